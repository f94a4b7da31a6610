//! Texture space (`render::texturing::space`, Watt §8.7): a solid texture on a
//! moved object is unchanged in object space and changes in world space;
//! `texture_transform` maps P, N (inverse transpose), the differentials and
//! the footprint; bump mapping through a texture space keeps unit normals
//! above the surface, and finite differences and the chain-ruled AD
//! gradient agree with the analytic tilt.
//!
//! Samples are built from real ray hits on the scene's objects
//! (`SceneObject::intersect`), so the transforms come from the scene loader.

use glam::{Affine3A, Quat, Vec2, Vec3, Vec3A};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use texl::render::geometry::shape::{Ray, SceneObject};
use texl::render::shading::{ShadingSample, footprint_of_differentials};
use texl::render::texturing::bump::{
    BumpMethod, BumpScratch, BumpSettings, BumpStats, bump_batch_normals,
};
use texl::render::texturing::space::{SurfaceSpace, TextureSpace, TextureSpaceSettings};
use texl::render::texturing::texl::VmTextureFactory;
use texl::render::{
    NoTextureFactory, Scene, SceneError, ShadingBatch, SurfaceTexture, TextureOutputs, parse_scene,
};

/// A scene file placed in `examples/`, so `file = "marble.texl"` resolves.
fn example_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/texture_space_test.toml")
}

