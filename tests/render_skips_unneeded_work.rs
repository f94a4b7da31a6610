//! The renderer computes only what the scene requires: a material's program
//! keeps only the outputs it binds, derivative lanes exist only where noise
//! is band-limited, raster mode skips shadow maps that cannot shadow
//! anything (with byte-identical images), and `--stats` reports it all.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use glam::{Vec2, Vec3};
use texl::render::scene::default_scene::{DefaultObject, default_scene};
use texl::render::shading::ShadingSample;
use texl::render::shading::{ProgramStats, TextureStats};
use texl::render::studies::stats::SceneStats;
use texl::render::texturing::texl::{VmTexture, VmTextureFactory};
use texl::render::{
    Image, RenderMode, RenderOptions, Scene, ShadingBatch, SurfaceTexture, TextureOutputs,
    parse_scene, render_scene,
};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

/// A scene text anchored in `examples/`, so `file = "stone.texl"` resolves.
fn scene(text: &str) -> Scene {
    parse_scene(
        text,
        &examples().join("needs_test.toml"),
        &VmTextureFactory::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"))
}

fn program_stats(texture: &dyn SurfaceTexture) -> ProgramStats {
    match texture.stats() {
        TextureStats::Program(program) => program,
        other => panic!("expected a .texl program, got {other:?}"),
    }
}

const CAMERA_AND_LIGHT: &str = r#"
[render]
size = [48, 36]
spp = 1
[camera]
look_from = [0, 1.5, 4]
look_at = [0, 0.5, 0]
fov = 40
[[lights]]
type = "point"
position = [2, 4, 3]
intensity = [20, 20, 20]
"#;

fn stone_scene(bindings: &[&str]) -> Scene {
    let mut text = CAMERA_AND_LIGHT.to_string();
    for (index, bind) in bindings.iter().enumerate() {
        text.push_str(&format!(
            "[materials.stone{index}]\ntexture = {{ file = \"stone.texl\" }}\nbind = {bind}\n\
             [[objects]]\nshape = {{ type = \"sphere\", radius = 0.5 }}\nmaterial = \"stone{index}\"\n\
             translate = [{x}, 0.5, 0]\n",
            x = index as f32 * 1.2 - 0.6
        ));
    }
    scene(&text)
}

/// Deterministic samples spread over a unit cube, with a footprint and a time.
fn sample_batch(count: usize) -> ShadingBatch {
    let mut batch = ShadingBatch::with_capacity(count);
    for index in 0..count {
        let f = index as f32;
        let p = Vec3::new(
            (f * 0.618_034).fract() * 2.0 - 1.0,
            (f * 0.414_214).fract() * 2.0 - 1.0,
            (f * 0.732_051).fract() * 2.0 - 1.0,
        );
        batch.push(&ShadingSample {
            p_object: p,
            p_world: p,
            n_world: p.normalize_or(Vec3::Y),
            n_object: p.normalize_or(Vec3::Y),
            ng_world: p.normalize_or(Vec3::Y),
            incident: Vec3::NEG_Z,
            uv: Vec2::new(p.x, p.y),
            time: 0.25 * f / count as f32,
            footprint: 1e-3 * (1.0 + (index % 7) as f32),
            ..Default::default()
        });
    }
    batch
}

fn evaluate(texture: &dyn SurfaceTexture, batch: &ShadingBatch) -> TextureOutputs {
    let mut outputs = TextureOutputs::new(texture.outputs(), batch.len());
    texture.evaluate(batch, &mut outputs);
    outputs
}

fn output_index(texture: &dyn SurfaceTexture, name: &str) -> usize {
    texture
        .outputs()
        .iter()
        .position(|output| output.name == name)
        .unwrap_or_else(|| panic!("no output `{name}`"))
}

#[test]
fn unbound_outputs_are_dead_code_and_bound_outputs_are_unchanged() {
    let scene = stone_scene(&["{ diffuse = \"color\" }"]);
    let material = &scene.materials[0];
    let texture = material.texture.as_deref().unwrap();
    let stats = program_stats(texture);
    assert_eq!(stats.outputs_kept, ["color"]);
    assert_eq!(stats.outputs_dropped, ["height", "moss"]);
    assert!(
        stats.instructions < stats.instructions_parameters_folded,
        "{stats:?}"
    );
    assert!(
        stats.instructions_parameters_folded <= stats.instructions_unspecialised,
        "{stats:?}"
    );
    // The height's band-limited turbulence and the moss's 4D turbulence
    // went with their outputs: no footprint lanes, no 4D noise, no time.
    assert!(!stats.footprint_slice && !stats.uses_4d_noise, "{stats:?}");
    assert_eq!(stats.globals_read, ["P"]);
    assert_eq!(material.bindings.diffuse, Some(0));

    // The colour the material binds is bit for bit the full texture's.
    let full = VmTexture::compile_file(&examples().join("stone.texl"), None, []).unwrap();
    assert_eq!(full.outputs().len(), 3);
    let batch = sample_batch(150);
    let narrowed_outputs = evaluate(texture, &batch);
    let full_outputs = evaluate(&full, &batch);
    let full_colour = output_index(&full, "color");
    for lane in 0..batch.len() {
        let (a, b) = (
            narrowed_outputs.color_at(0, lane),
            full_outputs.color_at(full_colour, lane),
        );
        assert_eq!(
            a.to_array().map(f32::to_bits),
            b.to_array().map(f32::to_bits)
        );
    }
}

#[test]
fn a_bound_band_limited_height_keeps_its_footprint_slice() {
    let scene = stone_scene(&["{ diffuse = \"color\", bump = \"height\" }"]);
    let material = &scene.materials[0];
    let texture = material.texture.as_deref().unwrap();
    let stats = program_stats(texture);
    assert_eq!(stats.outputs_kept, ["color", "height"]);
    assert_eq!(stats.outputs_dropped, ["moss"]);
    assert!(stats.footprint_slice, "{stats:?}");
    assert!(!stats.uses_4d_noise, "{stats:?}");
    assert_eq!(stats.globals_read, ["P", "footprint"]);
    // The bindings point at the narrowed texture's outputs.
    assert_eq!(
        material.bindings.diffuse,
        Some(output_index(texture, "color"))
    );
    assert_eq!(
        material.bindings.bump,
        Some(output_index(texture, "height"))
    );

    let full = VmTexture::compile_file(&examples().join("stone.texl"), None, []).unwrap();
    let batch = sample_batch(100);
    let narrowed_outputs = evaluate(texture, &batch);
    let full_outputs = evaluate(&full, &batch);
    let (narrow_height, full_height) = (
        output_index(texture, "height"),
        output_index(&full, "height"),
    );
    for lane in 0..batch.len() {
        assert_eq!(
            narrowed_outputs.float_at(narrow_height, lane).to_bits(),
            full_outputs.float_at(full_height, lane).to_bits()
        );
    }
}

#[test]
fn two_materials_on_one_script_get_one_program_each() {
    let scene = stone_scene(&["{ diffuse = \"color\" }", "{ diffuse = \"moss\" }"]);
    let first = program_stats(scene.materials[0].texture.as_deref().unwrap());
    let second = program_stats(scene.materials[1].texture.as_deref().unwrap());
    assert_eq!(first.outputs_kept, ["color"]);
    assert_eq!(second.outputs_kept, ["moss"]);
    assert!(second.uses_4d_noise && second.globals_read.contains(&"time"));
    assert!(!first.uses_4d_noise);
}

#[test]
fn the_default_scene_keeps_the_outputs_bound_by_name() {
    let texture = VmTexture::compile_file(&examples().join("stone.texl"), None, []).unwrap();
    let scene = default_scene(Arc::new(texture), DefaultObject::Sphere);
    let material = &scene.materials[0];
    let stats = program_stats(material.texture.as_deref().unwrap());
    assert_eq!(stats.outputs_kept, ["color", "height"]);
    assert_eq!(stats.outputs_dropped, ["moss"]);
    assert!(material.bindings.bump.is_some() && material.bindings.diffuse.is_some());
}

#[test]
fn binding_a_missing_output_names_every_declared_output() {
    let text = format!(
        "{CAMERA_AND_LIGHT}[materials.s]\ntexture = {{ file = \"stone.texl\" }}\nbind = {{ diffuse = \"colour\" }}\n"
    );
    let error = parse_scene(
        &text,
        &examples().join("t.toml"),
        &VmTextureFactory::default(),
    )
    .unwrap_err();
    assert!(
        error.message.contains("no output `colour`")
            && error.message.contains("color, height, moss"),
        "{error}"
    );
}

#[test]
fn footprint_lanes_exist_only_for_band_limited_noise() {
    let marble = VmTexture::compile_file(&examples().join("marble.texl"), None, []).unwrap();
    let marble = program_stats(&marble);
    assert!(marble.footprint_slice, "turbulence(p) is band-limited");
    let veined = VmTexture::compile_file(&examples().join("veined_marble.texl"), None, []).unwrap();
    let veined = program_stats(&veined);
    assert!(!veined.footprint_slice, "turbulence(p, 6) is not");
    assert_eq!(veined.globals_read, ["P"]);
}

fn raster(scene: &Scene, build_every_shadow_map: bool) -> (Image, SceneStats) {
    let output = render_scene(
        scene,
        &RenderOptions {
            mode: RenderMode::Raster,
            threads: Some(2),
            width: Some(64),
            height: Some(48),
            samples_per_pixel: Some(2),
            build_every_shadow_map,
            ..RenderOptions::default()
        },
    )
    .unwrap();
    let stats = SceneStats::collect(scene, &output.stats);
    (output.image, stats)
}

/// How a render that skips unneeded shadow maps compares with one that
/// builds them all.
struct SkipComparison {
    /// Maps the render that builds every one of them built.
    built_when_asked: u32,
    built: u32,
    skipped: u32,
    /// Pixels whose bytes differ.
    differing_pixels: usize,
    /// The largest linear difference of a channel, skipping minus building.
    largest_increase: f32,
    /// Whether some channel came out darker with the skipping.
    any_darker: bool,
}

fn compare_skipping(text: &str) -> SkipComparison {
    let scene = scene(text);
    let (skipping, stats) = raster(&scene, false);
    let (building, all_stats) = raster(&scene, true);
    assert!(all_stats.shadow_maps.built >= stats.shadow_maps.built);
    assert_eq!(
        all_stats.shadow_maps.built + all_stats.shadow_maps.skipped,
        scene.lights.len() as u32
    );
    let mut comparison = SkipComparison {
        built_when_asked: all_stats.shadow_maps.built,
        built: stats.shadow_maps.built,
        skipped: stats.shadow_maps.skipped,
        differing_pixels: 0,
        largest_increase: 0.0,
        any_darker: false,
    };
    for (a, b) in skipping.pixels.iter().zip(&building.pixels) {
        if a != b {
            comparison.differing_pixels += 1;
        }
        let increase = *a - *b;
        comparison.any_darker |= increase.min_element() < 0.0;
        comparison.largest_increase = comparison.largest_increase.max(increase.max_element());
    }
    comparison
}

/// A skipped light that no visible sample consults: the same bytes.
fn skipping_changes_no_byte(text: &str) -> (u32, u32) {
    let comparison = compare_skipping(text);
    assert_eq!(
        comparison.differing_pixels, 0,
        "skipping shadow maps changed the image"
    );
    (comparison.built, comparison.skipped)
}

/// A skipped light that visible samples do consult, where nothing can
/// block it: the true visibility is 1, and the map's answer differs from
/// it only by the map's own self-shadowing (acne at grazing angles and at
/// a sphere's terminator, where the receiver-plane bias runs out). So
/// skipping may only brighten, and it brings the raster image closer to
/// the tracer's, whose shadow rays are exact.
fn skipping_only_removes_self_shadowing(text: &str) -> (u32, u32) {
    let comparison = compare_skipping(text);
    assert_eq!(
        comparison.built_when_asked,
        comparison.built + comparison.skipped,
        "every skipped light has a map to compare with"
    );
    assert!(!comparison.any_darker, "skipping darkened a pixel");
    let scene = scene(text);
    let (skipping, _) = raster(&scene, false);
    let (building, _) = raster(&scene, true);
    let traced = render_scene(
        &scene,
        &RenderOptions {
            mode: RenderMode::Trace,
            width: Some(64),
            height: Some(48),
            samples_per_pixel: Some(2),
            ..RenderOptions::default()
        },
    )
    .unwrap()
    .image;
    let squared_error = |image: &Image| -> f64 {
        image
            .pixels
            .iter()
            .zip(&traced.pixels)
            .map(|(a, b)| f64::from((*a - *b).length_squared()))
            .sum()
    };
    assert!(
        squared_error(&skipping) <= squared_error(&building),
        "skipping moved the raster image away from the tracer's ({} > {}); largest brightening {}",
        squared_error(&skipping),
        squared_error(&building),
        comparison.largest_increase
    );
    (comparison.built, comparison.skipped)
}

const LIGHTS: &str = r#"
[[lights]]
type = "sphere"
position = [3, 5, 2]
radius = 0.4
intensity = [40, 40, 40]
samples = 4
[[lights]]
type = "point"
position = [-2, 3, 3]
intensity = [10, 10, 10]
"#;

const VIEW: &str = r#"
[camera]
look_from = [0, 2, 5]
look_at = [0, 0.5, 0]
fov = 40
[materials.grey]
diffuse = [0.6, 0.6, 0.6]
"#;

#[test]
fn a_lone_ground_plane_needs_no_shadow_map() {
    let text =
        format!("{VIEW}{LIGHTS}[[objects]]\nshape = {{ type = \"plane\" }}\nmaterial = \"grey\"\n");
    assert_eq!(skipping_only_removes_self_shadowing(&text), (0, 2));
}

#[test]
fn a_lone_sphere_keeps_its_shadow_maps() {
    // Convex, but in raster mode a silhouette sample's normal is flipped
    // towards the camera and can face a light through the sphere; the map
    // shadows those samples, and skipping it would light them (a regression
    // this test caught: the skipping image drifted away from the tracer's).
    let text = format!(
        "{VIEW}{LIGHTS}[[objects]]\nshape = {{ type = \"sphere\", radius = 1 }}\nmaterial = \"grey\"\ntranslate = [0, 0.5, 0]\n"
    );
    assert_eq!(skipping_changes_no_byte(&text), (2, 0));
}

const PLANE_WITH_LIGHT_BELOW: &str = r#"
[camera]
look_from = [0, 2, 5]
look_at = [0, 0.5, 0]
fov = 40
[materials.grey]
diffuse = [0.6, 0.6, 0.6]
[[lights]]
type = "point"
position = [0, -3, 0]
intensity = [30, 30, 30]
[[lights]]
type = "directional"
direction = [0.2, 1, 0.1]
radiance = [1, 1, 1]
[[objects]]
shape = { type = "plane" }
material = "grey"
"#;

#[test]
fn lights_under_the_ground_the_camera_sees_from_above_are_skipped() {
    // Both lights shine on the plane's underside; its visible samples face
    // the camera, above, so no lookup is ever made: the same bytes.
    assert_eq!(skipping_changes_no_byte(PLANE_WITH_LIGHT_BELOW), (0, 2));
}

#[test]
fn a_sphere_over_the_plane_needs_both_maps() {
    // The light below still reaches the sphere's underside with the plane
    // in between; the light above casts the sphere's shadow on the plane.
    let text = format!(
        "{PLANE_WITH_LIGHT_BELOW}[[lights]]\ntype = \"point\"\nposition = [2, 4, 3]\nintensity = [20, 20, 20]\n\
         [[objects]]\nshape = {{ type = \"sphere\", radius = 0.5 }}\nmaterial = \"grey\"\ntranslate = [0, 0.5, 0]\n"
    );
    assert_eq!(skipping_changes_no_byte(&text), (3, 0));
}

#[test]
fn a_caster_out_of_view_still_gets_its_shadow_map() {
    // The camera looks straight down at the plane; the box sits above and
    // behind it, out of the frame, between the light and the plane.
    let text = r#"
[camera]
look_from = [0, 3, 0]
look_at = [0, 0, 0.001]
fov = 30
[materials.grey]
diffuse = [0.6, 0.6, 0.6]
[[lights]]
type = "point"
position = [0, 10, 0]
intensity = [200, 200, 200]
[[objects]]
shape = { type = "plane" }
material = "grey"
[[objects]]
shape = { type = "box", size = [0.5, 0.5, 0.5] }
material = "grey"
translate = [0, 6, 0]
"#;
    assert_eq!(skipping_changes_no_byte(text), (1, 0));
}

#[test]
fn scene_stats_count_meshes_and_images() {
    let meshes = texl::render::load_scene(
        &examples().join("meshes.toml"),
        &VmTextureFactory::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let output = render_scene(
        &meshes,
        &RenderOptions {
            width: Some(16),
            height: Some(12),
            samples_per_pixel: Some(1),
            ..RenderOptions::default()
        },
    )
    .unwrap();
    let stats = SceneStats::collect(&meshes, &output.stats);
    let triangles: usize = meshes
        .objects
        .iter()
        .filter_map(|object| match &object.shape {
            texl::render::geometry::shape::Shape::Mesh(mesh) => Some(mesh.mesh.triangle_count()),
            _ => None,
        })
        .sum();
    assert!(stats.meshes.bvhs_built >= 1 && triangles > 0);
    assert!(stats.meshes.triangles <= triangles);
    assert_eq!(stats.shadow_maps.built + stats.shadow_maps.skipped, 0);
    // Raster mode never queries a BVH, so a fresh load builds none.
    let meshes = texl::render::load_scene(
        &examples().join("meshes.toml"),
        &VmTextureFactory::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let (_, stats) = raster(&meshes, false);
    assert_eq!(stats.meshes.bvhs_built, 0);
    assert!(stats.meshes.meshes >= 1 && stats.shadow_maps.built >= 1);

    let mip = texl::render::load_scene(
        &examples().join("checkerboard_mip.toml"),
        &VmTextureFactory::default(),
    )
    .unwrap_or_else(|error| panic!("{error}"));
    let output = render_scene(
        &mip,
        &RenderOptions {
            width: Some(16),
            height: Some(12),
            samples_per_pixel: Some(1),
            ..RenderOptions::default()
        },
    )
    .unwrap();
    let stats = SceneStats::collect(&mip, &output.stats);
    assert_eq!(stats.images.textures, 1);
    assert_eq!(stats.images.loaded, 1);
    assert!(stats.images.pyramid_levels > 1, "{:?}", stats.images);
}

#[test]
fn render_stats_flag_prints_the_per_material_report() {
    let output_path = std::env::temp_dir().join(format!("texl-needs-{}.png", std::process::id()));
    let output = Command::new(env!("CARGO_BIN_EXE_texl"))
        .args(["render", "--size", "24x18", "--spp", "1", "--stats", "-o"])
        .arg(&output_path)
        .arg(examples().join("stone.texl"))
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&output_path);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    let summary = lines
        .iter()
        .position(|line| line.contains("24x18, 1 spp"))
        .unwrap_or_else(|| panic!("no summary line in:\n{stderr}"));
    let report = &lines[summary + 1..];
    assert!(
        report.iter().all(|line| line.starts_with("stats: ")),
        "{stderr}"
    );
    let has = |fragment: &str| report.iter().any(|line| line.contains(fragment));
    assert!(
        has("material `texture` (1 object, bump by finite differences): texture `stone`"),
        "{stderr}"
    );
    // The counts themselves belong to the optimiser; their order does not.
    let counts_line = report
        .iter()
        .find(|line| line.contains("instructions: "))
        .unwrap_or_else(|| panic!("no instruction counts in:\n{stderr}"));
    assert!(
        counts_line.ends_with("run (unbound outputs removed: moss)"),
        "{counts_line}"
    );
    let counts: Vec<usize> = counts_line
        .split(|c: char| !c.is_ascii_digit())
        .filter(|word| !word.is_empty())
        .map(|word| word.parse().unwrap())
        .collect();
    assert!(
        counts.len() == 3 && counts[0] >= counts[1] && counts[1] > counts[2],
        "{counts_line}"
    );
    assert!(
        has("computes color, height; reads P, footprint; footprint slice: yes; 4D noise: no"),
        "{stderr}"
    );
    assert!(has("material `ground` (1 object): no texture"), "{stderr}");
    assert!(
        has("shadow maps: none (trace mode casts shadow rays)"),
        "{stderr}"
    );
    assert!(has("bump: "), "{stderr}");
    assert!(has("non-finite samples: 0 NaN, 0 infinite"), "{stderr}");
}

/// A gradient program exists only for a material that bumps by AD, and
/// `--stats` reports its size once the render has built it.
#[test]
fn a_gradient_program_exists_only_for_an_ad_bump() {
    for (method, expect_gradient) in [("ad", true), ("fd", false)] {
        let mut text = CAMERA_AND_LIGHT.to_string();
        text.push_str(&format!(
            "[materials.stone]\ntexture = {{ file = \"stone.texl\" }}\n\
             bind = {{ diffuse = \"color\", bump = \"height\" }}\nbump_method = \"{method}\"\n\
             [[objects]]\nshape = {{ type = \"sphere\", radius = 0.5 }}\nmaterial = \"stone\"\n"
        ));
        let stone = scene(&text);
        let output = render_scene(&stone, &RenderOptions::default()).unwrap();
        let stats = SceneStats::collect(&stone, &output.stats);
        let texture = stone.materials[0].texture.as_ref().unwrap();
        let program = program_stats(texture.as_ref());
        assert_eq!(
            program.gradient_instructions.is_some(),
            expect_gradient,
            "{method}: {program:?}"
        );
        if let Some(count) = program.gradient_instructions {
            // Height and its three partials: more than nothing, and no
            // more than a few times the plain program.
            assert!(
                count > 0 && count < 8 * program.instructions,
                "{count} vs {}",
                program.instructions
            );
            assert_eq!(stats.bump.ad_fallback_batches, 0);
        }
    }
}

/// A texture that reports itself as a `.texl` program reading `globals`
/// (or as a native texture, `None`), delegates its colour to `inner`, and
/// records what the tracer filled in the lanes it reports not to read.
struct LaneRecorder {
    inner: Arc<dyn SurfaceTexture>,
    globals: Option<Vec<&'static str>>,
    /// (any uv or dP/du non-zero, any footprint or dP/dx non-zero).
    seen: std::sync::Mutex<(bool, bool)>,
}

impl LaneRecorder {
    fn new(inner: Arc<dyn SurfaceTexture>, globals: Option<Vec<&'static str>>) -> Self {
        Self {
            inner,
            globals,
            seen: std::sync::Mutex::new((false, false)),
        }
    }
}

impl SurfaceTexture for LaneRecorder {
    fn outputs(&self) -> &[texl::render::OutputDesc] {
        self.inner.outputs()
    }

    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        let uv = (0..batch.len()).any(|i| batch.uv[i] != Vec2::ZERO || batch.dpdu[i] != Vec3::ZERO);
        let footprint = (0..batch.len())
            .any(|i| batch.footprint[i] != 0.0 || batch.dpdx_object[i] != Vec3::ZERO);
        let mut seen = self.seen.lock().unwrap();
        seen.0 |= uv;
        seen.1 |= footprint;
        self.inner.evaluate(batch, out)
    }

    fn stats(&self) -> TextureStats {
        match (&self.globals, self.inner.stats()) {
            (Some(globals), TextureStats::Program(program)) => {
                TextureStats::Program(ProgramStats {
                    globals_read: globals.clone(),
                    footprint_slice: false,
                    ..program
                })
            }
            _ => TextureStats::Native { outputs: 1 },
        }
    }
}

fn peer_marble() -> Arc<dyn SurfaceTexture> {
    Arc::new(
        VmTexture::compile_file(
            &examples().join("peer_marble.texl"),
            None,
            std::iter::empty(),
        )
        .expect("peer_marble.texl compiles"),
    )
}

fn small_trace() -> RenderOptions {
    RenderOptions {
        width: Some(40),
        height: Some(30),
        samples_per_pixel: Some(4),
        threads: Some(2),
        ..RenderOptions::default()
    }
}

/// The tracer fills uv, dP/du, the footprint and dP/dx only for a program
/// that reads them (peer_marble reads P alone), every lane for a native
/// texture or a program reading a global it does not know, and the image
/// is the same bytes whichever lanes were filled.
#[test]
fn the_tracer_fills_only_the_lanes_a_program_reads_with_the_same_image() {
    let render = |globals: Option<Vec<&'static str>>| {
        let recorder = Arc::new(LaneRecorder::new(peer_marble(), globals));
        let scene = default_scene(recorder.clone(), DefaultObject::Sphere);
        let image = render_scene(&scene, &small_trace()).unwrap().image;
        let seen = *recorder.seen.lock().unwrap();
        (image, seen)
    };
    let (p_only, seen) = render(Some(vec!["P"]));
    assert_eq!(seen, (false, false), "P alone: no uv, no footprint lanes");
    let (with_uv, seen) = render(Some(vec!["P", "uv"]));
    assert_eq!(seen, (true, false), "P and uv: uv lanes, no footprint");
    let (unknown, seen) = render(Some(vec!["P", "dPdx"]));
    assert_eq!(seen, (true, true), "an unknown global: every lane");
    let (native, seen) = render(None);
    assert_eq!(seen, (true, true), "a native texture: every lane");
    let bytes = |image: &Image| -> Vec<u32> {
        image
            .pixels
            .iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect()
    };
    for (name, image) in [("uv", &with_uv), ("unknown", &unknown), ("native", &native)] {
        assert!(bytes(image) == bytes(&p_only), "{name}: image differs");
    }
}
