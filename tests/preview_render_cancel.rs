//! `RenderOptions::cancel`: a live preview stops a render in flight when
//! the script changes.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::texturing::texl::VmTexture;
use texl::render::{RenderError, RenderMode, RenderOptions, render_scene};

fn marble_scene() -> texl::render::Scene {
    let texture = VmTexture::compile_file(
        std::path::Path::new("examples/marble.texl"),
        None,
        std::iter::empty(),
    )
    .unwrap();
    default_scene(Arc::new(texture), DefaultObject::Sphere)
}

const MODES: [RenderMode; 2] = [RenderMode::Trace, RenderMode::Raster];

#[test]
fn a_render_cancelled_before_it_starts_renders_no_band() {
    let scene = marble_scene();
    for mode in MODES {
        let rows = Arc::new(AtomicU32::new(0));
        let counter = Arc::clone(&rows);
        let options = RenderOptions {
            width: Some(64),
            height: Some(64),
            samples_per_pixel: Some(1),
            mode,
            cancel: Some(Arc::new(AtomicBool::new(true))),
            progress: Some(Arc::new(move |done| {
                counter.fetch_add(done, Ordering::Relaxed);
            })),
            ..RenderOptions::default()
        };
        assert_eq!(
            render_scene(&scene, &options).err(),
            Some(RenderError::Cancelled),
            "{mode:?}"
        );
        assert_eq!(rows.load(Ordering::Relaxed), 0, "{mode:?}");
    }
}

#[test]
fn a_render_cancelled_in_flight_stops_between_bands() {
    let scene = marble_scene();
    for mode in MODES {
        let cancel = Arc::new(AtomicBool::new(false));
        let rows = Arc::new(AtomicU32::new(0));
        let (flag, counter) = (Arc::clone(&cancel), Arc::clone(&rows));
        let options = RenderOptions {
            width: Some(64),
            height: Some(256),
            samples_per_pixel: Some(1),
            mode,
            threads: Some(1),
            cancel: Some(cancel),
            // Cancel once the first band is done.
            progress: Some(Arc::new(move |done| {
                counter.fetch_add(done, Ordering::Relaxed);
                flag.store(true, Ordering::Relaxed);
            })),
            ..RenderOptions::default()
        };
        assert_eq!(
            render_scene(&scene, &options).err(),
            Some(RenderError::Cancelled),
            "{mode:?}"
        );
        let rendered = rows.load(Ordering::Relaxed);
        assert!(rendered > 0 && rendered < 256, "{mode:?}: {rendered} rows");
    }
}

#[test]
fn a_render_not_cancelled_is_the_same_image_with_or_without_the_flag() {
    let scene = marble_scene();
    let plain = RenderOptions {
        width: Some(32),
        height: Some(24),
        samples_per_pixel: Some(2),
        ..RenderOptions::default()
    };
    let with_flag = RenderOptions {
        cancel: Some(Arc::new(AtomicBool::new(false))),
        ..plain.clone()
    };
    let a = render_scene(&scene, &plain).unwrap();
    let b = render_scene(&scene, &with_flag).unwrap();
    assert_eq!(a.image, b.image);
}
