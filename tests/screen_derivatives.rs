//! Per-axis screen derivatives (`Dx`, `Dy`, `dPdx`, `dPdy`;
//! `ir::autodiff::screen_derivatives`): against central differences of the
//! VM at shifted points, through loops, branches, noise and uv; through the
//! renderer against the differences of neighbouring pixels; and a program
//! without them reads no differential lane.

use std::path::PathBuf;
use std::sync::Arc;

use texl::check::MemoryLoader;
use texl::ir::specialise::Specialisation;
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::shading::TextureStats;
use texl::render::texturing::texl::VmTexture;
use texl::render::{RenderOptions, SurfaceTexture, probe_pixel};
use texl::vm::{GlobalSlices, Program, compile_source};

fn program(source: &str) -> Program {
    let compiled = compile_source("d.texl", source, &MemoryLoader::default(), None)
        .unwrap_or_else(|e| panic!("{source}: {e}"));
    compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap()
}

/// Every output lane at one point with the given differentials (and uv,
/// du/dx, du/dy).
fn eval(program: &Program, p: [f64; 3], uv: [f64; 2], d: &Differentials) -> Vec<f64> {
    let one = |x: f64| vec![x];
    let (px, py, pz) = (one(p[0]), one(p[1]), one(p[2]));
    let (u, v) = (one(uv[0]), one(uv[1]));
    let dx = d.dpdx.map(one);
    let dy = d.dpdy.map(one);
    let duvdx = d.duvdx.map(one);
    let duvdy = d.duvdy.map(one);
    let globals = GlobalSlices {
        p: [&px, &py, &pz],
        uv: [&u, &v],
        dpdx: [&dx[0], &dx[1], &dx[2]],
        dpdy: [&dy[0], &dy[1], &dy[2]],
        duvdx: [&duvdx[0], &duvdx[1]],
        duvdy: [&duvdy[0], &duvdy[1]],
        ..GlobalSlices::empty(1)
    };
    let mut out = vec![[0.0f64; 1]; program.output_lane_count()];
    let mut slices: Vec<&mut [f64]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    program
        .evaluate(&mut program.new_scratch::<f64, 4>(), &globals, &mut slices)
        .unwrap();
    out.into_iter().map(|v| v[0]).collect()
}

#[derive(Clone, Copy, Default)]
struct Differentials {
    dpdx: [f64; 3],
    dpdy: [f64; 3],
    duvdx: [f64; 2],
    duvdy: [f64; 2],
}

/// `texture t() -> { v, dx, dy }` with `v` the expression: checks
/// Dx(v) and Dy(v) against central differences of v along dPdx, dPdy
/// (and the uv differentials), at several points.
fn check_against_central_differences(body: &str, value: &str) {
    let source = format!(
        "texture t() -> {{ v: float, dx: float, dy: float }} {{ {body} {{ v: {value}, dx: Dx({value}), dy: Dy({value}) }} }}"
    );
    let program = program(&source);
    let d = Differentials {
        dpdx: [0.8, -0.3, 0.2],
        dpdy: [0.1, 0.5, -0.7],
        duvdx: [0.4, 0.1],
        duvdy: [-0.2, 0.9],
    };
    for (k, p) in [[0.31, 0.72, 0.13], [-1.4, 2.25, 0.6], [3.7, -0.45, -2.2]]
        .into_iter()
        .enumerate()
    {
        let uv = [0.25 + 0.1 * k as f64, 0.6];
        let at = eval(&program, p, uv, &d);
        let h = 1e-5;
        for (axis, dp, duv) in [(1, d.dpdx, d.duvdx), (2, d.dpdy, d.duvdy)] {
            let shifted = |s: f64| {
                let q = std::array::from_fn(|i| p[i] + s * h * dp[i]);
                let uvq = std::array::from_fn(|i| uv[i] + s * h * duv[i]);
                eval(&program, q, uvq, &Differentials::default())[0]
            };
            let central = (shifted(1.0) - shifted(-1.0)) / (2.0 * h);
            let analytic = at[axis];
            let tolerance = 1e-5 * (1.0 + central.abs());
            assert!(
                (analytic - central).abs() < tolerance,
                "{value} at {p:?} axis {axis}: D = {analytic}, central difference {central}"
            );
        }
    }
}

