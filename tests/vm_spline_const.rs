//! `SplineConst`: a spline whose knots are all literals runs from the knot
//! table, and gives the same bits as the generic path (`eval_intrinsic`
//! lane by lane) in f64 and f32, NaN and out-of-range `t` included.

use texl::ir::specialise::Specialisation;
use texl::ir::{Builder, Function, GlobalLane, OutputInfo};
use texl::lanes::{Intrinsic, eval_intrinsic};
use texl::vm::{CompiledTexture, GlobalSlices};

const KNOTS: [f64; 5] = [0.9, 0.1, 0.7, 0.3, 0.2];

/// Outputs `spline(P.x, KNOTS)`, `spline_linear(P.x, KNOTS)` and
/// `spline(P.x, P.y, KNOTS[1..])` (a non-constant knot: the generic path).
fn spline_ir() -> Function {
    let mut function = Function::new("splines");
    let mut b = Builder::new(&mut function);
    let t = b.global(GlobalLane::Px);
    let y = b.global(GlobalLane::Py);
    let mut lanes = Vec::new();
    for intrinsic in [
        Intrinsic::Spline { knots: 5 },
        Intrinsic::SplineLinear { knots: 5 },
    ] {
        let mut args = vec![t];
        for k in KNOTS {
            args.push(b.const_f(k));
        }
        lanes.push(b.call(intrinsic, args));
    }
    let mut args = vec![t, y];
    for k in &KNOTS[1..] {
        args.push(b.const_f(*k));
    }
    lanes.push(b.call(Intrinsic::Spline { knots: 5 }, args));
    b.finish();
    for lane in lanes {
        function.outputs.push(OutputInfo {
            name: format!("o{}", lane.0),
            type_name: "float".into(),
            lanes: vec![lane],
        });
    }
    function
}

fn check<R: texl::lanes::Real>() {
    let program = CompiledTexture::from_ir(spline_ir())
        .specialise(&Specialisation::default())
        .unwrap();
    let text = program.disassemble();
    assert_eq!(text.matches("splinek").count(), 2, "{text}");
    assert_eq!(text.matches("call   ").count(), 1, "{text}");
    let ts: Vec<R> = [-1.0, 0.0, 0.1, 0.25, 0.5, 0.74, 0.999, 1.0, 3.0, f64::NAN]
        .iter()
        .cycle()
        .take(45)
        .enumerate()
        .map(|(i, &t)| R::from_f64(t + i as f64 * 1e-3))
        .collect();
    let ys: Vec<R> = (0..ts.len())
        .map(|i| R::from_f64(i as f64 * 0.1 - 2.0))
        .collect();
    let mut out = vec![vec![R::ZERO; ts.len()]; 3];
    let mut scratch = program.new_scratch::<R, 16>();
    let globals = GlobalSlices {
        p: [&ts, &ys, &[]],
        ..GlobalSlices::empty(ts.len())
    };
    let mut slices: Vec<&mut [R]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    program
        .evaluate(&mut scratch, &globals, &mut slices)
        .unwrap();
    let knots: Vec<R> = KNOTS.iter().map(|&k| R::from_f64(k)).collect();
    for (s, &t) in ts.iter().enumerate() {
        let mut args = vec![t];
        args.extend_from_slice(&knots);
        let cr = eval_intrinsic(Intrinsic::Spline { knots: 5 }, &args);
        let lin = eval_intrinsic(Intrinsic::SplineLinear { knots: 5 }, &args);
        args[1] = ys[s];
        let generic = eval_intrinsic(Intrinsic::Spline { knots: 5 }, &args);
        assert_eq!(
            out[0][s].to_f64().to_bits(),
            cr.to_f64().to_bits(),
            "t = {t}"
        );
        assert_eq!(
            out[1][s].to_f64().to_bits(),
            lin.to_f64().to_bits(),
            "t = {t}"
        );
        assert_eq!(
            out[2][s].to_f64().to_bits(),
            generic.to_f64().to_bits(),
            "t = {t}"
        );
    }
}

#[test]
fn constant_knot_splines_match_the_generic_path_f64() {
    check::<f64>();
}

#[test]
fn constant_knot_splines_match_the_generic_path_f32() {
    check::<f32>();
}
