//! Automatic differentiation of bump heights in the VM (`ir::autodiff`,
//! `bump_method = "ad"`), checked against analytic answers, central
//! differences in f64 and the finite-difference bump path:
//!
//! - `B = a·x` on a plane tilts N by atan(a) (AD to 1e-5 rad in f32:
//!   essentially exact; FD to 1e-3 as in tests/render_techniques.rs), and a
//!   constant B leaves N unchanged;
//! - the bumpy sphere's fBm height: AD's gradient equals f64 central
//!   differences of the same program, and AD normals agree with the native
//!   FD bump of `render::texturing::bump::HeightTexture` (an independent fBm);
//! - every example texture's float outputs at random points (AD in f64 vs
//!   central differences, points near a kink skipped);
//! - random IR programs (branches, kept and unrolled loops, selects,
//!   min/max/clamp, noise, fractals, splines): AD vs central differences,
//!   and the VM's fused gradient instruction vs the IR interpreter bit for
//!   bit;
//! - whole renders: the bark cylinder with AD has no fallback batch and
//!   matches the FD render.

mod common;

use common::psnr::psnr_srgb8;
use std::path::{Path, PathBuf};

use glam::{Affine3A, Vec2, Vec3};
use proptest::prelude::*;
use texl::ir::autodiff::{AutodiffError, partial_output_names};
use texl::ir::specialise::Specialisation;
use texl::ir::{
    BinaryOp, Builder, Constant, Function, GlobalLane, Op, OutputInfo, ScalarType, ValueId,
};
use texl::lanes::Intrinsic;
use texl::render::geometry::shape::{SceneObject, Shape};
use texl::render::shading::{ShadingBatch, ShadingSample, SurfaceTexture, TextureOutputs};
use texl::render::texturing::bump::{
    BumpMethod, BumpScratch, BumpSettings, BumpStats, bump_batch_normals,
};
use texl::render::texturing::native::{HeightField, HeightSpace, HeightTexture};
use texl::render::texturing::texl::{VmTexture, VmTextureFactory};
use texl::render::{RenderOptions, parse_scene, render_scene};
use texl::syntax::source::FileSystemLoader;
use texl::vm::{CompiledTexture, GlobalSlices, GradientProgramError, Program};

fn examples_directory() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

fn compile(source: &str) -> CompiledTexture {
    texl::vm::compile_source("test.texl", source, &FileSystemLoader, None)
        .unwrap_or_else(|error| panic!("{error}"))
        .texture
}

fn vm_texture(source: &str, bindings: Vec<(String, Vec<Constant>)>) -> VmTexture {
    VmTexture::from_compiled(
        compile(source),
        Specialisation {
            bindings,
            used_outputs: None,
        },
    )
    .unwrap()
}

// ---------------------------------------------------------------------------
// The bump stage with a VM texture.

const RAMP: &str = "texture ramp(a: float = 0.5) -> { color: color, height: float } {
    { color: rgb(1.0, 1.0, 1.0), height: a * P.x }
}";

/// Lanes on the y = 0 plane (N = +y, P_u = x, P_v = −z, the renderer's
/// plane); `dpdu` zero makes the solid-gradient path run in FD.
fn plane_batch(footprint: f32, parametric: bool) -> ShadingBatch {
    let mut batch = ShadingBatch::with_capacity(8);
    for i in 0..8 {
        let p = Vec3::new(-1.5 + 0.4 * i as f32, 0.0, 0.3 * i as f32 - 1.0);
        batch.push(&ShadingSample {
            p_object: p,
            p_world: p,
            n_world: Vec3::Y,
            n_object: Vec3::Y,
            ng_world: Vec3::Y,
            incident: Vec3::new(0.3, -1.0, 0.1).normalize(),
            uv: Vec2::new(p.x, -p.z),
            dpdu: if parametric { Vec3::X } else { Vec3::ZERO },
            dpdv: if parametric { Vec3::NEG_Z } else { Vec3::ZERO },
            dpdx_object: Vec3::X * footprint,
            dpdy_object: Vec3::NEG_Z * footprint,
            duvdx: Vec2::new(footprint, 0.0),
            duvdy: Vec2::new(0.0, footprint),
            footprint,
            ..ShadingSample::default()
        });
    }
    batch
}

fn bumped(
    objects: &[SceneObject],
    texture: &dyn SurfaceTexture,
    height_channel: usize,
    batch: &ShadingBatch,
    method: BumpMethod,
    scale: f32,
) -> (Vec<Vec3>, BumpStats) {
    let mut outputs = TextureOutputs::new(texture.outputs(), batch.len());
    texture.evaluate(batch, &mut outputs);
    let mut normals = Vec::new();
    let mut stats = BumpStats::default();
    bump_batch_normals(
        objects,
        &BumpSettings { scale, method },
        height_channel,
        texture,
        batch,
        &outputs,
        &mut BumpScratch::default(),
        &mut normals,
        &mut stats,
    );
    (normals, stats)
}

