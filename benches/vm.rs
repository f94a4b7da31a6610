//! The VM against native Rust, per sample, on one thread:
//!
//! - marble (`spline(0.5 + 0.5 sin(x·k + a·turbulence(p, 8)))`) through the
//!   VM in f32 and f64 (batch widths 16, 32, 64) vs the same texture
//!   hand-written over the same batch noise functions, and vs a plain
//!   scalar hand-written marble (one sample at a time);
//! - cheap textures (a few arithmetic ops; a checker mixing two colours by
//!   a step), no noise: the VM's overhead against the same Rust;
//! - specialisation: marble with its parameters as run-time registers vs
//!   folded in.
//!
//! Run: `cargo bench --bench vm -- --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use texl::ir::specialise::Specialisation;
use texl::ir::{
    BinaryOp, Builder, Constant, Function, GlobalLane, Op, OutputInfo, ParamInfo, ScalarType,
};
use texl::lanes::Intrinsic;
use texl::lanes::noise_calls::{self, turbulence3};
use texl::noise::spline_catmull_rom;
use texl::vm::{CompiledTexture, GlobalSlices, Program};

const SAMPLES: usize = 4096;
const SCALE: f64 = 4.0;
const VEINS: f64 = 2.0;
/// Catmull-Rom knots per channel (first and last are tangent controls).
const KNOTS: [[f64; 6]; 3] = [
    [0.95, 0.95, 0.80, 0.35, 0.10, 0.10],
    [0.93, 0.93, 0.75, 0.30, 0.08, 0.08],
    [0.90, 0.90, 0.70, 0.28, 0.08, 0.08],
];

/// Marble as IR, with `scale` and `veins` as parameters.
fn marble_ir() -> Function {
    let mut function = Function::new("marble");
    for (name, default) in [("scale", SCALE), ("veins", VEINS)] {
        function.params.push(ParamInfo {
            name: name.into(),
            type_name: "float".into(),
            lane_types: vec![ScalarType::Float],
            default: vec![Constant::Float(default)],
            range: None,
            choices: None,
        });
    }
    let mut b = Builder::new(&mut function);
    let scale = b.def(ScalarType::Float, Op::Param { param: 0, lane: 0 });
    let veins = b.def(ScalarType::Float, Op::Param { param: 1, lane: 0 });
    let p: Vec<_> = [GlobalLane::Px, GlobalLane::Py, GlobalLane::Pz]
        .into_iter()
        .map(|lane| {
            let g = b.global(lane);
            b.binary(BinaryOp::MulF, g, scale)
        })
        .collect();
    let turbulence = b.call(Intrinsic::Turbulence3 { octaves: 8 }, p.clone());
    let scaled = b.binary(BinaryOp::MulF, veins, turbulence);
    let phase = b.binary(BinaryOp::AddF, p[0], scaled);
    let wave = b.call(Intrinsic::Sin, vec![phase]);
    let half = b.const_f(0.5);
    let halved = b.binary(BinaryOp::MulF, half, wave);
    let t = b.binary(BinaryOp::AddF, half, halved);
    let mut lanes = Vec::new();
    for channel in KNOTS {
        let mut args = vec![t];
        for k in channel {
            args.push(b.const_f(k));
        }
        lanes.push(b.call(Intrinsic::Spline { knots: 6 }, args));
    }
    b.finish();
    function.outputs.push(OutputInfo {
        name: String::new(),
        type_name: "color".into(),
        lanes,
    });
    function
}

/// `P.x * 2 + P.y * 0.5 - P.z`.
fn cheap_ir() -> Function {
    let mut function = Function::new("cheap");
    let mut b = Builder::new(&mut function);
    let (x, y, z) = (
        b.global(GlobalLane::Px),
        b.global(GlobalLane::Py),
        b.global(GlobalLane::Pz),
    );
    let two = b.const_f(2.0);
    let half = b.const_f(0.5);
    let a = b.binary(BinaryOp::MulF, x, two);
    let c = b.binary(BinaryOp::MulF, y, half);
    let s = b.binary(BinaryOp::AddF, a, c);
    let v = b.binary(BinaryOp::SubF, s, z);
    b.finish();
    function.outputs.push(OutputInfo {
        name: String::new(),
        type_name: "float".into(),
        lanes: vec![v],
    });
    function
}

/// The two colours of [`checker_ir`].
const CHECKER_COLOURS: [[f64; 3]; 2] = [[0.9, 0.85, 0.8], [0.1, 0.12, 0.2]];

