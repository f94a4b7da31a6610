//! Shadow Z-buffers and their percentage-closer filtered lookups.

use super::super::film::SampleRng;
use super::super::light::{Light, orthonormal_basis};
use super::super::shape::SceneObject;
use super::SHADOW_MAP_RESOLUTION;
use super::tessellate::RasterMesh;
use super::view::{ScreenTriangle, View, floor_exact};
use glam::{Vec2, Vec3, Vec3A};

/// The shadow maps' near distance from the light (scene units).
pub(super) const SHADOW_NEAR: f32 = 1e-2;

/// Largest PCF kernel radius in texels (the penumbra of an area light is
/// clamped to it); the cube faces are widened by this much so a kernel
/// near a face's edge stays inside the face.
pub(super) const MAX_FILTER_RADIUS_TEXELS: f32 = 24.0;

/// Constant part of the depth bias, in texels of world size at the
/// receiver: the depth a texel-sized step can add on a surface facing the
/// light, plus the quantisation of the stored depth. The slope part comes
/// from the receiver plane (below), not from a constant.
pub(super) const DEPTH_BIAS_TEXELS: f32 = 1.5;

/// One depth map: the distance along the view's forward axis to the nearest
/// surface, per texel (∞ where nothing was drawn).
pub(super) struct DepthMap {
    pub(super) view: View,
    pub(super) depth: Vec<f32>,
    /// `min_levels[k]` holds the least depth over tiles of 2^(k+1) × 2^(k+1)
    /// texels (a min-depth pyramid, as hierarchical-Z keeps), so the
    /// blocker search can prove a whole region blocker-free with at most
    /// four reads instead of its taps.
    pub(super) min_levels: Vec<MinLevel>,
    /// World size of one texel at unit depth (`texel_world_size`), computed
    /// once: its square root and two divisions were paid per light lookup.
    pub(super) texel_per_unit_depth: f32,
}

/// One level of [`DepthMap::min_levels`].
pub(super) struct MinLevel {
    pub(super) side: usize,
    pub(super) min_depth: Vec<f32>,
}

/// Coarsest min-pyramid tile, in texels: the widest blocker search
/// (2 · MAX_FILTER_RADIUS_TEXELS + 1 = 49 texels) fits in 2 × 2 such tiles.
pub(super) const MAX_MIN_TILE_TEXELS: usize = 64;

/// The golden angle 2π (1 − 1/φ): successive taps of a Vogel spiral turn by
/// it, so any N of them spread evenly over the disc (Vogel 1979).
pub(super) const GOLDEN_ANGLE: f32 = 2.399_963;

impl DepthMap {
    /// Renders every object into a map seen through `view`, sampling at
    /// texel centres.
    pub(super) fn render(view: View, meshes: &[RasterMesh]) -> DepthMap {
        let resolution = view.width;
        let mut depth = vec![f32::INFINITY; (resolution * view.height) as usize];
        let mut polygon = Vec::new();
        for mesh in meshes {
            for corners in &mesh.triangles {
                let corners = corners.map(|i| mesh.positions_world[i as usize]);
                view.clip_triangle(corners, &mut polygon);
                for fan in 1..polygon.len().saturating_sub(1) {
                    let fan_corners = [polygon[0], polygon[fan], polygon[fan + 1]];
                    let film = fan_corners.map(|v| view.film(v.x, v.y, v.w));
                    let Some((x0, y0, dl1, dl2)) = ScreenTriangle::edge_setup(film) else {
                        continue;
                    };
                    // Linear in screen space: 1/w for a perspective view,
                    // the depth itself for an orthographic one.
                    let key = Vec3::from(
                        fan_corners.map(|v| if view.perspective { 1.0 / v.w } else { v.depth }),
                    );
                    let xs = film.map(|f| f.0);
                    let ys = film.map(|f| f.1);
                    let setup = ScreenTriangle {
                        x0,
                        y0,
                        dl1,
                        dl2,
                        min: Vec2::new(xs[0].min(xs[1]).min(xs[2]), ys[0].min(ys[1]).min(ys[2])),
                        max: Vec2::new(xs[0].max(xs[1]).max(xs[2]), ys[0].max(ys[1]).max(ys[2])),
                        inverse_w: Vec3::ZERO,
                        barycentric_over_w: [Vec3::ZERO; 3],
                        object: 0,
                        triangle: 0,
                    };
                    let (min_x, max_x, min_y, max_y) = setup.pixel_bounds(view.width, view.height);
                    for texel_y in min_y..=max_y {
                        let centre_y = texel_y as f32 + 0.5;
                        let Some((span_start, span_end)) =
                            setup.row_span(centre_y, centre_y, min_x, max_x)
                        else {
                            continue;
                        };
                        for texel_x in span_start as i32..=span_end as i32 {
                            let Some(weights) =
                                setup.screen_weights(texel_x as f32 + 0.5, texel_y as f32 + 0.5)
                            else {
                                continue;
                            };
                            let interpolated = key.dot(weights);
                            let distance = if view.perspective {
                                1.0 / interpolated
                            } else {
                                interpolated
                            };
                            let index = (texel_y as u32 * resolution + texel_x as u32) as usize;
                            if distance < depth[index] {
                                depth[index] = distance;
                            }
                        }
                    }
                }
            }
        }
        let min_levels = min_pyramid(&depth, resolution as usize, view.height as usize);
        let texel_per_unit_depth = 2.0 / view.right.length() / view.width as f32;
        DepthMap {
            view,
            depth,
            min_levels,
            texel_per_unit_depth,
        }
    }

