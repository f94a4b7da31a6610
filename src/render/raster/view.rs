//! Projection, clipping and triangle setup.

use super::super::camera::CameraDesc;
use super::tessellate::RasterMesh;
use glam::{Vec2, Vec3, Vec3A};

/// The camera's near clipping distance, in scene units. 1/w depth keeps its
/// precision however small this is; it only has to exclude w ≤ 0.
pub(super) const CAMERA_NEAR: f32 = 1e-3;

/// Clipping against |x| ≤ GUARD_BAND·w (and y) instead of the viewport
/// keeps screen coordinates small for the edge functions; what lies in the
/// guard band is rejected by the pixel loops.
pub(super) const GUARD_BAND: f32 = 1.25;

/// A view to rasterize from: the camera, a cube-map face or an orthographic
/// light view. Clip space is (x, y, w) with the visible region |x|, |y| ≤ w;
/// `depth` is the distance along `forward` (w itself for a perspective view).
#[derive(Clone, Copy, Debug)]
pub(super) struct View {
    pub(super) origin: Vec3A,
    pub(super) forward: Vec3A,
    /// Scaled so that x_clip = (p − origin)·right (likewise up).
    pub(super) right: Vec3A,
    pub(super) up: Vec3A,
    pub(super) perspective: bool,
    /// Near clipping distance along `forward` (perspective views only).
    pub(super) near: f32,
    pub(super) width: u32,
    pub(super) height: u32,
}

#[derive(Clone, Copy, Debug)]
pub(super) struct ClipVertex {
    pub(super) x: f32,
    pub(super) y: f32,
    pub(super) w: f32,
    pub(super) depth: f32,
    /// Barycentrics in the unclipped triangle (linear in clip space).
    pub(super) barycentric: Vec3,
}

impl ClipVertex {
    pub(super) fn lerp(self, other: ClipVertex, t: f32) -> ClipVertex {
        ClipVertex {
            x: self.x + (other.x - self.x) * t,
            y: self.y + (other.y - self.y) * t,
            w: self.w + (other.w - self.w) * t,
            depth: self.depth + (other.depth - self.depth) * t,
            barycentric: self.barycentric + (other.barycentric - self.barycentric) * t,
        }
    }
}

impl View {
    /// The same projection as `Camera::generate_ray` inverts: film x right,
    /// y down, the vertical field of view spanning the image height.
    pub(super) fn camera(desc: &CameraDesc, width: u32, height: u32) -> View {
        let forward = Vec3A::from(desc.look_at - desc.look_from).normalize();
        let right_unit = forward.cross(Vec3A::from(desc.up)).normalize();
        let up_unit = right_unit.cross(forward);
        let half_height = (desc.vertical_fov_degrees.to_radians() * 0.5).tan();
        let half_width = half_height * width as f32 / height as f32;
        View {
            origin: desc.look_from.into(),
            forward,
            right: right_unit / half_width,
            up: up_unit / half_height,
            perspective: true,
            near: CAMERA_NEAR,
            width,
            height,
        }
    }

    pub(super) fn clip_vertex(&self, p: Vec3A, barycentric: Vec3) -> ClipVertex {
        let relative = p - self.origin;
        let depth = relative.dot(self.forward);
        ClipVertex {
            x: relative.dot(self.right),
            y: relative.dot(self.up),
            w: if self.perspective { depth } else { 1.0 },
            depth,
            barycentric,
        }
    }

    /// Film coordinates (pixels, y down) of a clip-space point.
    pub(super) fn film(&self, x: f32, y: f32, w: f32) -> (f32, f32) {
        (
            (x / w + 1.0) * 0.5 * self.width as f32,
            (1.0 - y / w) * 0.5 * self.height as f32,
        )
    }

    /// Clips a triangle (Sutherland–Hodgman in homogeneous clip space,
    /// against the near plane and the guard band) and returns it as a fan.
    pub(super) fn clip_triangle(&self, corners: [Vec3A; 3], out: &mut Vec<ClipVertex>) {
        out.clear();
        let barycentrics = [Vec3::X, Vec3::Y, Vec3::Z];
        let mut polygon: Vec<ClipVertex> = (0..3)
            .map(|i| self.clip_vertex(corners[i], barycentrics[i]))
            .collect();
        let near = if self.perspective {
            self.near
        } else {
            f32::NEG_INFINITY
        };
        let planes: [&dyn Fn(&ClipVertex) -> f32; 5] = [
            &|v| v.w - near,
            &|v| GUARD_BAND * v.w - v.x,
            &|v| GUARD_BAND * v.w + v.x,
            &|v| GUARD_BAND * v.w - v.y,
            &|v| GUARD_BAND * v.w + v.y,
        ];
        let mut next = Vec::with_capacity(8);
        for plane in planes {
            if polygon.is_empty() {
                return;
            }
            next.clear();
            for index in 0..polygon.len() {
                let current = polygon[index];
                let following = polygon[(index + 1) % polygon.len()];
                let (d_current, d_following) = (plane(&current), plane(&following));
                if d_current >= 0.0 {
                    next.push(current);
                }
                if (d_current >= 0.0) != (d_following >= 0.0) {
                    let t = d_current / (d_current - d_following);
                    next.push(current.lerp(following, t));
                }
            }
            std::mem::swap(&mut polygon, &mut next);
        }
        out.extend(polygon);
    }
}

