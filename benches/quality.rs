//! The noise quality knobs, per sample: examples/marble.texl through the VM
//! under each noise basis, with band-limiting off, with the octave cap,
//! and in f64 (what each setting costs; `texl tradeoff` measures
//! what it buys). One thread, 4096 samples on a plane patch with a
//! footprint of 0.004 (about 6 of the 8 octaves kept at the marble's scale
//! of 2.5).
//!
//! Run: `cargo bench --bench quality -- --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use texl::check::FileSystemLoader;
use texl::ir::quality::NoiseQuality;
use texl::ir::specialise::Specialisation;
use texl::lanes::Real;
use texl::noise::NoiseBasis;
use texl::vm::{DEFAULT_LANES, GlobalSlices, Program, compile_source_with_quality};

const SAMPLES: usize = 4096;
const FOOTPRINT: f64 = 0.004;

fn marble(quality: &NoiseQuality) -> Program {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/marble.texl");
    let source = std::fs::read_to_string(path).unwrap();
    let compiled = compile_source_with_quality(path, &source, &FileSystemLoader, None, quality)
        .unwrap_or_else(|error| panic!("{error}"));
    compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap()
}

fn bench_program<R: Real>(c: &mut Criterion, name: &str, program: &Program) {
    let side = (SAMPLES as f64).sqrt() as usize;
    let xs: Vec<R> = (0..SAMPLES)
        .map(|i| R::from_f64((i % side) as f64 * 0.013 - 0.4))
        .collect();
    let ys: Vec<R> = (0..SAMPLES)
        .map(|i| R::from_f64((i / side) as f64 * 0.011 + 0.1))
        .collect();
    let zs: Vec<R> = vec![R::from_f64(0.3); SAMPLES];
    let footprints: Vec<R> = vec![R::from_f64(FOOTPRINT); SAMPLES];
    let globals = GlobalSlices {
        p: [&xs, &ys, &zs],
        footprint: &footprints,
        ..GlobalSlices::empty(SAMPLES)
    };
    let mut outputs = vec![vec![R::ZERO; SAMPLES]; program.output_lane_count()];
    let mut scratch = program.new_scratch::<R, DEFAULT_LANES>();
    let mut group = c.benchmark_group("quality_marble");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function(name, |b| {
        b.iter(|| {
            let mut slices: Vec<&mut [R]> = outputs.iter_mut().map(|o| o.as_mut_slice()).collect();
            program
                .evaluate(&mut scratch, black_box(&globals), &mut slices)
                .unwrap();
        })
    });
    group.finish();
}

fn knobs(c: &mut Criterion) {
    for basis in NoiseBasis::ALL {
        let quality = NoiseQuality {
            basis,
            ..NoiseQuality::DEFAULT
        };
        bench_program::<f32>(c, &format!("{}_f32", basis.name()), &marble(&quality));
    }
    let unfiltered = NoiseQuality {
        band_limit: false,
        ..NoiseQuality::DEFAULT
    };
    bench_program::<f32>(c, "no_band_limit_f32", &marble(&unfiltered));
    let capped = NoiseQuality {
        octave_cap: Some(4),
        ..NoiseQuality::DEFAULT
    };
    bench_program::<f32>(c, "max_octaves_4_f32", &marble(&capped));
    bench_program::<f64>(c, "gradient-quintic_f64", &marble(&NoiseQuality::DEFAULT));
}

criterion_group!(benches, knobs);
criterion_main!(benches);
