//! A bounding volume hierarchy over one triangle mesh, and the ray-triangle
//! test it uses.
//!
//! Build: binned surface area heuristic (pbrt-v3 §4.3.2, with 16 bins on each
//! of the three axes) or, for comparison, a median split on the longest
//! centroid axis. Nodes are flattened depth first into 48-byte records: an
//! interior node's first child follows it, its second child is stored.
//!
//! Ray-triangle test: the *watertight* algorithm of Woop, Benthin and Wald
//! (JCGT 2013) as written in pbrt-v3 §3.6.2: a ray hitting the shared edge or
//! vertex of two triangles hits at least one of them, so a closed mesh has no
//! cracks. Edge functions that come out exactly zero in f32 are recomputed in
//! f64 (pbrt's fallback).
//!
//! Degenerate triangles are skipped twice over: at build time every triangle
//! with zero area `(p1-p0) × (p2-p0) = 0` or a non-finite corner is left out
//! of the tree (counted in [`BvhStats::skipped_triangle_count`]); and the
//! watertight test itself rejects a triangle whose projection onto the
//! ray's plane has zero signed area (determinant 0), which also covers rays
//! parallel to (in the plane of) a triangle.
//!
//! Precision: everything is f32. Hit distances and points carry a relative
//! error of a few ulps of the coordinates involved (|origin| and the
//! triangle's distance from the origin), about 1e-7 × that magnitude, so a
//! mesh kept within ~1e4 units of its own origin resolves detail to ~1e-3;
//! callers offset secondary rays with `t_min` (there is no built-in epsilon).
//!
//! Rays with a NaN or infinite origin or direction, or a zero direction, hit
//! nothing; NaN `t_min`/`t_max` hit nothing. Nothing here panics on such input.

use glam::{Vec3, Vec3A};

use super::triangle_mesh::{MeshHit, TriangleMesh};

/// An axis-aligned bounding box. [`Aabb::EMPTY`] has min = +∞, max = -∞, so
/// the union with anything is that thing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::INFINITY,
        max: Vec3::NEG_INFINITY,
    };

    pub fn new(min: Vec3, max: Vec3) -> Self {
        Aabb { min, max }
    }

    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    pub fn union_point(&self, p: Vec3) -> Aabb {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    pub fn extent(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }

    pub fn centre(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Surface area, 0 for an empty box.
    pub fn surface_area(&self) -> f32 {
        let e = self.extent();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

impl TriangleMesh {
    /// The axis-aligned box around all positions ([`Aabb::EMPTY`] when there
    /// are none).
    pub fn bounds(&self) -> Aabb {
        self.positions
            .iter()
            .fold(Aabb::EMPTY, |bounds, &p| bounds.union_point(p))
    }
}

/// How [`Bvh::build_with`] chooses splits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BvhBuildStrategy {
    /// Binned SAH, 16 bins per axis on all three axes; the default.
    BinnedSah,
    /// Object median on the longest centroid axis, leaves of ≤ 4 triangles.
    /// Kept only as the baseline the SAH is measured against.
    MedianSplit,
}

/// Shape statistics of a built tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhStats {
    pub node_count: usize,
    pub leaf_count: usize,
    pub max_depth: usize,
    pub max_leaf_size: usize,
    /// Triangles of the mesh left out because they are degenerate.
    pub skipped_triangle_count: usize,
    /// The tree's SAH cost, Σ over nodes of area(node)/area(root) × (0.125 for
    /// an interior node, count for a leaf); lower is better.
    pub sah_cost: f32,
}

/// Work done by traversals (see [`Bvh::intersect_counting`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalCounts {
    pub ray_count: u64,
    pub node_visit_count: u64,
    pub triangle_test_count: u64,
}

