//! Compile time of a long straight-line script: `compile_source` (check,
//! lower, optimise, emit) of a texture that is a chain of n `let`s, each
//! reading the one before (`let v{i} = v{i-1} * 1.0001 + P.y;`), for n =
//! 1k, 2k, 4k and 20k. The optimiser must stay near-linear in n (dead-code
//! elimination once marked one link of such a chain per sweep).
//!
//! Run: `cargo bench --profile ci --bench compile -- --warm-up-time 1 --measurement-time 5 --noplot`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use texl::check::MemoryLoader;
use texl::vm::compile_source;

/// The chain of `n` lets.
fn let_chain(n: usize) -> String {
    let mut source = String::from("texture t() -> float {\n    let v0 = P.x;\n");
    for i in 1..=n {
        source += &format!("    let v{i} = v{} * 1.0001 + P.y;\n", i - 1);
    }
    source + &format!("    v{n}\n}}\n")
}

fn compile_let_chains(c: &mut Criterion) {
    let mut group = c.benchmark_group("compile/let_chain");
    group.sample_size(10);
    for n in [1_000, 2_000, 4_000, 20_000] {
        let source = let_chain(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &source, |b, source| {
            b.iter(|| {
                compile_source("chain.texl", black_box(source), &MemoryLoader::new(), None)
                    .expect("the chain compiles")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, compile_let_chains);
criterion_main!(benches);
