//! Bump perturbation of normals (Watt §8.4, after Blinn 1978), as pure
//! functions of the height's derivatives; the caller (VM or renderer) finds
//! the derivatives by finite differences or automatic differentiation.
//!
//! # Guarantees
//!
//! Every function returns a unit, finite normal for every input:
//!
//! * a zero or non-finite shading normal is replaced by the geometric normal,
//!   and that by +Z if it too is degenerate;
//! * NaN height derivatives leave the normal unperturbed; infinite or huge
//!   ones tilt it all the way to the tangent plane (before the clamp below);
//! * a degenerate parametrization (`P_u × P_v` zero, as at a sphere's pole)
//!   leaves the normal unperturbed;
//! * **the clamp**: the result is never below the geometric surface: if its
//!   cosine with the geometric normal `N_g` would be less than
//!   [`MIN_COSINE_TO_GEOMETRIC_NORMAL`], it is rotated towards `N_g`, in the
//!   plane of the two, until the cosine is exactly that value (about 89.4°).

use glam::Vec3;

/// The least cosine allowed between a bumped normal and the geometric
/// normal. Small, so that only bumps that would flip the normal below the
/// surface are changed, but not zero, so the result still faces out.
pub const MIN_COSINE_TO_GEOMETRIC_NORMAL: f32 = 0.01;

/// pbrt's fallback step for finite-difference bump when the footprint is
/// zero (pbrt `BumpMap`, after pbrt-v3 issue 87).
pub const FALLBACK_BUMP_STEP: f32 = 0.0005;

/// The finite-difference step for a bump height in one parameter, from the
/// footprint (pbrt-v4 `BumpMap`: `du = ½(|∂u/∂x| + |∂u/∂y|)`), or
/// [`FALLBACK_BUMP_STEP`] when that is zero or not finite.
pub fn bump_finite_difference_step(dparam_dx: f32, dparam_dy: f32) -> f32 {
    let step = 0.5 * (dparam_dx.abs() + dparam_dy.abs());
    if step > 0.0 && step.is_finite() {
        step
    } else {
        FALLBACK_BUMP_STEP
    }
}

/// A unit normal to start from: `normal`, else `geometric_normal`, else +Z.
fn usable_normal(normal: Vec3, geometric_normal: Vec3) -> Vec3 {
    normal
        .try_normalize()
        .filter(|n| n.is_finite())
        .or_else(|| geometric_normal.try_normalize().filter(|n| n.is_finite()))
        .unwrap_or(Vec3::Z)
}

/// Split a scalar into a finite shape factor and a magnitude, so that
/// `value = shape × magnitude` also "holds" for infinite values (shape ±1,
/// magnitude ∞) and nothing later computes ∞ × 0. NaN is `None`.
fn split_magnitude(values: [f32; 2]) -> Option<([f32; 2], f32)> {
    if values.iter().any(|v| v.is_nan()) {
        return None;
    }
    let largest = values[0].abs().max(values[1].abs());
    if largest.is_infinite() {
        Some((
            values.map(|v| if v.is_infinite() { v.signum() } else { 0.0 }),
            f32::INFINITY,
        ))
    } else if largest == 0.0 {
        Some(([0.0, 0.0], 0.0))
    } else {
        Some((values.map(|v| v / largest), largest))
    }
}

/// `normalize(n + magnitude × shape)` for a unit `n`, robust to huge and
/// infinite magnitudes: the length is taken of the rescaled offset, and an
/// offset so large that n no longer matters in f32 gives the offset's own
/// direction. A NaN or zero offset returns `n`.
fn tilt(n: Vec3, shape: Vec3, magnitude: f32) -> Vec3 {
    if shape.is_nan() || magnitude.is_nan() {
        return n;
    }
    // Rescale the shape itself so its largest component is ±1 (guarding
    // against a shape that overflowed).
    let shape = if shape.is_finite() {
        shape
    } else {
        Vec3::select(shape.is_finite_mask(), Vec3::ZERO, shape.signum())
    };
    let largest = shape.abs().max_element();
    if largest == 0.0 || magnitude == 0.0 {
        return n;
    }
    let unit_shape = shape / largest;
    let direction = unit_shape.normalize();
    let length = magnitude * (largest * unit_shape.length());
    let tilted = if length.is_finite() && length < 1e12 {
        (n + length * direction).normalize()
    } else {
        direction
    };
    if tilted.is_finite() && tilted != Vec3::ZERO {
        tilted
    } else {
        n
    }
}

