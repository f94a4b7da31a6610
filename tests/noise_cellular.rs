//! Cellular noise, `cellnoise` and `hash` (`texl::noise::cellular`):
//!
//! - golden values from the independent Python implementation
//!   (`tests/golden/cellular.py` → `cellular.csv`): f64 bit for bit, f32
//!   distances within 1e-4 at the f32-rounded points;
//! - properties: F1 ≤ F2; F1 = 0 at a feature point; the id and point are
//!   constant on the segment from a point to its feature point (a Voronoi
//!   cell is star-shaped about its site in all three metrics); `cellnoise`
//!   constant inside an integer cell; F1 is 1-Lipschitz in its metric (the
//!   triangle inequality); partials vs central differences;
//! - the 3D batch equals the scalar form bit for bit on every dispatch path
//!   (the f32 AVX2 kernel included), at extremes too;
//! - the periodic forms: equal at p and p + period bit for bit for dyadic
//!   p, a zero period is the plain form, batch == scalar.

use proptest::prelude::*;
use std::path::Path;
use texl::noise::{
    BatchDispatchPath, CellFeature, CellMetric, Real, cell_noise, cellular, cellular3_batch,
    force_batch_dispatch_path, periodic_cellular, periodic_cellular3_batch, point_hash,
};

struct GoldenRow {
    kind: String,
    dims: usize,
    metric: CellMetric,
    jitter: f64,
    p: [f64; 4],
    values: [f64; 7],
}

fn golden_rows() -> Vec<GoldenRow> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/cellular.csv");
    let text = std::fs::read_to_string(&path).expect("tests/golden/cellular.csv");
    let rows: Vec<GoldenRow> = text
        .lines()
        .skip(1)
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            let float = |i: usize| cells[i].parse::<f64>().expect("a float");
            GoldenRow {
                kind: cells[0].to_string(),
                dims: cells[1].parse().expect("dims"),
                metric: CellMetric::from_index(cells[2].parse().expect("metric")).expect("metric"),
                jitter: float(3),
                p: [float(4), float(5), float(6), float(7)],
                values: std::array::from_fn(|k| float(8 + k)),
            }
        })
        .collect();
    assert!(rows.len() > 3000, "the golden file lost rows");
    rows
}

/// (f1, f2, id, point) at the first `dims` coordinates of `p`.
fn cellular_at<R: Real>(
    dims: usize,
    p: [R; 4],
    jitter: R,
    metric: CellMetric,
) -> (R, R, R, [R; 4]) {
    fn widen<R: Real, const D: usize>(c: texl::noise::Cells<R, D>) -> (R, R, R, [R; 4]) {
        let mut point = [R::ZERO; 4];
        point[..D].copy_from_slice(&c.point);
        (c.f1, c.f2, c.id, point)
    }
    match dims {
        2 => widen(cellular([p[0], p[1]], jitter, metric)),
        3 => widen(cellular([p[0], p[1], p[2]], jitter, metric)),
        _ => widen(cellular(p, jitter, metric)),
    }
}

fn hash_like<R: Real>(kind: &str, dims: usize, p: [R; 4]) -> R {
    let f = if kind == "hash" {
        point_hash_dyn::<R>
    } else {
        cell_noise_dyn::<R>
    };
    f(dims, p)
}

fn cell_noise_dyn<R: Real>(dims: usize, p: [R; 4]) -> R {
    match dims {
        1 => cell_noise([p[0]]),
        2 => cell_noise([p[0], p[1]]),
        3 => cell_noise([p[0], p[1], p[2]]),
        _ => cell_noise(p),
    }
}

fn point_hash_dyn<R: Real>(dims: usize, p: [R; 4]) -> R {
    match dims {
        1 => point_hash([p[0]]),
        2 => point_hash([p[0], p[1]]),
        3 => point_hash([p[0], p[1], p[2]]),
        _ => point_hash(p),
    }
}

#[test]
fn f64_matches_the_python_reference_bit_for_bit() {
    let mut checked = 0;
    for row in golden_rows() {
        if row.kind == "cellular" {
            let (f1, f2, id, point) = cellular_at(row.dims, row.p, row.jitter, row.metric);
            let ours = [f1, f2, id, point[0], point[1], point[2], point[3]];
            for (k, (a, b)) in ours.iter().zip(&row.values).enumerate() {
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "column {k} at {:?} dims {} {:?} jitter {}: {a} vs {b}",
                    row.p,
                    row.dims,
                    row.metric,
                    row.jitter
                );
            }
        } else {
            let ours = hash_like(&row.kind, row.dims, row.p);
            assert_eq!(
                ours.to_bits(),
                row.values[0].to_bits(),
                "{} at {:?}",
                row.kind,
                row.p
            );
        }
        checked += 1;
    }
    assert!(checked > 3000);
}