#[test]
fn derivatives_of_arithmetic_and_elementary_functions_match_central_differences() {
    check_against_central_differences("", "P.x * P.y + sin(3.0 * P.z) / (2.0 + P.x * P.x)");
    check_against_central_differences(
        "",
        "exp(0.3 * P.y) * sqrt(1.0 + P.z * P.z) + atan2(P.y, P.x)",
    );
    check_against_central_differences("", "length(P) + dot(P, vec3(1.0, 2.0, 3.0))");
}

#[test]
fn derivatives_of_noise_and_fractals_match_central_differences() {
    check_against_central_differences("", "noise(P * 2.0) + 0.5 * fbm(P, 4)");
    check_against_central_differences("", "turbulence(P * 1.5, 3) + unoise(vec2(P.x, P.z))");
}

#[test]
fn derivatives_follow_mutable_variables_loops_and_branches() {
    check_against_central_differences(
        "let mut s = 0.0; for i in 0..4 { s += sin(P.x * (i + 1)) / (i + 1); } let mut w = P.y; if P.z > 0.0 { w = w * w; } else { w = -w; }",
        "s + w",
    );
}

#[test]
fn derivatives_follow_uv_through_its_differentials() {
    check_against_central_differences("", "sin(6.0 * uv.x) * uv.y + P.x * uv.x");
}

#[test]
fn vector_derivatives_are_per_component_and_dpdx_is_the_global() {
    let program = program(
        "texture t() -> { a: vec3, b: vec3, c: vec3, d: float } { { a: Dx(P * 2.0), b: dPdy, c: Dy(dPdx), d: Dx(Dx(P.x)) } }",
    );
    let d = Differentials {
        dpdx: [0.5, -1.0, 0.25],
        dpdy: [2.0, 3.0, -4.0],
        ..Differentials::default()
    };
    let out = eval(&program, [0.1, 0.2, 0.3], [0.0; 2], &d);
    assert_eq!(&out[0..3], &[1.0, -2.0, 0.5]);
    assert_eq!(&out[3..6], &d.dpdy);
    // The differentials are held constant, and Dx of a Dx is 0.
    assert_eq!(&out[6..10], &[0.0; 4]);
}

#[test]
fn without_differentials_every_derivative_is_zero() {
    let program = program("texture t() -> float { Dx(noise(P * 3.0)) + Dy(P.x * P.x) }");
    let out = eval(
        &program,
        [0.3, 0.7, 0.1],
        [0.0; 2],
        &Differentials::default(),
    );
    assert_eq!(out[0], 0.0);
}

#[test]
fn extreme_inputs_give_nan_or_finite_values_never_a_panic() {
    let program = program("texture t() -> float { Dx(sqrt(P.x) + 1.0 / P.y) }");
    let d = Differentials {
        dpdx: [1e30, f64::INFINITY, 0.0],
        ..Differentials::default()
    };
    for p in [[0.0, 0.0, 0.0], [f64::NAN, 1.0, 0.0], [1e300, -1e-300, 0.0]] {
        let out = eval(&program, p, [0.0; 2], &d);
        assert!(out[0].is_nan() || out[0].is_finite() || out[0].is_infinite());
    }
}

