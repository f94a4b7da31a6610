//! Noise speed, side by side with noise-rs, FastNoise Lite and simdnoise.
//!
//! Every benchmark evaluates the same 512×512 points on a plane (spacing
//! 1/32, z = 0.37, t = 0.61) and reports throughput in elements, so
//! criterion's "time per iteration / 262144" is ns per sample. The
//! "vm16"/"vm64" groups call the batch API on 16- and 64-lane slices, the
//! shape the VM uses. See benches/README.md for the command and ratios.
//!
//! The "bases" group times each `--noise-basis` setting (`basis_noise3_batch`,
//! `basis_noise4_batch`) on one 1024-point batch of scattered points, so its
//! rows compare the bases with each other.
//!
//! The "lattice" group times the long-period lattice against Perlin's
//! (`basis_noise3_on_batch`, turbulence, the split forms).
//!
//! The "multifractal8" group times the ridged multifractal and the
//! controlled turbulence against `turbulence3_batch` at 8 octaves.
//!
//! The "cellular3" group times 3D cellular F1 and F2 (f32 batch, as the VM
//! calls it) against FastNoise Lite's cellular distances.
//!
//! The comparison crates are dev-dependencies of the benches only.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fastnoise_lite::{
    CellularDistanceFunction, CellularReturnType, FastNoiseLite, FractalType, NoiseType,
};
use noise::{Fbm, MultiFractal, NoiseFn, Perlin};
use std::hint::black_box;
use texl::noise::{self as tn, CellFeature, CellMetric, FractalParams, NoiseBasis, Real};

const SIDE: usize = 512;
const SPACING: f64 = 1.0 / 32.0;
const Z: f64 = 0.37;
const T: f64 = 0.61;

struct Plane<R> {
    xs: Vec<R>,
    ys: Vec<R>,
    zs: Vec<R>,
    ts: Vec<R>,
}

fn plane<R: Real>() -> Plane<R> {
    let mut xs = Vec::with_capacity(SIDE * SIDE);
    let mut ys = Vec::with_capacity(SIDE * SIDE);
    for j in 0..SIDE {
        for i in 0..SIDE {
            xs.push(R::from_f64(i as f64 * SPACING));
            ys.push(R::from_f64(j as f64 * SPACING));
        }
    }
    let n = xs.len();
    Plane {
        xs,
        ys,
        zs: vec![R::from_f64(Z); n],
        ts: vec![R::from_f64(T); n],
    }
}

fn ours_batch<R: Real>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    lanes: usize,
    kernel: impl Fn(&Plane<R>, std::ops::Range<usize>, &mut [R]),
) {
    let plane = plane::<R>();
    let mut out = vec![R::ZERO; SIDE * SIDE];
    c.bench_function(
        format!("texl {} batch{} {name}", R::NAME, lanes_label(lanes)),
        |b| {
            b.iter(|| {
                for (chunk_idx, out_chunk) in out.chunks_mut(lanes).enumerate() {
                    let start = chunk_idx * lanes;
                    kernel(&plane, start..start + out_chunk.len(), out_chunk);
                }
                black_box(&out);
            })
        },
    );
}

fn lanes_label(lanes: usize) -> String {
    if lanes >= SIDE * SIDE {
        String::new()
    } else {
        format!("/{lanes}")
    }
}

fn ours_scalar<R: Real>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    f: impl Fn(R, R, R, R) -> R,
) {
    let plane = plane::<R>();
    let mut out = vec![R::ZERO; SIDE * SIDE];
    c.bench_function(format!("texl {} scalar {name}", R::NAME), |b| {
        b.iter(|| {
            for (i, o) in out.iter_mut().enumerate() {
                *o = f(plane.xs[i], plane.ys[i], plane.zs[i], plane.ts[i]);
            }
            black_box(&out);
        })
    });
}

fn fastnoise(octaves: Option<i32>) -> FastNoiseLite {
    let mut fnl = FastNoiseLite::new();
    fnl.set_noise_type(Some(NoiseType::Perlin));
    fnl.set_frequency(Some(1.0));
    if let Some(octaves) = octaves {
        fnl.set_fractal_type(Some(FractalType::FBm));
        fnl.set_fractal_octaves(Some(octaves));
    }
    fnl
}