/// The angle between two unit vectors, accurate near 0 (acos of a dot
/// product near 1 is not: in f32 it cannot resolve less than ≈ 3e-4 rad).
fn angle_between(a: Vec3, b: Vec3) -> f32 {
    a.cross(b).length().atan2(a.dot(b))
}

fn plane() -> Vec<SceneObject> {
    vec![SceneObject::new(Shape::Plane, 0, Affine3A::IDENTITY)]
}

/// AD of `a·x` is exact up to f32 rounding of the normal (≈ 1e-7); 1e-5
/// rad leaves room for acos near 0. FD's bound is the one of
/// tests/render_techniques.rs (f32 rounding of B over the step).
const AD_TILT_TOLERANCE: f32 = 1e-5;
const FD_TILT_TOLERANCE: f32 = 1e-3;

#[test]
fn a_ramp_tilts_the_normal_by_atan_of_its_slope_with_fd_and_ad() {
    for slope in [0.1f32, 0.5, 1.0, 3.0] {
        let texture = vm_texture(
            RAMP,
            vec![("a".into(), vec![Constant::Float(f64::from(slope))])],
        );
        for parametric in [true, false] {
            for (method, tolerance) in [
                (BumpMethod::AutomaticDifferentiation, AD_TILT_TOLERANCE),
                (BumpMethod::FiniteDifference, FD_TILT_TOLERANCE),
            ] {
                let batch = plane_batch(0.01, parametric);
                let (normals, stats) = bumped(&plane(), &texture, 1, &batch, method, 1.0);
                assert_eq!(stats.ad_fallback_batches, 0);
                if method == BumpMethod::AutomaticDifferentiation {
                    assert_eq!(stats.extra_evaluations, 0, "AD evaluates nothing extra");
                }
                for n in normals {
                    let tilt = n.dot(Vec3::Y).clamp(-1.0, 1.0).acos();
                    assert!(
                        (tilt - slope.atan()).abs() < tolerance,
                        "slope {slope} {method:?} parametric {parametric}: {tilt} vs {}",
                        slope.atan()
                    );
                    assert!(n.x < 0.0 && n.z.abs() < 1e-4, "{n}");
                }
            }
        }
    }
}

#[test]
fn a_constant_height_leaves_the_normal_unchanged() {
    let texture = vm_texture(RAMP, vec![("a".into(), vec![Constant::Float(0.0)])]);
    for parametric in [true, false] {
        let batch = plane_batch(0.0, parametric);
        let (normals, stats) = bumped(
            &plane(),
            &texture,
            1,
            &batch,
            BumpMethod::AutomaticDifferentiation,
            1.0,
        );
        assert_eq!(stats.ad_fallback_batches, 0);
        for n in normals {
            assert_eq!(n, Vec3::Y);
        }
    }
    // The partials of a constant are constant zeros: the gradient program
    // has no instruction beyond the height's own `0 · x` (kept: it is NaN
    // for an infinite x).
    let program = texture.gradient_program(1).expect("differentiable");
    assert_eq!(
        program.counts().instructions,
        1,
        "{}",
        program.disassemble()
    );
}

#[test]
fn a_uv_height_falls_back_to_finite_differences_and_is_counted() {
    let texture = vm_texture(
        "texture t() -> { color: color, height: float } {
            { color: rgb(1.0, 1.0, 1.0), height: 0.5 * uv.x }
        }",
        Vec::new(),
    );
    let (normals, stats) = bumped(
        &plane(),
        &texture,
        1,
        &plane_batch(0.01, true),
        BumpMethod::AutomaticDifferentiation,
        1.0,
    );
    assert_eq!(stats.ad_fallback_batches, 1);
    assert_eq!(stats.extra_evaluations, 2);
    // FD still tilts it: B_u = 0.5.
    for n in normals {
        assert!((n.dot(Vec3::Y).acos() - 0.5f32.atan()).abs() < FD_TILT_TOLERANCE);
    }
    let error = compile("texture t() -> float { 0.5 * uv.x }")
        .specialise_with_gradient(&Specialisation::default(), "")
        .unwrap_err();
    assert_eq!(
        error,
        GradientProgramError::Autodiff(AutodiffError::DependsOnUv)
    );
}

// ---------------------------------------------------------------------------
// f64 AD against central differences.

