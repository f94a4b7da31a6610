//! The VM checked against the reference evaluator: one harness for the
//! agreement tests, the annotated-program runner (`tests/lang.rs`) and the
//! `fuzz_vm` target. Both run in f64; at footprint 0 they must agree bit
//! for bit (see the module doc of [`crate::eval`]).

use std::fmt;

use crate::eval::{EvalError, Sample, evaluate};
use crate::ir::specialise::{Specialisation, SpecialiseError};
use crate::lanes::Real;
use crate::vm::{Compiled, GlobalSlices, RuntimeError};

/// One texture evaluated at a list of samples by the VM and by the evaluator.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The VM's output lanes per sample (`vm[sample][lane]`, record fields
    /// concatenated), or the runtime error that stopped it: the VM stops the
    /// whole call at the first batch with a lane over the loop limit.
    pub vm: Result<Vec<Vec<f64>>, RuntimeError>,
    /// The evaluator's output lanes, or its runtime error, per sample.
    pub evaluator: Vec<Result<Vec<f64>, EvalError>>,
}

/// An output lane of a sample on which the two disagree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mismatch {
    pub sample: usize,
    pub lane: usize,
    pub vm: f64,
    pub evaluator: f64,
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "sample {} lane {}: vm {} evaluator {}",
            self.sample, self.lane, self.vm, self.evaluator
        )
    }
}

/// The same bits, or both NaN (NaN payloads are not part of the semantics).
pub fn same_result(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

impl Comparison {
    /// Every lane where both produced a value and the values are not
    /// [`same_result`]. Samples where either reported a runtime error are
    /// skipped; whether the errors agree is the caller's question.
    pub fn mismatches(&self) -> Vec<Mismatch> {
        let Ok(vm) = &self.vm else {
            return Vec::new();
        };
        let mut mismatches = Vec::new();
        for (sample, (got, expected)) in vm.iter().zip(&self.evaluator).enumerate() {
            let Ok(expected) = expected else { continue };
            for (lane, (&vm, &evaluator)) in got.iter().zip(expected).enumerate() {
                if !same_result(vm, evaluator) {
                    mismatches.push(Mismatch {
                        sample,
                        lane,
                        vm,
                        evaluator,
                    });
                }
            }
        }
        mismatches
    }
}

/// Specialises the texture of `compiled` on its parameter defaults and
/// evaluates it at `samples` through the VM (f64, `LANES` samples a batch)
/// and through the evaluator.
pub fn compare_with_vm<const LANES: usize>(
    compiled: &Compiled,
    samples: &[Sample<f64>],
) -> Result<Comparison, SpecialiseError> {
    compare_with_vm_in::<f64, LANES>(compiled, samples)
}

/// [`compare_with_vm`] in the precision `R` (`f32` or `f64`): both sides
/// compute in `R`, the samples are rounded to `R` once, and the results are
/// widened to `f64` exactly. Bit-for-bit agreement holds in f64 only; in
/// f32 a folded constant is the f64 result rounded once (see `ir::fold`),
/// so callers compare f32 results with a tolerance.
pub fn compare_with_vm_in<R: Real, const LANES: usize>(
    compiled: &Compiled,
    samples: &[Sample<f64>],
) -> Result<Comparison, SpecialiseError> {
    let program = compiled.texture.specialise(&Specialisation::default())?;
    let samples: Vec<Sample<R>> = samples.iter().map(narrow).collect();
    let lane = |field: fn(&Sample<R>) -> R| samples.iter().map(field).collect::<Vec<R>>();
    let (px, py, pz) = (lane(|s| s.p[0]), lane(|s| s.p[1]), lane(|s| s.p[2]));
    let (nx, ny, nz) = (lane(|s| s.n[0]), lane(|s| s.n[1]), lane(|s| s.n[2]));
    let (ix, iy, iz) = (lane(|s| s.i[0]), lane(|s| s.i[1]), lane(|s| s.i[2]));
    let (u, v) = (lane(|s| s.uv[0]), lane(|s| s.uv[1]));
    let (time, footprint) = (lane(|s| s.time), lane(|s| s.footprint));
    let dpdx = [
        lane(|s| s.dpdx[0]),
        lane(|s| s.dpdx[1]),
        lane(|s| s.dpdx[2]),
    ];
    let dpdy = [
        lane(|s| s.dpdy[0]),
        lane(|s| s.dpdy[1]),
        lane(|s| s.dpdy[2]),
    ];
    let globals = GlobalSlices {
        count: samples.len(),
        p: [&px, &py, &pz],
        n: [&nx, &ny, &nz],
        i: [&ix, &iy, &iz],
        uv: [&u, &v],
        time: &time,
        footprint: &footprint,
        dpdx: [&dpdx[0], &dpdx[1], &dpdx[2]],
        dpdy: [&dpdy[0], &dpdy[1], &dpdy[2]],
        ..GlobalSlices::empty(samples.len())
    };
    let mut out = vec![vec![R::ZERO; samples.len()]; program.output_lane_count()];
    let mut slices: Vec<&mut [R]> = out.iter_mut().map(|lane| lane.as_mut_slice()).collect();
    let vm = program
        .evaluate(
            &mut program.new_scratch::<R, LANES>(),
            &globals,
            &mut slices,
        )
        .map(|()| {
            (0..samples.len())
                .map(|sample| out.iter().map(|lane| lane[sample].to_f64()).collect())
                .collect()
        });
    let texture = compiled.program.function(compiled.texture_id);
    let evaluator = samples
        .iter()
        .map(|&sample| {
            evaluate::<R>(&compiled.program, texture, &[], sample)
                .map(|lanes| lanes.into_iter().map(|x| x.to_f64()).collect())
        })
        .collect();
    Ok(Comparison { vm, evaluator })
}

/// `sample` rounded to the precision `R`.
fn narrow<R: Real>(sample: &Sample<f64>) -> Sample<R> {
    let r = R::from_f64;
    Sample {
        p: sample.p.map(r),
        n: sample.n.map(r),
        i: sample.i.map(r),
        uv: sample.uv.map(r),
        time: r(sample.time),
        footprint: r(sample.footprint),
        dpdx: sample.dpdx.map(r),
        dpdy: sample.dpdy.map(r),
    }
}