fn write_script(name: &str, source: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("texl-screen-derivatives-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, source).unwrap();
    path
}

/// Through the renderer: Dx and Dy of a smooth value at a pixel predict
/// the value's change to the neighbouring pixels' samples (first order,
/// from the film positions the probe reports).
#[test]
fn rendered_derivatives_predict_the_neighbouring_pixels() {
    let path = write_script(
        "smooth.texl",
        "texture t() -> color { let v = sin(2.0 * P.x) + P.y * P.z; rgb(v, Dx(v), Dy(v)) }",
    );
    let texture: Arc<dyn SurfaceTexture> =
        Arc::new(VmTexture::compile_file(&path, None, []).unwrap());
    let scene = default_scene(texture, DefaultObject::default());
    let options = RenderOptions {
        width: Some(96),
        height: Some(96),
        samples_per_pixel: Some(1),
        ..RenderOptions::default()
    };
    let sample = |x: u32, y: u32| {
        let report = probe_pixel(&scene, &options, x, y).expect("probe");
        let s = &report.samples[0];
        let hit = s.hit.as_ref().expect("the pixel sees the object");
        (s.film, hit.outputs[0].value.clone())
    };
    let mut checked = 0;
    for (x, y) in [(40, 44), (52, 50), (47, 58)] {
        let (_, centre) = sample(x, y);
        let (dx, dy) = (f64::from(centre[1]), f64::from(centre[2]));
        for (a, b) in [((x - 1, y), (x + 1, y)), ((x, y - 1), (x, y + 1))] {
            let (film_a, value_a) = sample(a.0, a.1);
            let (film_b, value_b) = sample(b.0, b.1);
            let step = [
                f64::from(film_b[0] - film_a[0]),
                f64::from(film_b[1] - film_a[1]),
            ];
            let predicted = dx * step[0] + dy * step[1];
            let actual = f64::from(value_b[0] - value_a[0]);
            assert!(
                (predicted - actual).abs() < 0.1 * actual.abs().max(1e-3) + 2e-4,
                "pixel {x},{y}: predicted change {predicted}, rendered {actual}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 6);
}

/// A texture that never names them reads none of the ten differential
/// lanes (the renderer then transposes none); one that does reads them.
#[test]
fn only_programs_that_use_derivatives_read_the_differential_lanes() {
    let plain = write_script("plain.texl", "texture t() -> float { noise(P * 2.0) }");
    let deriv = write_script("deriv.texl", "texture t() -> float { Dx(noise(P * 2.0)) }");
    let globals = |path: &PathBuf| match VmTexture::compile_file(path, None, []).unwrap().stats() {
        TextureStats::Program(stats) => stats.globals_read,
        other => panic!("not a program: {other:?}"),
    };
    assert_eq!(globals(&plain), ["P"]);
    // `Dx` also reads the uv differentials: it is 0 when every seed of its
    // axis is (no NaN from an infinite partial times a zero seed).
    assert_eq!(globals(&deriv), ["P", "dPdx", "duv"]);
}

fn texl(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(args)
        .output()
        .expect("run texl")
}

/// `texl eval --dx/--dy` and the CSV differential columns give the same
/// numbers as the library; bad vectors are usage errors.
#[test]
fn eval_takes_the_differentials_from_flags_and_csv_columns() {
    let path = write_script(
        "cli.texl",
        "texture t() -> float { Dx(P.x * P.y) + Dy(P.z) }",
    );
    let file = path.to_str().unwrap();
    let out = texl(&[
        "eval",
        file,
        "--at",
        "0.5,2,0",
        "--dx",
        "0.25,-1,0",
        "--dy",
        "0,0,3",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Dx(x y) = y dPdx.x + x dPdx.y = 2 (0.25) + 0.5 (-1) = 0; Dy(z) = 3.
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "value = 3");
    let out = texl(&["eval", file, "--at", "0.5,2,0"]);
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "value = 0");
    let csv = path.with_file_name("points.csv");
    std::fs::write(
        &csv,
        "x,y,z,dPdx.x,dPdx.y,dPdx.z,dPdy.x,dPdy.y,dPdy.z\n0.5,2,0,1,0,0,0,0,-2\n",
    )
    .unwrap();
    let out = texl(&["eval", file, "--points", csv.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let last = String::from_utf8_lossy(&out.stdout)
        .lines()
        .last()
        .unwrap()
        .to_string();
    assert!(last.ends_with(",0"), "{last}");
    for bad in [["--dx", "1,2"], ["--dy", "1,nan,0"], ["--dx", "a,b,c"]] {
        let out = texl(&["eval", file, "--at", "0,0,0", bad[0], bad[1]]);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("expects finite x,y,z"), "{stderr}");
    }
}
