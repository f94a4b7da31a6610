//! Edit-to-frame latency of `texl preview` (a harness, not a timed test):
//! the preview of a copy of `examples/marble.texl` on the built-in scene at
//! the preview's default size and quality; the script is rewritten on disk
//! (a different `stripes` default each time) and the time from the write
//! to the pushed frame is taken from the page's event stream, for the
//! first (coarse) frame and the refined one. Goal: first frame within
//! 150 ms p95 on two cores.
//!
//! `cargo bench --bench preview_latency` (`-- --edits N`, default 25).

#[path = "../tests/preview_client/mod.rs"]
mod preview_client;

use preview_client::{Preview, scratch_directory};
use std::time::{Duration, Instant};

const WAIT: Duration = Duration::from_secs(120);

fn percentile(sorted: &[f64], fraction: f64) -> f64 {
    let index = ((sorted.len() as f64 - 1.0) * fraction).round() as usize;
    sorted[index.min(sorted.len() - 1)]
}

fn summary(name: &str, mut millis: Vec<f64>) {
    millis.sort_by(f64::total_cmp);
    println!(
        "{name:<28} p50 {:7.1} ms   p95 {:7.1} ms   min {:7.1}   max {:7.1}   (n = {})",
        percentile(&millis, 0.5),
        percentile(&millis, 0.95),
        millis[0],
        millis[millis.len() - 1],
        millis.len()
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let edits: usize = args
        .iter()
        .position(|arg| arg == "--edits")
        .and_then(|index| args.get(index + 1))
        .and_then(|value| value.parse().ok())
        .unwrap_or(25);
    let directory = scratch_directory("latency");
    let marble =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/marble.texl"))
            .expect("examples/marble.texl");
    let script = directory.join("marble.texl");
    std::fs::write(&script, &marble).unwrap();
    let preview = Preview::start(&directory, "marble.texl", &[]);
    let mut events = preview.events();
    let warm_up = events.next_refined_frame(WAIT).expect("the first frame");
    let mut generation = warm_up.data["generation"].as_u64().unwrap();
    println!(
        "texl preview at {}x{} (the default), default quality; {edits} edits of marble.texl",
        warm_up.data["full_width"], warm_up.data["full_height"]
    );

    let (mut first_frames, mut refined_frames, mut first_renders) =
        (Vec::new(), Vec::new(), Vec::new());
    for edit in 0..edits {
        // Quiet between edits, so each is measured alone.
        std::thread::sleep(Duration::from_millis(300));
        let stripes = format!("stripes: float = {:.2}", 2.0 + 0.05 * (edit % 20) as f64);
        let text = marble.replacen("stripes: float = 2.5", &stripes, 1);
        let written = Instant::now();
        std::fs::write(&script, text).unwrap();
        let mut first_seen = None;
        loop {
            let event = events
                .next_named("frame", WAIT)
                .expect("a frame after the edit");
            if event.data["generation"].as_u64().unwrap() <= generation {
                continue;
            }
            let elapsed = written.elapsed().as_secs_f64() * 1e3;
            if first_seen.is_none() {
                first_seen = Some(elapsed);
                first_renders.push(event.data["millis"].as_f64().unwrap());
            }
            if event.data["refined"] == true {
                generation = event.data["generation"].as_u64().unwrap();
                refined_frames.push(elapsed);
                break;
            }
        }
        first_frames.push(first_seen.unwrap());
    }
    summary("edit → first frame", first_frames);
    summary("edit → refined frame", refined_frames);
    summary("first pass render alone", first_renders);
}
