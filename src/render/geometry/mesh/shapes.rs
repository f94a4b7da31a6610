//! Tessellations of the analytic shapes (for the z-buffer rasterizer) and
//! the vase, a surface of revolution.
//!
//! Every shape is in its own object space, z up, with pbrt's
//! parameterisations so a texture looks the same on the tessellated and the
//! analytic version (φ = atan2(y, x) in [0, 2π)):
//!
//! | shape      | surface                                   | u              | v                              |
//! |------------|-------------------------------------------|----------------|--------------------------------|
//! | `sphere`   | radius 1 about the origin                 | φ / 2π         | θ / π, θ = acos z (0 at +z)     |
//! | `cylinder` | radius r, z in [z_min, z_max], no caps    | φ / 2π         | (z - z_min) / (z_max - z_min)  |
//! | `disc`     | radius r in the plane z = 0, facing +z    | φ / 2π         | 1 - ρ / r (1 at the centre)     |
//! | `quad`     | [0, 1]² in z = 0, facing +z               | x              | y                              |
//! | `plane`    | [-h, h]² in z = 0, facing +z              | x              | y (object coordinates)         |
//! | `cuboid`   | [-h, h] on each axis, faces outward       | per face, see [`TriangleMesh::cuboid`] |                |
//! | `vase`     | a profile (ρ, z) turned about z           | φ / 2π         | arc length from the profile's start / total |
//!
//! Along the seam φ = 0 ≡ 2π the vertices are duplicated (u = 0 and u = 1),
//! and at a pole (ρ = 0) each column has its own vertex with that column's
//! u, so uvs interpolate without wrap-around. Quads touching a pole become
//! one triangle, so generators emit no zero-area triangles.

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use super::triangle_mesh::{MeshError, TriangleMesh};

/// Positions on a grid of `(columns + 1) × (rows + 1)` vertices, vertex
/// `(column, row)` at index `row * (columns + 1) + column`, triangulated into
/// quads `(c, r), (c+1, r), (c+1, r+1), (c, r+1)` wound counter-clockwise in
/// (column, row). `collapsed_row(row)` says that a row's vertices all share
/// one position (a pole), so quads touching it lose their degenerate half.
fn grid_indices(columns: u32, rows: u32, collapsed_row: impl Fn(u32) -> bool) -> Vec<[u32; 3]> {
    let stride = columns + 1;
    let mut indices = Vec::with_capacity((columns * rows * 2) as usize);
    for row in 0..rows {
        for column in 0..columns {
            let a = row * stride + column;
            let b = a + 1;
            let c = a + stride + 1;
            let d = a + stride;
            let bottom_collapsed = collapsed_row(row);
            let top_collapsed = collapsed_row(row + 1);
            if bottom_collapsed && top_collapsed {
                continue;
            }
            // Triangle (a, b, c) has the edge a-b on the bottom row; it is
            // degenerate when that row is a pole. Likewise (a, c, d) at the top.
            if !bottom_collapsed {
                indices.push([a, b, c]);
            }
            if !top_collapsed {
                indices.push([a, c, d]);
            }
        }
    }
    indices
}

impl TriangleMesh {
    /// A unit sphere with `n_theta` rings of latitude (θ from the +z pole) and
    /// `n_phi` segments of longitude; u = φ/2π, v = θ/π. Vertex normals are
    /// the exact sphere normals. Counts below 2 (θ) and 3 (φ) are raised.
    pub fn sphere(n_theta: u32, n_phi: u32) -> TriangleMesh {
        let n_theta = n_theta.max(2);
        let n_phi = n_phi.max(3);
        let mut positions = Vec::new();
        let mut uvs = Vec::new();
        // Rows go from θ = π (the -z pole) up to θ = 0 so that the grid's
        // counter-clockwise (column, row) order faces outwards.
        for row in 0..=n_theta {
            let v = 1.0 - row as f32 / n_theta as f32;
            let theta = v * PI;
            for column in 0..=n_phi {
                let u = column as f32 / n_phi as f32;
                let phi = u * TAU;
                let (sin_theta, cos_theta) = if row == 0 {
                    (0.0, -1.0)
                } else if row == n_theta {
                    (0.0, 1.0)
                } else {
                    theta.sin_cos()
                };
                let (sin_phi, cos_phi) = phi.sin_cos();
                positions.push(Vec3::new(
                    sin_theta * cos_phi,
                    sin_theta * sin_phi,
                    cos_theta,
                ));
                uvs.push(Vec2::new(u, v));
            }
        }
        let indices = grid_indices(n_phi, n_theta, |row| row == 0 || row == n_theta);
        let normals = positions.clone();
        TriangleMesh {
            positions,
            normals: Some(normals),
            uvs: Some(uvs),
            indices,
        }
    }

