//! `texl slice`: the unlit texture on the plane z = Z over [0, scale]²
//! (Watt Figure 8.20a), run as a user runs it.

use std::path::{Path, PathBuf};
use std::process::Command;

fn texl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_texl"))
}

fn scratch_directory(name: &str) -> PathBuf {
    let directory = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).unwrap();
    directory
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// sRGB encoding of a linear value to 8 bits, as the film writes PNGs
/// (IEC 61966-2-1).
fn srgb8(linear: f64) -> u8 {
    let linear = linear.clamp(0.0, 1.0);
    let encoded = if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    };
    (encoded * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

#[test]
fn same_bytes_for_any_thread_count() {
    let directory = scratch_directory("slice_threads");
    let mut images = Vec::new();
    for threads in ["1", "2", "3"] {
        let path = directory.join(format!("marble_{threads}.png"));
        let status = texl()
            .arg("slice")
            .arg(example("marble.texl"))
            .args([
                "--size",
                "67x41",
                "--z",
                "0.3",
                "--scale",
                "2",
                "--threads",
                threads,
            ])
            .arg("-o")
            .arg(&path)
            .status()
            .unwrap();
        assert!(status.success());
        images.push(std::fs::read(&path).unwrap());
    }
    assert_eq!(images[0], images[1]);
    assert_eq!(images[0], images[2]);
    let decoded = image::load_from_memory(&images[0]).unwrap();
    assert_eq!((decoded.width(), decoded.height()), (67, 41));
}

#[test]
fn float_output_is_grey_and_pixels_sample_the_plane() {
    let directory = scratch_directory("slice_grey");
    let script = directory.join("ramp.texl");
    // x / scale across, y / scale up, z and time as given: each visible.
    std::fs::write(
        &script,
        "texture ramp(k: float = 1.0) -> float { k * (0.5 * P.x + 0.25 * P.y) + P.z + time }\n",
    )
    .unwrap();
    let output = directory.join("ramp.png");
    let status = texl()
        .arg("slice")
        .arg(&script)
        .args([
            "--size", "8x4", "--scale", "1", "--z", "0.1", "--time", "0.05",
        ])
        .args(["--set", "k=0.5", "-o"])
        .arg(&output)
        .status()
        .unwrap();
    assert!(status.success());
    let image = image::open(&output).unwrap().to_rgb8();
    for row in 0..4u32 {
        for column in 0..8u32 {
            // Pixel centres; row 0 is the top of the picture, y = scale.
            let x = (column as f64 + 0.5) / 8.0;
            let y = 1.0 - (row as f64 + 0.5) / 4.0;
            let value = 0.5 * (0.5 * x + 0.25 * y) + 0.1 + 0.05;
            let pixel = image.get_pixel(column, row).0;
            assert_eq!(pixel[0], pixel[1]);
            assert_eq!(pixel[1], pixel[2]);
            assert!(
                (pixel[0] as i32 - srgb8(value) as i32).abs() <= 1,
                "pixel ({column}, {row}) is {pixel:?}, expected {} for {value}",
                srgb8(value)
            );
        }
    }
}

#[test]
fn flame_slice_shows_the_colour_output() {
    let directory = scratch_directory("slice_flame");
    let output = directory.join("flame.png");
    let run = texl()
        .arg("slice")
        .arg(example("flame.texl"))
        .args(["--size", "32x32", "--scale", "2", "--time", "0.5", "-o"])
        .arg(&output)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stderr).contains("output `color`"));
    let image = image::open(&output).unwrap().to_rgb8();
    // Bottom left is the flame's base centre (hot: bright, red above
    // green above blue); top right is outside the flame (black).
    let [red, green, blue] = image.get_pixel(0, 31).0;
    assert!(
        red > 150 && red > green && green >= blue,
        "{red} {green} {blue}"
    );
    assert_eq!(image.get_pixel(31, 0).0, [0, 0, 0]);
}

#[test]
fn unknown_parameter_lists_the_real_ones() {
    let directory = scratch_directory("slice_errors");
    let run = texl()
        .arg("slice")
        .arg(example("flame.texl"))
        .args(["--set", "widht=2", "-o"])
        .arg(directory.join("never.png"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("unknown parameter `widht`"), "{stderr}");
    assert!(stderr.contains("half_width, height, rise"), "{stderr}");
    assert!(!directory.join("never.png").exists());

    let run = texl()
        .arg("slice")
        .arg(example("flame.texl"))
        .args(["--output-name", "nothing", "-o"])
        .arg(directory.join("never.png"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("color: color, opacity: float"), "{stderr}");

    let run = texl()
        .arg("slice")
        .arg(example("flame.texl"))
        .args(["--size", "0x10", "-o"])
        .arg(directory.join("never.png"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no pixels"));
}

/// `--tileable` on the seamless marble tile: the tile is accepted, and a
/// slice over two periods each way (the tile's pixel grid continued) is
/// four copies of it, byte for byte: the tile equals its copy shifted by
/// one period in x, in y and in both.
#[test]
fn tileable_marble_tile_equals_its_copies_shifted_by_one_period() {
    let directory = scratch_directory("slice_tileable");
    let tile_path = directory.join("tile.png");
    let output = texl()
        .arg("slice")
        .arg(example("marble_tile.texl"))
        .args(["--size", "64x48", "--scale", "4", "--tileable"])
        .arg("-o")
        .arg(&tile_path)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let twice_path = directory.join("twice.png");
    let status = texl()
        .arg("slice")
        .arg(example("marble_tile.texl"))
        .args(["--size", "128x96", "--scale", "8"])
        .arg("-o")
        .arg(&twice_path)
        .status()
        .unwrap();
    assert!(status.success());
    let tile = image::open(&tile_path).unwrap().to_rgb8();
    let twice = image::open(&twice_path).unwrap().to_rgb8();
    let mut distinct = std::collections::HashSet::new();
    for (qx, qy) in [(0, 0), (64, 0), (0, 48), (64, 48)] {
        for y in 0..48 {
            for x in 0..64 {
                let pixel = tile.get_pixel(x, y);
                distinct.insert(pixel.0);
                assert_eq!(
                    pixel,
                    twice.get_pixel(qx + x, qy + y),
                    "({x}, {y}) in ({qx}, {qy})"
                );
            }
        }
    }
    // A marble, not a flat colour that would tile trivially.
    assert!(distinct.len() > 100, "{} colours", distinct.len());
}

/// `--tileable` refuses a texture that does not repeat over the slice
/// (plain `turbulence`), with the point and the remedy, and writes nothing.
#[test]
fn tileable_refuses_a_texture_that_does_not_repeat() {
    let directory = scratch_directory("slice_not_tileable");
    let path = directory.join("marble.png");
    let output = texl()
        .arg("slice")
        .arg(example("marble.texl"))
        .args(["--size", "32x32", "--scale", "4", "--tileable"])
        .arg("-o")
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("--tileable: the texture does not repeat every 4"),
        "{stderr}"
    );
    assert!(stderr.contains("pnoise(p, period)"), "{stderr}");
    assert!(!path.exists());
}
