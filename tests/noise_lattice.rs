//! The long-period lattice (`NoiseLattice::Long`): its period is 2^32
//! cells per axis and not 256, its statistics are those of Perlin's
//! lattice (so the band-limiting means and the documented ranges hold),
//! its batch forms equal the scalar ones bit for bit on every dispatch
//! path, its analytic partials match central differences, and Perlin's
//! lattice through the `_on` forms is the reference bit for bit.

mod common;

use common::rng::SplitMix64;
use texl::noise::*;

const TWO_32: f64 = 4_294_967_296.0;

fn params(basis: NoiseBasis, lattice: NoiseLattice, octaves: u32) -> FractalParams {
    FractalParams {
        max_octaves: octaves,
        basis,
        lattice,
        ..FractalParams::default()
    }
}

/// Dyadic points (multiples of 1/64 in [-1000, 1000]), so `p + 2^32` and
/// `p + 256` are exact in f64.
fn dyadic_points(seed: u64, n: usize) -> Vec<[f64; 3]> {
    let mut rng = SplitMix64(seed);
    let mut coordinate = || (rng.range(-64_000.0, 64_000.0)).round() / 64.0;
    (0..n)
        .map(|_| [coordinate(), coordinate(), coordinate()])
        .collect()
}

#[test]
fn the_long_lattice_repeats_every_2_to_the_32_cells_bit_for_bit() {
    let points = dyadic_points(11, 300);
    for basis in NoiseBasis::ALL {
        let turbulence = params(basis, NoiseLattice::Long, 6);
        for p in &points {
            for axis in 0..3 {
                for periods in [1.0, -1.0, 5.0] {
                    let mut q = *p;
                    q[axis] += periods * TWO_32;
                    let long =
                        |p: [f64; 3]| basis_noise3_on(NoiseLattice::Long, basis, p[0], p[1], p[2]);
                    assert_eq!(
                        long(*p).to_bits(),
                        long(q).to_bits(),
                        "{basis:?} {p:?} axis {axis}"
                    );
                    let t = 0.375 + p[0];
                    let long4 = |p: [f64; 3], t: f64| {
                        basis_noise4_on(NoiseLattice::Long, basis, p[0], p[1], p[2], t)
                    };
                    assert_eq!(long4(*p, t).to_bits(), long4(q, t).to_bits());
                    assert_eq!(
                        long4(*p, t).to_bits(),
                        long4(*p, t + periods * TWO_32).to_bits()
                    );
                    assert_eq!(
                        turbulence3(*p, &turbulence).to_bits(),
                        turbulence3(q, &turbulence).to_bits(),
                        "{basis:?} turbulence {p:?} axis {axis}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_long_lattice_does_not_repeat_every_256_cells_and_perlins_does() {
    let points = dyadic_points(12, 2000);
    for basis in NoiseBasis::ALL {
        let mut long_equal = 0;
        for p in &points {
            // Off the lattice planes, where gradient noise is 0 anyway.
            let p = [p[0] + 0.3125, p[1] + 0.1875, p[2] + 0.0625];
            let q = [p[0] + 256.0, p[1], p[2]];
            let on = |lattice, p: [f64; 3]| basis_noise3_on(lattice, basis, p[0], p[1], p[2]);
            assert_eq!(
                on(NoiseLattice::Perlin, p).to_bits(),
                on(NoiseLattice::Perlin, q).to_bits()
            );
            if on(NoiseLattice::Long, p) == on(NoiseLattice::Long, q) {
                long_equal += 1;
            }
        }
        assert!(
            long_equal <= points.len() / 100,
            "{basis:?}: {long_equal} of {} points repeat after 256 cells",
            points.len()
        );
    }
}

/// Perlin's lattice through the `_on` forms and `FractalParams::lattice`
/// is the reference functions, bit for bit.
#[test]
fn perlins_lattice_on_the_lattice_forms_is_the_reference() {
    for p in dyadic_points(13, 500) {
        let p = [p[0] * 0.37, p[1] * 0.71, p[2] * 0.13];
        for basis in NoiseBasis::ALL {
            let perlin = NoiseLattice::Perlin;
            assert_eq!(
                basis_noise3_on(perlin, basis, p[0], p[1], p[2]).to_bits(),
                basis_noise3(basis, p[0], p[1], p[2]).to_bits()
            );
            assert_eq!(
                basis_noise4_on(perlin, basis, p[0], p[1], p[2], 0.3).to_bits(),
                basis_noise4(basis, p[0], p[1], p[2], 0.3).to_bits()
            );
        }
        assert_eq!(
            basis_noise3_on(
                NoiseLattice::Perlin,
                NoiseBasis::GradientQuintic,
                p[0],
                p[1],
                p[2]
            ),
            improved_noise3(p[0], p[1], p[2])
        );
    }
}

/// Mean |noise| over many cells matches the constants measured on
/// Perlin's lattice (which band-limited turbulence adds for dropped
/// octaves), within the same 3e-3 as `noise_properties`; the mean is 0;
/// value noise stays within [-1, 1]; gradient noise within the range
/// documented for Perlin's lattice.
#[test]
fn long_lattice_statistics_match_perlins() {
    let mut rng = SplitMix64(21);
    let n = 200_000;
    for basis in NoiseBasis::ALL {
        let (mut sum, mut sum_abs, mut max_abs) = (0.0, 0.0, 0.0f64);
        let (mut sum_abs4, mut max_abs4) = (0.0, 0.0f64);
        for _ in 0..n {
            let p = [0; 3].map(|_| rng.range(-1e6, 1e6));
            let t = rng.range(-1e6, 1e6);
            let v = basis_noise3_on(NoiseLattice::Long, basis, p[0], p[1], p[2]);
            sum += v;
            sum_abs += v.abs();
            max_abs = max_abs.max(v.abs());
            let v4 = basis_noise4_on(NoiseLattice::Long, basis, p[0], p[1], p[2], t);
            sum_abs4 += v4.abs();
            max_abs4 = max_abs4.max(v4.abs());
        }
        let mean_abs = sum_abs / n as f64;
        let mean_abs4 = sum_abs4 / n as f64;
        assert!(
            (mean_abs - basis.mean_abs()).abs() < 3e-3,
            "{basis:?}: mean |noise| {mean_abs} vs {}",
            basis.mean_abs()
        );
        assert!(
            (mean_abs4 - basis.mean_abs4()).abs() < 3e-3,
            "{basis:?}: 4D mean |noise| {mean_abs4} vs {}",
            basis.mean_abs4()
        );
        assert!(
            (sum / n as f64).abs() < 3e-3,
            "{basis:?}: mean {}",
            sum / n as f64
        );
        let bound = match basis {
            NoiseBasis::ValueLinear => 1.0,
            NoiseBasis::ValueCubic => 1.953,
            NoiseBasis::GradientCubicFade => 1.045,
            NoiseBasis::GradientQuintic => 1.036,
        };
        assert!(max_abs <= bound, "{basis:?}: max |noise| {max_abs}");
        assert!(max_abs4 <= 1.25, "{basis:?}: 4D max |noise| {max_abs4}");
    }
}

/// Batch == scalar bit for bit for the long lattice's noise and fractal
/// batches, f32 and f64, on every dispatch path this CPU has, over lengths
/// around the vector widths and the fractal chunk, with huge coordinates.
#[test]
fn long_lattice_batches_equal_scalars_on_every_path() {
    fn check<R: Real>(to_bits: impl Fn(R) -> u64) {
        let mut rng = SplitMix64(31);
        let n = 131;
        let special = [0.0, -0.0, 1e12, -3.5e9, 4_294_967_296.5, -0.5, 1e30];
        let mut lane = || -> Vec<R> {
            (0..n)
                .map(|i| {
                    R::from_f64(if i % 13 == 4 {
                        special[i % special.len()]
                    } else {
                        rng.range(-300.0, 300.0)
                    })
                })
                .collect()
        };
        let (xs, ys, zs, ts) = (lane(), lane(), lane(), lane());
        let fps: Vec<R> = (0..n).map(|i| R::from_f64(i as f64 * 0.002)).collect();
        let long = NoiseLattice::Long;
        for len in [0, 1, 7, 8, 9, 17, 63, 64, 65, 131] {
            let (x, y, z, t, fp) = (&xs[..len], &ys[..len], &zs[..len], &ts[..len], &fps[..len]);
            let mut out = vec![R::ZERO; len];
            for basis in NoiseBasis::ALL {
                basis_noise3_on_batch(long, basis, x, y, z, &mut out);
                for i in 0..len {
                    let scalar = basis_noise3_on(long, basis, x[i], y[i], z[i]);
                    assert_eq!(
                        to_bits(out[i]),
                        to_bits(scalar),
                        "{basis:?} noise3 lane {i}"
                    );
                }
                basis_noise4_on_batch(long, basis, x, y, z, t, &mut out);
                for i in 0..len {
                    let scalar = basis_noise4_on(long, basis, x[i], y[i], z[i], t[i]);
                    assert_eq!(
                        to_bits(out[i]),
                        to_bits(scalar),
                        "{basis:?} noise4 lane {i}"
                    );
                }
                let params = params(basis, long, 6);
                turbulence3_batch(x, y, z, &params, &mut out);
                for i in 0..len {
                    let scalar = turbulence3([x[i], y[i], z[i]], &params);
                    assert_eq!(
                        to_bits(out[i]),
                        to_bits(scalar),
                        "{basis:?} turbulence lane {i}"
                    );
                }
                fbm3_bandlimited_batch(x, y, z, fp, &params, &mut out);
                for i in 0..len {
                    let scalar = fbm3_bandlimited([x[i], y[i], z[i]], fp[i], &params);
                    assert_eq!(to_bits(out[i]), to_bits(scalar), "{basis:?} fbm lane {i}");
                }
                turbulence4_bandlimited_batch(x, y, z, t, fp, &params, &mut out);
                for i in 0..len {
                    let scalar = turbulence4_bandlimited([x[i], y[i], z[i]], t[i], fp[i], &params);
                    assert_eq!(
                        to_bits(out[i]),
                        to_bits(scalar),
                        "{basis:?} turbulence4 lane {i}"
                    );
                }
            }
        }
    }
    let paths = [
        BatchDispatchPath::Portable,
        BatchDispatchPath::Sse41,
        BatchDispatchPath::Avx2,
        BatchDispatchPath::Avx512Vl,
    ];
    let mut ran = 0;
    for path in paths {
        if !force_batch_dispatch_path(Some(path)) {
            continue;
        }
        ran += 1;
        check::<f32>(|x| u64::from(x.to_bits()));
        check::<f64>(f64::to_bits);
    }
    force_batch_dispatch_path(None);
    assert!(ran >= 1, "no dispatch path ran");
}

/// The analytic partials (AD bump's) of long-lattice noise and fractals
/// match central differences in f64, and their values are the plain
/// functions' bit for bit.
#[test]
fn long_lattice_partials_match_central_differences() {
    let long = NoiseLattice::Long;
    let h = 1e-4;
    let mut rng = SplitMix64(41);
    for _ in 0..300 {
        let p = [0; 3].map(|_| rng.range(-50.0, 50.0) + 3e9);
        for basis in NoiseBasis::ALL {
            let (value, gradient) = basis_noise3_on_with_gradient(long, basis, p[0], p[1], p[2]);
            assert_eq!(value, basis_noise3_on(long, basis, p[0], p[1], p[2]));
            let params = params(basis, long, 4);
            let (fbm_value, fbm_gradient) = fbm3_with_gradient(p, &params);
            assert_eq!(fbm_value, fbm3(p, &params));
            for axis in 0..3 {
                let shifted = |d: f64| {
                    let mut q = p;
                    q[axis] += d;
                    q
                };
                let (a, b) = (shifted(h), shifted(-h));
                // At 3e9 a step rounds to whole f64 ulps (4.8e-7): divide
                // by the step actually taken.
                let step = a[axis] - b[axis];
                let noise_at = |q: [f64; 3]| basis_noise3_on(long, basis, q[0], q[1], q[2]);
                let central = (noise_at(a) - noise_at(b)) / step;
                // Value noise linear is only C0 across cells (the finest
                // octave's are 1/8 wide): skip steps that cross a border.
                if (p[axis] * 8.0 - (p[axis] * 8.0).round()).abs() < 16.0 * h {
                    continue;
                }
                assert!(
                    (central - gradient[axis]).abs() < 1e-3,
                    "{basis:?} ∂{axis} at {p:?}: {} vs {central}",
                    gradient[axis]
                );
                let central = (fbm3(a, &params) - fbm3(b, &params)) / step;
                assert!(
                    (central - fbm_gradient[axis]).abs() < 1e-2,
                    "{basis:?} fbm ∂{axis} at {p:?}: {} vs {central}",
                    fbm_gradient[axis]
                );
            }
        }
    }
}

/// A split origin a whole number of long periods away is the same point:
/// the split cell is taken mod 2^32 exactly, so f32 evaluation at 2^32·k +
/// o equals that at o bit for bit, for noise and every fractal.
#[test]
fn split_origin_whole_periods_away_is_bit_identical() {
    let long = NoiseLattice::Long;
    let near = [0.25, -17.5, 1234.125];
    for k in [1.0, -3.0, 200_000.0] {
        let far = near.map(|c| ExactCoordinate::new(c + k * TWO_32));
        let near = near.map(ExactCoordinate::new);
        for i in 0..100 {
            let offset = [i as f32 * 0.031 - 1.5, i as f32 * -0.017, i as f32 * 0.007];
            for basis in NoiseBasis::ALL {
                assert_eq!(
                    basis_noise3_split_on(long, basis, far, offset).to_bits(),
                    basis_noise3_split_on(long, basis, near, offset).to_bits()
                );
                let params = params(basis, long, 6);
                let kind = SplitFractal {
                    turbulence: true,
                    footprint: Some(0.01),
                };
                assert_eq!(
                    fractal3_split(far, offset, kind, &params).to_bits(),
                    fractal3_split(near, offset, kind, &params).to_bits(),
                    "{basis:?} k = {k}"
                );
            }
        }
    }
}

/// A scene texture's `lattice` key: a bad value is an error at its line
/// naming the choices, and the key applies to `.texl` textures only.
#[test]
fn the_scene_lattice_key_is_checked_at_its_line() {
    use texl::render::parse_scene;
    use texl::render::texturing::texl::VmTextureFactory;
    let directory = std::env::temp_dir().join(format!("texl-lattice-key-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    std::fs::write(
        directory.join("t.texl"),
        "texture t() -> color { rgb(noise(P)) }\n",
    )
    .unwrap();
    let scene = |texture: &str| {
        format!(
            "[camera]\nlook_from = [0, 1, 5]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.m]\ntexture = {texture}\n"
        )
    };
    let parse = |text: String| {
        parse_scene(
            &text,
            &directory.join("scene.toml"),
            &VmTextureFactory::default(),
        )
    };
    assert!(parse(scene(r#"{ file = "t.texl", lattice = "long" }"#)).is_ok());
    assert!(parse(scene(r#"{ file = "t.texl", lattice = "perlin" }"#)).is_ok());
    let Err(error) = parse(scene(r#"{ file = "t.texl", lattice = "short" }"#)) else {
        panic!("a bad lattice is an error");
    };
    let error = error.to_string();
    assert!(
        error.contains("scene.toml:6:") && error.contains("\"perlin\" or \"long\""),
        "{error}"
    );
    let Err(error) = parse(scene(r#"{ native = "checker", lattice = "long" }"#)) else {
        panic!("lattice on a native texture is an error");
    };
    let error = error.to_string();
    assert!(error.contains("applies to .texl files"), "{error}");
}
