//! The real-client suite: `examples/ports/` holds public procedural shaders
//! ported to texl (Blender's OSL nodes, Apache-2.0; pbrt-v3's textures,
//! BSD). Each is checked here against a transliteration of the original
//! algorithm written for this test (not copied code): the original's
//! control flow and arithmetic in Rust f64, at 800 points.
//!
//! Agreement, per port: bit for bit where the original does not use noise
//! (brick, magic, checker, wave without distortion); where it does, the
//! transliteration calls texl's noise in place of the original's (Blender's
//! and pbrt's Perlin variants differ from Perlin's 2002 noise), and the port
//! still agrees bit for bit — the tolerance stated per test is then 0, and
//! `pbrt_noise_differs_from_perlins_in_two_gradient_cases` measures how far
//! pbrt's own noise is from the substitute.
//!
//! Each port also renders on the default sphere against a small golden
//! image, `tests/golden/ports/<name>.png` (the gallery's settings;
//! `TEXL_UPDATE_PORTS_GOLDEN=1` rewrites these only).

mod common;

use std::path::Path;
use std::sync::Arc;

use common::psnr::psnr_srgb8_bytes;
use texl::check::MemoryLoader;
use texl::ir::Constant;
use texl::ir::specialise::Specialisation;
use texl::noise::improved_noise3 as noise3;
use texl::vm::{GlobalSlices, Program, compile_source};

const POINTS: usize = 800;

/// 800 deterministic points in [-4, 4)^3 (and uv in [0, 4)^2), with some
/// on lattice and brick boundaries.
fn points() -> Vec<([f64; 3], [f64; 2])> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..POINTS)
        .map(|k| {
            if k % 50 == 0 {
                let c = (k / 50) as f64 * 0.25 - 2.0;
                ([c, c * 0.5, -c], [c.abs(), 0.5])
            } else {
                let p = [next() * 8.0 - 4.0, next() * 8.0 - 4.0, next() * 8.0 - 4.0];
                (p, [next() * 4.0, next() * 4.0])
            }
        })
        .collect()
}