#[test]
fn f32_distances_match_the_reference_within_1e_4() {
    let mut checked = 0;
    for row in golden_rows() {
        if row.kind != "cellular" || row.p.iter().any(|x| x.abs() > 100.0) {
            continue;
        }
        let p32 = row.p.map(|x| x as f32);
        let (f1, f2, _, _) = cellular_at(row.dims, p32, row.jitter as f32, row.metric);
        // The reference at the f32-rounded point, so only f32 arithmetic differs.
        let p64 = p32.map(f64::from);
        let (r1, r2, _, _) = cellular_at(row.dims, p64, f64::from(row.jitter as f32), row.metric);
        assert!((f64::from(f1) - r1).abs() < 1e-4, "F1 at {:?}", row.p);
        assert!((f64::from(f2) - r2).abs() < 1e-4, "F2 at {:?}", row.p);
        checked += 1;
    }
    assert!(checked > 1000);
}

#[test]
fn hash_and_cellnoise_agree_between_f32_and_f64() {
    for row in golden_rows() {
        if row.kind == "cellular" {
            continue;
        }
        let p32 = row.p.map(|x| x as f32);
        let p64 = p32.map(f64::from);
        let a = hash_like::<f32>(&row.kind, row.dims, p32);
        let b = hash_like::<f64>(&row.kind, row.dims, p64);
        assert_eq!(f64::from(a), b, "{} at {:?}", row.kind, row.p);
    }
}

fn metric_distance(metric: CellMetric, a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    match metric {
        CellMetric::Euclidean => (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
        CellMetric::Manhattan => d[0].abs() + d[1].abs() + d[2].abs(),
        CellMetric::Chebyshev => d[0].abs().max(d[1].abs()).max(d[2].abs()),
    }
}

fn any_metric() -> impl Strategy<Value = CellMetric> {
    prop::sample::select(CellMetric::ALL.to_vec())
}

fn point3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-50.0f64..50.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn f1_is_at_most_f2(p in point3(), jitter in 0.0f64..=1.0, metric in any_metric()) {
        let c = cellular(p, jitter, metric);
        prop_assert!(c.f1 >= 0.0 && c.f1 <= c.f2, "{} {}", c.f1, c.f2);
        let c2 = cellular([p[0], p[1]], jitter, metric);
        prop_assert!(c2.f1 <= c2.f2);
        let c4 = cellular([p[0], p[1], p[2], p[0] - p[1]], jitter, metric);
        prop_assert!(c4.f1 <= c4.f2);
    }

    #[test]
    fn f1_is_zero_at_a_feature_point(p in point3(), jitter in 0.0f64..=1.0, metric in any_metric()) {
        let q = cellular(p, jitter, metric).point;
        let at_q = cellular(q, jitter, metric);
        // q is its cell's corner plus an offset in [0, 1), rounded once:
        // the distance back to it is that rounding, at most an ulp of |q|
        // per axis.
        let scale = 1.0 + q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        prop_assert!(at_q.f1 <= 4.0 * f64::EPSILON * scale, "{}", at_q.f1);
        prop_assert_eq!(at_q.point, q);
    }

    #[test]
    fn id_and_point_are_constant_towards_the_feature_point(
        p in point3(), jitter in 0.0f64..=1.0, metric in any_metric(), t in 0.01f64..0.99,
    ) {
        let c = cellular(p, jitter, metric);
        let between: [f64; 3] = std::array::from_fn(|a| c.point[a] + t * (p[a] - c.point[a]));
        let d = cellular(between, jitter, metric);
        // Away from a tie (where either cell may win by rounding).
        if c.f2 - c.f1 > 1e-9 {
            prop_assert_eq!(d.id, c.id);
            prop_assert_eq!(d.point, c.point);
        }
    }

    #[test]
    fn cellnoise_is_constant_inside_an_integer_cell(p in point3(), f in prop::array::uniform3(0.0f64..1.0)) {
        let cell = p.map(f64::floor);
        let inside: [f64; 3] = std::array::from_fn(|a| cell[a] + f[a]);
        prop_assert_eq!(cell_noise(inside), cell_noise(p));
        let v = cell_noise(p);
        prop_assert!((0.0..1.0).contains(&v));
    }

    #[test]
    fn f1_obeys_the_triangle_inequality_of_its_metric(
        a in point3(), step in prop::array::uniform3(-0.7f64..0.7),
        jitter in 0.0f64..=1.0, metric in any_metric(),
    ) {
        let b: [f64; 3] = std::array::from_fn(|k| a[k] + step[k]);
        let (fa, fb) = (cellular(a, jitter, metric).f1, cellular(b, jitter, metric).f1);
        prop_assert!((fa - fb).abs() <= metric_distance(metric, a, b) + 1e-12);
    }

    #[test]
    fn distance_partials_match_central_differences(
        p in point3(), jitter in 0.0f64..=1.0, metric in any_metric(),
    ) {
        let h = 1e-6;
        for feature in [CellFeature::F1, CellFeature::F2, CellFeature::Edge] {
            let gradient = cellular(p, jitter, metric).feature_gradient(feature);
            for axis in 0..3 {
                let at = |delta: f64| {
                    let mut q = p;
                    q[axis] += delta;
                    cellular(q, jitter, metric).feature(feature)
                };
                let (minus, centre, plus) = (at(-h), at(0.0), at(h));
                let (backward, forward) = ((centre - minus) / h, (plus - centre) / h);
                // Skip kinks: a cell border, a metric's ridge, F1 = 0.
                if (forward - backward).abs() > 1e-4 {
                    continue;
                }
                let central = (plus - minus) / (2.0 * h);
                prop_assert!(
                    (gradient[axis] - central).abs() < 1e-5,
                    "{feature:?} axis {axis}: {} vs {central}", gradient[axis]
                );
            }
        }
    }
}

