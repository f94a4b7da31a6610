//! `texl noise`: the README's first command until the renderer lands.
#![allow(clippy::approx_constant)] // 3.14 is the reference's anchor point, not π.

use std::process::Command;

fn texl_noise(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_texl"))
        .arg("noise")
        .args(args)
        .output()
        .expect("run texl");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).trim().to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn prints_the_reference_value_with_round_trip_precision() {
    let (ok, stdout, _) = texl_noise(&["--at", "3.14,42,7"]);
    assert!(ok);
    assert_eq!(stdout, "0.13691995878400012");
    let (ok, stdout, _) = texl_noise(&["--at", "3.14,42,7", "--precision", "f32"]);
    assert!(ok);
    assert_eq!(
        stdout.parse::<f32>().unwrap(),
        texl::noise::improved_noise3(3.14f32, 42.0, 7.0)
    );
}

#[test]
fn every_kind_matches_the_library() {
    use texl::noise::*;
    let params = FractalParams {
        max_octaves: 5,
        ..FractalParams::default()
    };
    let p = [-1.5, 2.25, 0.3];
    let cases: [(&[&str], f64); 6] = [
        (
            &["--kind", "value-linear"],
            value_noise3_linear(p[0], p[1], p[2]),
        ),
        (
            &["--kind", "value-cubic"],
            value_noise3_cubic(p[0], p[1], p[2]),
        ),
        (
            &["--kind", "turbulence", "--octaves", "5"],
            turbulence3(p, &params),
        ),
        (
            &["--kind", "fbm", "--octaves", "5", "--footprint", "0.01"],
            fbm3_bandlimited(p, 0.01, &params),
        ),
        (&["--time", "0.7"], improved_noise4(p[0], p[1], p[2], 0.7)),
        (
            &["--kind", "turbulence", "--octaves", "5", "--time", "0.7"],
            turbulence4(p, 0.7, &params),
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["--at", "-1.5,2.25,0.3"];
        args.extend_from_slice(extra);
        let (ok, stdout, stderr) = texl_noise(&args);
        assert!(ok, "{args:?}: {stderr}");
        assert_eq!(stdout.parse::<f64>().unwrap(), expected, "{args:?}");
    }
}

#[test]
fn bad_input_is_a_usage_error() {
    let (ok, _, stderr) = texl_noise(&["--at", "1,2"]);
    assert!(!ok);
    assert!(stderr.contains("x,y,z"), "{stderr}");
    let (ok, _, stderr) = texl_noise(&["--at", "1,2,3", "--footprint", "0.1"]);
    assert!(!ok);
    assert!(stderr.contains("--footprint"), "{stderr}");
}

/// `--noise-lattice long` evaluates on the long lattice, far from the
/// origin too (the cell is exact in f64 at 3e9), and is not Perlin's.
#[test]
fn the_noise_lattice_flag_picks_the_long_lattice() {
    use texl::noise::*;
    let p = [3e9 + 0.375, -2.25, 0.3];
    let at = "3000000000.375,-2.25,0.3";
    let (ok, stdout, stderr) = texl_noise(&["--at", at, "--noise-lattice", "long"]);
    assert!(ok, "{stderr}");
    let long = basis_noise3_on(
        NoiseLattice::Long,
        NoiseBasis::GradientQuintic,
        p[0],
        p[1],
        p[2],
    );
    assert_eq!(stdout.parse::<f64>().unwrap(), long);
    let (ok, stdout, _) = texl_noise(&["--at", at, "--kind", "fbm", "--noise-lattice", "long"]);
    assert!(ok);
    let params = FractalParams {
        lattice: NoiseLattice::Long,
        ..FractalParams::default()
    };
    assert_eq!(stdout.parse::<f64>().unwrap(), fbm3(p, &params));
    let (ok, perlin, _) = texl_noise(&["--at", at]);
    assert!(ok);
    assert_ne!(perlin.parse::<f64>().unwrap(), long);
    let (ok, _, stderr) = texl_noise(&["--at", at, "--noise-lattice", "short"]);
    assert!(!ok);
    assert!(
        stderr.contains("perlin") && stderr.contains("long"),
        "{stderr}"
    );
}
