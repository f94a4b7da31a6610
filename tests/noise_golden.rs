//! Every row of tests/golden/improved_noise3.csv, produced by Perlin's Java
//! reference (tests/golden/ImprovedNoise.java, see tests/golden/README.md):
//! f64 within 1e-12 (in fact exactly equal), f32 at the f32-rounded point
//! within 1e-5, scalar and batch.
#![allow(clippy::approx_constant)] // 3.14 is the reference's anchor point, not π.

use texl::noise::{improved_noise3, improved_noise3_batch};

struct GoldenRow {
    point: [f64; 3],
    reference: f64,
    wrapped: f64,
    point_f32: [f32; 3],
    wrapped_at_f32_point: f64,
}

fn golden_rows() -> Vec<GoldenRow> {
    let text = include_str!("golden/improved_noise3.csv");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("x,y,z,reference,wrapped,x32,y32,z32,wrapped32")
    );
    lines
        .map(|line| {
            let f: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
            assert_eq!(f.len(), 9, "bad golden row {line}");
            GoldenRow {
                point: [f[0], f[1], f[2]],
                reference: f[3],
                wrapped: f[4],
                point_f32: [f[5] as f32, f[6] as f32, f[7] as f32],
                wrapped_at_f32_point: f[8],
            }
        })
        .collect()
}

#[test]
fn golden_file_has_thousands_of_rows_and_the_anchor() {
    let rows = golden_rows();
    assert!(rows.len() > 2500, "{} rows", rows.len());
    assert_eq!(rows[0].point, [3.14, 42.0, 7.0]);
    assert_eq!(rows[0].reference, 0.13691995878400012);
    assert_eq!(improved_noise3(3.14f64, 42.0, 7.0), 0.13691995878400012);
}

#[test]
fn f64_matches_the_reference_on_every_row() {
    let rows = golden_rows();
    let mut n_saturated = 0;
    for row in &rows {
        let [x, y, z] = row.point;
        let ours = improved_noise3(x, y, z);
        // Our lattice wrap is the intended behaviour: compare with the
        // reference's wrapped variant everywhere.
        assert!(
            (ours - row.wrapped).abs() <= 1e-12,
            "noise{:?} = {ours}, reference (wrapped) {}",
            row.point,
            row.wrapped
        );
        // It is in fact bit-for-bit the same value (up to the sign of zero).
        assert_eq!(ours, row.wrapped, "not exact at {:?}", row.point);
        if row.reference != row.wrapped {
            // Only where the reference's (int) cast saturates: |floor| ≥ 2^31.
            n_saturated += 1;
            assert!(
                row.point.iter().any(|c| c.floor().abs() >= 2f64.powi(31)),
                "reference and wrapped differ at a small point {:?}",
                row.point
            );
        } else {
            assert_eq!(ours, row.reference);
        }
    }
    // The generator writes large coordinates up to 1e12; some saturate.
    assert!(n_saturated > 50, "only {n_saturated} saturated rows");
}

#[test]
fn f32_matches_the_reference_at_f32_points_on_every_row() {
    for row in golden_rows() {
        let [x, y, z] = row.point_f32;
        let ours = improved_noise3(x, y, z) as f64;
        assert!(
            (ours - row.wrapped_at_f32_point).abs() <= 1e-5,
            "f32 noise{:?} = {ours}, reference {}",
            row.point_f32,
            row.wrapped_at_f32_point
        );
    }
}

#[test]
fn batch_matches_the_reference_on_every_row() {
    let rows = golden_rows();
    let xs: Vec<f64> = rows.iter().map(|r| r.point[0]).collect();
    let ys: Vec<f64> = rows.iter().map(|r| r.point[1]).collect();
    let zs: Vec<f64> = rows.iter().map(|r| r.point[2]).collect();
    let mut out = vec![0.0; rows.len()];
    improved_noise3_batch(&xs, &ys, &zs, &mut out);
    for (row, ours) in rows.iter().zip(&out) {
        assert_eq!(*ours, row.wrapped, "batch at {:?}", row.point);
    }
    let xs: Vec<f32> = rows.iter().map(|r| r.point_f32[0]).collect();
    let ys: Vec<f32> = rows.iter().map(|r| r.point_f32[1]).collect();
    let zs: Vec<f32> = rows.iter().map(|r| r.point_f32[2]).collect();
    let mut out = vec![0.0f32; rows.len()];
    improved_noise3_batch(&xs, &ys, &zs, &mut out);
    for (row, ours) in rows.iter().zip(&out) {
        assert!((*ours as f64 - row.wrapped_at_f32_point).abs() <= 1e-5);
    }
}