    /// An open cylinder of `radius` about the z axis from `z_min` to `z_max`,
    /// `n_phi` segments around and `n_z` along; u = φ/2π,
    /// v = (z - z_min)/(z_max - z_min). No end caps (pbrt's cylinder has none:
    /// add `disc`s). Normals point away from the axis.
    pub fn cylinder(radius: f32, z_min: f32, z_max: f32, n_phi: u32, n_z: u32) -> TriangleMesh {
        let n_phi = n_phi.max(3);
        let n_z = n_z.max(1);
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut uvs = Vec::new();
        for row in 0..=n_z {
            let v = row as f32 / n_z as f32;
            let z = z_min + v * (z_max - z_min);
            for column in 0..=n_phi {
                let u = column as f32 / n_phi as f32;
                let (sin_phi, cos_phi) = (u * TAU).sin_cos();
                positions.push(Vec3::new(radius * cos_phi, radius * sin_phi, z));
                normals.push(Vec3::new(cos_phi, sin_phi, 0.0));
                uvs.push(Vec2::new(u, v));
            }
        }
        let mut mesh = TriangleMesh {
            positions,
            normals: Some(normals),
            uvs: Some(uvs),
            indices: grid_indices(n_phi, n_z, |_| false),
        };
        // With z_max < z_min the grid winds inwards; keep it facing outwards.
        if z_max < z_min {
            mesh.indices
                .iter_mut()
                .for_each(|corners| corners.swap(1, 2));
        }
        mesh
    }

    /// A disc of `radius` in the plane z = 0 facing +z, `n_phi` segments
    /// around and `n_rings` rings; u = φ/2π, v = 1 - ρ/radius (pbrt: v = 0 on
    /// the rim, 1 at the centre).
    pub fn disc(radius: f32, n_phi: u32, n_rings: u32) -> TriangleMesh {
        let n_phi = n_phi.max(3);
        let n_rings = n_rings.max(1);
        let mut positions = Vec::new();
        let mut uvs = Vec::new();
        // Rows run from the rim (row 0) to the centre (row n_rings): with the
        // column running counter-clockwise in φ, that order faces +z.
        for row in 0..=n_rings {
            let v = row as f32 / n_rings as f32;
            let rho = radius * (1.0 - v);
            for column in 0..=n_phi {
                let u = column as f32 / n_phi as f32;
                let (sin_phi, cos_phi) = (u * TAU).sin_cos();
                let p = if row == n_rings {
                    Vec3::ZERO
                } else {
                    Vec3::new(rho * cos_phi, rho * sin_phi, 0.0)
                };
                positions.push(p);
                uvs.push(Vec2::new(u, v));
            }
        }
        let normals = vec![Vec3::Z; positions.len()];
        TriangleMesh {
            positions,
            normals: Some(normals),
            uvs: Some(uvs),
            indices: grid_indices(n_phi, n_rings, |row| row == n_rings),
        }
    }

    /// The unit square [0, 1]² in z = 0 facing +z, `n_u × n_v` cells;
    /// uv = (x, y).
    pub fn quad(n_u: u32, n_v: u32) -> TriangleMesh {
        Self::rectangle(Vec2::ZERO, Vec2::ONE, n_u, n_v)
    }

    /// The square [-half_extent, half_extent]² in z = 0 facing +z, a finite
    /// stand-in for an infinite plane, `n × n` cells; uv = (x, y) in object
    /// coordinates, the natural parameterisation of the infinite plane.
    pub fn plane(half_extent: f32, n: u32) -> TriangleMesh {
        Self::rectangle(Vec2::splat(-half_extent), Vec2::splat(half_extent), n, n)
    }

    fn rectangle(min: Vec2, max: Vec2, n_u: u32, n_v: u32) -> TriangleMesh {
        let n_u = n_u.max(1);
        let n_v = n_v.max(1);
        let mut positions = Vec::new();
        let mut uvs = Vec::new();
        for row in 0..=n_v {
            let y = min.y + (max.y - min.y) * row as f32 / n_v as f32;
            for column in 0..=n_u {
                let x = min.x + (max.x - min.x) * column as f32 / n_u as f32;
                positions.push(Vec3::new(x, y, 0.0));
                uvs.push(Vec2::new(x, y));
            }
        }
        let normals = vec![Vec3::Z; positions.len()];
        TriangleMesh {
            positions,
            normals: Some(normals),
            uvs: Some(uvs),
            indices: grid_indices(n_u, n_v, |_| false),
        }
    }