/// The clamp of the module documentation: keep `n` (unit) at least
/// [`MIN_COSINE_TO_GEOMETRIC_NORMAL`] above the surface with unit normal
/// `geometric`.
pub fn clamp_above_geometric(n: Vec3, geometric: Vec3) -> Vec3 {
    let Some(geometric) = geometric.try_normalize().filter(|g| g.is_finite()) else {
        return n;
    };
    let cosine = n.dot(geometric);
    if cosine >= MIN_COSINE_TO_GEOMETRIC_NORMAL {
        return n;
    }
    // Rotate within the plane of n and N_g: keep n's tangential direction,
    // set the cosine to the minimum.
    let tangent = (n - cosine * geometric)
        .try_normalize()
        .unwrap_or_else(|| geometric.any_orthonormal_vector());
    let sine = (1.0 - MIN_COSINE_TO_GEOMETRIC_NORMAL * MIN_COSINE_TO_GEOMETRIC_NORMAL).sqrt();
    (MIN_COSINE_TO_GEOMETRIC_NORMAL * geometric + sine * tangent).normalize()
}

/// Blinn's bump for a parametric surface (Watt §8.4):
/// `N' = N + B_u (N × P_v) − B_v (N × P_u)`, the `B N_u` and `B N_v` terms
/// dropped as in the text, with `B_u, B_v` multiplied by `bump_scale`.
///
/// Displacing P by B along the *unit* normal n̂ and differentiating gives
/// `N' = P_u × P_v + B_u (n̂ × P_v) − B_v (n̂ × P_u)`, so the unperturbed
/// term is given the length of `P_u × P_v` and the crosses use the unit
/// normal; the result is then the same for any scaling of the
/// parametrization (and for B = a·x on a plane tilts N by exactly atan a).
/// `normal` is the shading normal (need not be unit, nor equal to
/// `P_u × P_v`'s direction); `geometric_normal` is for the clamp. The
/// result is unit length; see the module documentation for the guarantees.
pub fn blinn_bump_normal(
    normal: Vec3,
    geometric_normal: Vec3,
    dp_du: Vec3,
    dp_dv: Vec3,
    db_du: f32,
    db_dv: f32,
    bump_scale: f32,
) -> Vec3 {
    let n = usable_normal(normal, geometric_normal);
    let base_length = dp_du.cross(dp_dv).length();
    let result = if base_length > 0.0 && base_length.is_finite() {
        match split_magnitude([bump_scale * db_du, bump_scale * db_dv]) {
            Some(([bu, bv], magnitude)) => {
                // D = B_u (n̂ × P_v) − B_v (n̂ × P_u), then N' ∝ n̂ + D/|P_u × P_v|.
                let shape = (bu * n.cross(dp_dv) - bv * n.cross(dp_du)) / base_length;
                tilt(n, shape, magnitude)
            }
            None => n,
        }
    } else {
        n
    };
    clamp_above_geometric(result, geometric_normal)
}

/// Bump for a solid height field B(x, y, z) with gradient ∇B: the normal
/// is pulled against the gradient's tangent-plane part,
/// `N' = N − s(∇B − (∇B·N)N)` for unit N and `s = bump_scale`. This is
/// Blinn's formula with `B_u = ∇B·P_u`, `B_v = ∇B·P_v` on an orthonormal
/// parametrization. Unit result; see the module documentation.
pub fn gradient_bump_normal(
    normal: Vec3,
    geometric_normal: Vec3,
    height_gradient: Vec3,
    bump_scale: f32,
) -> Vec3 {
    let n = usable_normal(normal, geometric_normal);
    let gradient = bump_scale * height_gradient;
    if gradient.is_nan() {
        return clamp_above_geometric(n, geometric_normal);
    }
    // Rescale before projecting, so a huge or infinite gradient keeps its
    // direction instead of becoming ∞ − ∞.
    let (shape, magnitude) = if gradient.is_finite() {
        let largest = gradient.abs().max_element();
        if largest == 0.0 {
            return clamp_above_geometric(n, geometric_normal);
        }
        (gradient / largest, largest)
    } else {
        (
            Vec3::select(gradient.is_finite_mask(), Vec3::ZERO, gradient.signum()),
            f32::INFINITY,
        )
    };
    let tangential = shape - shape.dot(n) * n;
    clamp_above_geometric(tilt(n, -tangential, magnitude), geometric_normal)
}
