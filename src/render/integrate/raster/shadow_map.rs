//! Shadow Z-buffers and their percentage-closer filtered lookups.

use super::tessellate::RasterMesh;
use super::view::{ScreenTriangle, View, floor_exact, for_each_screen_triangle};
use crate::render::film::SampleRng;
use crate::render::geometry::light::{Light, orthonormal_basis};
use crate::render::geometry::shape::SceneObject;
use glam::{Vec2, Vec3A, Vec4};

/// Side of every shadow Z-buffer (each cube face, and the orthographic map).
/// 1024² keeps a 512-pixel image's shadow edges to about a pixel for the
/// default scene's key light, at 4 MB a face.
const SHADOW_MAP_RESOLUTION: u32 = 1024;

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
    /// How the point a map texel sees moves per texel step in x and in y:
    /// for a perspective view, the derivatives of the direction D(x, y)
    /// scaled to unit depth (D·forward = 1), for an orthographic one, of
    /// the ray origin. They give the receiver plane's depth slope in closed
    /// form ([`DepthMap::receiver_plane_gradient`]).
    pub(super) texel_steps: [Vec3A; 2],
    /// Half the map's size in texels (film x = (ndc_x + 1) · half width).
    pub(super) half_size: Vec2,
    /// The last texel's column and row (width − 1, height − 1).
    pub(super) last_texel: (i32, i32),
}

/// One level of [`DepthMap::min_levels`].
pub(super) struct MinLevel {
    pub(super) side: usize,
    pub(super) min_depth: Vec<f32>,
}

/// Coarsest min-pyramid tile, in texels: the widest blocker search
/// (2 · MAX_FILTER_RADIUS_TEXELS + 1 = 49 texels) fits in 2 × 2 such tiles.
pub(super) const MAX_MIN_TILE_TEXELS: usize = 64;

/// cos and sin of the golden angle 2π (1 − 1/φ) ≈ 2.399963 rad: successive
/// taps of a Vogel spiral turn by it, so any N of them spread evenly over
/// the disc (Vogel 1979).
const GOLDEN_ANGLE_COS: f32 = -0.737_368_9;
const GOLDEN_ANGLE_SIN: f32 = 0.675_490_3;

/// Most PCSS taps per lookup.
const MAX_TAPS: usize = 16;

/// Unit vectors at 1024 evenly spaced angles, so a random rotation of the
/// tap spiral is one table read instead of a `sin_cos` call.
static UNIT_CIRCLE: std::sync::LazyLock<[Vec2; 1024]> = std::sync::LazyLock::new(|| {
    std::array::from_fn(|k| {
        let (sin, cos) = (std::f32::consts::TAU * (k as f32 + 0.5) / 1024.0).sin_cos();
        Vec2::new(cos, sin)
    })
});

/// The unit vector at `turns` of a full turn, `turns` ∈ [0, 1), rounded
/// to 1/1024 of a turn.
fn unit_vector_at(turns: f32) -> Vec2 {
    UNIT_CIRCLE[((turns * 1024.0) as usize).min(1023)]
}

/// Taps of the once-per-pixel blocker search (32 measured no closer to
/// the tracer than 16 on checker_sphere and meshes).
const BLOCKER_SEARCH_TAPS: usize = 16;

/// `taps` (≤ N) points of a Vogel spiral on the unit disc, rotated and
/// radially jittered by two draws of `rng`: tap k at angle θ + k·golden
/// angle and radius sqrt((k + jitter) / taps).
fn vogel_spiral<const N: usize>(taps: usize, rng: &mut SampleRng) -> [Vec2; N] {
    let mut direction = unit_vector_at(rng.next_f32());
    let radial_jitter = rng.next_f32();
    let inverse_taps = 1.0 / taps as f32;
    let mut spiral = [Vec2::ZERO; N];
    for (tap, offset) in spiral[..taps.min(N)].iter_mut().enumerate() {
        *offset = direction * ((tap as f32 + radial_jitter) * inverse_taps).sqrt();
        direction = Vec2::new(
            direction.x * GOLDEN_ANGLE_COS - direction.y * GOLDEN_ANGLE_SIN,
            direction.x * GOLDEN_ANGLE_SIN + direction.y * GOLDEN_ANGLE_COS,
        );
    }
    spiral
}

