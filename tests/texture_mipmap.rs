//! Image textures and mip-mapping (Watt §8.8): level selection by Williams'
//! D, constant images, mean preservation, wrap modes, non-finite input,
//! sRGB decoding and loading PNG / EXR files.

use glam::{Vec2, Vec4};
use std::sync::Arc;
use texl::texture::mipmap::{linear_to_srgb, srgb_to_linear};
use texl::texture::procedural::checkerboard_mipmap;
use texl::texture::{ColourSpace, FilterMode, MipMap, MipMapCache, SamplerSettings, WrapMode};

/// A small deterministic pseudo-random generator (xorshift) for test data.
struct Xorshift(u64);

impl Xorshift {
    fn next_f32(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn random_mipmap(width: u32, height: u32, seed: u64) -> MipMap {
    let mut rng = Xorshift(seed);
    let texels = (0..width * height)
        .map(|_| {
            Vec4::new(
                rng.next_f32(),
                rng.next_f32(),
                rng.next_f32(),
                rng.next_f32(),
            )
        })
        .collect();
    MipMap::from_linear_rgba(width, height, texels).unwrap()
}

fn settings(filter: FilterMode, wrap: WrapMode) -> SamplerSettings {
    SamplerSettings {
        wrap_u: wrap,
        wrap_v: wrap,
        filter,
    }
}

const ALL_FILTERS: [FilterMode; 3] = [
    FilterMode::Point,
    FilterMode::Bilinear,
    FilterMode::Trilinear,
];
const ALL_WRAPS: [WrapMode; 3] = [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror];

#[test]
fn pyramid_sizes_halve_down_to_one_texel() {
    let sizes: Vec<(u32, u32)> = {
        let mipmap = random_mipmap(37, 10, 1);
        (0..mipmap.n_levels())
            .map(|i| (mipmap.level(i).width, mipmap.level(i).height))
            .collect()
    };
    assert_eq!(
        sizes,
        vec![(37, 10), (18, 5), (9, 2), (4, 1), (2, 1), (1, 1)]
    );
    assert_eq!(random_mipmap(256, 256, 2).n_levels(), 9);
}

#[test]
fn every_level_preserves_the_image_mean() {
    for (width, height, seed) in [
        (256, 256, 3),
        (37, 19, 4),
        (1, 7, 5),
        (5, 3, 6),
        (100, 1, 7),
    ] {
        let mipmap = random_mipmap(width, height, seed);
        let mean = mipmap.level(0).mean();
        for level in 0..mipmap.n_levels() {
            let level_mean = mipmap.level(level).mean();
            assert!(
                (level_mean - mean).abs().max_element() < 1e-5,
                "{width}×{height} level {level}: {level_mean} vs {mean}"
            );
        }
        assert!((mipmap.mean() - mean).abs().max_element() < 1e-5);
    }
}

#[test]
fn power_of_two_levels_are_two_by_two_box_averages() {
    let mipmap = random_mipmap(8, 8, 8);
    let fine = mipmap.level(0);
    let coarse = mipmap.level(1);
    for y in 0..4usize {
        for x in 0..4usize {
            let at = |i: usize, j: usize| fine.texels[j * 8 + i];
            let expected = (at(2 * x, 2 * y)
                + at(2 * x + 1, 2 * y)
                + at(2 * x, 2 * y + 1)
                + at(2 * x + 1, 2 * y + 1))
                / 4.0;
            assert!((coarse.texels[y * 4 + x] - expected).abs().max_element() < 1e-6);
        }
    }
}

#[test]
fn constant_image_filters_to_the_constant() {
    let colour = Vec4::new(0.25, 0.5, 0.75, 1.0);
    for (width, height) in [(64, 64), (37, 11)] {
        let mipmap =
            MipMap::from_linear_rgba(width, height, vec![colour; (width * height) as usize])
                .unwrap();
        let mut rng = Xorshift(9);
        for _ in 0..500 {
            let uv = Vec2::new(rng.next_f32() * 6.0 - 3.0, rng.next_f32() * 6.0 - 3.0);
            let derivative = Vec2::new(rng.next_f32(), rng.next_f32()) * rng.next_f32().powi(4);
            for filter in ALL_FILTERS {
                for wrap in ALL_WRAPS {
                    let value =
                        mipmap.sample(uv, derivative, derivative.perp(), &settings(filter, wrap));
                    assert!(
                        (value - colour).abs().max_element() < 1e-6,
                        "{filter:?} {wrap:?} {uv}: {value}"
                    );
                }
            }
        }
    }
}

#[test]
fn williams_level_matches_d_for_known_magnifications() {
    let mipmap = random_mipmap(256, 256, 10);
    let level = |du: f32, dv: f32| mipmap.williams_level(Vec2::new(du, 0.0), Vec2::new(0.0, dv));
    // One texel per pixel: level 0; 4 texels per pixel: D = log2(4) = 2.
    assert_eq!(level(1.0 / 256.0, 1.0 / 256.0), 0.0);
    assert!((level(4.0 / 256.0, 1.0 / 256.0) - 2.0).abs() < 1e-6);
    assert!((level(1.0 / 256.0, 4.0 / 256.0) - 2.0).abs() < 1e-6);
    assert!((level(3.0 / 256.0, 0.0) - 3f32.log2()).abs() < 1e-6);
    // Magnification clamps to 0, extreme minification to the 1×1 level.
    assert_eq!(level(0.1 / 256.0, 0.0), 0.0);
    assert_eq!(level(1000.0, 0.0), 8.0);
    // Non-square image: u is measured in width texels, v in height texels.
    let wide = random_mipmap(512, 64, 11);
    assert!((wide.williams_level(Vec2::new(0.0, 8.0 / 64.0), Vec2::ZERO) - 3.0).abs() < 1e-6);
    assert!((wide.williams_level(Vec2::new(8.0 / 512.0, 0.0), Vec2::ZERO) - 3.0).abs() < 1e-6);
}

#[test]
fn trilinear_at_integer_d_is_bilinear_of_that_level_and_blends_between() {
    let mipmap = random_mipmap(256, 256, 12);
    let trilinear = settings(FilterMode::Trilinear, WrapMode::Repeat);
    let uv = Vec2::new(0.3137, 0.6512);
    let at_level_2 = mipmap.sample(uv, Vec2::new(4.0 / 256.0, 0.0), Vec2::ZERO, &trilinear);
    let bilinear_2 = mipmap.sample_bilinear(2, uv, WrapMode::Repeat, WrapMode::Repeat);
    assert!((at_level_2 - bilinear_2).abs().max_element() < 1e-6);
    // D = 2.5: the average of levels 2 and 3.
    let halfway = mipmap.sample(
        uv,
        Vec2::new(2f32.powf(2.5) / 256.0, 0.0),
        Vec2::ZERO,
        &trilinear,
    );
    let bilinear_3 = mipmap.sample_bilinear(3, uv, WrapMode::Repeat, WrapMode::Repeat);
    assert!(
        (halfway - 0.5 * (bilinear_2 + bilinear_3))
            .abs()
            .max_element()
            < 1e-5
    );
    // Magnification: bilinear level 0.
    let magnified = mipmap.sample(uv, Vec2::new(0.1 / 256.0, 0.0), Vec2::ZERO, &trilinear);
    let bilinear_0 = mipmap.sample_bilinear(0, uv, WrapMode::Repeat, WrapMode::Repeat);
    assert!((magnified - bilinear_0).abs().max_element() < 1e-6);
}

#[test]
fn minified_checkerboard_is_grey_when_mip_mapped_but_not_when_point_sampled() {
    // Watt Figure 8.3: with 16 one-texel checks per pixel the mip-mapped
    // lookup is the mean (linear 0.5), point sampling picks black or white.
    let mipmap = checkerboard_mipmap(64, 64, [255, 255, 255], [0, 0, 0]).unwrap();
    let derivative = Vec2::new(16.0 / 64.0, 0.0);
    for k in 0..50 {
        let uv = Vec2::new(k as f32 * 0.0173 + 0.001, k as f32 * 0.0311 + 0.002);
        let mip = mipmap.sample(
            uv,
            derivative,
            derivative.perp(),
            &settings(FilterMode::Trilinear, WrapMode::Repeat),
        );
        assert!((mip.x - 0.5).abs() < 1e-5, "{mip}");
        let point = mipmap.sample(
            uv,
            derivative,
            derivative.perp(),
            &settings(FilterMode::Point, WrapMode::Repeat),
        );
        assert!(point.x == 0.0 || point.x == 1.0, "{point}");
    }
}

#[test]
fn wrap_modes_at_the_borders() {
    // A 4 × 1 ramp 0, 1, 2, 3.
    let texels = (0..4).map(|i| Vec4::splat(i as f32)).collect();
    let ramp = MipMap::from_linear_rgba(4, 1, texels).unwrap();
    let point = |u: f32, wrap: WrapMode| ramp.sample_point(0, Vec2::new(u, 0.5), wrap, wrap).x;
    // Texel −1, 4 and 5.
    assert_eq!(
        [
            point(-0.125, WrapMode::Repeat),
            point(-0.125, WrapMode::Clamp),
            point(-0.125, WrapMode::Mirror)
        ],
        [3.0, 0.0, 0.0]
    );
    assert_eq!(
        [
            point(1.125, WrapMode::Repeat),
            point(1.125, WrapMode::Clamp),
            point(1.125, WrapMode::Mirror)
        ],
        [0.0, 3.0, 3.0]
    );
    assert_eq!(
        [
            point(1.375, WrapMode::Repeat),
            point(1.375, WrapMode::Clamp),
            point(1.375, WrapMode::Mirror)
        ],
        [1.0, 3.0, 2.0]
    );
    // Bilinear at u = 0 is halfway between texel −1 and texel 0.
    let bilinear =
        |u: f32, wrap: WrapMode| ramp.sample_bilinear(0, Vec2::new(u, 0.5), wrap, wrap).x;
    assert_eq!(bilinear(0.0, WrapMode::Repeat), 1.5);
    assert_eq!(bilinear(0.0, WrapMode::Clamp), 0.0);
    assert_eq!(bilinear(0.0, WrapMode::Mirror), 0.0);
    assert_eq!(bilinear(1.0, WrapMode::Repeat), 1.5);
    assert_eq!(bilinear(1.0, WrapMode::Clamp), 3.0);
    // Mirror is continuous across the border: just inside and just outside
    // the right edge agree.
    let inside = bilinear(0.999, WrapMode::Mirror);
    let outside = bilinear(1.001, WrapMode::Mirror);
    assert!((inside - outside).abs() < 1e-3);
    // Repeat is periodic for far-away uv.
    assert!((bilinear(0.3, WrapMode::Repeat) - bilinear(1000.3, WrapMode::Repeat)).abs() < 1e-2);
}

#[test]
fn non_finite_input_never_panics_and_gives_the_documented_value() {
    let mipmap = random_mipmap(16, 8, 13);
    let mean = mipmap.mean();
    let nasty = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MAX,
        -f32::MAX,
        1e30,
        0.0,
    ];
    for filter in ALL_FILTERS {
        for wrap in ALL_WRAPS {
            let s = settings(filter, wrap);
            for &u in &nasty {
                for &d in &nasty {
                    let value =
                        mipmap.sample(Vec2::new(u, 0.5), Vec2::splat(d), Vec2::splat(d), &s);
                    assert!(
                        value.is_finite(),
                        "{filter:?} {wrap:?} u={u} d={d}: {value}"
                    );
                    if !u.is_finite() {
                        assert_eq!(value, mean);
                    }
                }
            }
        }
    }
    // NaN derivatives count as zero (level 0); infinite ones select the 1×1 level.
    assert_eq!(mipmap.williams_level(Vec2::NAN, Vec2::NAN), 0.0);
    assert_eq!(
        mipmap.williams_level(Vec2::new(f32::INFINITY, 0.0), Vec2::ZERO),
        (mipmap.n_levels() - 1) as f32
    );
}

#[test]
fn srgb_decoding_matches_the_standard_curve() {
    // Reference values of the IEC 61966-2-1 curve.
    assert!((srgb_to_linear(128.0 / 255.0) - 0.215_860_5).abs() < 1e-6);
    assert!((srgb_to_linear(10.0 / 255.0) - 10.0 / 255.0 / 12.92).abs() < 1e-9);
    assert_eq!(srgb_to_linear(1.0), 1.0);
    for i in 0..=255 {
        let encoded = i as f32 / 255.0;
        assert!((linear_to_srgb(srgb_to_linear(encoded)) - encoded).abs() < 1e-5);
    }
    // A 1-texel-checked black/white board averages to linear 0.5, which is
    // sRGB 188, not 128: filtering happens after decoding.
    let board = checkerboard_mipmap(2, 2, [255, 255, 255], [0, 0, 0]).unwrap();
    assert!((board.mean().x - 0.5).abs() < 1e-6);
    assert!(((linear_to_srgb(board.mean().x) * 255.0).round() - 188.0).abs() < 0.5);
}

fn temporary_path(name: &str) -> std::path::PathBuf {
    let directory = std::env::temp_dir().join(format!("texl-texture-tests-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    directory.join(name)
}

#[test]
fn loads_png_as_srgb_and_exr_as_linear() {
    let png_path = temporary_path("ramp.png");
    let png = image::RgbaImage::from_fn(4, 2, |x, y| {
        image::Rgba([(x * 60) as u8, 128, (y * 200) as u8, 255])
    });
    png.save(&png_path).unwrap();
    let loaded = MipMap::load(&png_path, ColourSpace::Auto).unwrap();
    assert_eq!((loaded.width(), loaded.height()), (4, 2));
    let texel = loaded.level(0).texels[4 + 3]; // x = 3, y = 1
    assert!(
        (texel
            - Vec4::new(
                srgb_to_linear(180.0 / 255.0),
                srgb_to_linear(128.0 / 255.0),
                srgb_to_linear(200.0 / 255.0),
                1.0
            ))
        .abs()
        .max_element()
            < 1e-6
    );
    let as_linear = MipMap::load(&png_path, ColourSpace::Linear).unwrap();
    assert!((as_linear.level(0).texels[4 + 3].y - 128.0 / 255.0).abs() < 1e-6);

    let exr_path = temporary_path("hdr.exr");
    let exr = image::Rgba32FImage::from_fn(3, 3, |x, y| {
        image::Rgba([2.5 * x as f32, 0.125, 10.0 * y as f32, 1.0])
    });
    image::DynamicImage::ImageRgba32F(exr)
        .save(&exr_path)
        .unwrap();
    let loaded = MipMap::load(&exr_path, ColourSpace::Auto).unwrap();
    let texel = loaded.level(0).texels[2 * 3 + 2];
    assert!(
        (texel - Vec4::new(5.0, 0.125, 20.0, 1.0))
            .abs()
            .max_element()
            < 1e-3,
        "{texel}"
    );

    let jpeg_path = temporary_path("grey.jpg");
    image::RgbImage::from_pixel(8, 8, image::Rgb([128, 128, 128]))
        .save(&jpeg_path)
        .unwrap();
    let loaded = MipMap::load(&jpeg_path, ColourSpace::Auto).unwrap();
    assert!((loaded.mean().x - srgb_to_linear(128.0 / 255.0)).abs() < 0.01);

    assert!(MipMap::load(&temporary_path("missing.png"), ColourSpace::Auto).is_err());
}

#[test]
fn cache_loads_each_file_once_and_shares_it() {
    let path = temporary_path("shared.png");
    image::RgbImage::from_pixel(4, 4, image::Rgb([10, 20, 30]))
        .save(&path)
        .unwrap();
    let cache = MipMapCache::new();
    let first = cache.get_or_load(&path, ColourSpace::Auto).unwrap();
    let second = cache.get_or_load(&path, ColourSpace::Auto).unwrap();
    assert!(Arc::ptr_eq(&first, &second));
    assert_eq!(cache.len(), 1);
    assert!(
        cache
            .get_or_load(&temporary_path("nope.png"), ColourSpace::Auto)
            .is_err()
    );
}

#[test]
fn bad_dimensions_are_errors() {
    assert!(MipMap::from_linear_rgba(0, 4, vec![]).is_err());
    assert!(MipMap::from_linear_rgba(2, 2, vec![Vec4::ONE; 3]).is_err());
}