/// Random points in [-range, range)³ from a 64-bit LCG.
fn random_points(count: usize, range: f64, seed: u64) -> Vec<[f64; 3]> {
    let mut state = seed;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 * range - range
    };
    (0..count).map(|_| [next(), next(), next()]).collect()
}

/// Evaluates `program` in f64 at points (other globals fixed), returning
/// every output lane per point.
fn evaluate_f64(program: &Program, points: &[[f64; 3]]) -> Vec<Vec<f64>> {
    let n = points.len();
    let xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = points.iter().map(|p| p[1]).collect();
    let zs: Vec<f64> = points.iter().map(|p| p[2]).collect();
    let nz = vec![1.0; n];
    let time = vec![0.3; n];
    // A renderer-like footprint: band-limited noise keeps ~6 octaves at
    // P·8 instead of all (whose finest wavelengths, ~1e-5, no central
    // difference could resolve).
    let footprint = vec![1e-3; n];
    let globals = GlobalSlices {
        p: [&xs, &ys, &zs],
        n: [&[], &[], &nz],
        time: &time,
        footprint: &footprint,
        ..GlobalSlices::empty(n)
    };
    let mut out = vec![vec![0.0f64; n]; program.output_lane_count()];
    let mut slices: Vec<&mut [f64]> = out.iter_mut().map(Vec::as_mut_slice).collect();
    let mut scratch = program.new_scratch::<f64, 32>();
    program
        .evaluate(&mut scratch, &globals, &mut slices)
        .expect("evaluates");
    (0..n)
        .map(|s| out.iter().map(|lane| lane[s]).collect())
        .collect()
}

/// Checks the last three outputs of `gradient` (∂B/∂P) against central
/// differences of output lane `height_lane` of `plain` at `points`.
///
/// The step is h = 1e-6 (truncation O(h² B''') ≈ 1e-12 · B''', rounding
/// ≈ 1e-16 |B| / h ≈ 1e-10 |B|); a point is skipped as "near a kink" when
/// the difference at h and at 4h disagree by more than 1e-5 (a jump of
/// `fract`, `floor`, a `min` switch or a zero of |noise| within 4e-6 of
/// it, or detail too fine for the step). Tolerance: 1e-5 · (1 + |∂B|). Returns how many points were compared.
fn compare_with_central_differences(
    plain: &Program,
    height_lane: usize,
    gradient: &Program,
    points: &[[f64; 3]],
    label: &str,
) -> usize {
    let ad = evaluate_f64(gradient, points);
    let stencil = |h: f64| -> Vec<[f64; 3]> {
        let mut shifted = Vec::with_capacity(points.len() * 6);
        for p in points {
            for axis in 0..3 {
                for sign in [1.0, -1.0] {
                    let mut q = *p;
                    q[axis] += sign * h;
                    shifted.push(q);
                }
            }
        }
        shifted
    };
    let central = |h: f64| -> Vec<[f64; 3]> {
        let values = evaluate_f64(plain, &stencil(h));
        (0..points.len())
            .map(|s| {
                std::array::from_fn(|axis| {
                    let plus = values[s * 6 + axis * 2][height_lane];
                    let minus = values[s * 6 + axis * 2 + 1][height_lane];
                    (plus - minus) / (2.0 * h)
                })
            })
            .collect()
    };
    let (fine, coarse) = (central(1e-6), central(4e-6));
    let mut compared = 0;
    for (s, p) in points.iter().enumerate() {
        let lanes = &ad[s];
        let partials = &lanes[lanes.len() - 3..];
        // Central differences err ∝ h², so when the h and 4h estimates agree
        // to 1e-5 the h one is within ≈ 1e-5/15 of the true slope.
        let smooth = (0..3).all(|k| {
            (fine[s][k] - coarse[s][k]).abs() <= 1e-5 * (1.0 + fine[s][k].abs())
                && fine[s][k].is_finite()
                && fine[s][k].abs() < 1e6
        });
        if !smooth {
            continue;
        }
        compared += 1;
        for k in 0..3 {
            let error = (partials[k] - fine[s][k]).abs();
            assert!(
                error <= 1e-5 * (1.0 + fine[s][k].abs()),
                "{label}: ∂/∂P{k} at {p:?}: AD {} vs central {}",
                partials[k],
                fine[s][k]
            );
        }
    }
    compared
}

/// The texl twin of the bumpy sphere's native `fbm_height` (amplitude 0.06,
/// frequency 5, 5 octaves of fBm, lacunarity 2, gain ½).
const BUMPY: &str = "texture bumpy(frequency: float = 5.0, amplitude: float = 0.06)
    -> { color: color, height: float } {
    { color: rgb(0.75, 0.2, 0.15), height: amplitude * fbm(P * frequency, 5) }
}";