/// One flattened node, 48 bytes: the bounds are 16-byte aligned `Vec3A`s so
/// the slab test loads each with one SIMD instruction.
#[derive(Clone, Copy, Debug)]
struct BvhNode {
    min: Vec3A,
    max: Vec3A,
    /// Leaf: first entry in `Bvh::triangles`. Interior: second child's index.
    offset: u32,
    /// Number of triangles for a leaf; 0 for an interior node.
    count: u16,
    /// The split axis of an interior node (0, 1, 2), for front-to-back order.
    axis: u16,
}

/// A triangle's corners copied out of the mesh in leaf order, so traversal
/// reads contiguous memory instead of chasing indices.
#[derive(Clone, Copy, Debug)]
struct PackedTriangle {
    corners: [Vec3; 3],
    /// Index into `mesh.indices`.
    triangle: u32,
}

/// A BVH over one [`TriangleMesh`]. It keeps its own packed copy of the
/// triangles' positions, so it stays valid only as long as the mesh's
/// positions and indices are unchanged: rebuild after [`TriangleMesh::transform`].
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<BvhNode>,
    triangles: Vec<PackedTriangle>,
    mesh_triangle_count: usize,
    skipped_triangle_count: usize,
}

/// Costs of the SAH, relative to one ray-triangle test (pbrt-v3's 1/8).
const TRAVERSAL_COST: f32 = 0.125;
const SAH_BIN_COUNT: usize = 16;
/// Nodes with more triangles than this are always split (when possible).
const SAH_MAX_LEAF_SIZE: usize = 8;
const MEDIAN_MAX_LEAF_SIZE: usize = 4;
/// Past this depth the builder falls back to halving by index, which bounds
/// the depth by log2(n) more levels, well inside the traversal stack.
const MAX_SAH_DEPTH: usize = 40;
const TRAVERSAL_STACK_SIZE: usize = 80;

/// Widening of a box's exit distance by 1 + 2γ₃ (γₙ = nε/(1-nε), ε = 2⁻²⁴),
/// pbrt-v3 §3.9.2, so rounding in the slab test never culls a box the ray
/// actually touches (which would make the BVH miss hits brute force finds).
const SLAB_EXIT_PADDING: f32 =
    1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

struct BuildPrimitive {
    bounds: Aabb,
    centroid: Vec3,
    triangle: u32,
}

impl Bvh {
    /// Builds with the binned SAH.
    pub fn build(mesh: &TriangleMesh) -> Bvh {
        Bvh::build_with(mesh, BvhBuildStrategy::BinnedSah)
    }