    /// The box [-h, h] (h = `half_extents`) with flat normals; 24 vertices, 12
    /// triangles. Each face is mapped to [0, 1]²: on the faces ±x, u runs
    /// along y (±), v along z; on ±y, u along x (∓), v along z; on ±z, u along
    /// x, v along y (±). "(±)" means the direction flips with the face so the
    /// texture is not mirrored when seen from outside; v is "up" (+z) on the
    /// four side faces.
    pub fn cuboid(half_extents: Vec3) -> TriangleMesh {
        let h = half_extents;
        // (normal, u axis, v axis) per face; u × v = normal keeps uv unmirrored
        // and the winding outward.
        let faces = [
            (Vec3::X, Vec3::Y, Vec3::Z),
            (Vec3::NEG_X, Vec3::NEG_Y, Vec3::Z),
            (Vec3::Y, Vec3::NEG_X, Vec3::Z),
            (Vec3::NEG_Y, Vec3::X, Vec3::Z),
            (Vec3::Z, Vec3::X, Vec3::Y),
            (Vec3::NEG_Z, Vec3::X, Vec3::NEG_Y),
        ];
        let mut mesh = TriangleMesh {
            positions: Vec::with_capacity(24),
            normals: Some(Vec::with_capacity(24)),
            uvs: Some(Vec::with_capacity(24)),
            indices: Vec::with_capacity(12),
        };
        for (normal, u_axis, v_axis) in faces {
            let base = mesh.positions.len() as u32;
            for (u, v) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
                let local = normal + (2.0 * u - 1.0) * u_axis + (2.0 * v - 1.0) * v_axis;
                mesh.positions.push(local * h);
                mesh.normals.as_mut().expect("set above").push(normal);
                mesh.uvs.as_mut().expect("set above").push(Vec2::new(u, v));
            }
            mesh.indices.push([base, base + 1, base + 2]);
            mesh.indices.push([base, base + 2, base + 3]);
        }
        mesh
    }

    /// A surface of revolution: `profile` (ρ, z) turned about the z axis in
    /// `segments` steps. u = φ/2π, v = arc length along the profile from its
    /// first point divided by the total (so a texture is not stretched where
    /// the profile is steep). Normals come from the profile's tangent, turned
    /// outward; profile points with ρ = 0 are poles. The profile should run
    /// from the bottom of the shape upwards (outside on its right), as
    /// [`VaseProfile::watt_vase`] does; it is not closed at either end.
    pub fn vase(profile: &VaseProfile, segments: u32) -> TriangleMesh {
        let segments = segments.max(3);
        let points = profile.points();
        let arc_fractions = profile.arc_length_fractions();
        let tangents = profile.tangents();
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut uvs = Vec::new();
        for (row, (&point, &tangent)) in points.iter().zip(&tangents).enumerate() {
            // Outward normal of the profile in the (ρ, z) half-plane: the
            // tangent (dρ, dz) turned clockwise, (dz, -dρ).
            let profile_normal = Vec2::new(tangent.y, -tangent.x);
            for column in 0..=segments {
                let u = column as f32 / segments as f32;
                let (sin_phi, cos_phi) = (u * TAU).sin_cos();
                positions.push(Vec3::new(point.x * cos_phi, point.x * sin_phi, point.y));
                normals.push(
                    Vec3::new(
                        profile_normal.x * cos_phi,
                        profile_normal.x * sin_phi,
                        profile_normal.y,
                    )
                    .try_normalize()
                    .unwrap_or(Vec3::Z),
                );
                uvs.push(Vec2::new(u, arc_fractions[row]));
            }
        }
        let rows = points.len() as u32 - 1;
        let indices = grid_indices(segments, rows, |row| points[row as usize].x == 0.0);
        TriangleMesh {
            positions,
            normals: Some(normals),
            uvs: Some(uvs),
            indices,
        }
    }
}

/// A profile curve for [`TriangleMesh::vase`]: points (ρ, z), ρ ≥ 0 the
/// distance from the axis, in order along the curve.
#[derive(Clone, Debug, PartialEq)]
pub struct VaseProfile {
    points: Vec<Vec2>,
}

impl VaseProfile {
    /// A profile from explicit points (used as a polyline). Needs at least
    /// two points, all finite with ρ ≥ 0, and a non-zero total length;
    /// consecutive duplicates are dropped.
    pub fn from_points(points: Vec<Vec2>) -> Result<Self, MeshError> {
        let bad = |reason: &str| {
            Err(MeshError::BadProfile {
                reason: reason.to_owned(),
            })
        };
        if let Some(point) = points.iter().find(|p| !p.is_finite() || p.x < 0.0) {
            return bad(&format!("point {point} must be finite with radius >= 0"));
        }
        let mut deduplicated: Vec<Vec2> = Vec::with_capacity(points.len());
        for point in points {
            if deduplicated.last() != Some(&point) {
                deduplicated.push(point);
            }
        }
        if deduplicated.len() < 2 {
            return bad("needs at least two distinct points");
        }
        Ok(VaseProfile {
            points: deduplicated,
        })
    }

