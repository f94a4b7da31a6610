//! The indexed triangle mesh itself: positions, optional normals and uvs,
//! validation, OBJ loading, welding, topology, and the surface frame at a
//! ray hit ([`MeshHit`], which the BVH returns). Kept apart from `mod.rs`
//! so the BVH and the generators build on it without a loop through the
//! module's facade.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use glam::{Mat4, Vec2, Vec3};

/// A ray hit on a mesh: distance along the ray (in units of `dir`'s length),
/// the triangle index into `mesh.indices`, and the barycentric weights of the
/// triangle's second and third corners (the first is `1 - b1 - b2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshHit {
    pub t: f32,
    pub triangle: u32,
    pub b1: f32,
    pub b2: f32,
}

/// An indexed triangle mesh with optional per-vertex normals and uvs.
///
/// `normals` and `uvs`, when present, have exactly one entry per position.
/// [`TriangleMesh::validate`] checks this and that every index is in range.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    pub positions: Vec<Vec3>,
    pub normals: Option<Vec<Vec3>>,
    pub uvs: Option<Vec<Vec2>>,
    pub indices: Vec<[u32; 3]>,
}

/// Why a mesh could not be loaded or built.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// The OBJ file could not be read (the reason) or parsed (tobj's
    /// message and, where it can be found, the OBJ line it is about).
    ObjLoad {
        path: PathBuf,
        line: Option<usize>,
        message: String,
    },
    /// The file parsed but holds no triangles (only points, lines or nothing).
    NoTriangles { path: PathBuf },
    /// A triangle names a vertex that does not exist.
    IndexOutOfRange {
        triangle: usize,
        index: u32,
        vertex_count: usize,
    },
    /// An attribute array does not have one entry per position.
    AttributeLength {
        attribute: &'static str,
        expected: usize,
        found: usize,
    },
    /// A position is NaN or infinite.
    NonFinitePosition { vertex: usize },
    /// A vase profile is unusable (fewer than two points, negative radius, ...).
    BadProfile { reason: String },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::ObjLoad {
                path,
                line: Some(line),
                message,
            } => write!(f, "{}:{line}: cannot load OBJ: {message}", path.display()),
            MeshError::ObjLoad {
                path,
                line: None,
                message,
            } => write!(f, "{}: cannot load OBJ: {message}", path.display()),
            MeshError::NoTriangles { path } => {
                write!(
                    f,
                    "{}: OBJ file contains no triangles or polygons",
                    path.display()
                )
            }
            MeshError::IndexOutOfRange {
                triangle,
                index,
                vertex_count,
            } => write!(
                f,
                "triangle {triangle} uses vertex {index}, but the mesh has only {vertex_count} vertices"
            ),
            MeshError::AttributeLength {
                attribute,
                expected,
                found,
            } => write!(
                f,
                "mesh has {expected} positions but {found} {attribute}; they must match one to one"
            ),
            MeshError::NonFinitePosition { vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite position")
            }
            MeshError::BadProfile { reason } => write!(f, "bad vase profile: {reason}"),
        }
    }
}

impl std::error::Error for MeshError {}

/// The local surface at a ray hit, in the mesh's own space.
///
/// - `p`: the hit point, interpolated from the triangle's vertices with the
///   hit's barycentrics (more accurate than `origin + t * dir`).
/// - `ng`: the unit geometric normal from the winding, flipped to the side of
///   `ns` when the mesh has vertex normals (pbrt's convention), so shading
///   code can compare the two.
/// - `ns`: the unit shading normal (interpolated vertex normals; `ng` if none).
/// - `uv`: interpolated vertex uvs; without uvs, the triangle's own
///   parameterisation (0,0), (1,0), (1,1) at its three vertices (pbrt's
///   default), i.e. `uv = (b1 + b2, b2)`.
/// - `dpdu`, `dpdv`: ∂P/∂u and ∂P/∂v from solving the triangle's uv → P
///   linear map (pbrt-v3 §3.6.2). When that map is singular (uvs collinear or
///   coincident) or the result is not finite, the fallback is an arbitrary
///   orthonormal pair perpendicular to `ng` (glam's `any_orthonormal_pair`),
///   so `dpdu × dpdv` is along `ng` and nothing is ever NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshSurface {
    pub p: Vec3,
    pub ng: Vec3,
    pub ns: Vec3,
    pub uv: Vec2,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
}