    /// The least stored depth over the texels `[x0, x1] × [y0, y1]`
    /// (inclusive, clamped to the map), or a lower bound of it read from
    /// the coarsest pyramid level whose tiles cover the box in 2 × 2.
    pub(super) fn min_depth_over(&self, x0: i64, x1: i64, y0: i64, y1: i64) -> f32 {
        let clamp_x = |x: i64| x.clamp(0, self.view.width as i64 - 1) as usize;
        let clamp_y = |y: i64| y.clamp(0, self.view.height as i64 - 1) as usize;
        let (x0, x1, y0, y1) = (clamp_x(x0), clamp_x(x1), clamp_y(y0), clamp_y(y1));
        let extent = (x1 - x0).max(y1 - y0) + 1;
        // Smallest tile side 2^(k+1) ≥ extent: the box then meets at most
        // two tiles per axis.
        let level = (extent.next_power_of_two().trailing_zeros() as usize)
            .saturating_sub(1)
            .min(self.min_levels.len() - 1);
        let min_level = &self.min_levels[level];
        let shift = level + 1;
        let mut least = f32::INFINITY;
        for tile_y in (y0 >> shift)..=(y1 >> shift) {
            for tile_x in (x0 >> shift)..=(x1 >> shift) {
                least = least.min(min_level.min_depth[tile_y * min_level.side + tile_x]);
            }
        }
        least
    }

    /// The map coordinates (texels, continuous) and depth of a world point;
    /// `None` behind a perspective view.
    pub(super) fn project(&self, p: Vec3A) -> Option<(f32, f32, f32)> {
        let vertex = self.view.clip_vertex(p, Vec3::ZERO);
        if vertex.w <= 0.0 {
            return None;
        }
        let (x, y) = self.view.film(vertex.x, vertex.y, vertex.w);
        Some((x, y, vertex.depth))
    }

    /// The stored depth of the texel containing map point (x, y), clamped
    /// to the map. `x.max(0.0) as usize` is `floor` clamped at zero (NaN
    /// goes to 0 too) without the libm call `floor` is on baseline x86-64.
    #[inline]
    pub(super) fn depth_at(&self, x: f32, y: f32) -> f32 {
        let texel_x = (x.max(0.0) as usize).min(self.view.width as usize - 1);
        let texel_y = (y.max(0.0) as usize).min(self.view.height as usize - 1);
        self.depth[texel_y * self.view.width as usize + texel_x]
    }

    /// World size of one texel at `depth`.
    pub(super) fn texel_world_size(&self, depth: f32) -> f32 {
        let per_unit_depth = self.texel_per_unit_depth;
        if self.view.perspective {
            per_unit_depth * depth
        } else {
            per_unit_depth
        }
    }
}