/// A clipped triangle on the film, set up for edge-function tests and
/// perspective-correct interpolation.
#[derive(Clone, Copy, Debug)]
pub(super) struct ScreenTriangle {
    pub(super) x0: f32,
    pub(super) y0: f32,
    /// Screen-space weight gradients: λ1 = dl1.x (x − x0) + dl1.y (y − y0),
    /// likewise λ2; λ0 = 1 − λ1 − λ2.
    pub(super) dl1: Vec2,
    pub(super) dl2: Vec2,
    pub(super) min: Vec2,
    pub(super) max: Vec2,
    /// 1/w at the three corners (linear in screen space, Watt §8.1.1).
    pub(super) inverse_w: Vec3,
    /// Each corner's unclipped barycentrics divided by its w.
    pub(super) barycentric_over_w: [Vec3; 3],
    pub(super) object: u32,
    pub(super) triangle: u32,
}

impl ScreenTriangle {
    /// Sets up the screen triangle of three projected corners; `None` when
    /// it has no area.
    pub(super) fn edge_setup(corners: [(f32, f32); 3]) -> Option<(f32, f32, Vec2, Vec2)> {
        let (x0, y0) = corners[0];
        let (x1, y1) = corners[1];
        let (x2, y2) = corners[2];
        // Edge functions (Pineda 1988) divided by the signed area, so the
        // inside test is the same for either winding.
        let area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
        if area == 0.0 || !area.is_finite() {
            return None;
        }
        let dl1 = Vec2::new(-(y0 - y2), x0 - x2) / area;
        let dl2 = Vec2::new(-(y1 - y0), x1 - x0) / area;
        Some((x0, y0, dl1, dl2))
    }

    /// Screen-space weights (λ0, λ1, λ2) at (x, y) when the point is inside.
    #[inline]
    pub(super) fn screen_weights(&self, x: f32, y: f32) -> Option<Vec3> {
        let dx = x - self.x0;
        let dy = y - self.y0;
        let l1 = self.dl1.x * dx + self.dl1.y * dy;
        let l2 = self.dl2.x * dx + self.dl2.y * dy;
        let l0 = 1.0 - l1 - l2;
        (l1 >= 0.0 && l2 >= 0.0 && l0 >= 0.0).then_some(Vec3::new(l0, l1, l2))
    }

    /// Perspective-correct barycentrics of the unclipped triangle at any
    /// film point, inside or (for quad neighbours) outside the triangle.
    pub(super) fn barycentric_at(&self, x: f32, y: f32) -> Option<Vec3> {
        let dx = x - self.x0;
        let dy = y - self.y0;
        let l1 = self.dl1.x * dx + self.dl1.y * dy;
        let l2 = self.dl2.x * dx + self.dl2.y * dy;
        let weights = Vec3::new(1.0 - l1 - l2, l1, l2);
        let inverse_w = self.inverse_w.dot(weights);
        if inverse_w <= 0.0 || !inverse_w.is_finite() {
            return None;
        }
        let over_w = self.barycentric_over_w[0] * weights.x
            + self.barycentric_over_w[1] * weights.y
            + self.barycentric_over_w[2] * weights.z;
        Some(over_w / inverse_w)
    }

    /// The pixel columns (inclusive, within min_x..=max_x) whose part of the
    /// strip y_top ≤ y ≤ y_bottom can meet the triangle: each of the three
    /// half-planes λ_i ≥ 0 bounds x once y is free in the strip (a
    /// conservative scan-line span, so no sample inside is ever skipped).
    pub(super) fn row_span(
        &self,
        y_top: f32,
        y_bottom: f32,
        min_x: i32,
        max_x: i32,
    ) -> Option<(u32, u32)> {
        let mut low = min_x as f32;
        let mut high = max_x as f32 + 1.0;
        let half_planes = [
            (self.dl1, 0.0),
            (self.dl2, 0.0),
            (-(self.dl1 + self.dl2), 1.0),
        ];
        for (gradient, at_first_corner) in half_planes {
            let best_y_term =
                (gradient.y * (y_top - self.y0)).max(gradient.y * (y_bottom - self.y0));
            // gradient.x (x − x0) ≥ −at_first_corner − best_y_term
            let needed = -at_first_corner - best_y_term;
            if gradient.x > 0.0 {
                low = low.max(self.x0 + needed / gradient.x);
            } else if gradient.x < 0.0 {
                high = high.min(self.x0 + needed / gradient.x);
            } else if needed > 0.0 {
                return None;
            }
        }
        // A hundredth of a pixel of slack for the rounding of the bounds.
        let first = (floor_exact(low - 0.01) as i32).max(min_x);
        let last = (floor_exact(high + 0.01) as i32).min(max_x);
        (first <= last).then_some((first as u32, last as u32))
    }