/// The receiver plane's depth around a lookup, less the depth bias: at
/// texel offset o from the lookup, `biased_depth + gradient · o`.
pub(super) struct ReceiverPlane {
    biased_depth: f32,
    gradient: Vec2,
}

impl ReceiverPlane {
    #[inline]
    fn at(&self, offset: Vec2) -> f32 {
        self.biased_depth + self.gradient.dot(offset)
    }

    /// The plane's greatest depth over the square of half-side `half_side`
    /// texels around the lookup.
    fn farthest_within(&self, half_side: f32) -> f32 {
        self.biased_depth + (self.gradient.x.abs() + self.gradient.y.abs()) * half_side
    }
}

/// The last blocker search of one spherical light, shared by the camera
/// samples of one pixel on one surface: its key (the caller's pixel and
/// object) and what it found. The samples of a pixel lie within about a
/// texel of each other in the map while the search spans the light's whole
/// penumbra reach (up to MAX_FILTER_RADIUS_TEXELS), so one search with a
/// pixel's worth of taps estimates the blockers as well as sixteen small
/// ones, and a pixel with no blocker near it costs one search, not one per
/// sample. Each sample still filters with its own taps at its own point.
#[derive(Clone, Copy, Debug)]
pub(super) struct BlockerCache {
    key: u64,
    mean_blocker_depth: Option<f32>,
}

impl Default for BlockerCache {
    fn default() -> Self {
        BlockerCache {
            key: u64::MAX,
            mean_blocker_depth: None,
        }
    }
}

impl DepthMap {
    /// Renders every object into a map seen through `view`, sampling at
    /// texel centres, with the min-depth pyramid only when `min_pyramid`
    /// asks (only a spherical light's blocker search reads it;
    /// [`DepthMap::min_depth_over`] must not be called without it).
    pub(super) fn render(view: View, meshes: &[RasterMesh], min_pyramid: bool) -> DepthMap {
        use rayon::prelude::*;
        let resolution = view.width as usize;
        // Rasterized as *nearness*, a quantity linear in screen space and
        // larger for nearer surfaces: 1/w for a perspective view, −depth
        // for an orthographic one; converted to depth once at the end (one
        // division per texel, not one per covered texel per triangle).
        let mut triangles = Vec::new();
        for_each_screen_triangle(&view, meshes, |fan_corners, setup| {
            let bounds = setup.pixel_bounds(view.width, view.height);
            if bounds.2 > bounds.3 {
                return;
            }
            let key = fan_corners.map(|v| {
                if view.perspective {
                    1.0 / v.w
                } else {
                    -v.depth
                }
            });
            triangles.push((setup, key, bounds));
        });
        // Strips of rows in parallel (the map of a single light is otherwise
        // one thread's work while the others wait for it), each strip taking
        // the triangles in the same order, so every texel sees the same
        // sequence of candidates and keeps the same value.
        const STRIP_ROWS: usize = 32;
        let mut nearness = vec![f32::NEG_INFINITY; resolution * view.height as usize];
        nearness
            .par_chunks_mut(STRIP_ROWS * resolution)
            .enumerate()
            .for_each(|(strip, texels)| {
                let first_row = (strip * STRIP_ROWS) as i32;
                let last_row = first_row + (texels.len() / resolution) as i32 - 1;
                for (setup, key, (min_x, max_x, min_y, max_y)) in &triangles {
                    if *max_y < first_row || *min_y > last_row {
                        continue;
                    }
                    for texel_y in (*min_y).max(first_row)..=(*max_y).min(last_row) {
                        let row = (texel_y - first_row) as usize * resolution;
                        rasterize_row(
                            setup,
                            key,
                            texel_y,
                            *min_x,
                            *max_x,
                            &mut texels[row..][..resolution],
                        );
                    }
                }
            });
        // In place: 1/(−∞) would be −0, and an empty texel is infinitely far.
        if view.perspective {
            for n in &mut nearness {
                *n = if *n > 0.0 { 1.0 / *n } else { f32::INFINITY };
            }
        } else {
            for n in &mut nearness {
                *n = -*n;
            }
        }
        let depth = nearness;
        let min_levels = if min_pyramid {
            self::min_pyramid(&depth, resolution, view.height as usize)
        } else {
            Vec::new()
        };
        let texel_per_unit_depth = 2.0 / view.right.length() / view.width as f32;
        // x_clip = r·right spans [−1, 1] over the width (per unit depth for a
        // perspective view), so one texel moves the seen point by
        // (2 / width) right / |right|²; film y runs down, against `up`.
        let texel_steps = [
            view.right * (2.0 / view.width as f32 / view.right.length_squared()),
            view.up * (-2.0 / view.height as f32 / view.up.length_squared()),
        ];
        DepthMap {
            view,
            depth,
            min_levels,
            texel_per_unit_depth,
            texel_steps,
            half_size: Vec2::new(view.width as f32, view.height as f32) * 0.5,
            last_texel: (view.width as i32 - 1, view.height as i32 - 1),
        }
    }

