//! The choice of lattice noise, as one enum: the speed/accuracy knob the
//! language and renderer expose.

use super::gradient::{FadeCurve, gradient_noise3, gradient_noise4};
use super::gradient::{
    gradient_noise3_cubic_fade, gradient_noise4_cubic_fade, improved_noise3, improved_noise4,
};
use super::interpolant::Interpolant;
use super::lattice::{LatticeCoordinate, Long, NoiseLattice};
use super::real::Real;
use super::value::{quadrilinear_value_noise, tricubic_value_noise, trilinear_value_noise};
use super::value::{value_noise3_cubic, value_noise3_linear, value_noise4_linear};

/// Which lattice noise a fractal sums.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum NoiseBasis {
    /// Value noise, trilinear (Watt §8.7.1: cheap, axis-aligned artefacts).
    ValueLinear,
    /// Value noise, tricubic Catmull-Rom over 4×4×4 lattice points.
    ValueCubic,
    /// Gradient noise with the 1985 cubic fade 3t² − 2t³.
    GradientCubicFade,
    /// Perlin's 2002 improved noise (quintic fade): the reference.
    ///
    /// Ranges (maximum |noise| found by random search plus local
    /// refinement, `cargo bench --bench noise_statistics_study -- max_abs`):
    /// GradientQuintic 1.035804 in 3D (so improved noise is *not* bounded by
    /// 1; near (96.5097, 207.3521, 93.5084)) and 1.196667 in 4D;
    /// GradientCubicFade 1.044194 / 1.232970; ValueLinear exactly 1 (proved:
    /// convex combination of values in [-1, 1]); ValueCubic 1.364694 (proved
    /// bound 1.25³ ≈ 1.953).
    #[default]
    GradientQuintic,
}

impl NoiseBasis {
    /// Every basis, for tests, benches and CLI help.
    pub const ALL: [NoiseBasis; 4] = [
        NoiseBasis::ValueLinear,
        NoiseBasis::ValueCubic,
        NoiseBasis::GradientCubicFade,
        NoiseBasis::GradientQuintic,
    ];

    /// The CLI and report name of the basis (`value-linear`, `value-cubic`,
    /// `gradient-cubic`, `gradient-quintic`).
    pub fn name(self) -> &'static str {
        match self {
            NoiseBasis::ValueLinear => "value-linear",
            NoiseBasis::ValueCubic => "value-cubic",
            NoiseBasis::GradientCubicFade => "gradient-cubic",
            NoiseBasis::GradientQuintic => "gradient-quintic",
        }
    }

    /// The basis a [`Self::name`] names.
    pub fn from_name(name: &str) -> Option<NoiseBasis> {
        NoiseBasis::ALL
            .into_iter()
            .find(|&basis| basis.name() == name)
    }

    /// Mean of |noise| over space, the value band-limited turbulence adds in
    /// place of each dropped octave.
    ///
    /// Measured by `cargo bench --bench noise_statistics_study --
    /// mean_abs`: the average of |noise| over
    /// 10⁷ uniform points in [0, 256)³ (whole permutation periods; 4D over
    /// [0, 256)⁴). Standard error is below 1e-4; the normal test suite
    /// re-measures each with 2·10⁵ points and checks the constant within
    /// 3e-3. (pbrt uses 0.2 for its improved noise; ours measures 0.2205.)
    pub fn mean_abs(self) -> f64 {
        match self {
            NoiseBasis::ValueLinear => MEAN_ABS_VALUE_LINEAR,
            NoiseBasis::ValueCubic => MEAN_ABS_VALUE_CUBIC,
            NoiseBasis::GradientCubicFade => MEAN_ABS_GRADIENT_CUBIC_FADE,
            NoiseBasis::GradientQuintic => MEAN_ABS_GRADIENT_QUINTIC,
        }
    }

    /// Mean of |noise| for the 4D form of this basis (see [`Self::mean_abs`]).
    pub fn mean_abs4(self) -> f64 {
        match self {
            NoiseBasis::ValueLinear | NoiseBasis::ValueCubic => MEAN_ABS4_VALUE_LINEAR,
            NoiseBasis::GradientCubicFade => MEAN_ABS4_GRADIENT_CUBIC_FADE,
            NoiseBasis::GradientQuintic => MEAN_ABS4_GRADIENT_QUINTIC,
        }
    }
}