#[test]
fn the_bumpy_sphere_height_gradient_equals_central_differences() {
    let texture = compile(BUMPY);
    let spec = Specialisation {
        bindings: Vec::new(),
        used_outputs: Some(vec!["height".into()]),
    };
    let plain = texture.specialise(&spec).unwrap();
    let gradient = texture.specialise_with_gradient(&spec, "height").unwrap();
    let names: Vec<&str> = gradient.outputs().iter().map(|o| o.name.as_str()).collect();
    let expected = partial_output_names("height");
    assert_eq!(names, ["height", &expected[0], &expected[1], &expected[2]]);
    // One fused value-and-gradient instruction per octave of fBm (a single
    // fractal call), not a value call plus three partial calls.
    let listing = gradient.disassemble();
    assert_eq!(listing.matches("grad ").count(), 1, "{listing}");
    let points: Vec<[f64; 3]> = random_points(300, 1.0, 3)
        .into_iter()
        .map(|p| {
            let length = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt().max(1e-3);
            p.map(|c| c / length)
        })
        .collect();
    let compared = compare_with_central_differences(&plain, 0, &gradient, &points, "bumpy");
    assert!(compared > 280, "only {compared} smooth points");
}

/// A batch of points on the unit sphere with the renderer's sphere frame
/// (P_u along the parallels, P_v along the meridians, P_u × P_v outward).
fn sphere_batch(count: usize, footprint: f32) -> ShadingBatch {
    let mut batch = ShadingBatch::with_capacity(count);
    for p in random_points(count, 1.0, 17) {
        let p = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32).normalize_or(Vec3::Z);
        // Away from the poles (the parametrization is degenerate there).
        let p = if p.y.abs() > 0.95 {
            Vec3::new(p.x + 0.5, 0.0, p.z).normalize()
        } else {
            p
        };
        let theta = p.y.clamp(-1.0, 1.0).acos();
        let phi = p.z.atan2(p.x);
        let dpdu = Vec3::new(-p.z, 0.0, p.x) * std::f32::consts::TAU;
        let dpdv = Vec3::new(
            theta.cos() * phi.cos(),
            -theta.sin(),
            theta.cos() * phi.sin(),
        ) * std::f32::consts::PI;
        let (dpdu, dpdv) = if dpdu.cross(dpdv).dot(p) < 0.0 {
            (dpdv, dpdu)
        } else {
            (dpdu, dpdv)
        };
        batch.push(&ShadingSample {
            p_object: p,
            p_world: p,
            n_world: p,
            n_object: p,
            ng_world: p,
            incident: -p,
            uv: Vec2::ZERO,
            dpdu,
            dpdv,
            dpdx_object: dpdu.normalize() * footprint,
            dpdy_object: dpdv.normalize() * footprint,
            duvdx: Vec2::new(footprint / dpdu.length(), 0.0),
            duvdy: Vec2::new(0.0, footprint / dpdv.length()),
            footprint: 0.0,
            ..ShadingSample::default()
        });
    }
    batch
}

/// AD (VM, f32) against the native FD bump of the same fBm: FD's forward
/// difference over a step of h = 2e-4 errs by about h·|B''|/2, with
/// |B''| ≲ 0.06 · Σ (5·2^i)² / 2^i ≈ 0.06 · 25 · 31 ≈ 50, i.e. ≈ 5e-3 in
/// the slope; we allow 0.01 rad per lane and 2e-3 rad on average.
#[test]
fn ad_normals_agree_with_the_native_fd_bump_of_the_bumpy_sphere() {
    let objects = vec![SceneObject::new(
        Shape::Sphere { radius: 1.0 },
        0,
        Affine3A::IDENTITY,
    )];
    let native = HeightTexture::new(
        HeightField::Fbm {
            frequency: 5.0,
            amplitude: 0.06,
            octaves: 5,
        },
        HeightSpace::Object,
        Vec3::ONE,
    );
    let vm = vm_texture(BUMPY, Vec::new());
    let batch = sphere_batch(64, 4e-5);
    let (by_fd, _) = bumped(
        &objects,
        &native,
        1,
        &batch,
        BumpMethod::FiniteDifference,
        1.0,
    );
    let (by_ad, stats) = bumped(
        &objects,
        &vm,
        1,
        &batch,
        BumpMethod::AutomaticDifferentiation,
        1.0,
    );
    assert_eq!(stats.ad_fallback_batches, 0);
    let mut total = 0.0;
    for (lane, (fd, ad)) in by_fd.iter().zip(&by_ad).enumerate() {
        let angle = angle_between(*fd, *ad);
        assert!(
            angle < 0.01,
            "lane {lane}: FD {fd} vs AD {ad} ({angle} rad)"
        );
        // The bump really moved the normal (else the test proves nothing).
        assert!(
            ad.dot(batch.n_world[lane]) < 0.99999,
            "lane {lane} unbumped"
        );
        total += angle;
    }
    let mean = total / by_fd.len() as f32;
    assert!(mean < 2e-3, "mean angle {mean}");
}