    /// A lower bound of the stored depths over the map region
    /// `[x0, x1] × [y0, y1]` (continuous texel coordinates, clamped to the
    /// map): the least of the ≤ 2 × 2 tiles of the finest pyramid level
    /// whose tiles are at least as wide as the region. Truncation stands
    /// for `floor` as in [`DepthMap::depth_at`].
    pub(super) fn min_depth_over(&self, x0: f32, x1: f32, y0: f32, y1: f32) -> f32 {
        let clamp_x = |x: f32| (x as i32).max(0).min(self.last_texel.0) as usize;
        let clamp_y = |y: f32| (y as i32).max(0).min(self.last_texel.1) as usize;
        let (x0, x1, y0, y1) = (clamp_x(x0), clamp_x(x1), clamp_y(y0), clamp_y(y1));
        let extent = (x1 - x0).max(y1 - y0) + 1;
        // Smallest tile side 2^(k+1) ≥ extent: the region then meets at
        // most two tiles per axis.
        let level = (extent.next_power_of_two().trailing_zeros() as usize)
            .saturating_sub(1)
            .min(self.min_levels.len() - 1);
        let min_level = &self.min_levels[level];
        let shift = level + 1;
        let (tile_x0, tile_x1) = (x0 >> shift, x1 >> shift);
        let (tile_y0, tile_y1) = (y0 >> shift, y1 >> shift);
        let tiles = &min_level.min_depth;
        if tile_x1 - tile_x0 <= 1 && tile_y1 - tile_y0 <= 1 {
            // The common case, unrolled: four reads (a repeated tile is
            // read twice, which changes no minimum).
            let (row0, row1) = (tile_y0 * min_level.side, tile_y1 * min_level.side);
            return tiles[row0 + tile_x0]
                .min(tiles[row0 + tile_x1])
                .min(tiles[row1 + tile_x0].min(tiles[row1 + tile_x1]));
        }
        // Wider than the coarsest level's pairs of tiles.
        let mut least = f32::INFINITY;
        for tile_y in tile_y0..=tile_y1 {
            for &tile in
                &tiles[tile_y * min_level.side + tile_x0..=tile_y * min_level.side + tile_x1]
            {
                least = least.min(tile);
            }
        }
        least
    }