/// A 3D checker: `mix(a, b, step(0.25, fract((floor(x) + floor(y) +
/// floor(z)) · 0.5)))` per colour channel.
fn checker_ir() -> Function {
    let mut function = Function::new("checker");
    let mut b = Builder::new(&mut function);
    let floors: Vec<_> = [GlobalLane::Px, GlobalLane::Py, GlobalLane::Pz]
        .into_iter()
        .map(|lane| {
            let g = b.global(lane);
            b.call(Intrinsic::Floor, vec![g])
        })
        .collect();
    let xy = b.binary(BinaryOp::AddF, floors[0], floors[1]);
    let sum = b.binary(BinaryOp::AddF, xy, floors[2]);
    let half = b.const_f(0.5);
    let halved = b.binary(BinaryOp::MulF, sum, half);
    let parity = b.call(Intrinsic::Fract, vec![halved]);
    let edge = b.const_f(0.25);
    let t = b.call(Intrinsic::Step, vec![edge, parity]);
    let mut lanes = Vec::new();
    for (&from, &to) in CHECKER_COLOURS[0].iter().zip(&CHECKER_COLOURS[1]) {
        let a = b.const_f(from);
        let z = b.const_f(to);
        lanes.push(b.call(Intrinsic::Mix, vec![a, z, t]));
    }
    b.finish();
    function.outputs.push(OutputInfo {
        name: String::new(),
        type_name: "color".into(),
        lanes,
    });
    function
}

/// [`checker_ir`] hand-written, the same operations (so the same bits).
fn native_checker(p: &[Vec<f32>; 3], out: &mut [Vec<f32>]) {
    let colours = CHECKER_COLOURS.map(|c| c.map(|x| x as f32));
    for s in 0..SAMPLES {
        let sum = p[0][s].floor() + p[1][s].floor() + p[2][s].floor();
        let h = sum * 0.5;
        let parity = h - h.floor();
        let t = if parity < 0.25 { 0.0 } else { 1.0 };
        for c in 0..3 {
            out[c][s] = colours[0][c] * (1.0 - t) + colours[1][c] * t;
        }
    }
}

fn points<R: texl::lanes::Real>() -> [Vec<R>; 3] {
    let mut state = 0x1234_5678_u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        R::from_f64((state >> 11) as f64 / (1u64 << 53) as f64 * 10.0)
    };
    let xs = (0..SAMPLES).map(|_| next()).collect();
    let ys = (0..SAMPLES).map(|_| next()).collect();
    let zs = (0..SAMPLES).map(|_| next()).collect();
    [xs, ys, zs]
}

fn run_vm<R: texl::lanes::Real, const LANES: usize>(
    program: &Program,
    p: &[Vec<R>; 3],
    out: &mut [Vec<R>],
) {
    let mut scratch = program.new_scratch::<R, LANES>();
    let globals = GlobalSlices {
        p: [&p[0], &p[1], &p[2]],
        ..GlobalSlices::empty(SAMPLES)
    };
    let mut slices: Vec<&mut [R]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    program
        .evaluate(&mut scratch, &globals, &mut slices)
        .expect("marble runs");
}

/// Marble hand-written over the batch noise, 32 samples at a time, the
/// same arithmetic order as the VM (so the results match bit for bit).
fn native_marble<R: texl::lanes::Real>(p: &[Vec<R>; 3], out: &mut [Vec<R>]) {
    const CHUNK: usize = 32;
    let scale = R::from_f64(SCALE);
    let veins = R::from_f64(VEINS);
    let half = R::from_f64(0.5);
    let knots: [[R; 6]; 3] = KNOTS.map(|c| c.map(R::from_f64));
    let (mut xs, mut ys, mut zs, mut turb) = (
        [R::ZERO; CHUNK],
        [R::ZERO; CHUNK],
        [R::ZERO; CHUNK],
        [R::ZERO; CHUNK],
    );
    for start in (0..SAMPLES).step_by(CHUNK) {
        let n = CHUNK.min(SAMPLES - start);
        for l in 0..n {
            xs[l] = p[0][start + l] * scale;
            ys[l] = p[1][start + l] * scale;
            zs[l] = p[2][start + l] * scale;
        }
        noise_calls::turbulence3_batch(&xs[..n], &ys[..n], &zs[..n], 8, &mut turb[..n]);
        for l in 0..n {
            let t = half + half * (xs[l] + veins * turb[l]).sin();
            for c in 0..3 {
                out[c][start + l] = spline_catmull_rom(t, &knots[c]);
            }
        }
    }
}