/// The min-depth pyramid of a `width` × `height` depth map: level k holds
/// the minimum over tiles of 2^(k+1) texels a side, up to
/// MAX_MIN_TILE_TEXELS. Partial tiles at the edges take the minimum of the
/// texels they have.
pub(super) fn min_pyramid(depth: &[f32], width: usize, height: usize) -> Vec<MinLevel> {
    let mut levels: Vec<MinLevel> = Vec::new();
    let (mut source, mut source_width, mut source_height) = (depth.to_vec(), width, height);
    let mut tile = 2;
    while tile <= MAX_MIN_TILE_TEXELS {
        let side = source_width.div_ceil(2);
        let rows = source_height.div_ceil(2);
        let mut min_depth = Vec::with_capacity(side * rows);
        for tile_y in 0..rows {
            let row_a = &source[2 * tile_y * source_width..][..source_width];
            let row_b =
                &source[(2 * tile_y + 1).min(source_height - 1) * source_width..][..source_width];
            // Whole 2 × 2 tiles through chunks (no per-texel bounds checks:
            // this loop was 95 M instructions of a 1.6 G raster profile),
            // then the odd last column's 1 × 2 tile (x_a = x_b there, and
            // a.min(a) = a, so the value is the one the general formula gives).
            for (pair_a, pair_b) in row_a.chunks_exact(2).zip(row_b.chunks_exact(2)) {
                min_depth.push(pair_a[0].min(pair_a[1]).min(pair_b[0].min(pair_b[1])));
            }
            if source_width % 2 == 1 {
                min_depth.push(row_a[source_width - 1].min(row_b[source_width - 1]));
            }
        }
        source.clone_from(&min_depth);
        (source_width, source_height) = (side, rows);
        levels.push(MinLevel { side, min_depth });
        tile *= 2;
    }
    levels
}

/// A light's shadow Z-buffer.
pub(super) enum ShadowMap {
    /// Six 90° faces (widened by the filter margin) around a point or the
    /// centre of a spherical light, in the order +x, −x, +y, −y, +z, −z.
    Cube(Vec<DepthMap>),
    Orthographic(DepthMap),
    /// Nothing can cast a shadow (a directional light over no finite object).
    Unshadowed,
}

impl ShadowMap {
    pub(super) fn render(
        light: &Light,
        objects: &[SceneObject],
        meshes: &[RasterMesh],
    ) -> ShadowMap {
        match *light {
            Light::Point { position, .. } => Self::cube(position, meshes),
            Light::Sphere { centre, .. } => Self::cube(centre, meshes),
            Light::Directional { direction, .. } => {
                let forward = direction.normalize_or(Vec3A::NEG_Y);
                let (right_unit, up_unit) = orthonormal_basis(forward);
                // The finite objects' world bounds in light space: their
                // shadows fall inside this box's footprint along the light.
                let mut low = Vec3A::splat(f32::INFINITY);
                let mut high = Vec3A::splat(f32::NEG_INFINITY);
                for (object, mesh) in objects.iter().zip(meshes) {
                    if object.shape.bounds().is_none() {
                        continue;
                    }
                    for &p in &mesh.positions_world {
                        let light_space =
                            Vec3A::new(p.dot(right_unit), p.dot(up_unit), p.dot(forward));
                        low = low.min(light_space);
                        high = high.max(light_space);
                    }
                }
                if !low.is_finite() || !high.is_finite() {
                    return ShadowMap::Unshadowed;
                }
                let centre = (low + high) * 0.5;
                let half_extent = ((high.x - low.x).max(high.y - low.y) * 0.5).max(1e-3)
                    * (1.0 + 2.0 * (MAX_FILTER_RADIUS_TEXELS + 2.0) / SHADOW_MAP_RESOLUTION as f32);
                let view = View {
                    origin: right_unit * centre.x + up_unit * centre.y + forward * low.z,
                    forward,
                    right: right_unit / half_extent,
                    up: up_unit / half_extent,
                    perspective: false,
                    near: f32::NEG_INFINITY,
                    width: SHADOW_MAP_RESOLUTION,
                    height: SHADOW_MAP_RESOLUTION,
                };
                ShadowMap::Orthographic(DepthMap::render(view, meshes))
            }
        }
    }

