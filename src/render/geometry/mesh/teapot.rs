//! The Utah teapot, tessellated from Newell's 32 bicubic Bézier patches
//! (data in [`super::teapot_data`]).

use glam::{Vec2, Vec3};

use super::teapot_data::{TEAPOT_CONTROL_POINTS, TEAPOT_PATCHES};
use super::triangle_mesh::{TriangleMesh, weld_positions};

/// Positions closer than this (in teapot units, the body is 4 wide) are the
/// same point on a shared patch edge: the seams evaluate to within a few ulps
/// of each other, and no two distinct tessellation vertices are this close
/// below 64 subdivisions per patch edge.
const TEAPOT_WELD_TOLERANCE: f32 = 1e-5;

/// |∂S/∂u × ∂S/∂v| below this counts as a pole. Away from the poles the
/// teapot's value is of order 0.1 to 30; at a pole it is rounding noise.
const POLE_NORMAL_THRESHOLD: f32 = 1e-4;

/// A bicubic Bézier patch: 4×4 control points, row-major, `points[row][column]`.
#[derive(Clone, Copy, Debug)]
pub struct BezierPatch {
    pub points: [[Vec3; 4]; 4],
}

/// The cubic Bernstein polynomials B₀..B₃ at t and their derivatives
/// (B_i(t) = C(3,i) tⁱ (1-t)³⁻ⁱ).
fn bernstein(t: f32) -> ([f32; 4], [f32; 4]) {
    let s = 1.0 - t;
    let values = [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t];
    let derivatives = [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * t * s,
        6.0 * t * s - 3.0 * t * t,
        3.0 * t * t,
    ];
    (values, derivatives)
}

impl BezierPatch {
    /// The patch's point and its partial derivatives at (u, v): u runs along
    /// a row (the column index), v down the rows. S(u,v) = Σᵢ Σⱼ Bᵢ(v) Bⱼ(u) Pᵢⱼ.
    pub fn evaluate(&self, u: f32, v: f32) -> (Vec3, Vec3, Vec3) {
        let (bu, dbu) = bernstein(u);
        let (bv, dbv) = bernstein(v);
        let mut point = Vec3::ZERO;
        let mut d_du = Vec3::ZERO;
        let mut d_dv = Vec3::ZERO;
        for row in 0..4 {
            for column in 0..4 {
                let control = self.points[row][column];
                point += bv[row] * bu[column] * control;
                d_du += bv[row] * dbu[column] * control;
                d_dv += dbv[row] * bu[column] * control;
            }
        }
        (point, d_du, d_dv)
    }
}

/// The 32 patches of the teapot, z up (Newell's coordinates).
pub fn teapot_patches() -> Vec<BezierPatch> {
    TEAPOT_PATCHES
        .iter()
        .map(|indices| {
            let mut points = [[Vec3::ZERO; 4]; 4];
            for (slot, &index) in indices.iter().enumerate() {
                points[slot / 4][slot % 4] =
                    Vec3::from_array(TEAPOT_CONTROL_POINTS[index as usize]);
            }
            BezierPatch { points }
        })
        .collect()
}

impl TriangleMesh {
    /// The Utah teapot: each of the 32 Bézier patches tessellated into a
    /// `subdivisions × subdivisions` grid (at least 1), z up, about 3.2 tall
    /// and 6 long (spout to handle), standing on z = 0.
    ///
    /// - uv is each patch's own (u, v) in [0, 1]², as in pbrt's and Blinn's
    ///   teapots, so vertices on patch edges are duplicated per patch.
    /// - Positions on shared patch edges are welded (snapped to one
    ///   representative), so neighbouring patches share exact positions and
    ///   the watertight ray test sees no cracks between them.
    /// - Normals are the analytic ∂S/∂u × ∂S/∂v of each patch, which keeps the
    ///   crease between body and bottom sharp. Where that vanishes (the lid
    ///   knob and the bottom centre, where a row of control points collapses
    ///   to one point) the area-weighted average of the welded vertex's
    ///   triangle normals is used instead.
    /// - Triangles that collapse (two corners welded to one point, at those
    ///   same poles) are dropped.
    pub fn teapot(subdivisions: u32) -> TriangleMesh {
        let n = subdivisions.max(1);
        let stride = n + 1;
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut uvs = Vec::new();
        let mut indices = Vec::new();
        for patch in teapot_patches() {
            let base = positions.len() as u32;
            for row in 0..=n {
                let v = row as f32 / n as f32;
                for column in 0..=n {
                    let u = column as f32 / n as f32;
                    let (point, d_du, d_dv) = patch.evaluate(u, v);
                    positions.push(point);
                    // At a pole one derivative is zero up to rounding (a few
                    // 1e-7), which would normalise to a random direction;
                    // zero marks "no analytic normal here", filled in below.
                    let normal = d_du.cross(d_dv);
                    let usable = normal.length() > POLE_NORMAL_THRESHOLD;
                    normals.push(if usable {
                        normal.normalize()
                    } else {
                        Vec3::ZERO
                    });
                    uvs.push(Vec2::new(u, v));
                }
            }
            for row in 0..n {
                for column in 0..n {
                    let a = base + row * stride + column;
                    let b = a + 1;
                    let c = a + stride + 1;
                    let d = a + stride;
                    indices.push([a, b, c]);
                    indices.push([a, c, d]);
                }
            }
        }

        // Weld, then drop the triangles that collapsed.
        let representative = weld_positions(&positions, TEAPOT_WELD_TOLERANCE);
        for vertex in 0..positions.len() {
            positions[vertex] = positions[representative[vertex] as usize];
        }
        indices.retain(|corners| {
            let [a, b, c] = corners.map(|i| representative[i as usize]);
            a != b && b != c && c != a
        });

        // Fallback normals at the poles: area-weighted face normals summed
        // over each welded vertex.
        let mut welded_sums = vec![Vec3::ZERO; positions.len()];
        for corners in &indices {
            let [p0, p1, p2] = corners.map(|i| positions[i as usize]);
            let area_vector = (p1 - p0).cross(p2 - p0);
            for &i in corners {
                welded_sums[representative[i as usize] as usize] += area_vector;
            }
        }
        for vertex in 0..positions.len() {
            if normals[vertex] == Vec3::ZERO {
                normals[vertex] = welded_sums[representative[vertex] as usize]
                    .try_normalize()
                    .unwrap_or(Vec3::Z);
            }
        }

        TriangleMesh {
            positions,
            normals: Some(normals),
            uvs: Some(uvs),
            indices,
        }
    }
}