    /// The map coordinates (texels, continuous) and depth of a world point;
    /// `None` behind a perspective view. `View::film` of
    /// `View::clip_vertex`, with one division (1/depth) instead of two.
    #[inline]
    pub(super) fn project(&self, p: Vec3A) -> Option<(f32, f32, f32)> {
        let view = &self.view;
        let relative = p - view.origin;
        let depth = relative.dot(view.forward);
        let (clip_x, clip_y) = (relative.dot(view.right), relative.dot(view.up));
        let (ndc_x, ndc_y) = if view.perspective {
            if depth <= 0.0 {
                return None;
            }
            let inverse_depth = 1.0 / depth;
            (clip_x * inverse_depth, clip_y * inverse_depth)
        } else {
            (clip_x, clip_y)
        };
        Some((
            (ndc_x + 1.0) * self.half_size.x,
            (1.0 - ndc_y) * self.half_size.y,
            depth,
        ))
    }

    /// The stored depth of the texel containing map point (x, y), clamped
    /// to the map. Truncation is `floor` wherever the clamp does not
    /// decide (it differs only on (−1, 0), which clamps to 0 either way;
    /// NaN goes to 0), and an f32 → i32 cast is one instruction where
    /// f32 → usize is a 64-bit two-way conversion and `floor` a libm call.
    #[inline]
    pub(super) fn depth_at(&self, x: f32, y: f32) -> f32 {
        let texel_x = (x as i32).max(0).min(self.last_texel.0) as usize;
        let texel_y = (y as i32).max(0).min(self.last_texel.1) as usize;
        self.depth[texel_y * self.view.width as usize + texel_x]
    }

    /// PCSS's blocker search (Fernando 2005) around map point (x, y): the
    /// mean depth of the stored surfaces nearer than the receiver plane at
    /// BLOCKER_SEARCH_TAPS spiral taps
    /// over a disc of `radius_texels` (clamped to [1, MAX_FILTER_RADIUS_TEXELS]),
    /// or `None` when none is. A blocker at depth d occludes part of a light
    /// of radius R for taps up to R (d_r − d) / d away, so searching R's
    /// width in texels covers blockers from halfway to the light down to
    /// the receiver.
    pub(super) fn search_blockers(
        &self,
        x: f32,
        y: f32,
        radius_texels: f32,
        receiver: &ReceiverPlane,
        rng: &mut SampleRng,
    ) -> Option<f32> {
        let search_texels = radius_texels.clamp(1.0, MAX_FILTER_RADIUS_TEXELS);
        // Early out: no stored depth in the search square is nearer than
        // the receiver plane's farthest point over it, so no tap can find a
        // blocker (the answer the taps would give, with ≤ 4 pyramid reads).
        // The 1e-5 relative slack covers the rounding of the per-tap sums.
        let deepest_receiver = receiver.farthest_within(search_texels);
        let least_stored = self.min_depth_over(
            x - search_texels,
            x + search_texels,
            y - search_texels,
            y + search_texels,
        );
        if least_stored >= deepest_receiver + deepest_receiver.abs() * 1e-5 {
            return None;
        }
        let spiral: [Vec2; BLOCKER_SEARCH_TAPS] = vogel_spiral(BLOCKER_SEARCH_TAPS, rng);
        let mut blocker_sum = 0.0;
        let mut blocker_count = 0;
        for &unit in &spiral {
            let offset = unit * search_texels;
            let stored = self.depth_at(x + offset.x, y + offset.y);
            if stored < receiver.at(offset) {
                blocker_sum += stored;
                blocker_count += 1;
            }
        }
        (blocker_count > 0).then(|| blocker_sum / blocker_count as f32)
    }