fn bench_noise3(c: &mut Criterion) {
    let mut g = c.benchmark_group("noise3");
    g.throughput(Throughput::Elements((SIDE * SIDE) as u64));
    let full = SIDE * SIDE;
    for lanes in [full, 64, 16] {
        ours_batch::<f32>(&mut g, "noise3", lanes, |p, r, out| {
            tn::improved_noise3_batch(&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r], out)
        });
    }
    ours_batch::<f64>(&mut g, "noise3", full, |p, r, out| {
        tn::improved_noise3_batch(&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r], out)
    });
    ours_scalar::<f32>(&mut g, "noise3", |x, y, z, _| tn::improved_noise3(x, y, z));
    ours_scalar::<f64>(&mut g, "noise3", |x, y, z, _| tn::improved_noise3(x, y, z));
    g.bench_function("simdnoise f32 gradient_3d", |b| {
        b.iter(|| {
            let (v, _, _) =
                simdnoise::NoiseBuilder::gradient_3d_offset(0.0, SIDE, 0.0, SIDE, Z as f32, 1)
                    .with_freq(SPACING as f32)
                    .generate();
            black_box(v)
        })
    });
    let fnl = fastnoise(None);
    let plane32 = plane::<f32>();
    let mut out32 = vec![0.0f32; full];
    g.bench_function("fastnoise-lite f32 perlin", |b| {
        b.iter(|| {
            for (i, o) in out32.iter_mut().enumerate() {
                *o = fnl.get_noise_3d(plane32.xs[i], plane32.ys[i], plane32.zs[i]);
            }
            black_box(&out32);
        })
    });
    let perlin = Perlin::new(0);
    let plane64 = plane::<f64>();
    let mut out64 = vec![0.0f64; full];
    g.bench_function("noise-rs f64 perlin", |b| {
        b.iter(|| {
            for (i, o) in out64.iter_mut().enumerate() {
                *o = perlin.get([plane64.xs[i], plane64.ys[i], plane64.zs[i]]);
            }
            black_box(&out64);
        })
    });
    g.finish();
}

fn bench_noise4(c: &mut Criterion) {
    let mut g = c.benchmark_group("noise4");
    g.throughput(Throughput::Elements((SIDE * SIDE) as u64));
    g.sample_size(20);
    let full = SIDE * SIDE;
    ours_batch::<f32>(&mut g, "noise4", full, |p, r, out| {
        tn::improved_noise4_batch(
            &p.xs[r.clone()],
            &p.ys[r.clone()],
            &p.zs[r.clone()],
            &p.ts[r],
            out,
        )
    });
    ours_batch::<f64>(&mut g, "noise4", full, |p, r, out| {
        tn::improved_noise4_batch(
            &p.xs[r.clone()],
            &p.ys[r.clone()],
            &p.zs[r.clone()],
            &p.ts[r],
            out,
        )
    });
    ours_scalar::<f32>(&mut g, "noise4", tn::improved_noise4);
    ours_scalar::<f64>(&mut g, "noise4", tn::improved_noise4);
    g.bench_function("simdnoise f32 gradient_4d", |b| {
        b.iter(|| {
            let (v, _, _) = simdnoise::NoiseBuilder::gradient_4d_offset(
                0.0, SIDE, 0.0, SIDE, Z as f32, 1, T as f32, 1,
            )
            .with_freq(SPACING as f32)
            .generate();
            black_box(v)
        })
    });
    let perlin = Perlin::new(0);
    let p64 = plane::<f64>();
    let mut out64 = vec![0.0f64; full];
    g.bench_function("noise-rs f64 perlin 4d", |b| {
        b.iter(|| {
            for (i, o) in out64.iter_mut().enumerate() {
                *o = perlin.get([p64.xs[i], p64.ys[i], p64.zs[i], p64.ts[i]]);
            }
            black_box(&out64);
        })
    });
    g.finish();
}

