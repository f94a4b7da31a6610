//! The checkerboard generator, the side-by-side writer, and Watt Figure
//! 8.3's measurement: on a receding checkerboard, mip-mapping is closer to a
//! supersampled reference than point sampling.

use glam::{Vec2, Vec4};
use texl::texture::procedural::{
    RecedingPlaneView, checkerboard_image, checkerboard_mipmap, side_by_side, write_side_by_side,
};
use texl::texture::{FilterMode, MipMap, SamplerSettings, WrapMode};

#[test]
fn checkerboard_squares_alternate_and_handle_uneven_sizes() {
    let board = checkerboard_image(8, 6, 4, 3, [255, 0, 0], [0, 0, 255]);
    // 2 × 2 texel squares; (0, 0) even, (2, 0) odd, (2, 2) even.
    assert_eq!(board.get_pixel(0, 0).0, [255, 0, 0]);
    assert_eq!(board.get_pixel(1, 1).0, [255, 0, 0]);
    assert_eq!(board.get_pixel(2, 0).0, [0, 0, 255]);
    assert_eq!(board.get_pixel(0, 2).0, [0, 0, 255]);
    assert_eq!(board.get_pixel(3, 3).0, [255, 0, 0]);
    // 5 texels into 2 checks: texels 0–2 are check 0, 3–4 check 1.
    let uneven = checkerboard_image(5, 1, 2, 1, [1, 1, 1], [2, 2, 2]);
    let row: Vec<u8> = (0..5).map(|x| uneven.get_pixel(x, 0).0[0]).collect();
    assert_eq!(row, vec![1, 1, 1, 2, 2]);
}

#[test]
fn side_by_side_places_images_left_to_right() {
    let a = image::RgbImage::from_pixel(3, 2, image::Rgb([10, 10, 10]));
    let b = image::RgbImage::from_pixel(2, 4, image::Rgb([200, 0, 0]));
    let strip = side_by_side(&[a, b], 1, [0, 255, 0]);
    assert_eq!(strip.dimensions(), (6, 4));
    assert_eq!(strip.get_pixel(2, 1).0, [10, 10, 10]);
    assert_eq!(strip.get_pixel(3, 0).0, [0, 255, 0]); // the gap
    assert_eq!(strip.get_pixel(0, 3).0, [0, 255, 0]); // below the shorter image
    assert_eq!(strip.get_pixel(5, 3).0, [200, 0, 0]);
    assert_eq!(side_by_side(&[], 4, [1, 2, 3]).dimensions(), (1, 1));

    let path = std::env::temp_dir().join(format!("texl-side-by-side-{}.png", std::process::id()));
    write_side_by_side(&path, std::slice::from_ref(&strip), 0, [0, 0, 0]).unwrap();
    assert_eq!(image::open(&path).unwrap().to_rgb8(), strip);
    let _ = std::fs::remove_file(path);
}

/// Root-mean-square error, per pixel of the plane, of one lookup per pixel
/// against the average of `n × n` point samples spread over the pixel.
fn receding_checkerboard_rms_error(
    mipmap: &MipMap,
    view: &RecedingPlaneView,
    filter: FilterMode,
) -> f32 {
    let settings = SamplerSettings {
        wrap_u: WrapMode::Repeat,
        wrap_v: WrapMode::Repeat,
        filter,
    };
    let reference_settings = SamplerSettings {
        filter: FilterMode::Point,
        ..settings
    };
    let n = 12;
    let (mut squared_error, mut n_pixels) = (0.0f64, 0u32);
    for y in 0..view.height {
        for x in 0..view.width {
            let Some((uv, duv_dx, duv_dy)) = view.uv_and_derivatives(x, y) else {
                continue;
            };
            let mut reference = Vec4::ZERO;
            let mut n_reference = 0;
            for j in 0..n {
                for i in 0..n {
                    let sub_x = x as f32 + (i as f32 + 0.5) / n as f32;
                    let sub_y = y as f32 + (j as f32 + 0.5) / n as f32;
                    if let Some(sub_uv) = view.uv_at(sub_x, sub_y) {
                        reference +=
                            mipmap.sample(sub_uv, Vec2::ZERO, Vec2::ZERO, &reference_settings);
                        n_reference += 1;
                    }
                }
            }
            let reference = reference / n_reference as f32;
            let value = mipmap.sample(uv, duv_dx, duv_dy, &settings);
            squared_error += ((value.x - reference.x) as f64).powi(2);
            n_pixels += 1;
        }
    }
    (squared_error / n_pixels.max(1) as f64).sqrt() as f32
}

#[test]
fn mip_mapping_beats_point_sampling_on_the_receding_checkerboard() {
    let mipmap = checkerboard_mipmap(256, 8, [230, 230, 230], [20, 20, 20]).unwrap();
    let view = RecedingPlaneView {
        width: 96,
        height: 64,
        ..RecedingPlaneView::default()
    };
    let point = receding_checkerboard_rms_error(&mipmap, &view, FilterMode::Point);
    let trilinear = receding_checkerboard_rms_error(&mipmap, &view, FilterMode::Trilinear);
    println!(
        "receding checkerboard RMS error (linear): point {point:.4}, trilinear {trilinear:.4}"
    );
    assert!(
        trilinear < 0.6 * point,
        "point {point}, trilinear {trilinear}"
    );
}

#[test]
fn receding_plane_derivatives_grow_towards_the_horizon() {
    let view = RecedingPlaneView::default();
    let near = view.uv_and_derivatives(128, 159).unwrap();
    let far = view.uv_and_derivatives(128, 48).unwrap();
    assert!(far.2.length() > 10.0 * near.2.length(), "{near:?} {far:?}");
    // Above the horizon there is no plane.
    assert!(view.uv_and_derivatives(128, 0).is_none());
}

#[test]
fn figure_8_3_panels_render_and_differ_only_in_the_distance() {
    use texl::texture::procedural::render_receding_plane;
    let mipmap = checkerboard_mipmap(256, 8, [230, 230, 230], [20, 20, 20]).unwrap();
    let view = RecedingPlaneView {
        width: 128,
        height: 80,
        ..RecedingPlaneView::default()
    };
    let panel = |filter| {
        let settings = SamplerSettings {
            wrap_u: WrapMode::Repeat,
            wrap_v: WrapMode::Repeat,
            filter,
        };
        render_receding_plane(&mipmap, &view, &settings, [120, 160, 220])
    };
    let point = panel(FilterMode::Point);
    let trilinear = panel(FilterMode::Trilinear);
    // Sky is the same; the nearest row is nearly the same (magnified, D ≤ 0
    // there, so only bilinear vs nearest differs at check edges); the rows
    // just below the horizon differ a lot (aliasing vs grey).
    assert_eq!(point.get_pixel(64, 0), trilinear.get_pixel(64, 0));
    let row_difference = |y: u32| -> f32 {
        (0..view.width)
            .map(|x| {
                (point.get_pixel(x, y).0[0] as f32 - trilinear.get_pixel(x, y).0[0] as f32).abs()
            })
            .sum::<f32>()
            / view.width as f32
    };
    assert!(row_difference(79) < 20.0, "{}", row_difference(79));
    assert!(row_difference(24) > 40.0, "{}", row_difference(24));
    if let Ok(directory) = std::env::var("TEXL_TEXTURE_WRITE_IMAGES") {
        let path = std::path::Path::new(&directory).join("figure_8_3.png");
        write_side_by_side(&path, &[point, trilinear], 4, [255, 255, 255]).unwrap();
    }
}
