//! The embedded scene of `texl render FILE.texl`: the textured object on a
//! ground plane, a key light with soft shadows, a camera that frames it.

use super::description::{RenderSettings, Scene};
use super::material::Material;
use crate::render::geometry::camera::CameraDesc;
use crate::render::geometry::light::Light;
use crate::render::geometry::mesh::{TriangleMesh, VaseProfile};
use crate::render::geometry::shape::{MeshShape, SceneObject, Shape};
use crate::render::reflection::{ReflectionModel, SurfaceCoefficients};
use crate::render::shading::SurfaceTexture;
use glam::{Affine3A, DVec3, Quat, Vec3, Vec3A};
use std::sync::Arc;

/// The object the texture is shown on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DefaultObject {
    #[default]
    Sphere,
    /// The textured ground plane alone.
    Plane,
    Cube,
    Cylinder,
    /// The mesh module's vase (surface of revolution), 1.6 units tall.
    Vase,
    /// Newell's teapot, tessellated, scaled to about 1.4 units tall.
    Teapot,
}

impl DefaultObject {
    pub const NAMES: [&'static str; 6] = ["sphere", "plane", "cube", "cylinder", "vase", "teapot"];

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "sphere" => Some(Self::Sphere),
            "plane" => Some(Self::Plane),
            "cube" => Some(Self::Cube),
            "cylinder" => Some(Self::Cylinder),
            "vase" => Some(Self::Vase),
            "teapot" => Some(Self::Teapot),
            _ => None,
        }
    }
}

/// Builds the default scene around `texture`, bound by output name (see
/// [`Material::with_texture_by_convention`]). The object's material is a
/// plastic Blinn–Phong; the ground a matte light grey.
pub fn default_scene(texture: Arc<dyn SurfaceTexture>, object: DefaultObject) -> Scene {
    let mut textured = Material::matte("texture", Vec3::ONE);
    textured.model = ReflectionModel::BlinnPhong;
    textured.coefficients = SurfaceCoefficients {
        diffuse: Vec3::ONE,
        specular: Vec3::splat(0.25),
        shininess: 48.0,
        roughness: 0.3,
    };
    let textured = textured.with_texture_by_convention(texture);
    let ground = Material::matte("ground", Vec3::splat(0.6));

    let mut objects = Vec::new();
    let place = |translation: Vec3, rotation_y_degrees: f32| {
        Affine3A::from_rotation_translation(
            Quat::from_rotation_y(rotation_y_degrees.to_radians()),
            translation,
        )
    };
    match object {
        DefaultObject::Plane => {
            objects.push(SceneObject::new(Shape::Plane, 0, Affine3A::IDENTITY));
        }
        DefaultObject::Sphere => {
            objects.push(SceneObject::new(
                Shape::Sphere { radius: 1.0 },
                0,
                place(Vec3::Y, 0.0),
            ));
        }
        DefaultObject::Cube => {
            objects.push(SceneObject::new(
                Shape::Cuboid {
                    half_size: Vec3::splat(0.8),
                },
                0,
                place(Vec3::new(0.0, 0.8, 0.0), 30.0),
            ));
        }
        DefaultObject::Cylinder => {
            objects.push(SceneObject::new(
                Shape::Cylinder {
                    radius: 0.75,
                    height: 1.8,
                    capped: true,
                },
                0,
                place(Vec3::new(0.0, 0.9, 0.0), 0.0),
            ));
        }
        DefaultObject::Vase | DefaultObject::Teapot => {
            // The generated meshes are z-up; the scene is y-up.
            let (mesh, scale) = if object == DefaultObject::Vase {
                (TriangleMesh::vase(&VaseProfile::watt_vase(), 96), 1.2)
            } else {
                (TriangleMesh::teapot(12), 0.45)
            };
            let centroid = mesh.centroid();
            let mut shape_object = SceneObject::new(
                Shape::Mesh(Arc::new(MeshShape::new(mesh))),
                0,
                place(Vec3::ZERO, 20.0)
                    * Affine3A::from_scale(Vec3::splat(scale))
                    * Affine3A::from_rotation_x(-std::f32::consts::FRAC_PI_2),
            );
            shape_object.centroid_object = centroid.into();
            objects.push(shape_object);
        }
    }
    let materials = if object == DefaultObject::Plane {
        vec![textured]
    } else {
        objects.push(SceneObject::new(Shape::Plane, 1, Affine3A::IDENTITY));
        vec![textured, ground]
    };
    let (look_from, look_at) = if object == DefaultObject::Plane {
        (Vec3::new(0.0, 2.5, 5.0), Vec3::new(0.0, 0.0, -1.0))
    } else {
        (Vec3::new(0.0, 2.0, 5.2), Vec3::new(0.0, 0.8, 0.0))
    };
    Scene {
        camera: CameraDesc {
            look_from: look_from.as_dvec3(),
            look_at: look_at.as_dvec3(),
            up: Vec3::Y,
            vertical_fov_degrees: 35.0,
        },
        lights: vec![
            Light::Sphere {
                centre: DVec3::new(4.0, 6.0, 4.0),
                radius: 0.6,
                intensity: Vec3::splat(70.0),
                samples: 8,
            },
            // A dim fill from the camera side so the shadowed side is not black.
            Light::Directional {
                direction: Vec3A::new(0.3, -0.5, -1.0).normalize(),
                radiance: Vec3::splat(0.15),
            },
        ],
        materials,
        objects,
        settings: RenderSettings {
            background: Vec3::new(0.55, 0.62, 0.72),
            ambient: Vec3::splat(0.08),
            ..RenderSettings::default()
        },
        environment: None,
    }
}