fn bench_fractals(c: &mut Criterion) {
    let params = FractalParams::default();
    let full = SIDE * SIDE;
    for (group_name, absolute) in [("turbulence8", true), ("fbm8", false)] {
        let mut g = c.benchmark_group(group_name);
        g.throughput(Throughput::Elements(full as u64));
        // An iteration is 262144 samples × 8 octaves (up to ~1 s for the
        // scalar and noise-rs rows): 10 samples keep the run short.
        g.sample_size(10);
        for lanes in [full, 64, 16] {
            ours_batch::<f32>(&mut g, group_name, lanes, |p, r, out| {
                let (xs, ys, zs) = (&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r]);
                if absolute {
                    tn::turbulence3_batch(xs, ys, zs, &params, out)
                } else {
                    tn::fbm3_batch(xs, ys, zs, &params, out)
                }
            });
        }
        ours_batch::<f64>(&mut g, group_name, full, |p, r, out| {
            let (xs, ys, zs) = (&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r]);
            if absolute {
                tn::turbulence3_batch(xs, ys, zs, &params, out)
            } else {
                tn::fbm3_batch(xs, ys, zs, &params, out)
            }
        });
        ours_scalar::<f32>(&mut g, group_name, |x, y, z, _| {
            if absolute {
                tn::turbulence3([x, y, z], &params)
            } else {
                tn::fbm3([x, y, z], &params)
            }
        });
        ours_scalar::<f64>(&mut g, group_name, |x, y, z, _| {
            if absolute {
                tn::turbulence3([x, y, z], &params)
            } else {
                tn::fbm3([x, y, z], &params)
            }
        });
        if absolute {
            ours_batch::<f32>(
                &mut g,
                "turbulence8 bandlimited w=1e-3",
                full,
                |p, r, out| {
                    let fps = vec![1e-3f32; r.len()];
                    tn::turbulence3_bandlimited_batch(
                        &p.xs[r.clone()],
                        &p.ys[r.clone()],
                        &p.zs[r],
                        &fps,
                        &params,
                        out,
                    )
                },
            );
            ours_batch::<f32>(&mut g, "turbulence4d8", full, |p, r, out| {
                tn::turbulence4_batch(
                    &p.xs[r.clone()],
                    &p.ys[r.clone()],
                    &p.zs[r.clone()],
                    &p.ts[r],
                    &params,
                    out,
                )
            });
        }
        g.bench_function(format!("simdnoise f32 {group_name}"), |b| {
            b.iter(|| {
                let (v, _, _) = if absolute {
                    simdnoise::NoiseBuilder::turbulence_3d_offset(0.0, SIDE, 0.0, SIDE, Z as f32, 1)
                        .with_freq(SPACING as f32)
                        .with_octaves(8)
                        .generate()
                } else {
                    simdnoise::NoiseBuilder::fbm_3d_offset(0.0, SIDE, 0.0, SIDE, Z as f32, 1)
                        .with_freq(SPACING as f32)
                        .with_octaves(8)
                        .generate()
                };
                black_box(v)
            })
        });
        // FastNoise Lite and noise-rs have no Σ|n| turbulence; their 8-octave
        // FBm has the same cost structure (8 noise evaluations a sample).
        let fnl = fastnoise(Some(8));
        let p32 = plane::<f32>();
        let mut out32 = vec![0.0f32; full];
        g.bench_function("fastnoise-lite f32 fbm8", |b| {
            b.iter(|| {
                for (i, o) in out32.iter_mut().enumerate() {
                    *o = fnl.get_noise_3d(p32.xs[i], p32.ys[i], p32.zs[i]);
                }
                black_box(&out32);
            })
        });
        let fbm = Fbm::<Perlin>::new(0).set_octaves(8);
        let p64 = plane::<f64>();
        let mut out64 = vec![0.0f64; full];
        g.bench_function("noise-rs f64 fbm8", |b| {
            b.iter(|| {
                for (i, o) in out64.iter_mut().enumerate() {
                    *o = fbm.get([p64.xs[i], p64.ys[i], p64.zs[i]]);
                }
                black_box(&out64);
            })
        });
        g.finish();
    }
}