    /// The depth slope ∂d/∂(x, y), in depth units per texel, of the plane
    /// through world point `p` (at `depth`) with normal `normal`, as the map
    /// sees it, clamped to 8 texels of depth per texel for grazing planes.
    ///
    /// Closed form, no extra projections: a perspective texel (x, y) sees
    /// the plane at depth t = (n·r) / (n·D(x, y)) with r = p − origin and
    /// n·D = (n·r)/d at the sample, so ∂t/∂x = −d² (n·∂D/∂x) / (n·r); an
    /// orthographic one at t = (n·r − n·E(x, y)) / (n·forward), so
    /// ∂t/∂x = −(n·∂E/∂x) / (n·forward). Either is independent of the sign
    /// of `normal`.
    pub(super) fn receiver_plane_gradient(&self, p: Vec3A, depth: f32, normal: Vec3A) -> Vec2 {
        let along = Vec2::new(
            normal.dot(self.texel_steps[0]),
            normal.dot(self.texel_steps[1]),
        );
        let scale = if self.view.perspective {
            -depth * depth / normal.dot(p - self.view.origin)
        } else {
            -1.0 / normal.dot(self.view.forward)
        };
        let limit = 8.0 * self.texel_world_size(depth);
        let gradient = along * scale;
        if gradient.is_finite() {
            gradient.clamp_length_max(limit)
        } else if scale.is_nan() {
            Vec2::ZERO
        } else {
            // An edge-on plane (n·r = 0): the slope in `along`'s direction
            // is unbounded; the clamp keeps its direction.
            along.normalize_or_zero() * (limit * scale.signum())
        }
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

/// One texel row of a depth-map triangle: every texel centre of the row
/// inside the triangle keeps the larger of its stored nearness and the
/// triangle's (`key` at the corners). λ1, λ2 and the key are affine in the
/// centre's x along the row (value = row part + x part · centre_x); four
/// texels at a time, each lane the scalar expression's own operations
/// (no FMA), so the stored values are the scalar loop's to the bit.
fn rasterize_row(
    setup: &ScreenTriangle,
    key: &[f32; 3],
    texel_y: i32,
    min_x: i32,
    max_x: i32,
    row: &mut [f32],
) {
    let centre_y = texel_y as f32 + 0.5;
    let Some((span_start, span_end)) = setup.row_span(centre_y, centre_y, min_x, max_x) else {
        return;
    };
    let (x0, y0, dl1, dl2) = (setup.x0, setup.y0, setup.dl1, setup.dl2);
    let (key_1, key_2) = (key[1] - key[0], key[2] - key[0]);
    let key_per_x = key_1 * dl1.x + key_2 * dl2.x;
    let dy = centre_y - y0;
    let l1_row = dl1.y * dy - dl1.x * x0;
    let l2_row = dl2.y * dy - dl2.x * x0;
    let key_row = key[0] + key_1 * l1_row + key_2 * l2_row;
    let texel = |centre_x: f32, stored: &mut f32| {
        let l1 = l1_row + dl1.x * centre_x;
        let l2 = l2_row + dl2.x * centre_x;
        let key_here = key_row + key_per_x * centre_x;
        if l1 >= 0.0 && l2 >= 0.0 && l1 + l2 <= 1.0 && key_here > *stored {
            *stored = key_here;
        }
    };
    let span = &mut row[span_start as usize..=span_end as usize];
    let mut chunks = span.chunks_exact_mut(4);
    let mut column = span_start as f32;
    let (l1_row4, l2_row4, key_row4) = (
        Vec4::splat(l1_row),
        Vec4::splat(l2_row),
        Vec4::splat(key_row),
    );
    let (dl1_x4, dl2_x4, key_per_x4) = (
        Vec4::splat(dl1.x),
        Vec4::splat(dl2.x),
        Vec4::splat(key_per_x),
    );
    for stored in &mut chunks {
        // Integers below 2^24 and their halves are exact in f32.
        let centre = Vec4::new(column, column + 1.0, column + 2.0, column + 3.0) + Vec4::splat(0.5);
        let l1 = l1_row4 + dl1_x4 * centre;
        let l2 = l2_row4 + dl2_x4 * centre;
        let key_here = key_row4 + key_per_x4 * centre;
        let current = Vec4::from_slice(stored);
        let take = l1.cmpge(Vec4::ZERO)
            & l2.cmpge(Vec4::ZERO)
            & (l1 + l2).cmple(Vec4::ONE)
            & key_here.cmpgt(current);
        Vec4::select(take, key_here, current).write_to_slice(stored);
        column += 4.0;
    }
    for stored in chunks.into_remainder() {
        texel(column + 0.5, stored);
        column += 1.0;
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
            // Only a spherical light's blocker search reads the min pyramid.
            Light::Point { position, .. } => Self::cube(position, meshes, false),
            Light::Sphere { centre, .. } => Self::cube(centre, meshes, true),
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
                ShadowMap::Orthographic(DepthMap::render(view, meshes, false))
            }
        }
    }

