//! Triangle meshes: OBJ loading, generated shapes (vase, Utah teapot,
//! tessellated analytic shapes), a BVH for ray queries, and the surface
//! frame (P, Ng, Ns, uv, dP/du, dP/dv) at a hit.
//!
//! Conventions shared by every generator in this module, chosen to match
//! pbrt (whose analytic shapes the renderer mirrors):
//! - **z is up** and shapes of revolution turn about the z axis; the azimuth
//!   is φ = atan2(y, x) taken in [0, 2π).
//! - Triangles wind counter-clockwise seen from outside, so
//!   `(p1 - p0) × (p2 - p0)` points out of the surface.
//! - uv, where present, is per vertex; a texture seam is represented by
//!   duplicated vertices (same position, different uv).
//!
//! **Invariant:** this module knows nothing of scenes, materials or the VM;
//! the renderer wraps a `TriangleMesh` plus its `Bvh` as one of its shapes.

pub mod bvh;
mod obj;
pub mod shapes;
pub mod teapot;
pub mod teapot_data;
mod triangle_mesh;

pub use bvh::{
    Aabb, Bvh, BvhBuildStrategy, BvhStats, TraversalCounts, WatertightRay,
    intersect_triangle_watertight,
};
pub use shapes::VaseProfile;
pub use triangle_mesh::{
    MeshError, MeshHit, MeshSurface, MeshTopology, TriangleMesh, weld_positions,
};
