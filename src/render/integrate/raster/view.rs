//! Projection, clipping and triangle setup.

use super::tessellate::RasterMesh;
use crate::render::geometry::camera::CameraDesc;
use crate::render::geometry::frame::relative_to;
use glam::{BVec4A, DVec3, Vec2, Vec3, Vec3A, Vec4};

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
    /// In the render frame whose origin is `frame_origin`, as
    /// `Camera::new` places the tracer's camera.
    pub(super) fn camera(desc: &CameraDesc, frame_origin: DVec3, width: u32, height: u32) -> View {
        let look_from = relative_to(desc.look_from, frame_origin);
        let forward = (relative_to(desc.look_at, frame_origin) - look_from).normalize();
        let right_unit = forward.cross(Vec3A::from(desc.up)).normalize();
        let up_unit = right_unit.cross(forward);
        let half_height = (desc.vertical_fov_degrees.to_radians() * 0.5).tan();
        let half_width = half_height * width as f32 / height as f32;
        View {
            origin: look_from,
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
        let vertices = [0, 1, 2].map(|i| self.clip_vertex(corners[i], barycentrics[i]));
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
        // The two common cases without clipping: a triangle inside every
        // plane is kept as it is (as clipping leaves it, to the bit), and
        // one wholly outside a plane has nothing inside (most triangles, for
        // a cube face's view; clipping could at most leave a rounding-thin
        // sliver along the plane).
        let inside = vertices.map(|v| planes.map(|plane| plane(&v) >= 0.0));
        if inside
            .iter()
            .all(|vertex| vertex.iter().all(|&inside| inside))
        {
            out.extend(vertices);
            return;
        }
        if (0..planes.len()).any(|plane| inside.iter().all(|vertex| !vertex[plane])) {
            return;
        }
        let mut polygon = vertices.to_vec();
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

    /// Screen-space weights (λ0, λ1, λ2) at (x, y), inside or not.
    #[inline]
    pub(super) fn weights_at(&self, x: f32, y: f32) -> Vec3 {
        let dx = x - self.x0;
        let dy = y - self.y0;
        let l1 = self.dl1.x * dx + self.dl1.y * dy;
        let l2 = self.dl2.x * dx + self.dl2.y * dy;
        let l0 = 1.0 - l1 - l2;
        Vec3::new(l0, l1, l2)
    }

    /// Four points' depth test quantities at once: whether each is inside
    /// (`weights_inside(weights_at(..))`) and its 1/w
    /// (`inverse_w.dot(weights_at(..))`), every lane computed with the
    /// scalar forms' operations in their order (no FMA), so to the bit.
    #[inline]
    pub(super) fn depth_lanes(&self, x: Vec4, y: Vec4) -> (BVec4A, Vec4) {
        let dx = x - Vec4::splat(self.x0);
        let dy = y - Vec4::splat(self.y0);
        let l1 = Vec4::splat(self.dl1.x) * dx + Vec4::splat(self.dl1.y) * dy;
        let l2 = Vec4::splat(self.dl2.x) * dx + Vec4::splat(self.dl2.y) * dy;
        let l0 = Vec4::ONE - l1 - l2;
        let inside = l1.cmpge(Vec4::ZERO) & l2.cmpge(Vec4::ZERO) & l0.cmpge(Vec4::ZERO);
        let q = self.inverse_w;
        let inverse_w = Vec4::splat(q.x) * l0 + Vec4::splat(q.y) * l1 + Vec4::splat(q.z) * l2;
        (inside, inverse_w)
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

/// The inside test of screen weights (λ0, λ1, λ2): all non-negative, so a
/// sample on an edge belongs to both triangles that share it (the depth
/// test picks one), and NaN is outside.
#[inline]
pub(super) fn weights_inside(weights: Vec3) -> bool {
    weights.y >= 0.0 && weights.z >= 0.0 && weights.x >= 0.0
}

/// How much of a pixel a triangle covers, as far as its camera samples'
/// inside tests can tell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum PixelCoverage {
    /// No sample in the pixel is inside (`weights_inside`).
    Outside,
    /// Every sample in the pixel is inside.
    Inside,
    /// Test each sample.
    Partial,
}

/// A screen triangle of the camera pass, with what its samples'
/// perspective-correct barycentrics and 2×2-quad differences need.
#[derive(Clone, Copy, Debug)]
pub(super) struct CameraTriangle {
    pub(super) screen: ScreenTriangle,
    /// The unclipped barycentrics over w (xyz) and 1/w (w) at the first
    /// corner's film point (x0, y0), then their ∂/∂x and ∂/∂y: both are
    /// affine in screen space (Watt §8.1.1), so these give them anywhere.
    homogeneous: [Vec4; 3],
    /// (0, ∂(1/w)/∂x, ∂(1/w)/∂y, 0), for the partners' 1/w.
    inverse_w_steps: Vec4,
    /// Per weight λ_i: how far its value at a pixel's centre, as
    /// `weights_at` computes it, can be from its value at any sample of
    /// that pixel (see `pixel_coverage`).
    coverage_margin: Vec3,
}

/// A camera sample's perspective-correct barycentrics and their changes
/// across its 2×2 pixel quad.
#[derive(Clone, Copy, Debug)]
pub(super) struct SampleBarycentrics {
    pub(super) barycentric: Vec3A,
    /// Along the quad's column pair (x) and its row pair (y); zero where
    /// the other pixel of the pair lies behind the eye.
    pub(super) quad_differences: [Vec3A; 2],
}

impl CameraTriangle {
    fn new(screen: ScreenTriangle) -> CameraTriangle {
        // (b/w, 1/w) = h0 λ0 + h1 λ1 + h2 λ2 with λ0 = 1 − λ1 − λ2: h0 at
        // (x0, y0), where λ = (1, 0, 0), and gradient
        // (h1 − h0) ∇λ1 + (h2 − h0) ∇λ2.
        let q = screen.inverse_w.to_array();
        let [h0, h1, h2] =
            [0, 1, 2].map(|i| Vec3A::from(screen.barycentric_over_w[i]).extend(q[i]));
        let (dl1, dl2) = (screen.dl1, screen.dl2);
        let along_x = (h1 - h0) * dl1.x + (h2 - h0) * dl2.x;
        let along_y = (h1 - h0) * dl1.y + (h2 - h0) * dl2.y;
        CameraTriangle {
            screen,
            homogeneous: [h0, along_x, along_y],
            inverse_w_steps: Vec4::new(0.0, along_x.w, along_y.w, 0.0),
            coverage_margin: coverage_margin(&screen),
        }
    }

    /// Whether the triangle covers none, all or part of the samples of the
    /// pixel whose top-left corner is (pixel_x, pixel_y), from its weights
    /// at the pixel's centre: exactly what testing every sample with
    /// `weights_inside(weights_at(..))` would find, for Outside and Inside, rounding
    /// included (the margins bound it), so the pixel loop may skip the
    /// tests and the image does not change.
    #[inline]
    pub(super) fn pixel_coverage(&self, pixel_x: f32, pixel_y: f32) -> PixelCoverage {
        let centre = self.screen.weights_at(pixel_x + 0.5, pixel_y + 0.5);
        if centre.cmplt(-self.coverage_margin).any() {
            PixelCoverage::Outside
        } else if centre.cmpge(self.coverage_margin).all() {
            PixelCoverage::Inside
        } else {
            // Near an edge, or NaN anywhere.
            PixelCoverage::Partial
        }
    }

    /// The perspective-correct barycentrics of the unclipped triangle at
    /// the film point (x, y) of a sample, and their differences across the
    /// sample's 2×2 pixel quad at its own sub-pixel offset (a GPU's quad
    /// derivatives). `partner` is the direction of the other pixel of each
    /// pair: +1 from a quad's left column (top row), −1 from its right
    /// column (bottom row); without it the differences are zero and not
    /// computed. `None` where 1/w ≤ 0 at the sample (only on a degenerate
    /// edge).
    ///
    /// Closed form, exact in real arithmetic: b = N/D with N = b/w and
    /// D = 1/w affine in screen space, so one pixel along x they are
    /// N ± N_x and D ± D_x, and
    /// b(x + 1) − b(x) = (N_x − b D_x) / D(x + 1) and
    /// b(x) − b(x − 1) = (N_x − b D_x) / D(x − 1):
    /// one division per axis instead of the partner's own barycentrics.
    #[inline]
    pub(super) fn sample_barycentrics(
        &self,
        x: f32,
        y: f32,
        partner: Option<Vec2>,
    ) -> Option<SampleBarycentrics> {
        let [at_first_corner, along_x, along_y] = self.homogeneous;
        let here =
            at_first_corner + along_x * (x - self.screen.x0) + along_y * (y - self.screen.y0);
        let inverse_w = here.w;
        let Some(partner) = partner else {
            // The vector test's first lane, alone.
            if !(inverse_w > 0.0 && inverse_w < f32::INFINITY) {
                return None;
            }
            return Some(SampleBarycentrics {
                barycentric: Vec3A::from_vec4(here) / inverse_w,
                quad_differences: [Vec3A::ZERO; 2],
            });
        };
        // 1/w at the sample and at its two partners, tested together
        // (0 < 1/w < ∞; one vector compare, where the scalar form compiles
        // to a float-class test per value).
        let inverse_ws = Vec4::splat(inverse_w)
            + Vec4::new(0.0, partner.x, partner.y, 0.0) * self.inverse_w_steps;
        let valid = (inverse_ws.cmpgt(Vec4::ZERO) & inverse_ws.cmplt(Vec4::INFINITY)).bitmask();
        if valid & 1 == 0 {
            return None;
        }
        let barycentric = Vec3A::from_vec4(here) / inverse_w;
        let difference = |gradient: Vec4, partner_inverse_w: f32, partner_valid: bool| {
            if partner_valid {
                (Vec3A::from_vec4(gradient) - barycentric * gradient.w) / partner_inverse_w
            } else {
                Vec3A::ZERO
            }
        };
        Some(SampleBarycentrics {
            barycentric,
            quad_differences: [
                difference(along_x, inverse_ws.y, valid & 2 != 0),
                difference(along_y, inverse_ws.z, valid & 4 != 0),
            ],
        })
    }
}

/// The margins of [`CameraTriangle::pixel_coverage`]. For a weight λ with
/// gradient g, the exact λ varies by at most h = (|g.x| + |g.y|) / 2
/// between a pixel's centre and any point of the pixel, and `weights_at`
/// evaluates λ1 = g.x (x − x0) + g.y (y − y0) to within
/// 3u (|g.x| |x − x0| + |g.y| |y − y0|) (u = 2⁻²⁴; one rounding each for
/// the difference, the product and the sum, no FMA), and
/// λ0 = (1 − λ1) − λ2 to within the errors of λ1 and λ2 plus 2u (1 + |λ1| + |λ2|).
/// Every pixel the loops visit lies within a pixel of the triangle's
/// bounding box, which holds (x0, y0), so |x − x0| ≤ (max.x − min.x) + 1.
/// A centre value at least h + 2E (E bounding the error at the centre and
/// at the sample alike) therefore leaves every sample's computed λ ≥ 0, and
/// one below −(h + 2E) leaves every sample's < 0. The bounds are taken
/// with room to spare (4u, 8u) for the rounding of the bounds themselves.
fn coverage_margin(screen: &ScreenTriangle) -> Vec3 {
    let u = f32::EPSILON * 0.5;
    let reach = screen.max - screen.min + Vec2::ONE;
    let (g1, g2) = (screen.dl1.abs(), screen.dl2.abs());
    let largest_1 = g1.dot(reach);
    let largest_2 = g2.dot(reach);
    let error_1 = 4.0 * u * largest_1;
    let error_2 = 4.0 * u * largest_2;
    let error_0 = error_1 + error_2 + 8.0 * u * (1.0 + largest_1 + largest_2);
    let half_extent = |g: Vec2| 0.5 * (g.x + g.y) * (1.0 + 4.0 * u);
    let g0 = (screen.dl1 + screen.dl2).abs() + 2.0 * u * (g1 + g2);
    Vec3::new(
        half_extent(g0) + 2.0 * error_0,
        half_extent(g1) + 2.0 * error_1,
        half_extent(g2) + 2.0 * error_2,
    )
}

/// Every object's triangles clipped against `view` (near plane, guard
/// band) and set up on its film, one fan triangle at a time with its clip
/// corners: what the camera pass and every depth map rasterize.
pub(super) fn for_each_screen_triangle(
    view: &View,
    meshes: &[RasterMesh],
    mut each: impl FnMut([ClipVertex; 3], ScreenTriangle),
) {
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
                each(
                    fan_corners,
                    ScreenTriangle {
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
                    },
                );
            }
        }
    }
}