fn port(name: &str, bindings: &[(&str, Constant)]) -> Program {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/ports")
        .join(name);
    let source = std::fs::read_to_string(&path).unwrap();
    let compiled = compile_source(name, &source, &MemoryLoader::default(), None)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    compiled
        .texture
        .specialise(&Specialisation {
            bindings: bindings
                .iter()
                .map(|(n, c)| (n.to_string(), vec![*c]))
                .collect(),
            used_outputs: None,
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Every output lane of `program` at every point (f64, differentials 0).
fn run(program: &Program) -> Vec<Vec<f64>> {
    let pts = points();
    let axis = |a: usize| pts.iter().map(|p| p.0[a]).collect::<Vec<_>>();
    let (xs, ys, zs) = (axis(0), axis(1), axis(2));
    let us: Vec<f64> = pts.iter().map(|p| p.1[0]).collect();
    let vs: Vec<f64> = pts.iter().map(|p| p.1[1]).collect();
    let globals = GlobalSlices {
        p: [&xs, &ys, &zs],
        uv: [&us, &vs],
        ..GlobalSlices::empty(POINTS)
    };
    let mut out = vec![vec![0.0f64; POINTS]; program.output_lane_count()];
    let mut slices: Vec<&mut [f64]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    program
        .evaluate(&mut program.new_scratch::<f64, 8>(), &globals, &mut slices)
        .unwrap();
    (0..POINTS)
        .map(|s| out.iter().map(|lane| lane[s]).collect())
        .collect()
}

/// The port agrees with `reference` at every point: bit for bit.
fn assert_bit_exact(
    name: &str,
    program: &Program,
    reference: impl Fn([f64; 3], [f64; 2]) -> Vec<f64>,
) {
    let got = run(program);
    for (k, (p, uv)) in points().into_iter().enumerate() {
        let want = reference(p, uv);
        assert_eq!(got[k].len(), want.len(), "{name}: output lanes");
        for (lane, (g, w)) in got[k].iter().zip(&want).enumerate() {
            assert!(
                g.to_bits() == w.to_bits(),
                "{name} at P = {p:?}, uv = {uv:?}, lane {lane}: port {g}, transliteration {w}"
            );
        }
    }
}

fn mix3(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    std::array::from_fn(|i| a[i] * (1.0 - t) + b[i] * t)
}

// --- Blender: node_brick_texture.osl -------------------------------------

/// OSL `int` arithmetic is 32-bit two's complement (wrapping in practice).
fn brick_noise(ns: i32) -> f64 {
    let mut n = ns.wrapping_add(1013) & 2147483647;
    n = (n >> 13) ^ n;
    let nn = n
        .wrapping_mul(n.wrapping_mul(n).wrapping_mul(60493).wrapping_add(19990303))
        .wrapping_add(1376312589)
        & 2147483647;
    0.5 * (f64::from(nn) / 1073741824.0)
}

struct Brick {
    offset: f64,
    offset_frequency: i32,
    squash: f64,
    squash_frequency: i32,
    scale: f64,
    mortar_size: f64,
    mortar_smooth: f64,
    bias: f64,
    brick_width: f64,
    row_height: f64,
}

fn osl_smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    // texl's (and OSL's) clamped Hermite t^2 (3 - 2t).
    if e0 == e1 {
        return if x < e0 { 0.0 } else { 1.0 };
    }
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn blender_brick(b: &Brick, p_in: [f64; 3]) -> Vec<f64> {
    let p = p_in.map(|c| c * b.scale);
    let (c1, c2, mortar) = ([0.2; 3], [0.8; 3], [0.0; 3]);
    let mut brick_width = b.brick_width;
    let mut offset = 0.0;
    let rownum = (p[1] / b.row_height).floor() as i32;
    if b.offset_frequency != 0 && b.squash_frequency != 0 {
        brick_width *= if rownum.wrapping_rem(b.squash_frequency) != 0 {
            1.0
        } else {
            b.squash
        };
        offset = if rownum.wrapping_rem(b.offset_frequency) != 0 {
            0.0
        } else {
            brick_width * b.offset
        };
    }
    let bricknum = ((p[0] + offset) / brick_width).floor() as i32;
    let x = (p[0] + offset) - brick_width * f64::from(bricknum);
    let y = p[1] - b.row_height * f64::from(rownum);
    let tint =
        (brick_noise((rownum << 16).wrapping_add(bricknum & 65535)) + b.bias).clamp(0.0, 1.0);
    let min_dist = x.min(y).min((brick_width - x).min(b.row_height - y));
    let fac = if min_dist >= b.mortar_size {
        0.0
    } else if b.mortar_smooth == 0.0 {
        1.0
    } else {
        osl_smoothstep(0.0, b.mortar_smooth, 1.0 - min_dist / b.mortar_size)
    };
    let mut col = c1;
    if fac != 1.0 {
        let facm = 1.0 - tint;
        col = std::array::from_fn(|i| facm * c1[i] + tint * c2[i]);
    }
    let color = mix3(col, mortar, fac);
    vec![color[0], color[1], color[2], fac]
}

#[test]
fn blender_brick_is_bit_exact() {
    let defaults = Brick {
        offset: 0.5,
        offset_frequency: 2,
        squash: 1.0,
        squash_frequency: 1,
        scale: 5.0,
        mortar_size: 0.02,
        mortar_smooth: 0.0,
        bias: 0.0,
        brick_width: 0.5,
        row_height: 0.25,
    };
    let program = port("blender_brick.texl", &[]);
    assert_bit_exact("brick", &program, |p, _| blender_brick(&defaults, p));
    // Squashed rows, smooth mortar, a bias and wide mortar.
    let varied = Brick {
        squash: 0.62,
        squash_frequency: 3,
        offset_frequency: 3,
        mortar_size: 0.08,
        mortar_smooth: 0.3,
        bias: 0.2,
        ..defaults
    };
    let program = port(
        "blender_brick.texl",
        &[
            ("squash", Constant::Float(0.62)),
            ("squash_frequency", Constant::Int(3)),
            ("offset_frequency", Constant::Int(3)),
            ("mortar_size", Constant::Float(0.08)),
            ("mortar_smooth", Constant::Float(0.3)),
            ("bias", Constant::Float(0.2)),
        ],
    );
    assert_bit_exact("brick (varied)", &program, |p, _| blender_brick(&varied, p));
}

// --- Blender: node_magic_texture.osl -------------------------------------

fn blender_magic(p: [f64; 3], scale: f64, n: i32, distortion: f64) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let fmod_floored = |a: f64, b: f64| a - b * (a / b).floor();
    let dist = distortion;
    let a = fmod_floored(p[0] * scale, tau);
    let b = fmod_floored(p[1] * scale, tau);
    let c = fmod_floored(p[2] * scale, tau);
    let mut x = ((a + b + c) * 5.0).sin();
    let mut y = ((-a + b - c) * 5.0).cos();
    let mut z = -((-a - b + c) * 5.0).cos();
    if n > 0 {
        x *= dist;
        y *= dist;
        z *= dist;
        y = -(x - y + z).cos();
        y *= dist;
        if n > 1 {
            x = (x - y - z).cos();
            x *= dist;
            if n > 2 {
                z = (-x - y - z).sin();
                z *= dist;
                if n > 3 {
                    x = -(-x + y - z).cos();
                    x *= dist;
                    if n > 4 {
                        y = -(-x + y + z).sin();
                        y *= dist;
                        if n > 5 {
                            y = -(-x + y + z).cos();
                            y *= dist;
                            if n > 6 {
                                x = (x + y + z).cos();
                                x *= dist;
                                if n > 7 {
                                    z = (x + y - z).sin();
                                    z *= dist;
                                    if n > 8 {
                                        x = -(-x - y + z).cos();
                                        x *= dist;
                                        if n > 9 {
                                            y = -(x - y + z).sin();
                                            y *= dist;
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    let mut dist = dist;
    if dist != 0.0 {
        dist *= 2.0;
        x /= dist;
        y /= dist;
        z /= dist;
    }
    let col = [0.5 - x, 0.5 - y, 0.5 - z];
    vec![
        col[0],
        col[1],
        col[2],
        (col[0] + col[1] + col[2]) * (1.0 / 3.0),
    ]
}

#[test]
fn blender_magic_is_bit_exact_at_every_depth() {
    for depth in 0..=10 {
        let program = port("blender_magic.texl", &[("depth", Constant::Int(depth))]);
        assert_bit_exact(&format!("magic depth {depth}"), &program, |p, _| {
            blender_magic(p, 5.0, depth, 5.0)
        });
    }
    let program = port(
        "blender_magic.texl",
        &[("distortion", Constant::Float(0.0))],
    );
    assert_bit_exact("magic distortion 0", &program, |p, _| {
        blender_magic(p, 5.0, 2, 0.0)
    });
}

// --- Blender: node_checker_texture.osl -----------------------------------

fn blender_checker(ip: [f64; 3], scale: f64) -> Vec<f64> {
    let p = ip.map(|c| (c * scale + 0.000001) * 0.999999);
    let xi = p[0].floor().abs() as i32;
    let yi = p[1].floor().abs() as i32;
    let zi = p[2].floor().abs() as i32;
    let fac = if i32::from(xi % 2 == yi % 2) == zi % 2 {
        1.0
    } else {
        0.0
    };
    let c = if fac == 1.0 { [0.8; 3] } else { [0.2; 3] };
    vec![c[0], c[1], c[2], fac]
}

#[test]
fn blender_checker_is_bit_exact() {
    let program = port("blender_checker.texl", &[]);
    assert_bit_exact("checker", &program, |p, _| blender_checker(p, 5.0));
}

// --- Blender: node_wave_texture.osl --------------------------------------

/// Blender's `fractal_noise` with texl's unsigned noise substituted.
fn fractal_unoise(p: [f64; 3], detail: f64, roughness: f64) -> f64 {
    let unoise = |q: [f64; 3]| 0.5 + 0.5 * noise3(q[0], q[1], q[2]);
    let (mut fscale, mut amp, mut maxamp, mut sum) = (1.0, 1.0, 0.0, 0.0);
    let octaves = detail.clamp(0.0, 15.0);
    let n = octaves as i32;
    for _ in 0..=n {
        let t = unoise(p.map(|c| c * fscale));
        sum += t * amp;
        maxamp += amp;
        amp *= roughness.clamp(0.0, 1.0);
        fscale *= 2.0;
    }
    let rmd = octaves - octaves.floor();
    if rmd != 0.0 {
        let t = unoise(p.map(|c| c * fscale));
        let sum2 = sum + t * amp;
        let sum = sum / maxamp;
        let sum2 = sum2 / (maxamp + amp);
        sum * (1.0 - rmd) + sum2 * rmd
    } else {
        sum / maxamp
    }
}

#[allow(clippy::too_many_arguments)]
fn blender_wave(
    p_in: [f64; 3],
    wave_type: i32,
    bands: i32,
    rings: i32,
    profile: i32,
    distortion: f64,
    detail: f64,
    phase: f64,
) -> Vec<f64> {
    let scale = 5.0;
    let p = p_in.map(|c| (c * scale + 0.000001) * 0.999999);
    let mut n = if wave_type == 0 {
        match bands {
            0 => p[0] * 20.0,
            1 => p[1] * 20.0,
            2 => p[2] * 20.0,
            _ => (p[0] + p[1] + p[2]) * 10.0,
        }
    } else {
        let keep = match rings {
            0 => [0.0, 1.0, 1.0],
            1 => [1.0, 0.0, 1.0],
            2 => [1.0, 1.0, 0.0],
            _ => [1.0, 1.0, 1.0],
        };
        let rp: [f64; 3] = std::array::from_fn(|i| if rings == 3 { p[i] } else { p[i] * keep[i] });
        (rp[0] * rp[0] + rp[1] * rp[1] + rp[2] * rp[2]).sqrt() * 20.0
    };
    n += phase;
    if distortion != 0.0 {
        n += distortion * (fractal_unoise(p, detail, 0.5) * 2.0 - 1.0);
    }
    let tau = std::f64::consts::TAU;
    let fac = match profile {
        0 => 0.5 + 0.5 * (n - std::f64::consts::FRAC_PI_2).sin(),
        1 => {
            let m = n / tau;
            m - m.floor()
        }
        _ => {
            let m = n / tau;
            (m - (m + 0.5).floor()).abs() * 2.0
        }
    };
    vec![fac, fac, fac, fac]
}

#[test]
fn blender_wave_is_bit_exact_in_every_mode() {
    for wave_type in 0..2 {
        for direction in 0..4 {
            for profile in 0..3 {
                let program = port(
                    "blender_wave.texl",
                    &[
                        ("wave_type", Constant::Int(wave_type)),
                        ("bands_direction", Constant::Int(direction)),
                        ("rings_direction", Constant::Int(direction)),
                        ("profile", Constant::Int(profile)),
                        ("phase_offset", Constant::Float(0.75)),
                    ],
                );
                assert_bit_exact(
                    &format!("wave {wave_type} {direction} {profile}"),
                    &program,
                    |p, _| {
                        blender_wave(p, wave_type, direction, direction, profile, 0.0, 2.0, 0.75)
                    },
                );
            }
        }
    }
}

#[test]
fn blender_wave_with_distortion_matches_the_formula_with_texls_noise() {
    for detail in [0.0, 2.0, 3.5] {
        let program = port(
            "blender_wave.texl",
            &[
                ("distortion", Constant::Float(4.0)),
                ("detail", Constant::Float(detail)),
            ],
        );
        assert_bit_exact(
            &format!("wave distortion, detail {detail}"),
            &program,
            |p, _| blender_wave(p, 0, 0, 0, 0, 4.0, detail, 0.0),
        );
    }
}

// --- pbrt-v3: textures/dots.h --------------------------------------------

/// pbrt's 2-D `Noise(x, y)` is `Noise(x, y, 0.5)`; `noise` is the 3-D
/// noise used (texl's here, pbrt's own in the measurement below).
fn pbrt_dots(uv: [f64; 2], noise: &dyn Fn(f64, f64, f64) -> f64) -> Vec<f64> {
    let (s, t) = (8.0 * uv[0] + 0.0, 8.0 * uv[1] + 0.0);
    let s_cell = (s + 0.5).floor();
    let t_cell = (t + 0.5).floor();
    let mut inside = false;
    if noise(s_cell + 0.5, t_cell + 0.5, 0.5) > 0.0 {
        let radius = 0.35;
        let max_shift = 0.5 - radius;
        let s_center = s_cell + max_shift * noise(s_cell + 1.5, t_cell + 2.8, 0.5);
        let t_center = t_cell + max_shift * noise(s_cell + 4.5, t_cell + 9.8, 0.5);
        let (ds, dt) = (s - s_center, t - t_center);
        inside = ds * ds + dt * dt < radius * radius;
    }
    let c = if inside {
        [0.85, 0.2, 0.15]
    } else {
        [0.95, 0.92, 0.85]
    };
    vec![c[0], c[1], c[2], if inside { 1.0 } else { 0.0 }]
}

#[test]
fn pbrt_dots_is_bit_exact_with_texls_noise() {
    let program = port("pbrt_dots.texl", &[]);
    assert_bit_exact("dots", &program, |_, uv| pbrt_dots(uv, &noise3));
    // The points hit both inside and outside the dots.
    let inside = run(&program).iter().filter(|lanes| lanes[3] == 1.0).count();
    assert!(
        (50..750).contains(&inside),
        "{inside} of {POINTS} inside a dot"
    );
}

// --- pbrt-v3: textures/marble.h, core/texture.cpp FBm ---------------------

fn pbrt_fbm(p: [f64; 3], dpdx: [f64; 3], dpdy: [f64; 3], omega: f64, max_octaves: i32) -> f64 {
    let len2 = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let len2 = len2(dpdx).max(len2(dpdy));
    // pbrt's Log2 is log(x) / ln 2, multiplied by 1 / ln 2.
    let log2 = len2.ln() * std::f64::consts::LOG2_E;
    let n = (-1.0 - 0.5 * log2).clamp(0.0, f64::from(max_octaves));
    let n_int = n.floor() as i32;
    let (mut sum, mut lambda, mut o) = (0.0, 1.0, 1.0);
    for _ in 0..n_int {
        sum += o * noise3(lambda * p[0], lambda * p[1], lambda * p[2]);
        lambda *= 1.99;
        o *= omega;
    }
    let n_partial = n - f64::from(n_int);
    sum += o
        * osl_smoothstep(0.3, 0.7, n_partial)
        * noise3(lambda * p[0], lambda * p[1], lambda * p[2]);
    sum
}

fn pbrt_marble(p_in: [f64; 3], octaves: i32) -> Vec<f64> {
    let (omega, scale, variation) = (0.5, 1.0, 0.2);
    let p = p_in.map(|c| c * scale);
    let marble = p[1] + variation * pbrt_fbm(p, [0.0; 3], [0.0; 3], omega, octaves);
    let t = 0.5 + 0.5 * marble.sin();
    let c: [[f64; 3]; 9] = [
        [0.58, 0.58, 0.6],
        [0.58, 0.58, 0.6],
        [0.58, 0.58, 0.6],
        [0.5, 0.5, 0.5],
        [0.6, 0.59, 0.58],
        [0.58, 0.58, 0.6],
        [0.58, 0.58, 0.6],
        [0.2, 0.2, 0.33],
        [0.58, 0.58, 0.6],
    ];
    let nseg = 6;
    // pbrt-v3 has min(1, ...) here (its issue #252); the fix clamps to
    // [0, nseg - 1], as the port does.
    let first = ((t * f64::from(nseg)).floor() as i32).clamp(0, nseg - 1) as usize;
    let t = t * f64::from(nseg) - first as f64;
    let lerp = |a: [f64; 3], b: [f64; 3]| -> [f64; 3] {
        std::array::from_fn(|i| (1.0 - t) * a[i] + t * b[i])
    };
    let (c0, c1, c2, c3) = (c[first], c[first + 1], c[first + 2], c[first + 3]);
    let s0 = lerp(c0, c1);
    let s1 = lerp(c1, c2);
    let s2 = lerp(c2, c3);
    let s0 = lerp(s0, s1);
    let s1 = lerp(s1, s2);
    let out = lerp(s0, s1);
    out.iter().map(|x| 1.5 * x).collect()
}

#[test]
fn pbrt_marble_is_bit_exact_with_texls_noise() {
    for octaves in [8, 3] {
        let program = port("pbrt_marble.texl", &[("octaves", Constant::Int(octaves))]);
        assert_bit_exact(&format!("marble {octaves} octaves"), &program, |p, _| {
            pbrt_marble(p, octaves)
        });
    }
}

/// pbrt's gradient choice (`Grad` in core/noise.cpp), on the same
/// permutation and fade as Perlin's 2002 noise: it differs from Perlin's
/// for hash values 13 and 14 only. Measured here: the share of
/// lattice-cell hashes that differ (2/16) and the RMS difference of the
/// two noises over the points, which bounds how far the pbrt ports are
/// from pbrt's own values.
#[test]
fn pbrt_noise_differs_from_perlins_in_two_gradient_cases() {
    let perm = |i: i32| i32::from(texl::noise::PERLIN_PERMUTATION[(i & 255) as usize]);
    let grad_pbrt = |h: i32, x: f64, y: f64, z: f64| {
        let h = h & 15;
        let u = if h < 8 || h == 12 || h == 13 { x } else { y };
        let v = if h < 4 || h == 12 || h == 13 { y } else { z };
        (if h & 1 != 0 { -u } else { u }) + (if h & 2 != 0 { -v } else { v })
    };
    let fade = |t: f64| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let lerp = |t: f64, a: f64, b: f64| a + t * (b - a);
    let pbrt_noise = |x: f64, y: f64, z: f64| {
        let (xi, yi, zi) = (x.floor() as i32, y.floor() as i32, z.floor() as i32);
        let (dx, dy, dz) = (x - x.floor(), y - y.floor(), z - z.floor());
        let g = |i: i32, j: i32, k: i32| {
            let h = perm(perm(perm(xi + i) + yi + j) + zi + k);
            grad_pbrt(h, dx - f64::from(i), dy - f64::from(j), dz - f64::from(k))
        };
        let (wx, wy, wz) = (fade(dx), fade(dy), fade(dz));
        let x00 = lerp(wx, g(0, 0, 0), g(1, 0, 0));
        let x10 = lerp(wx, g(0, 1, 0), g(1, 1, 0));
        let x01 = lerp(wx, g(0, 0, 1), g(1, 0, 1));
        let x11 = lerp(wx, g(0, 1, 1), g(1, 1, 1));
        lerp(wz, lerp(wy, x00, x10), lerp(wy, x01, x11))
    };
    let mut squared = 0.0;
    for (p, _) in points() {
        let d = pbrt_noise(p[0], p[1], p[2]) - noise3(p[0], p[1], p[2]);
        squared += d * d;
    }
    let rms = (squared / POINTS as f64).sqrt();
    // Two of sixteen gradients differ: the noises are correlated, not equal.
    assert!(rms > 0.01 && rms < 0.3, "RMS difference {rms}");
    let dots_agree = points()
        .into_iter()
        .filter(|(_, uv)| pbrt_dots(*uv, &noise3)[3] == pbrt_dots(*uv, &pbrt_noise)[3])
        .count();
    assert!(
        dots_agree * 10 >= POINTS * 7,
        "dots agree at {dots_agree} of {POINTS}"
    );
    eprintln!("pbrt noise vs Perlin 2002: RMS {rms:.4}; dots agree at {dots_agree}/{POINTS}");
}

/// The gallery's parameter settings of each port (README, Ports).
const GALLERY: [(&str, &[(&str, f64)]); 6] = [
    ("blender_brick", &[("scale", 2.0)]),
    ("blender_magic", &[("scale", 1.0)]),
    ("blender_checker", &[("scale", 3.0)]),
    ("blender_wave", &[("scale", 0.5), ("distortion", 6.0)]),
    ("pbrt_dots", &[]),
    ("pbrt_marble", &[("scale", 4.0), ("variation", 0.6)]),
];

#[test]
fn every_port_renders_like_its_golden_image() {
    use texl::render::scene::default_scene::{DefaultObject, default_scene};
    use texl::render::texturing::texl::VmTexture;
    use texl::render::{ParameterValue, RenderOptions, SurfaceTexture, render_scene, write_image};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let golden_directory = root.join("tests/golden/ports");
    let update = std::env::var_os("TEXL_UPDATE_PORTS_GOLDEN").is_some();
    let mut failures = Vec::new();
    for (name, settings) in GALLERY {
        let values: Vec<(&str, ParameterValue)> = settings
            .iter()
            .map(|(n, v)| (*n, ParameterValue::Float(*v)))
            .collect();
        let path = root.join(format!("examples/ports/{name}.texl"));
        let texture: Arc<dyn SurfaceTexture> = Arc::new(
            VmTexture::compile_file(&path, None, values.iter().map(|(n, v)| (*n, v)))
                .unwrap_or_else(|e| panic!("{e}")),
        );
        let scene = default_scene(texture, DefaultObject::default());
        let output = render_scene(
            &scene,
            &RenderOptions {
                width: Some(80),
                height: Some(60),
                samples_per_pixel: Some(2),
                threads: Some(2),
                ..RenderOptions::default()
            },
        )
        .unwrap();
        assert_eq!(
            output.stats.nan_samples + output.stats.infinite_samples,
            0,
            "{name}"
        );
        let golden_path = golden_directory.join(format!("{name}.png"));
        if update {
            std::fs::create_dir_all(&golden_directory).unwrap();
            write_image(&output.image, &golden_path).unwrap();
            continue;
        }
        let golden = image::open(&golden_path)
            .unwrap_or_else(|e| {
                panic!(
                    "{}: {e} (TEXL_UPDATE_PORTS_GOLDEN=1 creates it)",
                    golden_path.display()
                )
            })
            .to_rgb8();
        let psnr = psnr_srgb8_bytes(golden.as_raw(), &output.image.to_srgb8());
        if psnr < 40.0 {
            failures.push(format!("{name}: {psnr:.1} dB"));
        }
    }
    assert!(failures.is_empty(), "changed ports: {failures:?}");
}