    /// A smooth profile through `control_points`: a uniform Catmull-Rom
    /// spline (a cubic that interpolates every control point, with tangents
    /// from the neighbours), sampled `samples_per_span` times per span. The end points are
    /// duplicated as phantom neighbours, so the curve starts and ends at the
    /// first and last control points.
    pub fn catmull_rom(control_points: &[Vec2], samples_per_span: u32) -> Result<Self, MeshError> {
        if control_points.len() < 2 {
            return Self::from_points(control_points.to_vec());
        }
        let samples_per_span = samples_per_span.max(1);
        let n = control_points.len();
        let at = |i: isize| control_points[i.clamp(0, n as isize - 1) as usize];
        let mut points = Vec::new();
        for span in 0..n - 1 {
            let i = span as isize;
            let (p0, p1, p2, p3) = (at(i - 1), at(i), at(i + 1), at(i + 2));
            for sample in 0..samples_per_span {
                let t = sample as f32 / samples_per_span as f32;
                // Uniform Catmull-Rom basis: P(t) = ½ [2P1 + (-P0+P2)t +
                // (2P0-5P1+4P2-P3)t² + (-P0+3P1-3P2+P3)t³].
                let t2 = t * t;
                let t3 = t2 * t;
                let point = 0.5
                    * (2.0 * p1
                        + (p2 - p0) * t
                        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
                        + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t3);
                // Keep the curve off the far side of the axis (an overshoot
                // near a pole would give a negative radius).
                points.push(Vec2::new(point.x.max(0.0), point.y));
            }
        }
        points.push(control_points[n - 1]);
        Self::from_points(points)
    }

    /// The default profile: a simple vase in the spirit of the one in Watt's
    /// Figure 8.7 (a round belly on a narrow foot, a waisted neck and a
    /// flared lip), 1.6 units tall, closed at the bottom (it starts on the
    /// axis) and open at the lip. The book gives no numbers; these control
    /// points were chosen by eye: (ρ, z) pairs below.
    pub fn watt_vase() -> Self {
        const CONTROL_POINTS: [(f32, f32); 10] = [
            (0.0, 0.0),   // centre of the base, on the axis: closes the bottom
            (0.28, 0.0),  // foot
            (0.32, 0.06), // foot rim
            (0.52, 0.35), // lower belly
            (0.62, 0.6),  // widest point
            (0.52, 0.9),  // shoulder
            (0.26, 1.2),  // neck
            (0.22, 1.35), // narrowest
            (0.3, 1.52),  // flare
            (0.4, 1.6),   // lip
        ];
        let control_points: Vec<Vec2> = CONTROL_POINTS
            .iter()
            .map(|&(r, z)| Vec2::new(r, z))
            .collect();
        Self::catmull_rom(&control_points, 8).expect("the built-in profile is valid")
    }

    /// The profile's polyline points (ρ, z).
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// Total length of the polyline.
    pub fn arc_length(&self) -> f32 {
        self.points.windows(2).map(|w| w[0].distance(w[1])).sum()
    }

    /// For each point, its arc length from the first point over the total:
    /// 0 at the first point, exactly 1 at the last.
    pub fn arc_length_fractions(&self) -> Vec<f32> {
        let total = self.arc_length();
        let mut accumulated = 0.0;
        let mut fractions = vec![0.0];
        for w in self.points.windows(2) {
            accumulated += w[0].distance(w[1]);
            fractions.push(accumulated / total);
        }
        if let Some(last) = fractions.last_mut() {
            *last = 1.0;
        }
        fractions
    }

    /// The point at arc-length fraction `s` in [0, 1] (clamped), by linear
    /// interpolation along the polyline: the inverse of the v coordinate.
    pub fn point_at_fraction(&self, s: f32) -> Vec2 {
        let fractions = self.arc_length_fractions();
        let s = s.clamp(0.0, 1.0);
        let segment = fractions
            .partition_point(|&f| f <= s)
            .clamp(1, self.points.len() - 1)
            - 1;
        let span = fractions[segment + 1] - fractions[segment];
        let local = if span > 0.0 {
            (s - fractions[segment]) / span
        } else {
            0.0
        };
        self.points[segment].lerp(self.points[segment + 1], local)
    }

    /// Unit tangents at the points: central differences inside, one-sided at
    /// the ends.
    pub fn tangents(&self) -> Vec<Vec2> {
        let n = self.points.len();
        (0..n)
            .map(|i| {
                let before = self.points[i.saturating_sub(1)];
                let after = self.points[(i + 1).min(n - 1)];
                (after - before).try_normalize().unwrap_or(Vec2::Y)
            })
            .collect()
    }
}

impl Default for VaseProfile {
    fn default() -> Self {
        Self::watt_vase()
    }
}