/// Every object's triangles, clipped and projected for the camera.
pub(super) fn camera_triangles(view: &View, meshes: &[RasterMesh]) -> Vec<CameraTriangle> {
    let mut triangles = Vec::new();
    for_each_screen_triangle(view, meshes, |_, screen| {
        triangles.push(CameraTriangle::new(screen));
    });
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
    use super::{CameraTriangle, PixelCoverage, ScreenTriangle, floor_exact, weights_inside};
    use glam::{Vec2, Vec3, Vec3A};

    /// A clipped-looking screen triangle: corners at film points with
    /// different depths and general (not unit) unclipped barycentrics.
    fn perspective_triangle(film: [(f32, f32); 3], w: [f32; 3]) -> CameraTriangle {
        let (x0, y0, dl1, dl2) = ScreenTriangle::edge_setup(film).unwrap();
        let barycentrics = [
            Vec3::new(0.7, 0.2, 0.1),
            Vec3::new(0.1, 0.8, 0.1),
            Vec3::new(0.05, 0.15, 0.8),
        ];
        CameraTriangle::new(ScreenTriangle {
            x0,
            y0,
            dl1,
            dl2,
            min: Vec2::ZERO,
            max: Vec2::splat(64.0),
            inverse_w: Vec3::from(w.map(|w| 1.0 / w)),
            barycentric_over_w: [0, 1, 2].map(|i| barycentrics[i] / w[i]),
            object: 0,
            triangle: 0,
        })
    }

    /// Triangles large and small, thin and far from the first corner.
    fn coverage_triangles() -> [CameraTriangle; 4] {
        [
            perspective_triangle([(3.0, 2.0), (60.0, 9.0), (20.0, 55.0)], [1.0, 4.0, 9.0]),
            perspective_triangle([(0.3, 0.1), (63.7, 30.2), (1.1, 63.9)], [1.0, 1.0, 1.0]),
            // A sliver: nearly parallel long edges.
            perspective_triangle([(0.5, 0.5), (63.5, 40.0), (63.5, 40.8)], [1.0, 1.0, 1.0]),
            // Small, inside a few pixels.
            perspective_triangle([(10.2, 10.7), (12.9, 11.1), (11.4, 13.6)], [2.0, 3.0, 4.0]),
        ]
    }

    /// `pixel_coverage` agrees with testing every sample: in an Inside
    /// pixel every point is inside (`weights_inside`), in an Outside one none
    /// does, for triangles large and small, thin and far from the first
    /// corner, at points across the pixel including its closed edges.
    /// Most pixels of a large triangle are classified, not left Partial.
    #[test]
    fn pixel_coverage_agrees_with_every_sample_test() {
        let triangles = coverage_triangles();
        let offsets = [
            0.0,
            f32::EPSILON,
            0.013,
            0.25,
            0.5,
            0.731,
            0.999,
            1.0 - f32::EPSILON,
            1.0,
        ];
        let (mut inside, mut outside, mut partial) = (0, 0, 0);
        for triangle in &triangles {
            for pixel_y in 0..64 {
                for pixel_x in 0..64 {
                    let (x, y) = (pixel_x as f32, pixel_y as f32);
                    let coverage = triangle.pixel_coverage(x, y);
                    match coverage {
                        PixelCoverage::Inside => inside += 1,
                        PixelCoverage::Outside => outside += 1,
                        PixelCoverage::Partial => {
                            partial += 1;
                            continue;
                        }
                    }
                    for &offset_y in &offsets {
                        for &offset_x in &offsets {
                            let passes = weights_inside(
                                triangle.screen.weights_at(x + offset_x, y + offset_y),
                            );
                            assert_eq!(
                                passes,
                                coverage == PixelCoverage::Inside,
                                "{coverage:?} pixel ({pixel_x}, {pixel_y}) at +({offset_x}, {offset_y})"
                            );
                        }
                    }
                }
            }
        }
        assert!(
            inside > 2000 && outside > 6000,
            "{inside} {outside} {partial}"
        );
        assert!(partial < inside + outside, "{inside} {outside} {partial}");
    }

    /// `depth_lanes` is the scalar depth test to the bit: the same inside
    /// verdicts and 1/w bits as `weights_inside(weights_at(..))` and
    /// `inverse_w.dot(weights_at(..))`, at points inside and outside
    /// several triangles.
    #[test]
    fn depth_lanes_match_the_scalar_test_to_the_bit() {
        let triangles = coverage_triangles();
        let (mut inside, mut outside) = (0, 0);
        for triangle in &triangles {
            let screen = &triangle.screen;
            for step in 0..4096 {
                let xs = [0, 1, 2, 3].map(|k| ((step * 4 + k) % 257) as f32 * 0.251 - 0.3);
                let ys = [0, 1, 2, 3].map(|k| ((step * 4 + k) / 257) as f32 * 1.013 + 0.07);
                let (lanes_inside, lanes_w) =
                    screen.depth_lanes(glam::Vec4::from(xs), glam::Vec4::from(ys));
                let mask = lanes_inside.bitmask();
                for k in 0..4 {
                    let weights = screen.weights_at(xs[k], ys[k]);
                    let expected = weights_inside(weights);
                    assert_eq!(mask & (1 << k) != 0, expected, "({}, {})", xs[k], ys[k]);
                    assert_eq!(
                        lanes_w.to_array()[k].to_bits(),
                        screen.inverse_w.dot(weights).to_bits(),
                        "({}, {})",
                        xs[k],
                        ys[k]
                    );
                    if expected {
                        inside += 1;
                    } else {
                        outside += 1;
                    }
                }
            }
        }
        assert!(inside > 1000 && outside > 1000, "{inside} {outside}");
    }

    /// Perspective-correct barycentrics and 1/w at a film point, in f64
    /// from the triangle's own (f32) set-up: the reference the closed form
    /// is held to.
    fn barycentric_f64(triangle: &ScreenTriangle, x: f64, y: f64) -> ([f64; 3], f64) {
        let dx = x - triangle.x0 as f64;
        let dy = y - triangle.y0 as f64;
        let l1 = triangle.dl1.x as f64 * dx + triangle.dl1.y as f64 * dy;
        let l2 = triangle.dl2.x as f64 * dx + triangle.dl2.y as f64 * dy;
        let weights = [1.0 - l1 - l2, l1, l2];
        let q = triangle.inverse_w.to_array();
        let inverse_w: f64 = (0..3).map(|j| weights[j] * q[j] as f64).sum();
        let barycentric = [0, 1, 2].map(|i| {
            (0..3)
                .map(|j| weights[j] * triangle.barycentric_over_w[j][i] as f64)
                .sum::<f64>()
                / inverse_w
        });
        (barycentric, inverse_w)
    }

    /// `sample_barycentrics` gives the sample's perspective-correct
    /// barycentrics, and as its quad differences the differences of the
    /// partner pixel's barycentrics (what the rasterizer evaluated
    /// explicitly before), from either column and row of a quad, inside
    /// the triangle and for partners outside it, to f32 rounding where the
    /// partner's 1/w is not itself lost to cancellation; a partner behind
    /// the eye gives a zero difference, a sample behind it none at all.
    #[test]
    fn sample_barycentrics_and_quad_differences_match_an_f64_evaluation() {
        let triangles = [
            perspective_triangle([(3.0, 2.0), (60.0, 9.0), (20.0, 55.0)], [1.0, 4.0, 9.0]),
            perspective_triangle([(10.5, 40.25), (50.0, 3.0), (5.0, 7.5)], [30.0, 2.0, 0.5]),
            perspective_triangle([(0.0, 0.0), (64.0, 1.0), (1.0, 64.0)], [2.0, 2.0, 2.0]),
        ];
        let close = |got: f32, expected: f64, scale: f64| {
            (got as f64 - expected).abs() <= 1e-4 * scale.max(1e-2)
        };
        let mut compared = 0;
        for triangle in &triangles {
            let largest_inverse_w = triangle.screen.inverse_w.max_element() as f64;
            for step in 0..400 {
                let x = 1.0 + (step % 20) as f32 * 3.1 + 0.37;
                let y = 1.0 + (step / 20) as f32 * 3.1 + 0.61;
                let partner = Vec2::new(
                    if x as u32 & 1 == 0 { 1.0 } else { -1.0 },
                    if y as u32 & 1 == 0 { 1.0 } else { -1.0 },
                );
                let got = triangle.sample_barycentrics(x, y, Some(partner));
                let alone = triangle.sample_barycentrics(x, y, None);
                assert_eq!(
                    got.map(|b| b.barycentric.to_array().map(f32::to_bits)),
                    alone.map(|b| b.barycentric.to_array().map(f32::to_bits)),
                    "at ({x}, {y}): without the partner"
                );
                let (own, own_inverse_w) = barycentric_f64(&triangle.screen, x as f64, y as f64);
                if own_inverse_w < 0.05 * largest_inverse_w {
                    // Behind the eye, or ill-conditioned in any f32 evaluation.
                    assert!(own_inverse_w > 0.0 || got.is_none(), "at ({x}, {y})");
                    continue;
                }
                let got = got.unwrap_or_else(|| panic!("at ({x}, {y}): no barycentrics"));
                let own_scale = own.iter().fold(0.0f64, |m, e| m.max(e.abs()));
                for (i, &expected) in own.iter().enumerate() {
                    assert!(
                        close(got.barycentric[i], expected, own_scale),
                        "at ({x}, {y})"
                    );
                }
                let partners = [
                    (x as f64 + partner.x as f64, y as f64, partner.x as f64),
                    (x as f64, y as f64 + partner.y as f64, partner.y as f64),
                ];
                for (difference, (px, py, sign)) in got.quad_differences.into_iter().zip(partners) {
                    let (other, other_inverse_w) = barycentric_f64(&triangle.screen, px, py);
                    if other_inverse_w <= 0.0 {
                        assert_eq!(difference, Vec3A::ZERO, "at ({x}, {y}): behind the eye");
                        continue;
                    }
                    if other_inverse_w < 0.05 * largest_inverse_w {
                        continue; // ill-conditioned in any f32 evaluation
                    }
                    let expected = [0, 1, 2].map(|i| (other[i] - own[i]) * sign);
                    let scale = expected.iter().fold(0.0f64, |m, e| m.max(e.abs()));
                    for (i, &expected_i) in expected.iter().enumerate() {
                        assert!(
                            close(difference[i], expected_i, scale),
                            "at ({x}, {y}): {difference} vs {expected:?}"
                        );
                    }
                    compared += 1;
                }
            }
        }
        assert!(compared > 1000, "{compared}");
        // A partner behind the eye: 1/w falls to zero one pixel away.
        let steep = perspective_triangle([(0.0, 0.0), (1.0, 0.0), (0.0, 8.0)], [1.0, 1e9, 1.0]);
        let sample = steep
            .sample_barycentrics(0.9, 0.5, Some(Vec2::ONE))
            .unwrap();
        assert_eq!(sample.quad_differences[0], Vec3A::ZERO);
        assert_ne!(sample.quad_differences[1], Vec3A::ZERO);
        // A sample behind the eye has no barycentrics.
        assert!(
            steep
                .sample_barycentrics(1.9, 0.5, Some(Vec2::ONE))
                .is_none()
        );
        assert!(steep.sample_barycentrics(1.9, 0.5, None).is_none());
    }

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
