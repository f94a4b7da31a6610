//! `texl eval --points --precision f64` on a script returning `noise(P)`
//! reproduces Perlin's reference (the golden CSV generated from the Java
//! reference, `tests/golden/`) within 1e-12 through the whole language:
//! checker, lowering, passes, emitter and VM.

use std::process::Command;

#[test]
fn eval_of_noise_matches_the_java_reference() {
    let dir = std::env::temp_dir().join(format!("texl_eval_golden_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let script = dir.join("noise.texl");
    std::fs::write(&script, "texture n() -> float { noise(P) }\n").unwrap();
    let golden = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/improved_noise3.csv"),
    )
    .unwrap();
    let mut lines = golden.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (cx, cy, cz, cw) = (column("x"), column("y"), column("z"), column("wrapped"));
    let mut points = String::from("x,y,z\n");
    let mut expected = Vec::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        points.push_str(&format!("{},{},{}\n", cells[cx], cells[cy], cells[cz]));
        expected.push(cells[cw].parse::<f64>().unwrap());
    }
    let points_path = dir.join("points.csv");
    std::fs::write(&points_path, points).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args([
            "eval",
            script.to_str().unwrap(),
            "--points",
            points_path.to_str().unwrap(),
        ])
        .args(["--precision", "f64"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8(output.stdout).unwrap();
    let mut rows = stdout.lines();
    assert_eq!(rows.next(), Some("x,y,z,value"));
    let mut count = 0;
    for (row, want) in rows.zip(&expected) {
        let got: f64 = row.rsplit(',').next().unwrap().parse().unwrap();
        assert!(
            (got - want).abs() <= 1e-12 || (got.is_nan() && want.is_nan()),
            "row {row}: expected {want}"
        );
        count += 1;
    }
    assert_eq!(count, expected.len());
    assert!(count > 1000);
}

#[test]
fn unknown_set_names_list_the_real_parameters() {
    let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/marble.texl");
    let output = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args([
            "eval",
            examples.to_str().unwrap(),
            "--at",
            "0,0,0",
            "--set",
            "scal=2",
        ])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&output.stderr).contains(
            "unknown parameter `scal`; the texture's parameters are: scale, stripes, veins"
        )
    );
}