#[test]
fn every_example_texture_float_output_agrees_with_central_differences() {
    let mut checked = Vec::new();
    let mut refused = Vec::new();
    let mut paths: Vec<PathBuf> = std::fs::read_dir(examples_directory())
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "texl"))
        .collect();
    paths.sort();
    let points = random_points(120, 2.0, 41);
    for path in paths {
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.display().to_string();
        let texture = texl::vm::compile_source(&name, &source, &FileSystemLoader, None)
            .unwrap_or_else(|e| panic!("{e}"))
            .texture;
        let float_outputs: Vec<String> = texture
            .outputs()
            .iter()
            .filter(|o| o.lanes.len() == 1)
            .map(|o| o.name.clone())
            .collect();
        for output in float_outputs {
            let spec = Specialisation {
                bindings: Vec::new(),
                used_outputs: Some(vec![output.clone()]),
            };
            let label = format!("{name}:{output}");
            match texture.specialise_with_gradient(&spec, &output) {
                Ok(gradient) => {
                    let plain = texture.specialise(&spec).unwrap();
                    let compared =
                        compare_with_central_differences(&plain, 0, &gradient, &points, &label);
                    assert!(compared >= 60, "{label}: only {compared} smooth points");
                    checked.push(label);
                }
                Err(GradientProgramError::Autodiff(AutodiffError::DependsOnUv)) => {
                    refused.push(label)
                }
                Err(other) => panic!("{label}: {other}"),
            }
        }
    }
    eprintln!("AD checked: {checked:?}; refused (uv): {refused:?}");
    assert!(
        checked.iter().any(|l| l.ends_with("bark.texl:height")),
        "{checked:?}"
    );
    assert!(checked.len() >= 3, "{checked:?}");
}