// Measured constants (10^7 points each, standard error < 1e-4); see
// `NoiseBasis::mean_abs` for how.
pub const MEAN_ABS_VALUE_LINEAR: f64 = 0.2565;
pub const MEAN_ABS_VALUE_CUBIC: f64 = 0.3507;
pub const MEAN_ABS_GRADIENT_CUBIC_FADE: f64 = 0.2091;
pub const MEAN_ABS_GRADIENT_QUINTIC: f64 = 0.2205;
pub const MEAN_ABS4_VALUE_LINEAR: f64 = 0.2063;
pub const MEAN_ABS4_GRADIENT_CUBIC_FADE: f64 = 0.2180;
pub const MEAN_ABS4_GRADIENT_QUINTIC: f64 = 0.2358;

/// 3D noise of the given basis.
#[inline(always)]
pub fn basis_noise3<R: Real>(basis: NoiseBasis, x: R, y: R, z: R) -> R {
    match basis {
        NoiseBasis::ValueLinear => value_noise3_linear(x, y, z),
        NoiseBasis::ValueCubic => value_noise3_cubic(x, y, z),
        NoiseBasis::GradientCubicFade => gradient_noise3_cubic_fade(x, y, z),
        NoiseBasis::GradientQuintic => improved_noise3(x, y, z),
    }
}

/// 4D noise of the given basis. There is no 4D tricubic value noise (256
/// look-ups a sample); `ValueCubic` falls back to quadrilinear value noise.
#[inline(always)]
pub fn basis_noise4<R: Real>(basis: NoiseBasis, x: R, y: R, z: R, t: R) -> R {
    match basis {
        NoiseBasis::ValueLinear | NoiseBasis::ValueCubic => value_noise4_linear(x, y, z, t),
        NoiseBasis::GradientCubicFade => gradient_noise4_cubic_fade(x, y, z, t),
        NoiseBasis::GradientQuintic => improved_noise4(x, y, z, t),
    }
}

/// [`basis_noise3`] on `lattice` (Perlin's gives exactly [`basis_noise3`]).
#[inline(always)]
pub fn basis_noise3_on<R: Real>(lattice: NoiseLattice, basis: NoiseBasis, x: R, y: R, z: R) -> R {
    match lattice {
        NoiseLattice::Perlin => basis_noise3(basis, x, y, z),
        NoiseLattice::Long => basis_kernel3(basis, Long(x), Long(y), Long(z)),
    }
}

/// [`basis_noise4`] on `lattice`.
#[inline(always)]
pub fn basis_noise4_on<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    x: R,
    y: R,
    z: R,
    t: R,
) -> R {
    match lattice {
        NoiseLattice::Perlin => basis_noise4(basis, x, y, z, t),
        NoiseLattice::Long => basis_kernel4(basis, Long(x), Long(y), Long(z), Long(t)),
    }
}

/// 3D noise of `basis` at any lattice coordinate (plain or split), as any
/// [`Interpolant`] (the value, or the value and its gradient): the one
/// dispatch the fractal sums and the split forms share.
#[inline(always)]
pub(crate) fn basis_kernel3<R: Real, T: Interpolant<R>, C: LatticeCoordinate<Real = R>>(
    basis: NoiseBasis,
    x: C,
    y: C,
    z: C,
) -> T {
    match basis {
        NoiseBasis::ValueLinear => trilinear_value_noise(x, y, z),
        NoiseBasis::ValueCubic => tricubic_value_noise(x, y, z),
        NoiseBasis::GradientCubicFade => gradient_noise3(x, y, z, FadeCurve::Cubic),
        NoiseBasis::GradientQuintic => gradient_noise3(x, y, z, FadeCurve::Quintic),
    }
}

/// [`basis_kernel3`] in 4D (`ValueCubic` is quadrilinear, as in
/// [`basis_noise4`]).
#[inline(always)]
pub(crate) fn basis_kernel4<R: Real, T: Interpolant<R>, C: LatticeCoordinate<Real = R>>(
    basis: NoiseBasis,
    x: C,
    y: C,
    z: C,
    t: C,
) -> T {
    match basis {
        NoiseBasis::ValueLinear | NoiseBasis::ValueCubic => quadrilinear_value_noise(x, y, z, t),
        NoiseBasis::GradientCubicFade => gradient_noise4(x, y, z, t, FadeCurve::Cubic),
        NoiseBasis::GradientQuintic => gradient_noise4(x, y, z, t, FadeCurve::Quintic),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_names_round_trip() {
        for basis in NoiseBasis::ALL {
            assert_eq!(NoiseBasis::from_name(basis.name()), Some(basis));
        }
        assert_eq!(NoiseBasis::from_name("perlin"), None);
    }
}