/// Points of the "bases" batch.
const BASIS_BATCH: usize = 1024;

/// `n` points scattered over [-64, 64) (a fixed SplitMix64 stream), so every
/// lane falls in a different lattice cell, as on a textured surface.
fn scattered<R: Real>(n: usize, seed: u64) -> Vec<R> {
    let mut state = seed;
    (0..n)
        .map(|_| {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            let unit = (z >> 11) as f64 / (1u64 << 53) as f64;
            R::from_f64(unit * 128.0 - 64.0)
        })
        .collect()
}

/// `bases/{basis} {3d|4d} {f32|f64}`: one 1024-point batch of each basis.
fn bench_bases_for<R: Real>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
) {
    let (xs, ys, zs, ts) = (
        scattered::<R>(BASIS_BATCH, 1),
        scattered::<R>(BASIS_BATCH, 2),
        scattered::<R>(BASIS_BATCH, 3),
        scattered::<R>(BASIS_BATCH, 4),
    );
    let mut out = vec![R::ZERO; BASIS_BATCH];
    for basis in NoiseBasis::ALL {
        g.bench_function(format!("{} 3d {}", basis.name(), R::NAME), |b| {
            b.iter(|| {
                tn::basis_noise3_batch(basis, &xs, &ys, &zs, &mut out);
                black_box(&out);
            })
        });
        if basis == NoiseBasis::ValueCubic {
            continue; // 4D value-cubic is 4D value-linear (basis_noise4)
        }
        g.bench_function(format!("{} 4d {}", basis.name(), R::NAME), |b| {
            b.iter(|| {
                tn::basis_noise4_batch(basis, &xs, &ys, &zs, &ts, &mut out);
                black_box(&out);
            })
        });
    }
}

fn bench_bases(c: &mut Criterion) {
    let mut g = c.benchmark_group("bases");
    g.throughput(Throughput::Elements(BASIS_BATCH as u64));
    bench_bases_for::<f32>(&mut g);
    bench_bases_for::<f64>(&mut g);
    g.finish();
}

/// `split/…`: the far-origin (split) batch forms against the plain ones
/// on the same 1024 f32 offsets, the origin at 1e9 (`noise::split`): what
/// a world-space texture far from the origin pays for an exact lattice.
fn bench_split(c: &mut Criterion) {
    let mut g = c.benchmark_group("split");
    g.throughput(Throughput::Elements(BASIS_BATCH as u64));
    let (xs, ys, zs) = (
        scattered::<f32>(BASIS_BATCH, 1),
        scattered::<f32>(BASIS_BATCH, 2),
        scattered::<f32>(BASIS_BATCH, 3),
    );
    let origin = [1e9 + 0.25, 3.0, -2e9 + 0.5].map(tn::ExactCoordinate::new);
    let lanes = tn::SplitLanes {
        offsets: [&xs[..], &ys[..], &zs[..]],
        footprints: None,
    };
    let mut out = vec![0.0f32; BASIS_BATCH];
    for basis in NoiseBasis::ALL {
        g.bench_function(format!("{} 3d plain", basis.name()), |b| {
            b.iter(|| {
                tn::basis_noise3_batch(basis, &xs, &ys, &zs, &mut out);
                black_box(&out);
            })
        });
        g.bench_function(format!("{} 3d split", basis.name()), |b| {
            b.iter(|| {
                tn::basis_noise3_split_batch(basis, &origin, &lanes, &mut out);
                black_box(&out);
            })
        });
    }
    let params = tn::FractalParams {
        max_octaves: 5,
        ..tn::FractalParams::default()
    };
    g.bench_function("fbm5 plain", |b| {
        b.iter(|| {
            tn::fbm3_batch(&xs, &ys, &zs, &params, &mut out);
            black_box(&out);
        })
    });
    g.bench_function("fbm5 split", |b| {
        b.iter(|| {
            tn::fractal3_split_batch(&origin, &lanes, false, &params, &mut out);
            black_box(&out);
        })
    });
    g.finish();
}