/// One marble sphere (radius 1) placed by `object_transform` (TOML keys of
/// an object), the material's texture-space keys in `material_keys`.
fn marble_scene(material_keys: &str, object_transform: &str) -> Scene {
    let text = format!(
        r#"
[camera]
look_from = [0, 0, 6]
look_at = [0, 0, 0]
fov = 40

[materials.marble]
texture = {{ file = "marble.texl", parameters = {{ scale = 2.0 }} }}
{material_keys}

[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "marble"
{object_transform}
"#
    );
    parse_scene(&text, &example_path(), &VmTextureFactory::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The shading sample where a world ray first hits `object`, with the
/// object-space differentials `dpdx_object`, `dpdy_object` (the footprint
/// as the integrators compute it from them).
fn sample_on(
    object: &SceneObject,
    object_index: u32,
    ray: &Ray,
    dpdx_object: Vec3,
    dpdy_object: Vec3,
) -> ShadingSample {
    let hit = object
        .intersect(ray, 1e-4, f32::INFINITY)
        .expect("the test ray hits the object");
    let local = object.surface_at(&hit);
    let p_world = object.world_from_object.transform_point3a(local.p);
    let n_world = (object.normal_from_object * local.ns).normalize();
    ShadingSample {
        p_object: local.p.into(),
        p_world: p_world.into(),
        n_world: n_world.into(),
        n_object: local.ns.normalize().into(),
        ng_world: (object.normal_from_object * local.ng).normalize().into(),
        incident: ray.direction.normalize().into(),
        uv: local.uv,
        dpdu: (object.world_from_object.matrix3 * local.dpdu).into(),
        dpdv: (object.world_from_object.matrix3 * local.dpdv).into(),
        dpdx_object,
        dpdy_object,
        footprint: footprint_of_differentials(dpdx_object.into(), dpdy_object.into()),
        centroid_object: object.centroid_object.into(),
        object_index,
        ..Default::default()
    }
}

fn evaluate_colour(texture: &dyn SurfaceTexture, samples: &[ShadingSample]) -> Vec<Vec3> {
    let mut batch = ShadingBatch::with_capacity(samples.len());
    for sample in samples {
        batch.push(sample);
    }
    let mut out = TextureOutputs::new(texture.outputs(), batch.len());
    texture.evaluate(&batch, &mut out);
    (0..batch.len()).map(|lane| out.color_at(0, lane)).collect()
}

/// Rays from far outside towards a spread of points around `centre`.
fn rays_towards(centre: Vec3) -> Vec<Ray> {
    (0..24)
        .map(|k| {
            let angle = k as f32 * 0.77;
            let target = centre + 0.6 * Vec3::new(angle.cos(), (k as f32 * 0.31).sin(), 0.0);
            let origin = target + Vec3::new(0.3 * angle.sin(), 0.2, 8.0);
            Ray::new(origin.into(), (target - origin).normalize().into())
        })
        .collect()
}

const MOVED: &str = "translate = [1.5, -0.5, 0.7]\nrotate = [20, 50, -10]";

/// The same object-space points on the sphere, as samples of the sphere
/// placed at the origin and of the moved one.
fn same_object_points(home: &Scene, moved: &Scene) -> (Vec<ShadingSample>, Vec<ShadingSample>) {
    let dx = Vec3::new(0.01, 0.0, 0.0);
    let dy = Vec3::new(0.0, 0.01, 0.0);
    let at_home: Vec<ShadingSample> = rays_towards(Vec3::ZERO)
        .iter()
        .map(|ray| sample_on(&home.objects[0], 0, ray, dx, dy))
        .collect();
    // Carry each home ray into the moved object's frame: the moved object's
    // world_from_object times the home ray hits the same object-space point.
    let moved_object = &moved.objects[0];
    let at_moved: Vec<ShadingSample> = rays_towards(Vec3::ZERO)
        .iter()
        .map(|ray| {
            let moved_ray = ray.transformed(&moved_object.world_from_object);
            sample_on(moved_object, 0, &moved_ray, dx, dy)
        })
        .collect();
    for (a, b) in at_home.iter().zip(&at_moved) {
        assert!((a.p_object - b.p_object).length() < 1e-4);
        assert!((a.p_world - b.p_world).length() > 0.5);
    }
    (at_home, at_moved)
}

#[test]
fn object_space_texture_moves_with_the_object() {
    let home = marble_scene("", "");
    let moved = marble_scene("", MOVED);
    let (at_home, at_moved) = same_object_points(&home, &moved);
    let texture_home = home.materials[0].texture.as_ref().unwrap();
    let texture_moved = moved.materials[0].texture.as_ref().unwrap();
    let colours_home = evaluate_colour(texture_home.as_ref(), &at_home);
    let colours_moved = evaluate_colour(texture_moved.as_ref(), &at_moved);
    for (a, b) in colours_home.iter().zip(&colours_moved) {
        assert!((*a - *b).abs().max_element() < 2e-3, "{a} vs {b}");
    }
    // The explicit `space = "object"` is the same as the default.
    let explicit = marble_scene("space = \"object\"", MOVED);
    let colours_explicit = evaluate_colour(
        explicit.materials[0].texture.as_ref().unwrap().as_ref(),
        &at_moved,
    );
    assert_eq!(colours_explicit, colours_moved);
}

#[test]
fn world_space_texture_stays_in_the_world() {
    let home = marble_scene("space = \"world\"", "");
    let moved = marble_scene("space = \"world\"", MOVED);
    let (at_home, at_moved) = same_object_points(&home, &moved);
    let texture_home = home.materials[0].texture.as_ref().unwrap();
    let texture_moved = moved.materials[0].texture.as_ref().unwrap();
    // The same object-space points now sit elsewhere in the block: the
    // colours change (most of them visibly).
    let colours_home = evaluate_colour(texture_home.as_ref(), &at_home);
    let colours_moved = evaluate_colour(texture_moved.as_ref(), &at_moved);
    let changed = colours_home
        .iter()
        .zip(&colours_moved)
        .filter(|(a, b)| (**a - **b).abs().max_element() > 0.02)
        .count();
    assert!(changed > colours_home.len() / 2, "{changed} changed");
    // And the moved sphere shows the plain (unwrapped, object-space)
    // texture at its WORLD points: the block does not move. (The move is a
    // rotation and a translation, so the footprint is the same in both.)
    let plain = marble_scene("", "");
    let same_world_points: Vec<ShadingSample> = at_moved
        .iter()
        .map(|sample| ShadingSample {
            p_object: sample.p_world,
            n_object: sample.n_world,
            ..*sample
        })
        .collect();
    let colours_world = evaluate_colour(
        plain.materials[0].texture.as_ref().unwrap().as_ref(),
        &same_world_points,
    );
    for (a, b) in colours_world.iter().zip(&colours_moved) {
        assert!((*a - *b).abs().max_element() < 2e-3, "{a} vs {b}");
    }
}

#[test]
fn texture_transform_scale_two_is_the_texture_at_two_p() {
    let plain = marble_scene("", "");
    let scaled = marble_scene("texture_transform = { scale = 2 }", "");
    let plain_texture = plain.materials[0].texture.as_ref().unwrap();
    let scaled_texture = scaled.materials[0].texture.as_ref().unwrap();
    let dx = Vec3::new(0.004, 0.001, 0.0);
    let dy = Vec3::new(0.0, 0.003, 0.002);
    let samples: Vec<ShadingSample> = rays_towards(Vec3::ZERO)
        .iter()
        .map(|ray| sample_on(&scaled.objects[0], 0, ray, dx, dy))
        .collect();
    // What the transform should give: P → 2P, differentials and so the
    // footprint doubled (the band-limited turbulence sees the same
    // octaves), N unchanged by a uniform scale.
    let doubled: Vec<ShadingSample> = samples
        .iter()
        .map(|sample| ShadingSample {
            p_object: 2.0 * sample.p_object,
            dpdx_object: 2.0 * sample.dpdx_object,
            dpdy_object: 2.0 * sample.dpdy_object,
            footprint: 2.0 * sample.footprint,
            ..*sample
        })
        .collect();
    assert_eq!(
        evaluate_colour(scaled_texture.as_ref(), &samples),
        evaluate_colour(plain_texture.as_ref(), &doubled)
    );
    // And it is a different picture from the untransformed one.
    assert_ne!(
        evaluate_colour(scaled_texture.as_ref(), &samples),
        evaluate_colour(plain_texture.as_ref(), &samples)
    );
}

/// A wrapper around a constant texture, for looking at the transformed
/// batch itself.
fn space_with(settings: TextureSpaceSettings, objects: &[SceneObject]) -> TextureSpace {
    TextureSpace::new(
        Arc::new(texl::render::texturing::native::ConstantTexture::new(
            Vec3::ONE,
        )),
        settings,
        objects,
    )
}

fn batch_of(samples: &[ShadingSample]) -> ShadingBatch {
    let mut batch = ShadingBatch::with_capacity(samples.len());
    for sample in samples {
        batch.push(sample);
    }
    batch
}

#[test]
fn normals_transform_by_the_inverse_transpose() {
    // A non-uniform scale and a turn: a normal must stay perpendicular to
    // every transformed tangent, which M N (the wrong rule) does not.
    let texture_from_space = Affine3A::from_scale_rotation_translation(
        Vec3::new(1.0, 4.0, 0.5),
        Quat::from_rotation_z(0.4),
        Vec3::new(0.3, 0.0, -1.0),
    );
    let space = space_with(
        TextureSpaceSettings {
            space: SurfaceSpace::Object,
            texture_from_space,
        },
        &[],
    );
    let normals = [
        Vec3::new(1.0, 1.0, 0.0).normalize(),
        Vec3::new(0.2, -0.7, 0.6).normalize(),
        Vec3::Z,
    ];
    let samples: Vec<ShadingSample> = normals
        .iter()
        .map(|&n| ShadingSample {
            n_object: n,
            ..Default::default()
        })
        .collect();
    let mut transformed = ShadingBatch::default();
    space.transform_batch(&batch_of(&samples), &mut transformed);
    for (lane, &n) in normals.iter().enumerate() {
        let n_texture = transformed.n_object[lane];
        assert!((n_texture.length() - 1.0).abs() < 1e-5);
        let t1 = n.any_orthonormal_vector();
        let t2 = n.cross(t1);
        for tangent in [t1, t2] {
            let tangent_texture = texture_from_space.transform_vector3(tangent);
            assert!(
                n_texture.dot(tangent_texture).abs() < 1e-5 * tangent_texture.length(),
                "lane {lane}: {n_texture} not perpendicular to {tangent_texture}"
            );
        }
        // Same side of the surface as before.
        assert!(n_texture.dot(texture_from_space.transform_vector3(n)) > 0.0);
    }
    // The hand-worked case: scale (1, 4, 1) turns (1, 1, 0)/√2 into
    // (1, 1/4, 0) normalised.
    let stretch = space_with(
        TextureSpaceSettings {
            space: SurfaceSpace::Object,
            texture_from_space: Affine3A::from_scale(Vec3::new(1.0, 4.0, 1.0)),
        },
        &[],
    );
    stretch.transform_batch(&batch_of(&samples[..1]), &mut transformed);
    let expected = Vec3::new(1.0, 0.25, 0.0).normalize();
    assert!((transformed.n_object[0] - expected).length() < 1e-6);
}

#[test]
fn footprint_and_differentials_scale_with_the_transform() {
    let sample = ShadingSample {
        p_object: Vec3::new(0.5, 0.25, -1.0),
        dpdx_object: Vec3::new(0.01, 0.0, 0.0),
        dpdy_object: Vec3::new(0.0, 0.0, 0.005),
        // The mean of the two differentials' lengths.
        footprint: 0.0075,
        ..Default::default()
    };
    let transformed_with = |texture_from_space: Affine3A| {
        let mut transformed = ShadingBatch::default();
        space_with(
            TextureSpaceSettings {
                space: SurfaceSpace::Object,
                texture_from_space,
            },
            &[],
        )
        .transform_batch(&batch_of(&[sample]), &mut transformed);
        transformed
    };
    let tripled = transformed_with(Affine3A::from_scale(Vec3::splat(3.0)));
    assert!((tripled.footprint[0] - 0.0225).abs() < 1e-7);
    assert!((tripled.p_object[0] - 3.0 * sample.p_object).length() < 1e-6);
    assert!((tripled.dpdx_object[0] - 3.0 * sample.dpdx_object).length() < 1e-7);
    // A rotation and a translation do not change the footprint.
    let turned = transformed_with(Affine3A::from_rotation_translation(
        Quat::from_rotation_y(1.1),
        Vec3::new(5.0, 6.0, 7.0),
    ));
    assert!((turned.footprint[0] - 0.0075).abs() < 1e-7);
    // Stretching only z lengthens dP/dy (along z) to 0.025.
    let stretched = transformed_with(Affine3A::from_scale(Vec3::new(1.0, 1.0, 5.0)));
    assert!((stretched.footprint[0] - 0.0175).abs() < 1e-7);
    // Everything in world space passes through untouched.
    assert_eq!(stretched.p_world, vec![sample.p_world]);
    assert_eq!(stretched.incident, vec![sample.incident]);
    assert_eq!(stretched.uv, vec![Vec2::ZERO]);
}

#[test]
fn world_space_carries_the_object_differentials_into_the_world() {
    // An object scaled by 2 and turned: its object-space differential of
    // length 0.01 is 0.02 long in the world, and the footprint follows.
    let world_from_object = Affine3A::from_scale_rotation_translation(
        Vec3::splat(2.0),
        Quat::from_rotation_x(0.5),
        Vec3::new(1.0, 2.0, 3.0),
    );
    let object = SceneObject::new(
        texl::render::geometry::shape::Shape::Sphere { radius: 1.0 },
        0,
        world_from_object,
    );
    let space = space_with(
        TextureSpaceSettings {
            space: SurfaceSpace::World,
            texture_from_space: Affine3A::IDENTITY,
        },
        &[object],
    );
    let p_object = Vec3::new(0.0, 0.0, 1.0);
    let sample = ShadingSample {
        p_object,
        p_world: world_from_object.transform_point3(p_object),
        n_object: Vec3::Z,
        n_world: world_from_object.transform_vector3(Vec3::Z).normalize(),
        dpdx_object: Vec3::new(0.01, 0.0, 0.0),
        dpdy_object: Vec3::new(0.0, 0.01, 0.0),
        footprint: 0.01,
        ..Default::default()
    };
    let mut transformed = ShadingBatch::default();
    space.transform_batch(&batch_of(&[sample]), &mut transformed);
    assert!((transformed.p_object[0] - sample.p_world).length() < 1e-6);
    assert!((transformed.n_object[0] - sample.n_world).length() < 1e-6);
    assert!((transformed.footprint[0] - 0.02).abs() < 1e-6);
    let expected_dx = world_from_object.transform_vector3(sample.dpdx_object);
    assert!((transformed.dpdx_object[0] - expected_dx).length() < 1e-7);
    assert!((transformed.centroid_object[0] - Vec3::new(1.0, 2.0, 3.0)).length() < 1e-6);
}

/// A textured plane turned about y by 35° and moved, with a ramp height
/// B = a·x in the material's texture space, bumped with `method`.
fn ramp_plane_normals(space: &str, method: BumpMethod) -> (Vec<Vec3>, Vec<Vec3>) {
    let text = format!(
        r#"
[camera]
look_from = [0, 3, 3]
look_at = [0, 0, 0]
fov = 40

[materials.ramp]
texture = {{ native = "ramp_height", parameters = {{ slope = 0.5 }} }}
bind = {{ bump = "height" }}
space = "{space}"

[[objects]]
shape = {{ type = "plane" }}
material = "ramp"
rotate = [0, 35, 0]
translate = [0.4, 0, -0.3]
"#
    );
    let scene = parse_scene(&text, &example_path(), &NoTextureFactory).unwrap();
    bumped_normals(&scene, method, Vec3::ZERO, 0.02)
}

/// The bumped normals of the first object's material at rays aimed around
/// `centre` from above, and the geometric normals.
fn bumped_normals(
    scene: &Scene,
    method: BumpMethod,
    centre: Vec3,
    differential: f32,
) -> (Vec<Vec3>, Vec<Vec3>) {
    let material = &scene.materials[scene.objects[0].material_index];
    let texture = material.texture.as_ref().unwrap();
    let samples: Vec<ShadingSample> = (0..32)
        .map(|k| {
            let angle = k as f32 * 0.9;
            let target =
                centre + Vec3::new(angle.cos(), 0.0, angle.sin()) * (0.05 + 0.02 * k as f32);
            let origin = target + Vec3::new(0.5 * angle.sin(), 3.0, 1.0);
            let ray = Ray::new(origin.into(), (target - origin).normalize().into());
            let dx = Vec3::new(differential, 0.0, 0.0);
            let dy = Vec3::new(0.0, 0.0, differential);
            let mut sample = sample_on(&scene.objects[0], 0, &ray, dx, dy);
            // The integrators hand the texture normals facing the ray.
            if sample.ng_world.dot(sample.incident) > 0.0 {
                sample.ng_world = -sample.ng_world;
                sample.n_world = -sample.n_world;
                sample.n_object = -sample.n_object;
            }
            sample
        })
        .collect();
    let batch = batch_of(&samples);
    let mut outputs = TextureOutputs::new(texture.outputs(), batch.len());
    texture.evaluate(&batch, &mut outputs);
    let settings = BumpSettings {
        scale: material.bump.scale,
        method,
    };
    let mut normals = Vec::new();
    let mut stats = BumpStats::default();
    bump_batch_normals(
        &scene.objects,
        &settings,
        material.bindings.bump.unwrap(),
        texture.as_ref(),
        &batch,
        &outputs,
        &mut BumpScratch::default(),
        &mut normals,
        &mut stats,
    );
    if method == BumpMethod::AutomaticDifferentiation {
        assert_eq!(stats.ad_fallback_batches, 0, "the ramp has a gradient");
    }
    (normals, samples.iter().map(|s| s.ng_world).collect())
}

#[test]
fn world_space_ramp_bump_tilts_by_atan_slope_whatever_the_object_turn() {
    // B = 0.5 x_world on the horizontal plane: N' = normalize(−0.5, 1, 0)
    // (Watt §8.4 with the gradient's tangent part; the tilt is atan 0.5).
    let expected = Vec3::new(-0.5, 1.0, 0.0).normalize();
    for method in [
        BumpMethod::FiniteDifference,
        BumpMethod::AutomaticDifferentiation,
    ] {
        let (normals, _) = ramp_plane_normals("world", method);
        for normal in &normals {
            assert!(
                (*normal - expected).length() < 2e-3,
                "{method:?}: {normal} vs {expected}"
            );
        }
    }
    // In object space the ramp turns with the plane: B = 0.5 x_object, and
    // x_object is the world's x turned 35° about y.
    let x_object_in_world = Quat::from_rotation_y(35f32.to_radians()) * Vec3::X;
    let expected_object = (Vec3::Y - 0.5 * x_object_in_world).normalize();
    for method in [
        BumpMethod::FiniteDifference,
        BumpMethod::AutomaticDifferentiation,
    ] {
        let (normals, _) = ramp_plane_normals("object", method);
        for normal in &normals {
            assert!(
                (*normal - expected_object).length() < 2e-3,
                "{method:?}: {normal} vs {expected_object}"
            );
        }
    }
}

#[test]
fn world_space_fbm_bump_keeps_unit_normals_above_the_surface() {
    // A strong fBm bump in a stretched world-space texture on a moved,
    // turned, non-uniformly scaled sphere, with and without a footprint
    // (zero footprint takes the fallback finite-difference step).
    let text = r#"
[camera]
look_from = [0, 3, 3]
look_at = [0, 0, 0]
fov = 40

[materials.bumpy]
texture = { native = "fbm_height", parameters = { frequency = 9.0, amplitude = 0.4, octaves = 6 } }
bind = { bump = "height" }
bump_scale = 8
space = "world"
texture_transform = { scale = [1, 3, 0.5], rotate = [10, 20, 30], translate = [0.2, 0, 0] }

[[objects]]
shape = { type = "sphere", radius = 1 }
material = "bumpy"
translate = [0.3, -0.8, 0.1]
rotate = [0, 40, 15]
scale = [1.5, 0.8, 1.0]
"#;
    let scene = parse_scene(text, &example_path(), &NoTextureFactory).unwrap();
    let mut tilted = 0;
    for differential in [0.0, 0.003] {
        let (normals, geometric) = bumped_normals(
            &scene,
            BumpMethod::FiniteDifference,
            Vec3::new(0.3, -0.8, 0.1),
            differential,
        );
        for (normal, ng) in normals.iter().zip(&geometric) {
            assert!(normal.is_finite(), "{normal}");
            assert!((normal.length() - 1.0).abs() < 1e-4, "{normal}");
            assert!(normal.dot(*ng) >= 0.01 - 1e-5, "{normal} below {ng}");
            if normal.dot(*ng) < 0.99 {
                tilted += 1;
            }
        }
    }
    assert!(tilted > 16, "the bump should tilt most normals ({tilted})");
}

fn scene_error(material_keys: &str) -> SceneError {
    let text = format!(
        r#"
[camera]
look_from = [0, 0, 6]
look_at = [0, 0, 0]
fov = 40

[materials.m]
{material_keys}

[[objects]]
shape = {{ type = "sphere", radius = 1 }}
material = "m"
"#
    );
    parse_scene(&text, Path::new("dir/t.toml"), &NoTextureFactory).unwrap_err()
}

#[test]
fn bad_texture_space_keys_are_reported_with_their_position() {
    let checker = "texture = { native = \"checker\" }\n";
    let error = scene_error(&format!("{checker}space = \"wrold\""));
    assert!(error.message.contains("wrold"), "{error}");
    assert_eq!((error.line, error.column), (9, 9), "{error}");

    let error = scene_error(&format!("{checker}texture_transform = {{ scael = 2 }}"));
    assert!(error.message.contains("scael"), "{error}");
    assert_eq!((error.line, error.column), (9, 23), "{error}");

    let error = scene_error(&format!(
        "{checker}texture_transform = {{ scale = [1, 0, 1] }}"
    ));
    assert!(error.message.contains("non-zero"), "{error}");
    assert_eq!(error.line, 9, "{error}");

    let error = scene_error("space = \"world\"");
    assert!(error.message.contains("with a texture"), "{error}");
    assert_eq!((error.line, error.column), (8, 9), "{error}");
}

#[test]
fn plain_object_space_is_not_wrapped_and_other_spaces_are() {
    let home = marble_scene("", "");
    assert!(home.materials[0].texture_space.is_plain_object_space());
    let world = marble_scene("space = \"world\"", "");
    assert_eq!(world.materials[0].texture_space.space, SurfaceSpace::World);
    let transformed = marble_scene("texture_transform = { translate = [1, 0, 0] }", "");
    assert_eq!(
        transformed.materials[0]
            .texture_space
            .texture_from_space
            .translation,
        Vec3A::new(1.0, 0.0, 0.0)
    );
}