#[test]
fn batch_equals_scalar_on_every_dispatch_path() {
    fn check<R: Real>(to_bits: impl Fn(R) -> u64) {
        let n = 203;
        let column = |scale: f64, offset: f64| -> Vec<R> {
            (0..n)
                .map(|i| R::from_f64((i as f64 * scale + offset).sin() * 40.0))
                .collect()
        };
        let (xs, ys, zs) = (column(0.37, 0.1), column(0.91, 2.0), column(1.7, -1.0));
        let mut jitter: Vec<R> = (0..n)
            .map(|i| R::from_f64(i as f64 / n as f64 * 1.2 - 0.1))
            .collect();
        jitter[7] = R::from_f64(f64::NAN);
        let mut xs = xs;
        let mut ys = ys;
        xs[3] = R::from_f64(f64::NAN);
        xs[11] = R::from_f64(f64::INFINITY);
        // Extremes inside the 8-lane chunks: cells past ±2^31 (saturating),
        // past 2^24 (no fraction), tiny and signed-zero coordinates.
        for (l, x) in [
            (16, 3.0e9),
            (17, -3.0e9),
            (18, 1.0e30),
            (19, -2.147_483_648e9),
            (20, 2.0e7),
            (21, 1.0e-30),
            (22, -0.0),
            (23, -1.0e-38),
        ] {
            xs[l] = R::from_f64(x);
            ys[l + 8] = R::from_f64(x);
        }
        for metric in CellMetric::ALL {
            for feature in [
                CellFeature::F1,
                CellFeature::F2,
                CellFeature::Edge,
                CellFeature::Id,
                CellFeature::Point(2),
            ] {
                let mut out = vec![R::ZERO; n];
                cellular3_batch(&xs, &ys, &zs, &jitter, metric, feature, &mut out);
                for l in 0..n {
                    let scalar =
                        cellular([xs[l], ys[l], zs[l]], jitter[l], metric).feature(feature);
                    assert_eq!(
                        to_bits(out[l]),
                        to_bits(scalar),
                        "{metric:?} {feature:?} lane {l}"
                    );
                }
                assert!(
                    out[3].is_nan() && out[11].is_nan(),
                    "non-finite input gives NaN"
                );
            }
        }
    }
    let paths = [
        BatchDispatchPath::Portable,
        BatchDispatchPath::Sse41,
        BatchDispatchPath::Avx2,
        BatchDispatchPath::Avx512Vl,
    ];
    let mut run = 0;
    for path in paths {
        if !force_batch_dispatch_path(Some(path)) {
            eprintln!("dispatch path {} not supported: skipped", path.name());
            continue;
        }
        check::<f32>(|x| u64::from(x.to_bits()));
        check::<f64>(f64::to_bits);
        run += 1;
    }
    assert!(force_batch_dispatch_path(None));
    assert!(run >= 1);
}

/// A dyadic coordinate in [-64, 64) with 8 fraction bits: its sum with an
/// integer period below 2^10 is exact in f32 and f64.
fn dyadic() -> impl Strategy<Value = f64> {
    (-16384i32..16384).prop_map(|k| f64::from(k) / 256.0)
}