    pub(super) fn cube(centre: Vec3A, meshes: &[RasterMesh]) -> ShadowMap {
        // Widen each face so a filter kernel near its edge stays on it.
        let half_tangent =
            1.0 + 2.0 * (MAX_FILTER_RADIUS_TEXELS + 2.0) / SHADOW_MAP_RESOLUTION as f32;
        let faces = [
            (Vec3A::X, Vec3A::NEG_Z, Vec3A::Y),
            (Vec3A::NEG_X, Vec3A::Z, Vec3A::Y),
            (Vec3A::Y, Vec3A::X, Vec3A::NEG_Z),
            (Vec3A::NEG_Y, Vec3A::X, Vec3A::Z),
            (Vec3A::Z, Vec3A::X, Vec3A::Y),
            (Vec3A::NEG_Z, Vec3A::NEG_X, Vec3A::Y),
        ];
        // The six faces are independent: render them in parallel (the
        // shadow pass is otherwise serial per light).
        use rayon::prelude::*;
        let maps = faces
            .par_iter()
            .map(|&(forward, right, up)| {
                let view = View {
                    origin: centre,
                    forward,
                    right: right / half_tangent,
                    up: up / half_tangent,
                    perspective: true,
                    near: SHADOW_NEAR,
                    width: SHADOW_MAP_RESOLUTION,
                    height: SHADOW_MAP_RESOLUTION,
                };
                DepthMap::render(view, meshes)
            })
            .collect();
        ShadowMap::Cube(maps)
    }