// ---------------------------------------------------------------------------
// Random IR programs.

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random float program of P (and time) with bounded values: every step
/// combines earlier values with an operation whose derivative rule is under
/// test, squashing through `sin` where growth could overflow. Control flow:
/// divergent `if`s assigning a mutable variable, small unrolled loops and
/// kept loops (trip count > 16) carrying a mutable accumulator.
fn random_program(seed: u64) -> Function {
    let mut rng = Rng(seed);
    let mut function = Function::new("random");
    let accumulator = function.new_variable(ScalarType::Float, Some("acc".into()));
    let chosen = function.new_variable(ScalarType::Float, Some("chosen".into()));
    let mut b = Builder::new(&mut function);
    let mut pool: Vec<ValueId> = [GlobalLane::Px, GlobalLane::Py, GlobalLane::Pz]
        .into_iter()
        .map(|lane| b.global(lane))
        .collect();
    let time = b.global(GlobalLane::Time);
    pool.push(time);
    let zero = b.const_f(0.0);
    b.assign(accumulator, Op::Copy(zero));
    b.assign(chosen, Op::Copy(zero));
    for _ in 0..10 {
        let pick = |rng: &mut Rng, pool: &[ValueId]| pool[rng.below(pool.len())];
        let a = pick(&mut rng, &pool);
        let c = pick(&mut rng, &pool);
        let k = b.const_f(0.5 + rng.unit() * 1.5);
        let value = match rng.below(20) {
            0 => b.binary(BinaryOp::AddF, a, c),
            1 => b.binary(BinaryOp::SubF, a, c),
            2 => {
                let product = b.binary(BinaryOp::MulF, a, c);
                b.call(Intrinsic::Sin, vec![product])
            }
            3 => {
                // a / (1.5 + sin c): never near zero.
                let s = b.call(Intrinsic::Sin, vec![c]);
                let offset = b.const_f(1.5);
                let denominator = b.binary(BinaryOp::AddF, s, offset);
                b.binary(BinaryOp::DivF, a, denominator)
            }
            4 => {
                let scaled = b.binary(BinaryOp::MulF, a, k);
                b.call(Intrinsic::Cos, vec![scaled])
            }
            5 => {
                let s = b.call(Intrinsic::Sin, vec![a]);
                b.call(Intrinsic::Exp, vec![s])
            }
            6 => {
                // sqrt(1 + a²), pow(1 + a², k), log(1 + a²), log2(1 + a²), atan.
                let square = b.binary(BinaryOp::MulF, a, a);
                let one = b.const_f(1.0);
                let positive = b.binary(BinaryOp::AddF, square, one);
                match rng.below(5) {
                    0 => b.call(Intrinsic::Sqrt, vec![positive]),
                    1 => b.call(Intrinsic::Pow, vec![positive, k]),
                    2 => b.call(Intrinsic::Log, vec![positive]),
                    3 => b.call(Intrinsic::Log2, vec![positive]),
                    _ => b.call(Intrinsic::Atan, vec![a]),
                }
            }
            7 => b.call(Intrinsic::Atan2, vec![a, c]),
            8 => b.call(Intrinsic::Abs, vec![a]),
            9 => {
                let intrinsic = [
                    Intrinsic::Min,
                    Intrinsic::Max,
                    Intrinsic::Mod,
                    Intrinsic::Fmod,
                ][rng.below(4)];
                let c = if matches!(intrinsic, Intrinsic::Mod | Intrinsic::Fmod) {
                    k
                } else {
                    c
                };
                b.call(intrinsic, vec![a, c])
            }
            10 => {
                let lo = b.const_f(-0.5);
                let hi = b.const_f(0.7);
                b.call(Intrinsic::Clamp, vec![a, lo, hi])
            }
            11 => {
                let t = b.call(Intrinsic::Sin, vec![c]);
                b.call(Intrinsic::Mix, vec![a, k, t])
            }
            12 => {
                let e0 = b.const_f(-1.0);
                b.call(Intrinsic::Smoothstep, vec![e0, k, a])
            }
            13 => {
                let other = pick(&mut rng, &pool);
                b.call(Intrinsic::Noise3, vec![a, c, other])
            }
            14 => {
                let other = pick(&mut rng, &pool);
                let intrinsic = [
                    Intrinsic::Fbm3 { octaves: 3 },
                    Intrinsic::Turbulence3 { octaves: 3 },
                    Intrinsic::ValueNoise3Cubic,
                    Intrinsic::ValueNoise3Linear,
                ][rng.below(4)];
                b.call(intrinsic, vec![a, c, other])
            }
            15 => {
                let other = pick(&mut rng, &pool);
                b.call(Intrinsic::Noise4, vec![a, c, other, time])
            }
            16 => {
                // A spline of a squashed parameter whose knots depend on P.
                let s = b.call(Intrinsic::Sin, vec![a]);
                let half = b.const_f(0.5);
                let scaled = b.binary(BinaryOp::MulF, s, half);
                let t = b.binary(BinaryOp::AddF, scaled, half);
                let knot = b.call(Intrinsic::Sin, vec![c]);
                let fixed = b.const_f(0.3);
                let intrinsic = if rng.below(2) == 0 {
                    Intrinsic::Spline { knots: 5 }
                } else {
                    Intrinsic::SplineLinear { knots: 5 }
                };
                b.call(intrinsic, vec![t, fixed, knot, k, knot, fixed])
            }
            17 => {
                let cond = b.binary(BinaryOp::LtF, a, c);
                b.select(cond, a, c)
            }
            18 => {
                // if a < k { chosen = a * c } else { chosen = sin(c) }
                let cond = b.binary(BinaryOp::LtF, a, k);
                b.begin_region();
                let product = b.binary(BinaryOp::MulF, a, c);
                b.assign(chosen, Op::Copy(product));
                b.begin_region();
                let s = b.call(Intrinsic::Sin, vec![c]);
                b.assign(chosen, Op::Copy(s));
                b.end_if(cond);
                b.def(ScalarType::Float, Op::Copy(chosen))
            }
            _ => {
                // for i in 0..n { acc = sin(acc * 0.9 + a * 0.3) }, n = 3 (unrolled) or 20 (kept).
                let start = b.const_i(0);
                let end = b.const_i(if rng.below(2) == 0 { 3 } else { 20 });
                let counter = b.function.new_variable(ScalarType::Int, None);
                b.begin_region();
                let decay = b.const_f(0.9);
                let gain = b.const_f(0.3);
                let kept = b.binary(BinaryOp::MulF, accumulator, decay);
                let added = b.binary(BinaryOp::MulF, a, gain);
                let sum = b.binary(BinaryOp::AddF, kept, added);
                let squashed = b.call(Intrinsic::Sin, vec![sum]);
                b.assign(accumulator, Op::Copy(squashed));
                b.end_for(counter, start, end, 1);
                b.def(ScalarType::Float, Op::Copy(accumulator))
            }
        };
        pool.push(value);
    }
    // B mixes the last few values so most of the program is in the slice.
    let mut height = pool[pool.len() - 1];
    for &v in pool.iter().rev().skip(1).take(3) {
        height = b.binary(BinaryOp::AddF, height, v);
    }
    b.finish();
    function.outputs.push(OutputInfo {
        name: "height".into(),
        type_name: "float".into(),
        lanes: vec![height],
    });
    function
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(120))]

    #[test]
    fn ad_of_random_programs_agrees_with_central_differences(seed in any::<u64>()) {
        let texture = CompiledTexture::from_ir(random_program(seed));
        let spec = Specialisation::default();
        let plain = texture.specialise(&spec).unwrap();
        let gradient = texture.specialise_with_gradient(&spec, "height").unwrap();
        let points = random_points(24, 3.0, seed ^ 0x5eed);
        let compared = compare_with_central_differences(&plain, 0, &gradient, &points, &format!("seed {seed}"));
        // Most points are away from every kink: the comparison is not vacuous.
        prop_assert!(compared >= 12, "seed {seed}: only {compared} of 24 points smooth");

        // The VM (with its fused gradient instruction) equals the IR
        // interpreter on the differentiated IR, bit for bit.
        let mut function = texture.ir().clone();
        texl::ir::specialise::specialise(&mut function, &spec).unwrap();
        texl::ir::autodiff::differentiate(&mut function, "height").unwrap();
        texl::ir::validate::validate(&function).map_err(TestCaseError::fail)?;
        texl::ir::optimise::optimise(&mut function);
        texl::ir::validate::validate(&function).map_err(TestCaseError::fail)?;
        let vm = evaluate_f64(&gradient, &points);
        for (s, p) in points.iter().enumerate() {
            let globals = texl::ir::interp::globals_from(&[
                (GlobalLane::Px, p[0]), (GlobalLane::Py, p[1]), (GlobalLane::Pz, p[2]),
                (GlobalLane::Nz, 1.0), (GlobalLane::Time, 0.3), (GlobalLane::Footprint, 1e-3),
            ]);
            let expected = texl::ir::interp::interpret::<f64>(&function, &globals, &[]).unwrap();
            for (k, (&a, &b)) in vm[s].iter().zip(&expected).enumerate() {
                prop_assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "sample {s} lane {k}: vm {a} vs interpreter {b}");
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Whole renders.

/// Renders `scene_text` (a scene file's text, resolved against `path`)
/// with its bump method set to AD and to FD; returns the AD stats and the
/// PSNR between the two images.
fn render_ad_and_fd(scene_text: &str, path: &Path, size: u32) -> (texl::render::RenderStats, f64) {
    let options = RenderOptions {
        width: Some(size),
        height: Some(size * 3 / 4),
        samples_per_pixel: Some(2),
        ..RenderOptions::default()
    };
    let with_method = |method: &str| {
        let text = scene_text
            .replace(
                "bump_method = \"ad\"",
                &format!("bump_method = \"{method}\""),
            )
            .replace(
                "bump_method = \"fd\"",
                &format!("bump_method = \"{method}\""),
            );
        let scene = parse_scene(&text, path, &VmTextureFactory::default()).unwrap();
        render_scene(&scene, &options).unwrap()
    };
    let (ad, fd) = (with_method("ad"), with_method("fd"));
    assert!(ad.stats.bump.batches > 0);
    assert_eq!(fd.stats.bump.extra_evaluations, 2 * fd.stats.bump.batches);
    assert_eq!(ad.stats.nan_samples, 0);
    let psnr = psnr_srgb8(&ad.image, &fd.image);
    (ad.stats, psnr)
}

/// The bark cylinder (the example scene, AD) uses no FD fallback and no
/// extra evaluations, and looks like its FD render. Measured 27.8 dB at
/// 128 × 96, 2 spp: FD's step is the pixel footprint, so on the fine
/// roughness (fBm up to 24·8 cycles per unit) it takes the slope of a
/// secant across the pixel where AD takes the exact slope — both right,
/// different at that scale. Bound: 26 dB.
#[test]
fn an_ad_bump_render_has_no_fallback_and_matches_the_fd_render() {
    let path = examples_directory().join("bark_cylinder.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("bump_method = \"ad\""));
    let (stats, psnr) = render_ad_and_fd(&text, &path, 128);
    assert_eq!(stats.bump.ad_fallback_batches, 0);
    assert_eq!(stats.bump.extra_evaluations, 0);
    eprintln!("bark AD vs FD: {psnr:.1} dB");
    assert!(psnr >= 26.0, "AD vs FD render: {psnr:.1} dB");
}

/// The bumpy sphere with its height as a `.texl` texture (BUMPY), AD vs FD.
/// FD's step is half the pixel footprint, which at low resolution is longer
/// than the finest octave's wavelength (1/80), so FD's normals are a
/// secant's: the renders differ by 26.4 dB at 96 × 72 and 32.5 dB at
/// 384 × 288 (measured) — FD converging to AD as the step shrinks, not the
/// other way round (AD equals f64 central differences above). Bound: 24 dB.
#[test]
fn the_bumpy_sphere_rendered_with_ad_matches_fd() {
    let directory = std::env::temp_dir().join(format!("texl-autodiff-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    std::fs::write(directory.join("bumpy.texl"), BUMPY).unwrap();
    let path = examples_directory().join("bumpy_sphere.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "texture = { native = \"fbm_height\", parameters = { frequency = 5.0, amplitude = 0.06, octaves = 5 } }",
        &format!("texture = {{ file = {:?} }}", directory.join("bumpy.texl")),
    );
    assert!(
        text.contains("bumpy.texl"),
        "the example changed: update this test"
    );
    let (stats, psnr) = render_ad_and_fd(&text, &path, 96);
    std::fs::remove_dir_all(&directory).ok();
    assert_eq!(stats.bump.ad_fallback_batches, 0);
    eprintln!("bumpy sphere AD vs FD: {psnr:.1} dB");
    assert!(psnr >= 24.0, "AD vs FD render: {psnr:.1} dB");
}

/// `B = a sin(kx) sin(kz)`: the VM's f32 AD gradient equals the analytic
/// one, `(a k cos(kx) sin(kz), 0, a k sin(kx) cos(kz))`, to f32 rounding
/// (1e-5 relative to a·k), and the bumped normal is the analytic
/// `normalize(−B_x, 1, −B_z)` to 1e-5 rad.
#[test]
fn ad_of_a_product_of_sines_is_the_analytic_gradient() {
    let (a, k) = (0.05f32, 12.0f32);
    let texture = vm_texture(
        "texture waves(a: float = 0.05, k: float = 12.0) -> { color: color, height: float } {
            { color: rgb(1.0, 1.0, 1.0), height: a * sin(k * P.x) * sin(k * P.z) }
        }",
        Vec::new(),
    );
    let batch = plane_batch(0.01, true);
    let mut gradients = vec![Vec3::ZERO; batch.len()];
    assert!(texture.height_gradient(1, &batch, &mut gradients));
    let (normals, _) = bumped(
        &plane(),
        &texture,
        1,
        &batch,
        BumpMethod::AutomaticDifferentiation,
        1.0,
    );
    for ((p, g), n) in batch.p_object.iter().zip(&gradients).zip(&normals) {
        let exact = Vec3::new(
            a * k * (k * p.x).cos() * (k * p.z).sin(),
            0.0,
            a * k * (k * p.x).sin() * (k * p.z).cos(),
        );
        assert!((*g - exact).length() < 1e-5 * a * k, "{p}: {g} vs {exact}");
        let exact_normal = Vec3::new(-exact.x, 1.0, -exact.z).normalize();
        let angle = angle_between(exact_normal, *n);
        assert!(angle < 1e-5, "{p}: {n} vs {exact_normal} ({angle} rad)");
    }
}

/// Under every noise basis of the quality knob (`ir::quality` rewrites
/// `noise`/`fbm`/`turbulence` into `Basis*` intrinsics), the gradient
/// program still differentiates analytically and agrees with central
/// differences; the fused instruction is used.
#[test]
fn every_noise_basis_is_differentiated() {
    let source = "texture t() -> { color: color, height: float } {
        let p = P * 2.0;
        { color: rgb(1.0, 1.0, 1.0),
          height: 0.3 * noise(p) + 0.2 * fbm(p * 1.7, 4) + 0.1 * turbulence(p, 0.4, 3) + 0.1 * fbm(p) }
    }";
    let points = random_points(60, 2.0, 77);
    for basis in texl::noise::NoiseBasis::ALL {
        let quality = texl::ir::quality::NoiseQuality {
            basis,
            ..texl::ir::quality::NoiseQuality::DEFAULT
        };
        let texture = texl::vm::compile_source_with_quality(
            "t.texl",
            source,
            &FileSystemLoader,
            None,
            &quality,
        )
        .unwrap_or_else(|e| panic!("{e}"))
        .texture;
        let spec = Specialisation {
            bindings: Vec::new(),
            used_outputs: Some(vec!["height".into()]),
        };
        let plain = texture.specialise(&spec).unwrap();
        let gradient = texture.specialise_with_gradient(&spec, "height").unwrap();
        assert!(gradient.disassemble().contains("grad "), "{basis:?}");
        let compared =
            compare_with_central_differences(&plain, 0, &gradient, &points, &format!("{basis:?}"));
        assert!(compared >= 20, "{basis:?}: only {compared} smooth points");
    }
}
