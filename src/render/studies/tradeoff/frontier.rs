//! What the measured points say across knobs: the time each series needs
//! to reach a PSNR level ([`time_to_level`]), and the settings no other
//! setting beats on both time and PSNR ([`pareto_front`]).
//!
//! Both work on plain (seconds, PSNR) points, so they are tested on
//! synthetic series; [`run_series`] and [`run_front`] read them off a
//! [`TradeoffRun`].

use super::run::{KnobOutcome, MeasuredRender, TradeoffRun};

/// One measured setting: its render time and PSNR against the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub seconds: f64,
    pub psnr_db: f64,
}

/// When a series first reaches a PSNR level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeToLevel {
    /// At a measured setting (its index in the series).
    Measured {
        seconds: f64,
        setting: usize,
    },
    /// Between the consecutive settings `from` and `to`, interpolated.
    Interpolated {
        seconds: f64,
        from: usize,
        to: usize,
    },
    NotReached,
}

impl TimeToLevel {
    pub fn seconds(&self) -> Option<f64> {
        match *self {
            TimeToLevel::Measured { seconds, .. } | TimeToLevel::Interpolated { seconds, .. } => {
                Some(seconds)
            }
            TimeToLevel::NotReached => None,
        }
    }
}

/// The least time at which `series` reaches `level_db`: the cheapest point
/// with PSNR ≥ the level on the curve through its settings in order,
/// linear in PSNR against log time between consecutive settings (PSNR
/// rises by a fixed number of dB per doubling of samples, so that is the
/// shape the spp series has). A measured point beats an interpolated one
/// of equal time; a segment with an infinite PSNR end (a render identical
/// to the reference) has no interpolated crossing, only its ends.
pub fn time_to_level(series: &[Point], level_db: f64) -> TimeToLevel {
    let mut best = TimeToLevel::NotReached;
    let mut consider = |candidate: TimeToLevel| {
        let beats = match (candidate.seconds(), best.seconds()) {
            (Some(new), Some(old)) => new < old,
            (Some(_), None) => true,
            (None, _) => false,
        };
        if beats {
            best = candidate;
        }
    };
    for (setting, point) in series.iter().enumerate() {
        if point.psnr_db >= level_db {
            consider(TimeToLevel::Measured {
                seconds: point.seconds,
                setting,
            });
        }
    }
    for (from, pair) in series.windows(2).enumerate() {
        let (a, b) = (pair[0], pair[1]);
        let finite = a.psnr_db.is_finite() && b.psnr_db.is_finite();
        let crosses = a.psnr_db.min(b.psnr_db) < level_db && level_db < a.psnr_db.max(b.psnr_db);
        if finite && crosses {
            let fraction = (level_db - a.psnr_db) / (b.psnr_db - a.psnr_db);
            let (ta, tb) = (a.seconds.max(1e-12), b.seconds.max(1e-12));
            consider(TimeToLevel::Interpolated {
                seconds: ta * (tb / ta).powf(fraction),
                from,
                to: from + 1,
            });
        }
    }
    best
}

/// The indices of the points no other point dominates (as fast or faster
/// and as accurate or more, better in one), by time then PSNR descending.
/// Points equal in both are kept together; a NaN PSNR is never on it.
pub fn pareto_front(points: &[Point]) -> Vec<usize> {
    let dominates = |p: &Point, q: &Point| {
        p.seconds <= q.seconds
            && p.psnr_db >= q.psnr_db
            && (p.seconds < q.seconds || p.psnr_db > q.psnr_db)
    };
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&index| {
            let point = &points[index];
            !point.psnr_db.is_nan() && !points.iter().any(|other| dominates(other, point))
        })
        .collect();
    front.sort_by(|&a, &b| {
        points[a]
            .seconds
            .total_cmp(&points[b].seconds)
            .then(points[b].psnr_db.total_cmp(&points[a].psnr_db))
    });
    front
}

/// The PSNR levels of a study's time-to-level table: five multiples of
/// 5 dB ending at the highest one a finite PSNR of `points` reaches (so
/// the last is reached by something and the first by nearly everything).
pub fn psnr_levels(points: impl Iterator<Item = f64>) -> Vec<f64> {
    let best = points
        .filter(|psnr| psnr.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !best.is_finite() {
        return Vec::new();
    }
    let top = (best / 5.0).floor() * 5.0;
    (0..5)
        .rev()
        .map(|step| top - 5.0 * step as f64)
        .filter(|&level| level > 0.0)
        .collect()
}

fn point_of(render: &MeasuredRender) -> Point {
    Point {
        seconds: render.time.as_secs_f64(),
        psnr_db: render.error.psnr_db,
    }
}

/// Each measured knob's renders in setting order.
pub fn run_series(run: &TradeoffRun) -> Vec<(&'static str, &[MeasuredRender])> {
    run.knobs
        .iter()
        .filter_map(|result| match &result.outcome {
            KnobOutcome::Measured(renders) => Some((result.knob.name, renders.as_slice())),
            KnobOutcome::Skipped(_) => None,
        })
        .collect()
}

/// The study's time-to-level table: its levels, then per measured knob
/// the time to each. The levels span the fixed-spp series' PSNRs (every
/// knob's when it was not measured): a setting near the reference (the
/// `best` preset against a quick study's 64-spp reference) would otherwise
/// push them past what anything else reaches.
pub fn run_time_to_levels(run: &TradeoffRun) -> (Vec<f64>, Vec<(&'static str, Vec<TimeToLevel>)>) {
    let series = run_series(run);
    let spp: Vec<_> = series.iter().filter(|(name, _)| *name == "spp").collect();
    let level_series = if spp.is_empty() {
        series.iter().collect()
    } else {
        spp
    };
    let levels = psnr_levels(
        level_series
            .iter()
            .flat_map(|(_, renders)| renders.iter().map(|render| render.error.psnr_db)),
    );
    let rows = series
        .iter()
        .map(|(name, renders)| {
            let points: Vec<Point> = renders.iter().map(point_of).collect();
            let times = levels
                .iter()
                .map(|&level| time_to_level(&points, level))
                .collect();
            (*name, times)
        })
        .collect();
    (levels, rows)
}

/// The study's Pareto front over every knob's renders, the baseline (one
/// render, shared by the knobs) counted once, by time.
pub fn run_front(run: &TradeoffRun) -> Vec<&MeasuredRender> {
    let mut renders: Vec<&MeasuredRender> = Vec::new();
    for (_, series) in run_series(run) {
        for render in series {
            if !(render.is_baseline && renders.iter().any(|seen| seen.is_baseline)) {
                renders.push(render);
            }
        }
    }
    let points: Vec<Point> = renders.iter().map(|render| point_of(render)).collect();
    pareto_front(&points)
        .into_iter()
        .map(|index| renders[index])
        .collect()
}