    /// The fraction of `light` that reaches world point `p` (geometric
    /// normal `ng`, facing the viewer), by percentage-closer filtering:
    /// the *comparisons* with the stored depths are averaged over a filter
    /// region, never the depths themselves (Reeves et al. 1987). The region
    /// is sampled at jittered points, as Reeves did, `taps` of them per
    /// camera sample so a pixel's samples together cover it densely.
    ///
    /// A spherical light's region is its penumbra, estimated the PCSS way
    /// (Fernando 2005): the mean depth d_b of the blockers found in a search
    /// region gives a penumbra width R (d_r − d_b) / d_b at the receiver
    /// (similar triangles between the light of radius R, the blocker and
    /// the receiver at depth d_r).
    ///
    /// Depth bias: a tap at texel offset (Δx, Δy) is compared with the
    /// receiver *plane's* depth there (d_r + ∂d/∂x Δx + ∂d/∂y Δy, the
    /// receiver-plane depth bias of Isidoro 2006, so a tilted receiver does
    /// not shadow itself across a wide kernel) minus DEPTH_BIAS_TEXELS
    /// texels' world size.
    pub(super) fn visibility(
        &self,
        light: &Light,
        p: Vec3A,
        ng: Vec3A,
        samples_per_pixel: u32,
        filter_rng: impl FnOnce() -> SampleRng,
    ) -> f32 {
        let map = match self {
            ShadowMap::Unshadowed => return 1.0,
            ShadowMap::Orthographic(map) => map,
            ShadowMap::Cube(faces) => {
                let (Light::Point {
                    position: centre, ..
                }
                | Light::Sphere { centre, .. }) = *light
                else {
                    return 1.0;
                };
                let relative = p - centre;
                let axis = relative.abs().max_position();
                &faces[axis * 2 + usize::from(relative[axis] < 0.0)]
            }
        };
        let Some((x, y, depth)) = map.project(p) else {
            return 1.0;
        };
        // The orthographic map covers the finite objects' footprint along
        // the light; a point outside it has no finite occluder between it
        // and the light. Without this test its taps read the clamped edge
        // texels, where the ground plane's own depth shadowed the whole far
        // ground from the directional light (29 levels darker than the
        // tracer across meshes.toml's horizon band).
        let inside_map =
            x >= 0.0 && y >= 0.0 && x < map.view.width as f32 && y < map.view.height as f32;
        if !map.view.perspective && !inside_map {
            return 1.0;
        }
        let texel = map.texel_world_size(depth);
        // The receiver plane's depth gradient in texels, from two tangent steps.
        let (tangent, bitangent) = orthonormal_basis(ng);
        let step = texel.max(1e-6);
        let gradient = match (
            map.project(p + tangent * step),
            map.project(p + bitangent * step),
        ) {
            (Some((xa, ya, da)), Some((xb, yb, db))) => {
                let (ax, ay, ad) = (xa - x, ya - y, da - depth);
                let (bx, by, bd) = (xb - x, yb - y, db - depth);
                let determinant = ax * by - ay * bx;
                if determinant.abs() > 1e-12 {
                    let gradient = Vec2::new(
                        (ad * by - bd * ay) / determinant,
                        (bd * ax - ad * bx) / determinant,
                    );
                    // Grazing receivers: clamp the slope to 8 texels of depth per texel.
                    gradient.clamp_length_max(8.0 * texel)
                } else {
                    Vec2::ZERO
                }
            }
            _ => Vec2::ZERO,
        };
        let bias = DEPTH_BIAS_TEXELS * texel;
        let receiver_at = |offset: Vec2| depth + gradient.dot(offset) - bias;

        let Light::Sphere {
            radius: light_radius,
            ..
        } = *light
        else {
            // A point or directional light has a hard shadow: filter the
            // comparisons of the four texels around (x, y) with bilinear
            // weights (the 2 × 2 PCF of graphics hardware), each texel's
            // receiver depth taken at its own centre. Deterministic, so
            // hard shadow edges carry no tap noise.
            let (base_x, base_y) = (floor_exact(x - 0.5), floor_exact(y - 0.5));
            let (fraction_x, fraction_y) = (x - 0.5 - base_x, y - 0.5 - base_y);
            let mut lit = 0.0;
            for (corner_y, weight_y) in [(0.0, 1.0 - fraction_y), (1.0, fraction_y)] {
                for (corner_x, weight_x) in [(0.0, 1.0 - fraction_x), (1.0, fraction_x)] {
                    let centre = Vec2::new(base_x + corner_x + 0.5, base_y + corner_y + 0.5);
                    let offset = centre - Vec2::new(x, y);
                    if map.depth_at(centre.x, centre.y) >= receiver_at(offset) {
                        lit += weight_x * weight_y;
                    }
                }
            }
            return lit;
        };

        // Blocker search: a blocker at depth d occludes part of the light
        // for taps up to R (d_r − d) / d away (world size at the receiver);
        // searching R covers blockers from halfway to the light down to the
        // receiver.
        let search_texels = (light_radius / texel).clamp(1.0, MAX_FILTER_RADIUS_TEXELS);
        // Early out: no stored depth in the search square is nearer than
        // the receiver plane's nearest point over it, so no tap can find a
        // blocker (the answer the taps would give, with ≤ 4 pyramid reads).
        // The 1e-5 relative slack covers the rounding of the per-tap sums.
        let deepest_receiver = depth + (gradient.x.abs() + gradient.y.abs()) * search_texels - bias;
        let least_stored = map.min_depth_over(
            floor_exact(x - search_texels) as i64,
            floor_exact(x + search_texels) as i64,
            floor_exact(y - search_texels) as i64,
            floor_exact(y + search_texels) as i64,
        );
        if least_stored >= deepest_receiver + deepest_receiver.abs() * 1e-5 {
            return 1.0;
        }
        // A spherical light: PCSS (Fernando 2005) with Reeves' comparisons
        // at the taps of a Vogel spiral (stratified in area over the disc),
        // rotated and radially jittered per camera sample so a pixel's
        // samples together cover the disc densely. About 64 taps per pixel
        // in all, at least 4 per camera sample.
        // The spiral is drawn only past the early out: its random rotation
        // and jitter come from this lookup's own stream, so skipping them
        // for an unshadowed receiver changes no other value.
        let taps = (64 / samples_per_pixel.max(1)).clamp(4, 16);
        let mut rng = filter_rng();
        let rotation_angle = std::f32::consts::TAU * rng.next_f32();
        let radial_jitter = rng.next_f32();
        let (sin_start, cos_start) = rotation_angle.sin_cos();
        let (sin_step, cos_step) = GOLDEN_ANGLE.sin_cos();
        let spiral = |radius: f32| {
            let mut direction = Vec2::new(cos_start, sin_start);
            (0..taps).map(move |tap| {
                let offset =
                    direction * (radius * ((tap as f32 + radial_jitter) / taps as f32).sqrt());
                direction = Vec2::new(
                    direction.x * cos_step - direction.y * sin_step,
                    direction.x * sin_step + direction.y * cos_step,
                );
                offset
            })
        };

        let mut blocker_sum = 0.0;
        let mut blocker_count = 0;
        for offset in spiral(search_texels) {
            let stored = map.depth_at(x + offset.x, y + offset.y);
            if stored < receiver_at(offset) {
                blocker_sum += stored;
                blocker_count += 1;
            }
        }
        if blocker_count == 0 {
            return 1.0;
        }
        let blocker_depth = blocker_sum / blocker_count as f32;
        let penumbra_world = light_radius * (depth - blocker_depth) / blocker_depth.max(1e-6);
        let radius = (penumbra_world / texel).clamp(1.0, MAX_FILTER_RADIUS_TEXELS);
        let lit = spiral(radius)
            .filter(|&offset| map.depth_at(x + offset.x, y + offset.y) >= receiver_at(offset))
            .count();
        lit as f32 / taps as f32
    }
}