    pub(super) fn cube(centre: Vec3A, meshes: &[RasterMesh], min_pyramid: bool) -> ShadowMap {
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
                DepthMap::render(view, meshes, min_pyramid)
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
    /// the receiver at depth d_r). The blocker search is shared by the
    /// samples of a pixel on one surface: `pixel_key` names the pixel and
    /// surface, `blocker_cache` holds the light's last search
    /// ([`BlockerCache`]).
    ///
    /// Depth bias: a tap at texel offset (Δx, Δy) is compared with the
    /// receiver *plane's* depth there (d_r + ∂d/∂x Δx + ∂d/∂y Δy, the
    /// receiver-plane depth bias of Isidoro 2006, so a tilted receiver does
    /// not shadow itself across a wide kernel) minus DEPTH_BIAS_TEXELS
    /// texels' world size.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn visibility(
        &self,
        light: &Light,
        p: Vec3A,
        ng: Vec3A,
        samples_per_pixel: u32,
        filter_rng: impl FnOnce() -> SampleRng,
        blocker_cache: &mut BlockerCache,
        pixel_key: u64,
    ) -> f32 {
        // This pixel's first sample on this surface found nothing that could
        // shadow it from this (spherical) light: neither can the rest.
        if blocker_cache.key == pixel_key && blocker_cache.mean_blocker_depth.is_none() {
            return 1.0;
        }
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
        let gradient = map.receiver_plane_gradient(p, depth, ng);
        let receiver = ReceiverPlane {
            biased_depth: depth - DEPTH_BIAS_TEXELS * texel,
            gradient,
        };
        let receiver_at = |offset: Vec2| receiver.at(offset);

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

        // The blocker search, once per pixel and surface (`BlockerCache`).
        let mut rng = filter_rng();
        let blocker_depth = if blocker_cache.key == pixel_key {
            blocker_cache.mean_blocker_depth
        } else {
            let found = map.search_blockers(x, y, light_radius / texel, &receiver, &mut rng);
            *blocker_cache = BlockerCache {
                key: pixel_key,
                mean_blocker_depth: found,
            };
            found
        };
        let Some(blocker_depth) = blocker_depth else {
            return 1.0;
        };
        // A spherical light: PCSS (Fernando 2005) with Reeves' comparisons
        // at the taps of a Vogel spiral (stratified in area over the disc),
        // rotated and radially jittered per camera sample so a pixel's
        // samples together cover the disc densely. About 64 taps per pixel
        // in all, at least 4 per camera sample.
        let penumbra_world = light_radius * (depth - blocker_depth) / blocker_depth.max(1e-6);
        let radius = (penumbra_world / texel).clamp(1.0, MAX_FILTER_RADIUS_TEXELS);
        let taps = (64 / samples_per_pixel.max(1)).clamp(4, MAX_TAPS as u32) as usize;
        let spiral: [Vec2; MAX_TAPS] = vogel_spiral(taps, &mut rng);
        let lit = spiral[..taps]
            .iter()
            .filter(|&&unit| {
                let offset = unit * radius;
                map.depth_at(x + offset.x, y + offset.y) >= receiver_at(offset)
            })
            .count();
        lit as f32 / taps as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 64² map seen through `view` (nothing drawn: only its projection
    /// and texel steps matter here).
    fn empty_map(perspective: bool) -> DepthMap {
        let forward = Vec3A::new(0.3, -1.0, 0.2).normalize();
        let (right, up) = orthonormal_basis(forward);
        let scale = if perspective { 1.1 } else { 0.25 };
        DepthMap::render(
            View {
                origin: Vec3A::new(1.0, 6.0, -2.0),
                forward,
                right: right / scale,
                up: up / scale,
                perspective,
                near: if perspective {
                    SHADOW_NEAR
                } else {
                    f32::NEG_INFINITY
                },
                width: 64,
                height: 64,
            },
            &[],
            false,
        )
    }

    /// The closed-form receiver-plane slope equals the slope measured by
    /// projecting points of the plane one texel apart: for perspective
    /// (cube face) and orthographic maps, planes of many tilts, either
    /// normal sign.
    #[test]
    fn receiver_plane_gradient_matches_projected_plane_points() {
        for perspective in [true, false] {
            let map = empty_map(perspective);
            let mut checked = 0;
            for k in 0..200 {
                let t = k as f32;
                let p = Vec3A::new((t * 0.37).sin() * 1.5, (t * 0.11).cos(), (t * 0.23).sin());
                let normal = Vec3A::new((t * 1.7).sin(), (t * 0.9).cos() + 1.2, (t * 2.3).cos())
                    .normalize()
                    * if k % 2 == 0 { 1.0 } else { -1.0 };
                let (x, y, depth) = map.project(p).unwrap();
                let gradient = map.receiver_plane_gradient(p, depth, normal);
                let limit = 8.0 * map.texel_world_size(depth);
                if gradient.length() >= 0.5 * limit {
                    continue; // clamped or nearly: not the closed form's job
                }
                // Points of the plane along two tangents, projected.
                let (tangent, bitangent) = orthonormal_basis(normal);
                let step = map.texel_world_size(depth) * 0.5;
                let (xa, ya, da) = map.project(p + tangent * step).unwrap();
                let (xb, yb, db) = map.project(p + bitangent * step).unwrap();
                // Predicted depth changes from the slope and the texel moves.
                for (dx, dy, dd) in [(xa - x, ya - y, da - depth), (xb - x, yb - y, db - depth)] {
                    let predicted = gradient.x * dx + gradient.y * dy;
                    let tolerance = 2e-3 * limit + 1e-5 * depth.abs();
                    assert!(
                        (predicted - dd).abs() <= tolerance,
                        "perspective {perspective}, case {k}: slope predicts {predicted}, plane moves {dd}"
                    );
                }
                checked += 1;
            }
            assert!(checked > 100, "only {checked} unclamped planes");
        }
    }

    /// Edge-on and degenerate receivers give a finite, clamped slope.
    #[test]
    fn receiver_plane_gradient_is_finite_for_edge_on_planes() {
        for perspective in [true, false] {
            let map = empty_map(perspective);
            let p = Vec3A::new(0.2, 0.5, 0.1);
            let (_, _, depth) = map.project(p).unwrap();
            let towards = if perspective {
                p - map.view.origin
            } else {
                map.view.forward
            };
            // Normal perpendicular to the line of sight: edge-on.
            let (edge_on, _) = orthonormal_basis(towards.normalize());
            let limit = 8.0 * map.texel_world_size(depth);
            for normal in [edge_on, Vec3A::ZERO, Vec3A::splat(f32::NAN)] {
                let gradient = map.receiver_plane_gradient(p, depth, normal);
                assert!(gradient.is_finite(), "{normal:?}: {gradient:?}");
                assert!(
                    gradient.length() <= limit * (1.0 + 1e-5),
                    "{normal:?}: {gradient:?}"
                );
            }
        }
    }
}