    pub fn build_with(mesh: &TriangleMesh, strategy: BvhBuildStrategy) -> Bvh {
        let mut primitives: Vec<BuildPrimitive> = Vec::with_capacity(mesh.indices.len());
        for triangle in 0..mesh.indices.len() {
            let corners = mesh.triangle_positions(triangle);
            let finite = corners.iter().all(|c| c.is_finite());
            let area_vector = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
            if !finite || area_vector == Vec3::ZERO || !area_vector.is_finite() {
                continue;
            }
            let bounds = corners.iter().fold(Aabb::EMPTY, |b, &c| b.union_point(c));
            primitives.push(BuildPrimitive {
                bounds,
                centroid: bounds.centre(),
                triangle: triangle as u32,
            });
        }
        let skipped_triangle_count = mesh.indices.len() - primitives.len();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * primitives.len().max(1)),
            triangles: Vec::with_capacity(primitives.len()),
            mesh_triangle_count: mesh.indices.len(),
            skipped_triangle_count,
        };
        if !primitives.is_empty() {
            bvh.build_node(mesh, &mut primitives, strategy, 0);
        }
        bvh
    }

    /// Appends the node for `primitives` (and its subtree); returns its index.
    fn build_node(
        &mut self,
        mesh: &TriangleMesh,
        primitives: &mut [BuildPrimitive],
        strategy: BvhBuildStrategy,
        depth: usize,
    ) -> usize {
        let bounds = primitives
            .iter()
            .fold(Aabb::EMPTY, |b, p| b.union(&p.bounds));
        let node_index = self.nodes.len();
        self.nodes.push(BvhNode {
            min: bounds.min.into(),
            max: bounds.max.into(),
            offset: 0,
            count: 0,
            axis: 0,
        });
        let count = primitives.len();
        let split = if count == 1 {
            None
        } else {
            match strategy {
                BvhBuildStrategy::BinnedSah => {
                    if depth >= MAX_SAH_DEPTH {
                        Some(halve_by_index(primitives))
                    } else {
                        split_binned_sah(primitives, &bounds)
                    }
                }
                BvhBuildStrategy::MedianSplit => {
                    (count > MEDIAN_MAX_LEAF_SIZE).then(|| split_median(primitives))
                }
            }
        };
        match split {
            None => {
                let first = self.triangles.len() as u32;
                for primitive in primitives.iter() {
                    self.triangles.push(PackedTriangle {
                        corners: mesh.triangle_positions(primitive.triangle as usize),
                        triangle: primitive.triangle,
                    });
                }
                let node = &mut self.nodes[node_index];
                node.offset = first;
                node.count = count as u16;
            }
            Some((axis, middle)) => {
                let (left, right) = primitives.split_at_mut(middle);
                self.build_node(mesh, left, strategy, depth + 1);
                let second = self.build_node(mesh, right, strategy, depth + 1);
                let node = &mut self.nodes[node_index];
                node.offset = second as u32;
                node.axis = axis as u16;
            }
        }
        node_index
    }

    /// Number of triangles of the mesh the tree was built over.
    pub fn mesh_triangle_count(&self) -> usize {
        self.mesh_triangle_count
    }

    /// The box around every (non-degenerate) triangle.
    pub fn bounds(&self) -> Aabb {
        match self.nodes.first() {
            Some(root) => Aabb::new(root.min.into(), root.max.into()),
            None => Aabb::EMPTY,
        }
    }

    pub fn stats(&self) -> BvhStats {
        let mut stats = BvhStats {
            node_count: self.nodes.len(),
            leaf_count: 0,
            max_depth: 0,
            max_leaf_size: 0,
            skipped_triangle_count: self.skipped_triangle_count,
            sah_cost: 0.0,
        };
        let root_area = self.bounds().surface_area().max(f32::MIN_POSITIVE);
        let mut stack = vec![(0usize, 1usize)];
        while let Some((index, depth)) = stack.pop() {
            let Some(node) = self.nodes.get(index) else {
                break;
            };
            let area = Aabb::new(node.min.into(), node.max.into()).surface_area();
            stats.max_depth = stats.max_depth.max(depth);
            if node.count > 0 {
                stats.leaf_count += 1;
                stats.max_leaf_size = stats.max_leaf_size.max(node.count as usize);
                stats.sah_cost += area / root_area * node.count as f32;
            } else {
                stats.sah_cost += area / root_area * TRAVERSAL_COST;
                stack.push((index + 1, depth + 1));
                stack.push((node.offset as usize, depth + 1));
            }
        }
        stats
    }

    /// The closest hit with `t_min < t < t_max`, if any. `mesh` must be the
    /// mesh the tree was built from (checked in debug builds by triangle
    /// count); the hit's `triangle` indexes `mesh.indices`.
    pub fn intersect(
        &self,
        mesh: &TriangleMesh,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> Option<MeshHit> {
        debug_assert_eq!(
            mesh.indices.len(),
            self.mesh_triangle_count,
            "BVH used with another mesh"
        );
        self.traverse::<false>(origin, dir, t_min, t_max, &mut TraversalCounts::default())
    }

    /// [`Bvh::intersect`], also adding to `counts` the nodes visited and
    /// triangles tested: a machine-independent measure of tree quality.
    pub fn intersect_counting(
        &self,
        mesh: &TriangleMesh,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        counts: &mut TraversalCounts,
    ) -> Option<MeshHit> {
        debug_assert_eq!(
            mesh.indices.len(),
            self.mesh_triangle_count,
            "BVH used with another mesh"
        );
        counts.ray_count += 1;
        self.traverse::<false>(origin, dir, t_min, t_max, counts)
    }

    /// Whether anything blocks the ray with `t_min < t < t_max` (a shadow
    /// ray): stops at the first hit found, in any order.
    pub fn occluded(
        &self,
        mesh: &TriangleMesh,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> bool {
        debug_assert_eq!(
            mesh.indices.len(),
            self.mesh_triangle_count,
            "BVH used with another mesh"
        );
        self.traverse::<true>(origin, dir, t_min, t_max, &mut TraversalCounts::default())
            .is_some()
    }

    /// The counters are only written through `counts`; for the plain
    /// queries they are a local the optimiser removes.
    fn traverse<const ANY_HIT: bool>(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
        t_max: f32,
        counts: &mut TraversalCounts,
    ) -> Option<MeshHit> {
        let ray = WatertightRay::new(origin, dir)?;
        // NaN bounds compare false, so a NaN t_min or t_max is a miss.
        let interval_is_valid = t_min <= t_max;
        if self.nodes.is_empty() || !interval_is_valid {
            return None;
        }
        let origin_a = Vec3A::from(origin);
        let inverse_dir = Vec3A::ONE / Vec3A::from(dir);
        let dir_is_negative = [dir.x < 0.0, dir.y < 0.0, dir.z < 0.0];

        let mut closest: Option<MeshHit> = None;
        let mut closest_t = t_max;
        let mut stack = [0u32; TRAVERSAL_STACK_SIZE];
        let mut stack_len = 0usize;
        let mut node_index = 0usize;
        loop {
            let node = &self.nodes[node_index];
            counts.node_visit_count += 1;
            if slab_test(node, origin_a, inverse_dir, t_min, closest_t) {
                if node.count > 0 {
                    let first = node.offset as usize;
                    for packed in &self.triangles[first..first + node.count as usize] {
                        counts.triangle_test_count += 1;
                        if let Some((t, b1, b2)) =
                            intersect_triangle_watertight(&ray, packed.corners, t_min, closest_t)
                        {
                            closest_t = t;
                            closest = Some(MeshHit {
                                t,
                                triangle: packed.triangle,
                                b1,
                                b2,
                            });
                            if ANY_HIT {
                                return closest;
                            }
                        }
                    }
                } else {
                    // Visit the child on the ray's near side of the split first.
                    let (near, far) = if dir_is_negative[node.axis as usize] {
                        (node.offset as usize, node_index + 1)
                    } else {
                        (node_index + 1, node.offset as usize)
                    };
                    stack[stack_len] = far as u32;
                    stack_len += 1;
                    node_index = near;
                    continue;
                }
            }
            if stack_len == 0 {
                break;
            }
            stack_len -= 1;
            node_index = stack[stack_len] as usize;
        }
        closest
    }
}

/// Whether the ray overlaps the node's box within [t_min, t_max] (the slab
/// test, pbrt-v3 §3.1.2, with the exit padded by 1 + 2γ₃).
#[inline(always)]
fn slab_test(node: &BvhNode, origin: Vec3A, inverse_dir: Vec3A, t_min: f32, t_max: f32) -> bool {
    let t0 = (node.min - origin) * inverse_dir;
    let t1 = (node.max - origin) * inverse_dir;
    let entry = t0.min(t1).max_element().max(t_min);
    let exit = t0.max(t1).min_element().min(t_max) * SLAB_EXIT_PADDING;
    entry <= exit
}

/// Binned SAH split of `primitives` (reordered in place). Returns the split
/// axis and the index of the first primitive of the right half, or `None`
/// when a leaf is cheaper (and allowed).
fn split_binned_sah(primitives: &mut [BuildPrimitive], bounds: &Aabb) -> Option<(usize, usize)> {
    let count = primitives.len();
    let centroid_bounds = primitives
        .iter()
        .fold(Aabb::EMPTY, |b, p| b.union_point(p.centroid));
    let centroid_extent = centroid_bounds.extent();
    if centroid_extent.max_element() <= 0.0 {
        // Every centroid coincides: no plane separates them.
        return (count > SAH_MAX_LEAF_SIZE).then(|| halve_by_index(primitives));
    }

    // Best (cost, axis, bin boundary) over the three axes; cost per pbrt-v3:
    // C = 1/8 + (N_L A_L + N_R A_R) / A, against a leaf's C = N.
    let bin_of = |centroid: Vec3, axis: usize| -> usize {
        let offset = (centroid[axis] - centroid_bounds.min[axis]) / centroid_extent[axis];
        ((offset * SAH_BIN_COUNT as f32) as usize).min(SAH_BIN_COUNT - 1)
    };
    let parent_area = bounds.surface_area().max(f32::MIN_POSITIVE);
    let mut best: Option<(f32, usize, usize)> = None;
    for axis in 0..3 {
        if centroid_extent[axis] <= 0.0 {
            continue;
        }
        let mut bin_bounds = [Aabb::EMPTY; SAH_BIN_COUNT];
        let mut bin_counts = [0usize; SAH_BIN_COUNT];
        for primitive in primitives.iter() {
            let bin = bin_of(primitive.centroid, axis);
            bin_counts[bin] += 1;
            bin_bounds[bin] = bin_bounds[bin].union(&primitive.bounds);
        }
        // Sweep from the right to get the area and count of every suffix.
        let mut right_area = [0.0f32; SAH_BIN_COUNT];
        let mut right_count = [0usize; SAH_BIN_COUNT];
        let mut accumulated = Aabb::EMPTY;
        let mut accumulated_count = 0;
        for bin in (1..SAH_BIN_COUNT).rev() {
            accumulated = accumulated.union(&bin_bounds[bin]);
            accumulated_count += bin_counts[bin];
            right_area[bin] = accumulated.surface_area();
            right_count[bin] = accumulated_count;
        }
        let mut left = Aabb::EMPTY;
        let mut left_count = 0;
        for boundary in 1..SAH_BIN_COUNT {
            left = left.union(&bin_bounds[boundary - 1]);
            left_count += bin_counts[boundary - 1];
            if left_count == 0 || right_count[boundary] == 0 {
                continue;
            }
            let cost = TRAVERSAL_COST
                + (left_count as f32 * left.surface_area()
                    + right_count[boundary] as f32 * right_area[boundary])
                    / parent_area;
            if best.is_none_or(|(best_cost, _, _)| cost < best_cost) {
                best = Some((cost, axis, boundary));
            }
        }
    }
    let Some((cost, axis, boundary)) = best else {
        return (count > SAH_MAX_LEAF_SIZE).then(|| halve_by_index(primitives));
    };
    if count <= SAH_MAX_LEAF_SIZE && cost >= count as f32 {
        return None;
    }
    // Partition: primitives in bins below `boundary` go left.
    let mut middle = 0;
    for index in 0..count {
        if bin_of(primitives[index].centroid, axis) < boundary {
            primitives.swap(index, middle);
            middle += 1;
        }
    }
    debug_assert!(middle > 0 && middle < count);
    Some((axis, middle))
}

/// Object median on the longest centroid axis.
fn split_median(primitives: &mut [BuildPrimitive]) -> (usize, usize) {
    let centroid_bounds = primitives
        .iter()
        .fold(Aabb::EMPTY, |b, p| b.union_point(p.centroid));
    let axis = centroid_bounds.extent().max_position();
    let middle = primitives.len() / 2;
    primitives.select_nth_unstable_by(middle, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
    (axis, middle)
}

/// Splits in two by position in the slice, for inputs no plane separates.
fn halve_by_index(primitives: &mut [BuildPrimitive]) -> (usize, usize) {
    (0, primitives.len() / 2)
}

/// A ray prepared for the watertight test: the axis permutation that makes
/// z the direction's dominant axis, and the shear that maps the direction to
/// +z (Woop et al. 2013, §3; pbrt-v3 §3.6.2).
#[derive(Clone, Copy, Debug)]
pub struct WatertightRay {
    origin: Vec3,
    permutation: [usize; 3],
    shear: Vec3,
}

impl WatertightRay {
    /// `None` for a ray that can hit nothing: a NaN or infinite origin or
    /// direction, or a zero direction.
    pub fn new(origin: Vec3, dir: Vec3) -> Option<Self> {
        if !origin.is_finite() || !dir.is_finite() || dir == Vec3::ZERO {
            return None;
        }
        let kz = dir.abs().max_position();
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Swapping kx and ky when dir[kz] < 0 keeps the triangle's winding
        // (and so the sign convention of the edge functions) unchanged.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let permuted = Vec3::new(dir[kx], dir[ky], dir[kz]);
        let shear = Vec3::new(
            -permuted.x / permuted.z,
            -permuted.y / permuted.z,
            1.0 / permuted.z,
        );
        Some(WatertightRay {
            origin,
            permutation: [kx, ky, kz],
            shear,
        })
    }
}

/// The watertight ray-triangle test (Woop, Benthin, Wald 2013; pbrt-v3
/// §3.6.2). Returns `(t, b1, b2)` for a hit with `t_min < t < t_max`, where
/// `b1`, `b2` weight `corners[1]`, `corners[2]`. Rejects triangles whose
/// projection along the ray has zero area (degenerate triangles, rays in the
/// triangle's plane). Either face counts as a hit (no back-face culling).
#[inline]
pub fn intersect_triangle_watertight(
    ray: &WatertightRay,
    corners: [Vec3; 3],
    t_min: f32,
    t_max: f32,
) -> Option<(f32, f32, f32)> {
    let [kx, ky, kz] = ray.permutation;
    let shear = ray.shear;
    // Translate to the ray origin, permute so the ray runs along z, shear x, y.
    let transform = |corner: Vec3| -> Vec3 {
        let p = corner - ray.origin;
        let p = Vec3::new(p[kx], p[ky], p[kz]);
        Vec3::new(p.x + shear.x * p.z, p.y + shear.y * p.z, p.z)
    };
    let p0 = transform(corners[0]);
    let p1 = transform(corners[1]);
    let p2 = transform(corners[2]);

    // Edge functions: twice the signed areas of the sub-triangles the ray's
    // (now x = y = 0) line makes with each edge.
    let mut e0 = p1.x * p2.y - p1.y * p2.x;
    let mut e1 = p2.x * p0.y - p2.y * p0.x;
    let mut e2 = p0.x * p1.y - p0.y * p1.x;
    if e0 == 0.0 || e1 == 0.0 || e2 == 0.0 {
        // An exact zero may be rounding; recompute in f64 so a ray through a
        // shared edge is decided the same way for both triangles.
        let (p0x, p0y) = (f64::from(p0.x), f64::from(p0.y));
        let (p1x, p1y) = (f64::from(p1.x), f64::from(p1.y));
        let (p2x, p2y) = (f64::from(p2.x), f64::from(p2.y));
        e0 = (p1x * p2y - p1y * p2x) as f32;
        e1 = (p2x * p0y - p2y * p0x) as f32;
        e2 = (p0x * p1y - p0y * p1x) as f32;
    }
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let determinant = e0 + e1 + e2;
    if determinant == 0.0 || !determinant.is_finite() {
        return None;
    }
    // Scaled hit distance: interpolate the sheared z with the edge functions.
    let z0 = shear.z * p0.z;
    let z1 = shear.z * p1.z;
    let z2 = shear.z * p2.z;
    let inverse_determinant = 1.0 / determinant;
    let t = (e0 * z0 + e1 * z1 + e2 * z2) * inverse_determinant;
    // Written so a NaN t is a miss.
    if !(t > t_min && t < t_max) {
        return None;
    }
    Some((t, e1 * inverse_determinant, e2 * inverse_determinant))
}