/// Counts describing how closed a mesh is, after welding vertices whose
/// positions agree within a tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeshTopology {
    /// Distinct positions after welding.
    pub welded_vertex_count: usize,
    /// Triangles whose welded corners are not three distinct vertices.
    pub degenerate_triangle_count: usize,
    /// Undirected edges used by exactly one triangle (holes, open rims).
    pub boundary_edge_count: usize,
    /// Undirected edges used by three or more triangles.
    pub non_manifold_edge_count: usize,
    /// Edges shared by two triangles that traverse it in the same direction,
    /// i.e. neighbours with opposite orientation.
    pub misoriented_edge_count: usize,
}

/// The fallback normal for a vertex or triangle with no usable area: +z.
/// Any unit vector would do; a fixed one keeps results deterministic.
const FALLBACK_NORMAL: Vec3 = Vec3::Z;

impl TriangleMesh {
    /// Builds a mesh and checks it (see [`TriangleMesh::validate`]).
    pub fn new(
        positions: Vec<Vec3>,
        normals: Option<Vec<Vec3>>,
        uvs: Option<Vec<Vec2>>,
        indices: Vec<[u32; 3]>,
    ) -> Result<Self, MeshError> {
        let mesh = TriangleMesh {
            positions,
            normals,
            uvs,
            indices,
        };
        mesh.validate()?;
        Ok(mesh)
    }