/// `lattice/…`: the long-period lattice (`NoiseLattice::Long`, the cell
/// mod 2^32 hashed) against Perlin's permutation on the same 1024 f32
/// points, for each basis in 3D, 8-octave turbulence, and the split (far
/// origin) noise and fBm at 1e9: what `--noise-lattice long` costs.
fn bench_lattice(c: &mut Criterion) {
    let mut g = c.benchmark_group("lattice");
    g.throughput(Throughput::Elements(BASIS_BATCH as u64));
    let (xs, ys, zs) = (
        scattered::<f32>(BASIS_BATCH, 1),
        scattered::<f32>(BASIS_BATCH, 2),
        scattered::<f32>(BASIS_BATCH, 3),
    );
    let mut out = vec![0.0f32; BASIS_BATCH];
    let origin = [1e9 + 0.25, 3.0, -2e9 + 0.5].map(tn::ExactCoordinate::new);
    let lanes = tn::SplitLanes {
        offsets: [&xs[..], &ys[..], &zs[..]],
        footprints: None,
    };
    for lattice in tn::NoiseLattice::ALL {
        let name = lattice.name();
        for basis in NoiseBasis::ALL {
            g.bench_function(format!("{} 3d {name}", basis.name()), |b| {
                b.iter(|| {
                    tn::basis_noise3_on_batch(lattice, basis, &xs, &ys, &zs, &mut out);
                    black_box(&out);
                })
            });
        }
        let params = FractalParams {
            max_octaves: 8,
            lattice,
            ..FractalParams::default()
        };
        g.bench_function(format!("turbulence8 {name}"), |b| {
            b.iter(|| {
                tn::turbulence3_batch(&xs, &ys, &zs, &params, &mut out);
                black_box(&out);
            })
        });
        let basis = NoiseBasis::GradientQuintic;
        g.bench_function(format!("gradient-quintic 3d split {name}"), |b| {
            b.iter(|| {
                tn::basis_noise3_split_on_batch(lattice, basis, &origin, &lanes, &mut out);
                black_box(&out);
            })
        });
        let fbm5 = FractalParams {
            max_octaves: 5,
            ..params
        };
        g.bench_function(format!("fbm5 split {name}"), |b| {
            b.iter(|| {
                tn::fractal3_split_batch(&origin, &lanes, false, &fbm5, &mut out);
                black_box(&out);
            })
        });
    }
    g.finish();
}

/// 3D cellular F1 and F2 (Euclidean, jitter 1) against FastNoise Lite's
/// cellular `Distance` and `Distance2` (Euclidean, its default jitter 1),
/// on the same plane at frequency 1.
fn bench_cellular(c: &mut Criterion) {
    let mut g = c.benchmark_group("cellular3");
    g.throughput(Throughput::Elements((SIDE * SIDE) as u64));
    g.sample_size(20);
    let full = SIDE * SIDE;
    let jitter = vec![1.0f32; full];
    for (name, feature) in [("f1", CellFeature::F1), ("f2", CellFeature::F2)] {
        for lanes in [full, 64] {
            let jitter = &jitter;
            ours_batch::<f32>(&mut g, name, lanes, move |p, r, out| {
                let j = &jitter[r.clone()];
                tn::cellular3_batch(
                    &p.xs[r.clone()],
                    &p.ys[r.clone()],
                    &p.zs[r],
                    j,
                    CellMetric::Euclidean,
                    feature,
                    out,
                )
            });
        }
    }
    ours_scalar::<f32>(&mut g, "f1", |x, y, z, _| {
        tn::cellular([x, y, z], 1.0, CellMetric::Euclidean).f1
    });
    let plane32 = plane::<f32>();
    let mut out32 = vec![0.0f32; full];
    for (name, returned) in [
        ("f1", CellularReturnType::Distance),
        ("f2", CellularReturnType::Distance2),
    ] {
        let mut fnl = FastNoiseLite::new();
        fnl.set_noise_type(Some(NoiseType::Cellular));
        fnl.set_frequency(Some(1.0));
        fnl.set_cellular_distance_function(Some(CellularDistanceFunction::Euclidean));
        fnl.set_cellular_return_type(Some(returned));
        g.bench_function(format!("fastnoise-lite f32 cellular {name}"), |b| {
            b.iter(|| {
                for (i, o) in out32.iter_mut().enumerate() {
                    *o = fnl.get_noise_3d(plane32.xs[i], plane32.ys[i], plane32.zs[i]);
                }
                black_box(&out32);
            })
        });
    }
    g.finish();
}