    /// Inclusive pixel bounds (min_x, max_x, min_y, max_y) clamped to the
    /// image; empty when min > max.
    pub(super) fn pixel_bounds(&self, width: u32, height: u32) -> (i32, i32, i32, i32) {
        let clamp_x = |v: f32| (floor_exact(v) as i32).clamp(0, width as i32 - 1);
        let clamp_y = |v: f32| (floor_exact(v) as i32).clamp(0, height as i32 - 1);
        if self.max.x < 0.0
            || self.max.y < 0.0
            || self.min.x >= width as f32
            || self.min.y >= height as f32
        {
            return (0, -1, 0, -1);
        }
        (
            clamp_x(self.min.x),
            clamp_x(self.max.x),
            clamp_y(self.min.y),
            clamp_y(self.max.y),
        )
    }
}

/// Every object's triangles, clipped and projected for the camera.
pub(super) fn camera_triangles(view: &View, meshes: &[RasterMesh]) -> Vec<ScreenTriangle> {
    let mut triangles = Vec::new();
    let mut polygon = Vec::new();
    for (object_index, mesh) in meshes.iter().enumerate() {
        for (triangle_index, corners) in mesh.triangles.iter().enumerate() {
            let corners = corners.map(|i| mesh.positions_world[i as usize]);
            view.clip_triangle(corners, &mut polygon);
            for fan in 1..polygon.len().saturating_sub(1) {
                let fan_corners = [polygon[0], polygon[fan], polygon[fan + 1]];
                let film = fan_corners.map(|v| view.film(v.x, v.y, v.w));
                let Some((x0, y0, dl1, dl2)) = ScreenTriangle::edge_setup(film) else {
                    continue;
                };
                let xs = film.map(|f| f.0);
                let ys = film.map(|f| f.1);
                triangles.push(ScreenTriangle {
                    x0,
                    y0,
                    dl1,
                    dl2,
                    min: Vec2::new(xs[0].min(xs[1]).min(xs[2]), ys[0].min(ys[1]).min(ys[2])),
                    max: Vec2::new(xs[0].max(xs[1]).max(xs[2]), ys[0].max(ys[1]).max(ys[2])),
                    inverse_w: Vec3::from(fan_corners.map(|v| 1.0 / v.w)),
                    barycentric_over_w: fan_corners.map(|v| v.barycentric / v.w),
                    object: object_index as u32,
                    triangle: triangle_index as u32,
                });
            }
        }
    }
    triangles
}

/// `v.floor()` to the bit, without the libm call `floor` is on baseline
/// x86-64 (≈ 40 instructions a call, 42 M of a 1.7 G-instruction raster
/// profile): truncate, then step down when truncation rounded up (v < 0).
/// Values of magnitude 2^23 and above are already integers (and NaN and
/// the infinities are their own floor), so they are returned unchanged.
#[inline]
pub(super) fn floor_exact(v: f32) -> f32 {
    if v.is_nan() || v.abs() >= 8_388_608.0 {
        return v;
    }
    let truncated = v as i32 as f32;
    if truncated > v {
        truncated - 1.0
    } else {
        truncated
    }
}

#[cfg(test)]
mod tests {
    use super::floor_exact;

    /// `floor_exact` must agree with libm's `floor` to the bit (the raster
    /// images are unchanged by it only then): integers, halves, values just
    /// below and above integers of either sign, the 2^23 boundary, the
    /// infinities and NaN, and a sweep of film-sized coordinates.
    #[test]
    fn floor_exact_matches_std_floor_to_the_bit() {
        let mut values = vec![
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            0.999_999_94,
            -0.999_999_94,
            1.000_000_1,
            -1.000_000_1,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            -8_388_608.0,
            1.0e20,
            -1.0e20,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
        ];
        for step in -40_000..40_000 {
            values.push(step as f32 * 0.037_5 + 0.001);
        }
        for v in values {
            let expected = v.floor();
            let got = floor_exact(v);
            // -0.0 and 0.0 are one value for every use here (a texel index,
            // a float base subtracted from a coordinate), so compare by value
            // for zeros and by bits otherwise.
            if expected == 0.0 {
                assert_eq!(got, 0.0, "floor_exact({v}) = {got}");
            } else {
                assert_eq!(got.to_bits(), expected.to_bits(), "floor_exact({v})");
            }
        }
        assert!(floor_exact(f32::NAN).is_nan());
    }
}