    /// Checks that attributes have one entry per position, every index is in
    /// range and every position is finite.
    pub fn validate(&self) -> Result<(), MeshError> {
        let vertex_count = self.positions.len();
        if let Some(normals) = &self.normals
            && normals.len() != vertex_count
        {
            return Err(MeshError::AttributeLength {
                attribute: "normals",
                expected: vertex_count,
                found: normals.len(),
            });
        }
        if let Some(uvs) = &self.uvs
            && uvs.len() != vertex_count
        {
            return Err(MeshError::AttributeLength {
                attribute: "uvs",
                expected: vertex_count,
                found: uvs.len(),
            });
        }
        for (triangle, corners) in self.indices.iter().enumerate() {
            for &index in corners {
                if index as usize >= vertex_count {
                    return Err(MeshError::IndexOutOfRange {
                        triangle,
                        index,
                        vertex_count,
                    });
                }
            }
        }
        if let Some(vertex) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinitePosition { vertex });
        }
        Ok(())
    }

    /// Loads every model of an OBJ file into one mesh.
    ///
    /// Polygons are triangulated (tobj's fan triangulation) and attributes are
    /// re-indexed to one index per vertex. Normals are taken from the file
    /// when every model has them, and otherwise computed as smooth
    /// area-weighted vertex normals ([`TriangleMesh::compute_smooth_normals`]).
    /// uvs are kept when every model has them (OBJ's `vt`, v pointing up as
    /// written, not flipped). Materials (`mtllib`/`usemtl`) are ignored: the
    /// scene file assigns materials.
    pub fn from_obj(path: impl AsRef<Path>) -> Result<Self, MeshError> {
        let path = path.as_ref();
        let models = super::obj::load_obj_models(path).map_err(|error| MeshError::ObjLoad {
            path: path.to_path_buf(),
            line: error.line,
            message: error.message,
        })?;

        let all_have_normals = models.iter().all(|model| !model.mesh.normals.is_empty());
        let all_have_uvs = models.iter().all(|model| !model.mesh.texcoords.is_empty());
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut uvs = Vec::new();
        let mut indices = Vec::new();
        for model in &models {
            let mesh = &model.mesh;
            let base = positions.len() as u32;
            positions.extend(
                mesh.positions
                    .chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2])),
            );
            if all_have_normals {
                normals.extend(
                    mesh.normals
                        .chunks_exact(3)
                        .map(|c| Vec3::new(c[0], c[1], c[2])),
                );
            }
            if all_have_uvs {
                uvs.extend(
                    mesh.texcoords
                        .chunks_exact(2)
                        .map(|c| Vec2::new(c[0], c[1])),
                );
            }
            indices.extend(
                mesh.indices
                    .chunks_exact(3)
                    .map(|c| [base + c[0], base + c[1], base + c[2]]),
            );
        }
        if indices.is_empty() {
            return Err(MeshError::NoTriangles {
                path: path.to_path_buf(),
            });
        }
        let mut mesh = TriangleMesh {
            positions,
            normals: all_have_normals.then_some(normals),
            uvs: all_have_uvs.then_some(uvs),
            indices,
        };
        mesh.validate().map_err(|error| MeshError::ObjLoad {
            path: path.to_path_buf(),
            line: None,
            message: error.to_string(),
        })?;
        match &mut mesh.normals {
            None => mesh.compute_smooth_normals(),
            // Files sometimes carry zero or unnormalised normals; normalise
            // them and replace unusable ones so shading never sees NaN.
            Some(normals) => {
                for normal in normals.iter_mut() {
                    *normal = normal.try_normalize().unwrap_or(FALLBACK_NORMAL);
                }
            }
        }
        Ok(mesh)
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// The three corner positions of triangle `triangle`.
    #[inline]
    pub fn triangle_positions(&self, triangle: usize) -> [Vec3; 3] {
        let [i0, i1, i2] = self.indices[triangle];
        [
            self.positions[i0 as usize],
            self.positions[i1 as usize],
            self.positions[i2 as usize],
        ]
    }

    /// Twice the triangle's area times its unit normal: `(p1-p0) × (p2-p0)`.
    #[inline]
    pub fn triangle_area_vector(&self, triangle: usize) -> Vec3 {
        let [p0, p1, p2] = self.triangle_positions(triangle);
        (p1 - p0).cross(p2 - p0)
    }

    /// Replaces `normals` with smooth vertex normals: each vertex gets the sum
    /// of its triangles' `(p1-p0) × (p2-p0)`, which weights each face by its
    /// area, normalised. Vertices touched only by zero-area triangles (or by
    /// none) get +z, so the result is never NaN.
    ///
    /// Vertices are not welded: a seam of duplicated vertices (for uvs) keeps
    /// one normal per side. Generators that want smoothing across such seams
    /// weld first (see `teapot`).
    pub fn compute_smooth_normals(&mut self) {
        let mut sums = vec![Vec3::ZERO; self.positions.len()];
        for triangle in 0..self.indices.len() {
            let area_vector = self.triangle_area_vector(triangle);
            for &index in &self.indices[triangle] {
                sums[index as usize] += area_vector;
            }
        }
        self.normals = Some(
            sums.into_iter()
                .map(|sum| sum.try_normalize().unwrap_or(FALLBACK_NORMAL))
                .collect(),
        );
    }

    /// Total surface area: the sum of the triangles' areas.
    pub fn surface_area(&self) -> f32 {
        (0..self.indices.len())
            .map(|triangle| 0.5 * self.triangle_area_vector(triangle).length())
            .sum()
    }

    /// The area-weighted centroid of the *surface* (not of the enclosed
    /// volume, and not the mean of the vertices): Σ Aᵢ cᵢ / Σ Aᵢ over the
    /// triangles, with cᵢ each triangle's centroid. It does not depend on how
    /// finely a surface is tessellated, which the vertex mean does, and it is
    /// defined for open surfaces, which the volume centroid is not. The sums
    /// are in f64 so a million triangles do not lose precision.
    ///
    /// Fallbacks: a mesh with no area returns the mean of the positions used
    /// by its triangles; an empty mesh returns the origin.
    pub fn centroid(&self) -> Vec3 {
        let mut weighted_sum = glam::DVec3::ZERO;
        let mut total_area = 0.0f64;
        let mut corner_sum = glam::DVec3::ZERO;
        for triangle in 0..self.indices.len() {
            let [p0, p1, p2] = self.triangle_positions(triangle);
            let area = 0.5 * f64::from((p1 - p0).cross(p2 - p0).length());
            let centre = (p0 + p1 + p2).as_dvec3() / 3.0;
            weighted_sum += centre * area;
            total_area += area;
            corner_sum += centre;
        }
        if total_area > 0.0 {
            (weighted_sum / total_area).as_vec3()
        } else if !self.indices.is_empty() {
            (corner_sum / self.indices.len() as f64).as_vec3()
        } else {
            Vec3::ZERO
        }
    }

    /// Applies an affine transform in place: positions by `matrix`, normals
    /// by its inverse transpose (renormalised). A transform that mirrors
    /// (negative determinant) would turn the winding inside out, so each
    /// triangle's last two corners are swapped to keep `(p1-p0) × (p2-p0)`
    /// pointing outwards. A singular matrix leaves normals to be recomputed
    /// from the (flattened) geometry.
    pub fn transform(&mut self, matrix: &Mat4) {
        for position in &mut self.positions {
            *position = matrix.transform_point3(*position);
        }
        let determinant = matrix.determinant();
        if determinant.abs() > f32::MIN_POSITIVE && determinant.is_finite() {
            if let Some(normals) = &mut self.normals {
                let normal_matrix = matrix.inverse().transpose();
                for normal in normals.iter_mut() {
                    *normal = normal_matrix
                        .transform_vector3(*normal)
                        .try_normalize()
                        .unwrap_or(FALLBACK_NORMAL);
                }
            }
        } else if self.normals.is_some() {
            self.compute_smooth_normals();
        }
        if determinant < 0.0 {
            for corners in &mut self.indices {
                corners.swap(1, 2);
            }
        }
    }

    /// Appends another mesh's triangles. Attributes survive only if both
    /// meshes have them.
    pub fn append(&mut self, other: &TriangleMesh) {
        let base = self.positions.len() as u32;
        self.normals = match (self.normals.take(), &other.normals) {
            (Some(mut mine), Some(theirs)) => {
                mine.extend_from_slice(theirs);
                Some(mine)
            }
            _ => None,
        };
        self.uvs = match (self.uvs.take(), &other.uvs) {
            (Some(mut mine), Some(theirs)) => {
                mine.extend_from_slice(theirs);
                Some(mine)
            }
            _ => None,
        };
        self.positions.extend_from_slice(&other.positions);
        self.indices
            .extend(other.indices.iter().map(|c| c.map(|i| i + base)));
    }

    /// The surface frame at a hit returned by `Bvh::intersect` on this mesh.
    /// See [`MeshSurface`] for what each field means and its fallbacks.
    pub fn surface_at(&self, hit: &MeshHit) -> MeshSurface {
        let [i0, i1, i2] = self.indices[hit.triangle as usize].map(|i| i as usize);
        let (p0, p1, p2) = (self.positions[i0], self.positions[i1], self.positions[i2]);
        let b1 = hit.b1;
        let b2 = hit.b2;
        let b0 = 1.0 - b1 - b2;
        let p = b0 * p0 + b1 * p1 + b2 * p2;

        let mut ng = (p1 - p0)
            .cross(p2 - p0)
            .try_normalize()
            .unwrap_or(FALLBACK_NORMAL);
        let ns = match &self.normals {
            Some(normals) => {
                let interpolated = b0 * normals[i0] + b1 * normals[i1] + b2 * normals[i2];
                let ns = interpolated.try_normalize().unwrap_or(ng);
                if ns.dot(ng) < 0.0 {
                    ng = -ng;
                }
                ns
            }
            None => ng,
        };

        // Corner uvs: the mesh's, or pbrt's default per-triangle
        // parameterisation (0,0), (1,0), (1,1).
        let (uv0, uv1, uv2) = match &self.uvs {
            Some(uvs) => (uvs[i0], uvs[i1], uvs[i2]),
            None => (
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
            ),
        };
        let uv = b0 * uv0 + b1 * uv1 + b2 * uv2;

        // ∂P/∂u, ∂P/∂v: solve [duv02 duv12]ᵀ [dpdu dpdv] = [dp02 dp12]
        // (pbrt-v3 §3.6.2, "Triangle::Intersect", partial derivatives).
        let duv02 = uv0 - uv2;
        let duv12 = uv1 - uv2;
        let dp02 = p0 - p2;
        let dp12 = p1 - p2;
        let determinant = duv02.x * duv12.y - duv02.y * duv12.x;
        let fallback = || ng.any_orthonormal_pair();
        let (dpdu, dpdv) = if determinant.abs() < 1e-12 {
            fallback()
        } else {
            let inverse = 1.0 / determinant;
            let dpdu = (duv12.y * dp02 - duv02.y * dp12) * inverse;
            let dpdv = (duv02.x * dp12 - duv12.x * dp02) * inverse;
            let spans_plane = dpdu.cross(dpdv).length_squared();
            if dpdu.is_finite() && dpdv.is_finite() && spans_plane.is_normal() {
                (dpdu, dpdv)
            } else {
                fallback()
            }
        };
        MeshSurface {
            p,
            ng,
            ns,
            uv,
            dpdu,
            dpdv,
        }
    }

    /// The change of the unit shading normal at `hit` for a small
    /// object-space step `dp` along the triangle (pbrt-v3 §3.6.2 computes
    /// ∂n/∂u, ∂n/∂v from the vertex normals per triangle; here the step is
    /// split over the edges directly, so meshes without uvs get it too):
    /// dp ≈ Δb1 (p1 − p0) + Δb2 (p2 − p0) by least squares, the
    /// interpolated normal n = Σ bᵢ nᵢ moves by Δn = Δb1 (n1 − n0) + Δb2 (n2 − n0),
    /// and its unit version by (Δn − n̂ (n̂·Δn)) / |n|. Zero without vertex
    /// normals (a faceted mesh's normal is constant on each triangle) or
    /// on a degenerate triangle.
    pub fn shading_normal_differential(&self, hit: &MeshHit, dp: Vec3) -> Vec3 {
        let Some(normals) = &self.normals else {
            return Vec3::ZERO;
        };
        let [i0, i1, i2] = self.indices[hit.triangle as usize].map(|i| i as usize);
        let edge_1 = self.positions[i1] - self.positions[i0];
        let edge_2 = self.positions[i2] - self.positions[i0];
        // Normal equations of min |Δb1 e1 + Δb2 e2 − dp|².
        let (a11, a12, a22) = (edge_1.dot(edge_1), edge_1.dot(edge_2), edge_2.dot(edge_2));
        let determinant = a11 * a22 - a12 * a12;
        let well_posed = determinant.abs() > f32::MIN_POSITIVE * (a11 * a22).max(1.0);
        if !well_posed {
            return Vec3::ZERO;
        }
        let (r1, r2) = (edge_1.dot(dp), edge_2.dot(dp));
        let delta_b1 = (a22 * r1 - a12 * r2) / determinant;
        let delta_b2 = (a11 * r2 - a12 * r1) / determinant;
        let b0 = 1.0 - hit.b1 - hit.b2;
        let interpolated = b0 * normals[i0] + hit.b1 * normals[i1] + hit.b2 * normals[i2];
        let length = interpolated.length();
        let usable = length > 1e-12; // false for NaN too
        if !usable {
            return Vec3::ZERO;
        }
        let unit = interpolated / length;
        let delta_n =
            delta_b1 * (normals[i1] - normals[i0]) + delta_b2 * (normals[i2] - normals[i0]);
        let result = (delta_n - unit * unit.dot(delta_n)) / length;
        if result.is_finite() {
            result
        } else {
            Vec3::ZERO
        }
    }

    /// Welds positions within `tolerance` of each other and returns, for each
    /// vertex, the index of its representative (the lowest-numbered vertex of
    /// its cluster). Uses a hash grid with cells of size `tolerance`, looking
    /// in the 27 surrounding cells, so points near a cell boundary still weld.
    pub fn weld_map(&self, tolerance: f32) -> Vec<u32> {
        weld_positions(&self.positions, tolerance)
    }

    /// How closed and consistently oriented the mesh is, after welding
    /// positions within `tolerance`.
    pub fn topology(&self, tolerance: f32) -> MeshTopology {
        let representative = self.weld_map(tolerance);
        let welded_vertex_count = representative
            .iter()
            .enumerate()
            .filter(|&(vertex, &rep)| vertex as u32 == rep)
            .count();
        // For each undirected edge (low, high): how many triangles use it, and
        // the sum of +1 for low→high and -1 for high→low traversals.
        let mut edges: HashMap<(u32, u32), (u32, i32)> = HashMap::new();
        let mut degenerate_triangle_count = 0;
        for corners in &self.indices {
            let [a, b, c] = corners.map(|i| representative[i as usize]);
            if a == b || b == c || c == a {
                degenerate_triangle_count += 1;
                continue;
            }
            for (from, to) in [(a, b), (b, c), (c, a)] {
                let key = (from.min(to), from.max(to));
                let entry = edges.entry(key).or_insert((0, 0));
                entry.0 += 1;
                entry.1 += if from < to { 1 } else { -1 };
            }
        }
        let mut topology = MeshTopology {
            welded_vertex_count,
            degenerate_triangle_count,
            boundary_edge_count: 0,
            non_manifold_edge_count: 0,
            misoriented_edge_count: 0,
        };
        for &(uses, direction_sum) in edges.values() {
            match uses {
                1 => topology.boundary_edge_count += 1,
                2 if direction_sum != 0 => topology.misoriented_edge_count += 1,
                2 => {}
                _ => topology.non_manifold_edge_count += 1,
            }
        }
        topology
    }
}

/// See [`TriangleMesh::weld_map`].
pub fn weld_positions(positions: &[Vec3], tolerance: f32) -> Vec<u32> {
    let tolerance = tolerance.max(f32::MIN_POSITIVE);
    let cell_of = |p: Vec3| -> [i64; 3] {
        let c = (p / tolerance).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut representative = Vec::with_capacity(positions.len());
    let tolerance_squared = tolerance * tolerance;
    for (vertex, &p) in positions.iter().enumerate() {
        let cell = cell_of(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let neighbour = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                    if let Some(members) = grid.get(&neighbour) {
                        for &member in members {
                            if positions[member as usize].distance_squared(p) <= tolerance_squared {
                                found = Some(member);
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        match found {
            Some(rep) => representative.push(rep),
            None => {
                representative.push(vertex as u32);
                grid.entry(cell).or_default().push(vertex as u32);
            }
        }
    }
    representative
}