/// Ridged multifractal against turbulence at equal octaves (8; f32 batch,
/// footprint 0), and the controlled turbulence (per-sample octaves,
/// lacunarity, gain) against the fixed one.
fn bench_multifractal(c: &mut Criterion) {
    let mut g = c.benchmark_group("multifractal8");
    g.throughput(Throughput::Elements((SIDE * SIDE) as u64));
    g.sample_size(20);
    let full = SIDE * SIDE;
    let fixed = FractalParams {
        max_octaves: 8,
        ..FractalParams::default()
    };
    ours_batch::<f32>(&mut g, "turbulence8", 64, |p, r, out| {
        tn::turbulence3_batch(&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r], &fixed, out)
    });
    let column = |x: f32| vec![x; full];
    let (octaves, lacunarity, gain, offset, footprint) = (
        column(8.0),
        column(2.0),
        column(0.5),
        column(1.0),
        column(0.0),
    );
    for kind in [tn::FractalKind::Turbulence, tn::FractalKind::Ridged] {
        let name = format!("{} controlled", kind.name());
        let (o, l, gn, of, fp) = (&octaves, &lacunarity, &gain, &offset, &footprint);
        ours_batch::<f32>(&mut g, &name, 64, move |p, r, out| {
            tn::controlled_fractal3_batch(
                kind,
                &p.xs[r.clone()],
                &p.ys[r.clone()],
                &p.zs[r.clone()],
                &o[r.clone()],
                &l[r.clone()],
                &gn[r.clone()],
                &of[r.clone()],
                &fp[r],
                out,
            )
        });
    }
    g.finish();
}

/// Periodic noise against plain noise (f32 batch, 64-lane calls as the
/// VM makes them; period 16 per axis, so the bench plane's 16 units cross
/// the wrap), and periodic turbulence against turbulence at 8 octaves.
/// The "p12" rows take period 12, which is not a power of two (the
/// kernel's general remainder, not the cell's low bits).
fn bench_periodic(c: &mut Criterion) {
    let mut g = c.benchmark_group("periodic");
    g.throughput(Throughput::Elements((SIDE * SIDE) as u64));
    g.sample_size(20);
    let params = FractalParams {
        max_octaves: 8,
        ..FractalParams::default()
    };
    ours_batch::<f32>(&mut g, "noise3", 64, |p, r, out| {
        tn::improved_noise3_batch(&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r], out)
    });
    ours_batch::<f32>(&mut g, "turbulence8", 64, |p, r, out| {
        tn::turbulence3_batch(&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r], &params, out)
    });
    for (suffix, period) in [("", 16.0f32), (" p12", 12.0)] {
        let q = vec![period; SIDE * SIDE];
        let q = &q;
        ours_batch::<f32>(&mut g, &format!("pnoise3{suffix}"), 64, move |p, r, out| {
            let periods = [&q[r.clone()], &q[r.clone()], &q[r.clone()]];
            tn::periodic_noise3_batch([&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r]], periods, out)
        });
        ours_batch::<f32>(
            &mut g,
            &format!("pturbulence8{suffix}"),
            64,
            move |p, r, out| {
                let periods = [&q[r.clone()], &q[r.clone()], &q[r.clone()]];
                let points = [&p.xs[r.clone()], &p.ys[r.clone()], &p.zs[r]];
                tn::periodic_fractal3_batch(points, periods, None, &params, true, out)
            },
        );
    }
    g.finish();
}

criterion_group!(
    benches,
    bench_lattice,
    bench_periodic,
    bench_noise3,
    bench_noise4,
    bench_fractals,
    bench_bases,
    bench_split,
    bench_cellular,
    bench_multifractal
);
criterion_main!(benches);
