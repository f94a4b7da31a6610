//! What each periodic overload (`pnoise`, `pturbulence`, `pfbm`) computes,
//! read by the lowering and both evaluators alike so they cannot disagree:
//! the intrinsic, and how the source arguments become its lanes
//! (coordinates, then one period per coordinate, then the footprint of a
//! band-limited sum).

use super::info::BuiltinId;
use crate::lanes::Intrinsic;

/// The shape of a periodic overload.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PeriodicForm {
    /// The source point: 2 (`vec2`), 3 (`vec3`) or 4 (`vec3, t`).
    pub source_dims: u8,
    /// `None` for `pnoise`; `Some(turbulence)` for `pturbulence` / `pfbm`.
    pub fractal: Option<bool>,
    /// Whether the octave count is an explicit argument (the last one);
    /// otherwise a fractal is band-limited by the point's footprint.
    pub explicit_octaves: bool,
}

/// The periodic form of `id`, or `None` for every other builtin.
pub fn periodic_form(id: BuiltinId) -> Option<PeriodicForm> {
    use BuiltinId::*;
    let form = |source_dims, fractal, explicit_octaves| PeriodicForm {
        source_dims,
        fractal,
        explicit_octaves,
    };
    Some(match id {
        PeriodicNoise2 => form(2, None, false),
        PeriodicNoise3 => form(3, None, false),
        PeriodicNoise4 => form(4, None, false),
        PeriodicTurbulence3 => form(3, Some(true), false),
        PeriodicTurbulence4 => form(4, Some(true), false),
        PeriodicTurbulence3Octaves => form(3, Some(true), true),
        PeriodicTurbulence4Octaves => form(4, Some(true), true),
        PeriodicFbm3 => form(3, Some(false), false),
        PeriodicFbm4 => form(4, Some(false), false),
        PeriodicFbm3Octaves => form(3, Some(false), true),
        PeriodicFbm4Octaves => form(4, Some(false), true),
        _ => return None,
    })
}

impl PeriodicForm {
    /// The lattice dimension: a 2D point is the z = 0 slice of 3D noise.
    pub fn dims(self) -> u8 {
        self.source_dims.max(3)
    }

    /// Whether the sum takes the point's footprint as its last lane.
    pub fn band_limited(self) -> bool {
        self.fractal.is_some() && !self.explicit_octaves
    }

    /// The index of the explicit octave-count argument, if any.
    pub fn octaves_argument(self) -> Option<usize> {
        self.explicit_octaves
            .then_some(if self.source_dims == 4 { 4 } else { 2 })
    }

    /// The intrinsic, with `octaves` the explicit count (or the
    /// band-limited cap).
    pub fn intrinsic(self, octaves: u32) -> Intrinsic {
        let dims = self.dims();
        match self.fractal {
            None => Intrinsic::PeriodicNoise { dims },
            Some(turbulence) => Intrinsic::PeriodicFractal {
                dims,
                turbulence,
                band_limited: self.band_limited(),
                octaves,
            },
        }
    }

    /// The intrinsic's lanes from the source arguments' lanes `args`:
    /// coordinates, periods (`zero` fills a 2D point's z and its period,
    /// which leaves z on Perlin's lattice), then `footprint` when
    /// band-limited.
    pub fn lanes<T: Copy>(self, args: &[Vec<T>], zero: T, footprint: Option<T>) -> Vec<T> {
        let mut lanes = Vec::with_capacity(9);
        let (point, period): (Vec<T>, Vec<T>) = match self.source_dims {
            2 => (
                vec![args[0][0], args[0][1], zero],
                vec![args[1][0], args[1][1], zero],
            ),
            3 => (args[0].clone(), args[1].clone()),
            _ => {
                let mut point = args[0].clone();
                point.push(args[1][0]);
                let mut period = args[2].clone();
                period.push(args[3][0]);
                (point, period)
            }
        };
        lanes.extend(point);
        lanes.extend(period);
        if self.band_limited() {
            lanes.extend(footprint);
        }
        lanes
    }
}