fn all_features<const D: usize>(c: &texl::noise::Cells<f64, D>) -> Vec<u64> {
    let mut v = vec![c.f1.to_bits(), c.f2.to_bits(), c.id.to_bits()];
    v.extend(c.f1_gradient.iter().map(|x| x.to_bits()));
    v.extend(c.f2_gradient.iter().map(|x| x.to_bits()));
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// F1, F2, the id and the partials at p and p + k·period are equal
    /// bit for bit (2D, 3D and 4D; k in -2..=2; periods 1..=9 per axis,
    /// fractional periods floored).
    #[test]
    fn periodic_forms_repeat_bit_for_bit(
        p in prop::array::uniform4(dyadic()),
        period in prop::array::uniform4(1u32..10),
        shift in prop::array::uniform4(-2i32..=2),
        jitter in 0.0f64..=1.0,
        metric in any_metric(),
    ) {
        let moved: [f64; 4] = core::array::from_fn(|a| p[a] + f64::from(shift[a]) * f64::from(period[a]));
        let per: [f64; 4] = core::array::from_fn(|a| f64::from(period[a]) + 0.75);
        let two = |q: [f64; 4]| periodic_cellular([q[0], q[1]], [per[0], per[1]], jitter, metric);
        prop_assert_eq!(all_features(&two(p)), all_features(&two(moved)));
        let three = |q: [f64; 4]| periodic_cellular([q[0], q[1], q[2]], [per[0], per[1], per[2]], jitter, metric);
        prop_assert_eq!(all_features(&three(p)), all_features(&three(moved)));
        let four = |q: [f64; 4]| periodic_cellular(q, per, jitter, metric);
        prop_assert_eq!(all_features(&four(p)), all_features(&four(moved)));
        // f32: the same points are exact there too.
        let p32 = p.map(|x| x as f32);
        let m32 = moved.map(|x| x as f32);
        let per32 = per.map(|x| x as f32);
        let a = periodic_cellular([p32[0], p32[1], p32[2]], [per32[0], per32[1], per32[2]], jitter as f32, metric);
        let b = periodic_cellular([m32[0], m32[1], m32[2]], [per32[0], per32[1], per32[2]], jitter as f32, metric);
        prop_assert_eq!((a.f1.to_bits(), a.f2.to_bits(), a.id.to_bits()), (b.f1.to_bits(), b.f2.to_bits(), b.id.to_bits()));
    }

    /// A period below 1 (0, negative, NaN) leaves its axis non-periodic:
    /// with every axis so, the periodic form is the plain one.
    #[test]
    fn periods_below_one_are_the_plain_form(
        p in point3(),
        period in prop::array::uniform3(prop_oneof![Just(f64::NAN), -5.0f64..0.999]),
        jitter in 0.0f64..=1.0,
        metric in any_metric(),
    ) {
        let plain = cellular(p, jitter, metric);
        let periodic = periodic_cellular(p, period, jitter, metric);
        prop_assert_eq!(all_features(&plain), all_features(&periodic));
        prop_assert_eq!(plain.point.map(f64::to_bits), periodic.point.map(f64::to_bits));
    }
}

#[test]
fn periodic_batch_equals_scalar_on_every_dispatch_path() {
    fn check<R: Real>(to_bits: impl Fn(R) -> u64) {
        let n = 77;
        let column = |scale: f64, offset: f64| -> Vec<R> {
            (0..n)
                .map(|i| R::from_f64((i as f64 * scale + offset).sin() * 12.0))
                .collect()
        };
        let p = [column(0.37, 0.1), column(0.91, 2.0), column(1.7, -1.0)];
        // Periods from 0 (not periodic) through 4.5 (floored to 4), with
        // a NaN and a huge one.
        let mut period: [Vec<R>; 3] = core::array::from_fn(|a| {
            (0..n)
                .map(|i| R::from_f64(((i + a) % 10) as f64 * 0.5))
                .collect()
        });
        period[0][5] = R::from_f64(f64::NAN);
        period[1][6] = R::from_f64(1.0e12);
        let jitter = vec![R::from_f64(0.9); n];
        for metric in CellMetric::ALL {
            for feature in [
                CellFeature::F1,
                CellFeature::F2,
                CellFeature::Edge,
                CellFeature::Id,
                CellFeature::Point(0),
            ] {
                let mut out = vec![R::ZERO; n];
                let ps = [p[0].as_slice(), p[1].as_slice(), p[2].as_slice()];
                let pers = [
                    period[0].as_slice(),
                    period[1].as_slice(),
                    period[2].as_slice(),
                ];
                periodic_cellular3_batch(ps, pers, &jitter, metric, feature, &mut out);
                for l in 0..n {
                    let scalar = periodic_cellular(
                        [p[0][l], p[1][l], p[2][l]],
                        [period[0][l], period[1][l], period[2][l]],
                        jitter[l],
                        metric,
                    )
                    .feature(feature);
                    assert_eq!(
                        to_bits(out[l]),
                        to_bits(scalar),
                        "{metric:?} {feature:?} lane {l}"
                    );
                }
            }
        }
    }
    let mut run = 0;
    for path in [BatchDispatchPath::Portable, BatchDispatchPath::Avx2] {
        if !force_batch_dispatch_path(Some(path)) {
            continue;
        }
        check::<f32>(|x| u64::from(x.to_bits()));
        check::<f64>(f64::to_bits);
        run += 1;
    }
    assert!(force_batch_dispatch_path(None));
    assert!(run >= 1);
}