/// Plain scalar marble: one sample at a time, no batching.
fn scalar_marble(p: &[Vec<f64>; 3], out: &mut [Vec<f64>]) {
    for s in 0..SAMPLES {
        let (x, y, z) = (p[0][s] * SCALE, p[1][s] * SCALE, p[2][s] * SCALE);
        let t = 0.5 + 0.5 * (x + VEINS * turbulence3(x, y, z, 8)).sin();
        for c in 0..3 {
            out[c][s] = spline_catmull_rom(t, &KNOTS[c]);
        }
    }
}

fn benches(c: &mut Criterion) {
    let texture = CompiledTexture::from_ir(marble_ir());
    let specialised = texture.specialise(&Specialisation::default()).unwrap();
    let unspecialised = texture.unspecialised();
    let p32 = points::<f32>();
    let p64 = points::<f64>();
    let mut out32 = vec![vec![0.0f32; SAMPLES]; 3];
    let mut out64 = vec![vec![0.0f64; SAMPLES]; 3];

    // The VM and the native marble must agree, or the comparison is moot.
    let mut check = vec![vec![0.0f64; SAMPLES]; 3];
    run_vm::<f64, 32>(&specialised, &p64, &mut out64);
    native_marble(&p64, &mut check);
    assert_eq!(out64, check, "VM and native marble differ");

    let mut group = c.benchmark_group("marble");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function("vm_f32_lanes16", |b| {
        b.iter(|| run_vm::<f32, 16>(&specialised, black_box(&p32), &mut out32))
    });
    group.bench_function("vm_f32_lanes32", |b| {
        b.iter(|| run_vm::<f32, 32>(&specialised, black_box(&p32), &mut out32))
    });
    group.bench_function("vm_f32_lanes64", |b| {
        b.iter(|| run_vm::<f32, 64>(&specialised, black_box(&p32), &mut out32))
    });
    group.bench_function("vm_f64_lanes32", |b| {
        b.iter(|| run_vm::<f64, 32>(&specialised, black_box(&p64), &mut out64))
    });
    group.bench_function("vm_f32_unspecialised", |b| {
        b.iter(|| run_vm::<f32, 32>(&unspecialised, black_box(&p32), &mut out32))
    });
    group.bench_function("native_f32", |b| {
        b.iter(|| native_marble(black_box(&p32), &mut out32))
    });
    group.bench_function("native_f64", |b| {
        b.iter(|| native_marble(black_box(&p64), &mut out64))
    });
    group.bench_function("scalar_reference_f64", |b| {
        b.iter(|| scalar_marble(black_box(&p64), &mut out64))
    });
    group.finish();

    let cheap = CompiledTexture::from_ir(cheap_ir())
        .specialise(&Specialisation::default())
        .unwrap();
    let mut cheap_out = vec![vec![0.0f32; SAMPLES]; 1];
    let mut group = c.benchmark_group("cheap");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function("vm_f32_lanes32", |b| {
        b.iter(|| run_vm::<f32, 32>(&cheap, black_box(&p32), &mut cheap_out))
    });
    group.bench_function("native_f32", |b| {
        b.iter(|| {
            let p = black_box(&p32);
            for s in 0..SAMPLES {
                cheap_out[0][s] = p[0][s] * 2.0 + p[1][s] * 0.5 - p[2][s];
            }
        })
    });
    let checker = CompiledTexture::from_ir(checker_ir())
        .specialise(&Specialisation::default())
        .unwrap();
    let mut checker_out = vec![vec![0.0f32; SAMPLES]; 3];
    let mut check = vec![vec![0.0f32; SAMPLES]; 3];
    run_vm::<f32, 32>(&checker, &p32, &mut checker_out);
    native_checker(&p32, &mut check);
    assert_eq!(checker_out, check, "VM and native checker differ");
    group.bench_function("checker_vm_f32_lanes32", |b| {
        b.iter(|| run_vm::<f32, 32>(&checker, black_box(&p32), &mut checker_out))
    });
    group.bench_function("checker_native_f32", |b| {
        b.iter(|| native_checker(black_box(&p32), &mut checker_out))
    });
    group.finish();
    eprintln!(
        "marble instructions: unspecialised {} / specialised {}; IR defs lowered {} optimised {} specialised {}",
        unspecialised.counts().instructions,
        specialised.counts().instructions,
        specialised.counts().ir_lowered,
        specialised.counts().ir_optimised,
        specialised.counts().ir_specialised,
    );
}

criterion_group!(vm, benches);
criterion_main!(vm);
