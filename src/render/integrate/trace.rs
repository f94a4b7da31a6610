//! The Whitted ray tracer (Watt §10.3.1).
//!
//! The image is cut into bands of rows, rendered in parallel (rayon). Inside
//! a band the tracer works a *wavefront* at a time: all camera samples of
//! the band are intersected, the hits grouped by material and shaded in
//! batches of `SHADING_BATCH_SIZE` (one texture call per batch, so a
//! batched VM runs each instruction across the whole batch), and the
//! reflected, refracted and see-through rays they spawn form the next
//! wavefront, until none are left or the depth limit is reached.
//!
//! Samples are splatted through the reconstruction filter into per-band
//! accumulators that reach one row beyond the band; the bands are summed
//! in band order afterwards, so the bytes never depend on the thread count.

use super::band::{
    BAND_ROWS, BandResult, CameraSample, Film, band_camera_samples, resolve_film, selected_bands,
    splat_band,
};
use super::options::RenderStats;
use super::shade::{
    FootprintSource, LightStrata, RenderContext, SurfaceSample, bump_material_batch,
    direct_lighting, escaped_radiance, evaluate_material_texture, modulated_inputs,
    shading_sample_from_surface, texture_outputs_per_material,
};
use crate::render::film::{SampleRng, mix64};
use crate::render::geometry::camera::RayDifferential;
use crate::render::geometry::light::{Light, LightSample};
use crate::render::geometry::mesh::MeshHit;
use crate::render::geometry::packet::{self, PACKET_WIDTH, RayPacket};
use crate::render::geometry::shape::{LocalSurface, ObjectHit, Ray, Shape, ShapePart};
use crate::render::reflection::fresnel_dielectric;
use crate::render::scene::description::Scene;
use crate::render::scene::material::Material;
use crate::render::shading::{
    SHADING_BATCH_SIZE, ShadingBatch, ShadingSample, TextureOutputs, TextureStats,
};
use crate::render::texturing::bump::BumpScratch;
use glam::{DVec3, Vec3, Vec3A};

/// Renders the image with the ray tracer, band by band in parallel; called
/// by `render_scene` inside its thread pool. `None` when the render was
/// cancelled.
pub(crate) fn render_trace(
    context: &RenderContext,
    progress: Option<&(dyn Fn(u32) + Send + Sync)>,
) -> Option<(Film, RenderStats)> {
    use rayon::prelude::*;
    let height = context.height;
    let bands: Vec<BandResult> = selected_bands(context)
        .par_iter()
        .map_init(
            || BandWorkspace::new(context.scene),
            |workspace, &band| {
                if context.cancelled() {
                    return None;
                }
                let first_row = band * BAND_ROWS;
                let last_row = (first_row + BAND_ROWS).min(height);
                let band = render_band(context, workspace, first_row, last_row);
                if let Some(progress) = progress {
                    progress(last_row - first_row);
                }
                Some(band)
            },
        )
        .collect::<Option<_>>()?;
    Some(resolve_film(context, bands))
}

/// Paths whose remaining weight is below this are not continued (the
/// adaptive depth control of Hall & Greenberg 1983).
const MIN_PATH_WEIGHT: f32 = 1e-3;

/// One ray of a wavefront, and whose sample it adds to.
#[derive(Clone, Copy, Debug)]
struct PathRay {
    ray: Ray,
    /// `None` for a ray from the camera (or continuing one unchanged
    /// through a partly opaque surface): its differential is the camera's
    /// at its sample's film point ([`PathRay::differential`]), computed
    /// only where a hit reads it.
    differential: Option<RayDifferential>,
    /// The product of the kr / kt / (1 − opacity) factors along the path.
    weight: Vec3,
    /// Index of the camera sample within the band.
    sample_index: u32,
    depth: u32,
    /// Distinguishes the paths of one camera sample, for their random streams.
    path_key: u64,
}

impl PathRay {
    /// The ray's differential, the camera's for a camera ray (the same
    /// bits `Camera::generate_ray` gives with the ray).
    fn differential(&self, context: &RenderContext, samples: &[CameraSample]) -> RayDifferential {
        self.differential.unwrap_or_else(|| {
            let sample = &samples[self.sample_index as usize];
            context.camera.ray_differential(
                sample.film_x,
                sample.film_y,
                context.differential_scale,
            )
        })
    }
}

/// What the tracer's lighting and secondary rays read of a hit, in world
/// space; what a texture reads is its [`ShadingSample`], written straight
/// into the material's batch, so this stays small.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Interaction {
    /// P, the shading normal (bumped, once the bump stage ran) and the
    /// geometric normal, both normals facing the incident ray.
    pub p_world: Vec3A,
    pub n_world: Vec3A,
    pub ng_world: Vec3A,
    /// The change of the world normal along dP/dx and dP/dy (facing side).
    pub dndx: Vec3A,
    pub dndy: Vec3A,
    pub dpdx: Vec3A,
    pub dpdy: Vec3A,
    /// True when the ray arrived on the outside of the surface.
    pub front_face: bool,
    /// How far secondary rays start off the surface along `ng_world`: the
    /// f32 error bound of P ([`SceneObject::ray_offset`](crate::render::geometry::shape::SceneObject::ray_offset)).
    pub ray_offset: f32,
}

impl Interaction {
    /// The origin of a secondary ray leaving P along `direction`: P moved
    /// by `ray_offset` along the geometric normal, to the side the ray goes
    /// (pbrt-v3 §3.9.5), so neither a bumped shading normal nor rounding
    /// lets it start on the wrong side and hit its own surface.
    pub fn spawn_origin(&self, direction: Vec3A) -> Vec3A {
        let (ng, p) = (self.ng_world, self.p_world);
        let offset = ng * self.ray_offset;
        if ng.dot(direction) < 0.0 {
            p - offset
        } else {
            p + offset
        }
    }
}

impl RenderContext<'_> {
    /// The nearest hit of one ray: a packet of one, so the pixel probe
    /// finds what the wavefront's packets find.
    pub(crate) fn closest_hit(&self, ray: &Ray) -> Option<(usize, ObjectHit)> {
        packet::closest_hits(&self.objects, &RayPacket::from_fn(1, |_| *ray)).get(0)
    }

    fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.objects
            .iter()
            .any(|object| object.occludes(ray, 0.0, t_max))
    }
}

/// What the shading of a material's hits reads beyond P, the normals, the
/// facing side and the spawn offset: the tracer computes only that. One
/// flag per group of derived quantities; each skipped group is left zero
/// in the [`Interaction`] and its sample, and nothing reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct HitNeeds {
    /// The material has a texture: its hits fill a shading batch.
    pub texture: bool,
    /// The texture reads the surface parameterisation: uv, dP/du, dP/dv
    /// (and, with `footprint`, du/dx...).
    pub uv: bool,
    /// The texture reads the footprint lanes from the ray differentials
    /// (dP/dx, dP/dy in object space, the scalar footprint).
    pub footprint: bool,
    /// The material can spawn a reflected or refracted ray (mirror or
    /// transmission weight): those rays' differentials need dP/dx, dP/dy in
    /// world space and dN/dx, dN/dy.
    pub secondary_rays: bool,
}

impl HitNeeds {
    /// Everything (the pixel probe reports the full interaction).
    pub(crate) const ALL: HitNeeds = HitNeeds {
        texture: true,
        uv: true,
        footprint: true,
        secondary_rays: true,
    };

    /// What `material`'s hits need. Only a `.texl` program in plain object
    /// space without a bump stage is taken at its word (the globals its
    /// specialised code reads, and its footprint slice); a native or image
    /// texture, a texture space (which maps by uv or tangents) or a bump
    /// stage (which steps along dP/du, dP/dv) gets every lane, and so does a
    /// program reading a global this list does not know.
    pub(crate) fn of(material: &Material) -> HitNeeds {
        let secondary_rays = material.mirror != Vec3::ZERO || material.transmission != Vec3::ZERO;
        let Some(texture) = &material.texture else {
            return HitNeeds {
                texture: false,
                uv: false,
                footprint: false,
                secondary_rays,
            };
        };
        match texture.stats() {
            TextureStats::Program(program)
                if material.texture_space.is_plain_object_space()
                    && material.bindings.bump.is_none() =>
            {
                let reads = |name: &str| program.globals_read.contains(&name);
                let unknown = program
                    .globals_read
                    .iter()
                    .any(|name| !["P", "N", "I", "uv", "time", "footprint"].contains(name));
                HitNeeds {
                    texture: true,
                    uv: unknown || reads("uv"),
                    footprint: unknown || program.footprint_slice || reads("footprint"),
                    secondary_rays,
                }
            }
            _ => HitNeeds {
                secondary_rays,
                ..HitNeeds::ALL
            },
        }
    }
}

/// Builds the shading sample for a hit: P in both spaces, facing normals,
/// dP/du, dP/dv, and the footprint from the ray differentials (the
/// differential rays meet the tangent plane at P; pbrt-v3 §10.1.1), as
/// far as `needs` asks. Inlined into the band loop, so the sample is
/// built where the batch stores it.
#[inline(always)]
pub(crate) fn interaction_at(
    context: &RenderContext,
    ray: &Ray,
    differential: Option<&RayDifferential>,
    object_index: usize,
    hit: &ObjectHit,
    needs: HitNeeds,
) -> (Interaction, ShadingSample) {
    let local = context.objects[object_index].surface_with(hit, needs.uv);
    let footprint = match differential {
        Some(differential) if needs.footprint || needs.secondary_rays => {
            FootprintSource::RayDifferential(differential)
        }
        _ => FootprintSource::Unknown,
    };
    interaction_from_surface(
        context,
        object_index,
        hit.part,
        hit.mesh_hit.as_ref(),
        &local,
        ray.direction,
        footprint,
        needs.texture,
        needs.secondary_rays,
    )
}

/// The tracer's interaction at a known surface point: the shared shading
/// sample ([`shading_sample_from_surface`]) and what secondary rays need
/// besides (the spawn offset; dN/dx, dN/dy when `normal_differentials`,
/// else zero). `texture_lanes` as `shading_sample_from_surface`'s.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn interaction_from_surface(
    context: &RenderContext,
    object_index: usize,
    part: ShapePart,
    mesh_hit: Option<&MeshHit>,
    local: &LocalSurface,
    incident: Vec3A,
    footprint: FootprintSource,
    texture_lanes: bool,
    normal_differentials: bool,
) -> (Interaction, ShadingSample) {
    let object = &context.objects[object_index];
    let SurfaceSample {
        sample,
        dpdx,
        dpdy,
        front_face,
    } = shading_sample_from_surface(
        context,
        object_index,
        local,
        incident,
        footprint,
        texture_lanes,
    );
    let facing_sign = if front_face { 1.0 } else { -1.0 };
    // dN/dx, dN/dy for the reflected and refracted differentials: the
    // shape's analytic derivative, or on a smooth mesh the derivative of
    // its interpolated vertex normals over the hit triangle.
    let normal_differential = |dp_object: Vec3A| -> Vec3A {
        match (&object.shape, mesh_hit) {
            (Shape::Mesh(mesh_shape), Some(hit)) => mesh_shape
                .mesh
                .shading_normal_differential(hit, dp_object.into())
                .into(),
            _ => object.shape.normal_differential(local.p, part, dp_object),
        }
    };
    let to_world_normal = |dn_object: Vec3A| (object.normal_from_object * dn_object) * facing_sign;
    let (dndx, dndy) = if normal_differentials {
        (
            to_world_normal(normal_differential(sample.dpdx_object.into())),
            to_world_normal(normal_differential(sample.dpdy_object.into())),
        )
    } else {
        (Vec3A::ZERO, Vec3A::ZERO)
    };
    let interaction = Interaction {
        p_world: sample.p_world.into(),
        n_world: sample.n_world.into(),
        ng_world: sample.ng_world.into(),
        dndx,
        dndy,
        dpdx,
        dpdy,
        front_face,
        ray_offset: object.ray_offset(local.p, sample.ng_world.into()),
    };
    (interaction, sample)
}

/// The shadow ray towards `light_sample` and how far it goes: from just
/// off P, on the side of the surface the light is (see
/// [`Interaction::spawn_origin`]).
fn shadow_ray(interaction: &Interaction, light_sample: &LightSample) -> (Ray, f32) {
    // Start on the side the shading normal faces (it decided the light
    // is visible, n·l > 0), even where the geometric normal disagrees
    // (a bumped or interpolated normal near the terminator).
    let ray = Ray::new(
        interaction.spawn_origin(interaction.n_world),
        light_sample.direction,
    );
    // Stop just short of the light: a few ulps of the distance, not a
    // fixed fraction (1e-4 of a 5000-unit shadow ray is half a unit,
    // enough to end it before an occluder wrapped around the light).
    let distance = if light_sample.distance.is_finite() {
        light_sample.distance * (1.0 - 8.0 * f32::EPSILON) - interaction.ray_offset
    } else {
        f32::INFINITY
    };
    (ray, distance)
}

/// The sample `direct_lighting` takes of a light that draws no random
/// numbers (a point or directional light: one stratum, `u1 = u2 = 0`), or
/// `None` for a light that draws them (a sphere light).
fn fixed_light_sample(light: &Light, p: Vec3A) -> Option<LightSample> {
    match light {
        Light::Sphere { .. } => None,
        _ => Some(light.sample(p, 0, 1, 0.0, 0.0)),
    }
}

/// Not yet known: the visibility callback traces the shadow ray itself.
const VISIBILITY_UNKNOWN: f32 = -1.0;

/// The visibility of every fixed light sample ([`fixed_light_sample`]) a
/// batch's lanes will ask for, traced in packets: `visibility[lane *
/// lights + light]` is 0 or 1, or [`VISIBILITY_UNKNOWN`] for a sphere
/// light and for a light behind the shading normal (which
/// `direct_lighting` skips). Each value is the one a scalar shadow ray
/// finds: the packet test is lane-exact.
fn fixed_light_visibility(
    context: &RenderContext,
    interactions: &[Interaction],
    queries: &mut Vec<(u32, Ray, f32)>,
    visibility: &mut Vec<f32>,
) {
    let lights = context.lights.len();
    visibility.clear();
    visibility.resize(interactions.len() * lights, VISIBILITY_UNKNOWN);
    queries.clear();
    for (lane, interaction) in interactions.iter().enumerate() {
        let (p, n) = (interaction.p_world, interaction.n_world);
        for (light_index, light) in context.lights.iter().enumerate() {
            if let Some(light_sample) = fixed_light_sample(light, p)
                && n.dot(light_sample.direction) > 0.0
            {
                let (ray, distance) = shadow_ray(interaction, &light_sample);
                queries.push(((lane * lights + light_index) as u32, ray, distance));
            }
        }
    }
    for chunk in queries.chunks(PACKET_WIDTH) {
        let rays = RayPacket::from_fn(chunk.len(), |lane| chunk[lane].1);
        let mut t_max = [0.0; PACKET_WIDTH];
        for (t, query) in t_max.iter_mut().zip(chunk) {
            *t = query.2;
        }
        let blocked = packet::occluded(&context.objects, &rays, &t_max);
        for (query, blocked) in chunk.iter().zip(blocked) {
            visibility[query.0 as usize] = if blocked { 0.0 } else { 1.0 };
        }
    }
}

/// The tracer's visibility: the packet-traced value where
/// [`fixed_light_visibility`] knows it (`known`, one per light), else one
/// shadow ray ([`shadow_ray`]).
fn shadow_ray_visibility<'a>(
    context: &'a RenderContext,
    interaction: &'a Interaction,
    known: &'a [f32],
    shadow_rays: &'a mut u64,
) -> impl FnMut(usize, &LightSample) -> f32 + 'a {
    move |light_index, light_sample| {
        *shadow_rays += 1;
        match known.get(light_index) {
            Some(&visibility) if visibility != VISIBILITY_UNKNOWN => visibility,
            _ => {
                let (ray, distance) = shadow_ray(interaction, light_sample);
                if context.occluded(&ray, distance) {
                    0.0
                } else {
                    1.0
                }
            }
        }
    }
}

fn reflect(direction: Vec3A, n: Vec3A) -> Vec3A {
    direction - n * (2.0 * direction.dot(n))
}

/// The mirror ray and its differentials (pbrt-v3 §10.1.3).
fn reflected_path(
    interaction: &Interaction,
    ray: &Ray,
    differential: &RayDifferential,
) -> (Ray, RayDifferential) {
    let (n, p) = (interaction.n_world, interaction.p_world);
    let direction = reflect(ray.direction, n);
    let wo = -ray.direction;
    let offset_differential = |aux_direction: Vec3A, dndx: Vec3A| -> Vec3A {
        let dwo = -(aux_direction - ray.direction);
        let d_dn = dwo.dot(n) + wo.dot(dndx);
        (direction - dwo + (dndx * wo.dot(n) + n * d_dn) * 2.0).normalize_or(direction)
    };
    (
        Ray::new(interaction.spawn_origin(direction), direction),
        RayDifferential {
            x_origin: p + interaction.dpdx,
            x_direction: offset_differential(differential.x_direction, interaction.dndx),
            y_origin: p + interaction.dpdy,
            y_direction: offset_differential(differential.y_direction, interaction.dndy),
        },
    )
}

/// The refracted ray for relative index `eta` = n_incident / n_transmitted,
/// or `None` under total internal reflection (Snell; pbrt-v3 §10.1.3 for
/// the differentials).
fn refracted_path(
    interaction: &Interaction,
    ray: &Ray,
    differential: &RayDifferential,
    eta: f32,
) -> Option<(Ray, RayDifferential)> {
    let (n, p) = (interaction.n_world, interaction.p_world);
    let wo = -ray.direction;
    let cos_incident = wo.dot(n);
    let sin_transmitted_squared = eta * eta * (1.0 - cos_incident * cos_incident).max(0.0);
    if sin_transmitted_squared >= 1.0 {
        return None;
    }
    let cos_transmitted = (1.0 - sin_transmitted_squared).sqrt();
    let direction = (ray.direction * eta + n * (eta * cos_incident - cos_transmitted)).normalize();
    let mu = eta * cos_incident - cos_transmitted;
    let offset_differential = |aux_direction: Vec3A, dndx: Vec3A| -> Vec3A {
        let dwo = -(aux_direction - ray.direction);
        let d_dn = dwo.dot(n) + wo.dot(dndx);
        let dmu = (eta - (eta * eta * cos_incident) / cos_transmitted) * d_dn;
        (direction - dwo * eta + dndx * mu + n * dmu).normalize_or(direction)
    };
    Some((
        Ray::new(interaction.spawn_origin(direction), direction),
        RayDifferential {
            x_origin: p + interaction.dpdx,
            x_direction: offset_differential(differential.x_direction, interaction.dndx),
            y_origin: p + interaction.dpdy,
            y_direction: offset_differential(differential.y_direction, interaction.dndy),
        },
    ))
}

/// The buffers one band needs, kept by a worker thread from band to band
/// (rayon's `map_init`), so rendering a band allocates nothing once the
/// first band has sized them: the wavefronts of a 4-row band at 16 spp
/// are megabytes, and allocating them per band cost page faults and
/// allocator traffic on every band.
pub(crate) struct BandWorkspace {
    samples: Vec<CameraSample>,
    wavefront: Vec<PathRay>,
    next_wavefront: Vec<PathRay>,
    /// The wavefront's hits in ray order: (ray index, object index, hit).
    hits: Vec<(u32, u32, ObjectHit)>,
    /// Indices into `hits`, one list per material, in ray order: a stable
    /// grouping by material (a counting sort), without moving the hits.
    hits_by_material: Vec<Vec<u32>>,
    /// Per material, what its hits need ([`HitNeeds::of`], asked once).
    needs_by_material: Vec<HitNeeds>,
    batch: ShadingBatch,
    interactions: Vec<Interaction>,
    outputs_per_material: Vec<Option<TextureOutputs>>,
    bump_scratch: BumpScratch,
    bumped_normals: Vec<Vec3>,
    /// A batch's shadow rays to fixed light samples, and what they found
    /// ([`fixed_light_visibility`]).
    shadow_queries: Vec<(u32, Ray, f32)>,
    visibility: Vec<f32>,
}

impl BandWorkspace {
    pub(crate) fn new(scene: &Scene) -> Self {
        Self {
            samples: Vec::new(),
            wavefront: Vec::new(),
            next_wavefront: Vec::new(),
            hits: Vec::new(),
            hits_by_material: vec![Vec::new(); scene.materials.len()],
            needs_by_material: scene.materials.iter().map(HitNeeds::of).collect(),
            batch: ShadingBatch::with_capacity(SHADING_BATCH_SIZE),
            interactions: Vec::with_capacity(SHADING_BATCH_SIZE),
            outputs_per_material: texture_outputs_per_material(scene),
            bump_scratch: BumpScratch::default(),
            bumped_normals: Vec::with_capacity(SHADING_BATCH_SIZE),
            shadow_queries: Vec::with_capacity(SHADING_BATCH_SIZE),
            visibility: Vec::with_capacity(SHADING_BATCH_SIZE),
        }
    }
}

fn render_band(
    context: &RenderContext,
    workspace: &mut BandWorkspace,
    first_row: u32,
    last_row: u32,
) -> BandResult {
    let mut stats = RenderStats::default();
    let BandWorkspace {
        samples,
        wavefront,
        next_wavefront,
        hits,
        hits_by_material,
        needs_by_material,
        batch,
        interactions,
        outputs_per_material,
        bump_scratch,
        bumped_normals,
        shadow_queries,
        visibility,
    } = workspace;

    band_camera_samples(context, first_row, last_row, samples);
    wavefront.clear();
    wavefront.extend(
        samples
            .iter()
            .enumerate()
            .map(|(sample_index, sample)| PathRay {
                ray: context.camera.primary_ray(sample.film_x, sample.film_y),
                differential: None,
                weight: Vec3::ONE,
                sample_index: sample_index as u32,
                depth: 0,
                path_key: 1,
            }),
    );
    stats.camera_samples = samples.len() as u64;

    let scene = context.scene;
    while !wavefront.is_empty() {
        stats.rays += wavefront.len() as u64;
        hits.clear();
        for list in hits_by_material.iter_mut() {
            list.clear();
        }
        for (packet_index, paths) in wavefront.chunks(PACKET_WIDTH).enumerate() {
            let rays = RayPacket::from_fn(paths.len(), |lane| paths[lane].ray);
            let found = packet::closest_hits(&context.objects, &rays);
            for (lane, path) in paths.iter().enumerate() {
                let ray_index = packet_index * PACKET_WIDTH + lane;
                match found.get(lane) {
                    Some((object_index, hit)) => {
                        hits_by_material[context.objects[object_index].material_index]
                            .push(hits.len() as u32);
                        hits.push((ray_index as u32, object_index as u32, hit));
                    }
                    None => {
                        let differential = path.differential(context, samples);
                        samples[path.sample_index as usize].radiance +=
                            path.weight * escaped_radiance(scene, &path.ray, &differential);
                    }
                }
            }
        }

        // Materials in index order, each material's hits in ray order:
        // the order a stable sort by material gives, so the result is
        // deterministic.
        for (material_index, group) in hits_by_material.iter().enumerate() {
            let material = &scene.materials[material_index];
            let needs = needs_by_material[material_index];
            for chunk in group.chunks(SHADING_BATCH_SIZE) {
                interactions.clear();
                // Only a textured material reads the batch (the texture,
                // then the bump stage); its lanes are written in place.
                let mut lanes = if needs.texture {
                    batch.p_world_origin = context.origin;
                    batch.p_object_origin = DVec3::ZERO;
                    Some(batch.lanes_mut(chunk.len()))
                } else {
                    batch.clear();
                    None
                };
                for (lane, &hit_index) in chunk.iter().enumerate() {
                    let (ray_index, object_index, hit) = &hits[hit_index as usize];
                    let path = &wavefront[*ray_index as usize];
                    // A path at the depth limit spawns nothing.
                    let path_needs = HitNeeds {
                        secondary_rays: needs.secondary_rays && path.depth < context.max_depth,
                        ..needs
                    };
                    let differential = (path_needs.footprint || path_needs.secondary_rays)
                        .then(|| path.differential(context, samples));
                    let (interaction, sample) = interaction_at(
                        context,
                        &path.ray,
                        differential.as_ref(),
                        *object_index as usize,
                        hit,
                        path_needs,
                    );
                    if let Some(lanes) = lanes.as_mut() {
                        lanes.set(lane, &sample);
                    }
                    interactions.push(interaction);
                }
                let outputs = evaluate_material_texture(
                    material,
                    batch,
                    &mut outputs_per_material[material_index],
                    &mut stats,
                );
                // Bump (Watt §8.4): perturb the shading normals before lighting.
                if bump_material_batch(
                    &context.objects,
                    material,
                    batch,
                    outputs,
                    bump_scratch,
                    bumped_normals,
                    &mut stats.bump,
                ) {
                    for (interaction, &normal) in interactions.iter_mut().zip(bumped_normals.iter())
                    {
                        interaction.n_world = normal.into();
                    }
                }
                fixed_light_visibility(context, interactions, shadow_queries, visibility);
                let lights = context.lights.len();
                for (lane, &hit_index) in chunk.iter().enumerate() {
                    let path = &wavefront[hits[hit_index as usize].0 as usize];
                    shade_lane(
                        context,
                        material,
                        outputs,
                        lane,
                        path,
                        &interactions[lane],
                        &visibility[lane * lights..(lane + 1) * lights],
                        samples,
                        next_wavefront,
                        &mut stats,
                    );
                }
            }
        }
        std::mem::swap(wavefront, next_wavefront);
        next_wavefront.clear();
    }

    splat_band(context, first_row, last_row, samples, stats)
}

#[allow(clippy::too_many_arguments)]
fn shade_lane(
    context: &RenderContext,
    material: &Material,
    outputs: Option<&TextureOutputs>,
    lane: usize,
    path: &PathRay,
    interaction: &Interaction,
    known_visibility: &[f32],
    samples: &mut [CameraSample],
    next_wavefront: &mut Vec<PathRay>,
    stats: &mut RenderStats,
) {
    let inputs = modulated_inputs(material, outputs, lane);
    let (p, n) = (interaction.p_world, interaction.n_world);
    let samples_per_pixel = context.samples_per_pixel;
    let sample_index = path.sample_index;
    // Keying the stream is three hashes and the sample's place in its
    // pixel two divisions; both skipped when no light draws (only a
    // drawing light reads them, and its strata).
    let (light_strata, mut rng) = if context.lights_draw_random {
        let sample_in_pixel = sample_index % samples_per_pixel;
        let rng = SampleRng::new(
            context.seed ^ path.path_key,
            sample_index / samples_per_pixel,
            path.depth,
            sample_in_pixel,
            1,
        );
        let light_strata = match &context.adaptive {
            None => sample_in_pixel.into(),
            // An adaptive pass's samples lie in their own pixel.
            Some(pass) => {
                let sample = &samples[sample_index as usize];
                pass.light_strata(sample.film_x as u32, sample.film_y as u32, sample_in_pixel)
            }
        };
        (light_strata, rng)
    } else {
        (LightStrata::from(0), SampleRng::unkeyed())
    };
    let local = direct_lighting(
        context,
        material,
        &inputs,
        p,
        n,
        -path.ray.direction,
        light_strata,
        &mut rng,
        &mut shadow_ray_visibility(
            context,
            interaction,
            known_visibility,
            &mut stats.shadow_rays,
        ),
    );
    let environment_light = context
        .scene
        .environment
        .as_ref()
        .map_or(Vec3::ZERO, |env| {
            env.prefiltered_lighting(
                inputs.coefficients.diffuse,
                inputs.coefficients.specular,
                n.into(),
                (-path.ray.direction).into(),
            )
        });
    samples[sample_index as usize].radiance +=
        path.weight * inputs.opacity * (local + environment_light);

    // Nothing to spawn: no see-through part, no mirror or transmission.
    if path.depth >= context.max_depth
        || (inputs.opacity >= 1.0
            && material.mirror == Vec3::ZERO
            && material.transmission == Vec3::ZERO)
    {
        return;
    }
    let differential = path.differential(context, samples);
    let mut spawn = |ray: Ray, differential: Option<RayDifferential>, weight: Vec3, kind: u64| {
        if weight.max_element() >= MIN_PATH_WEIGHT {
            next_wavefront.push(PathRay {
                ray,
                differential,
                weight,
                sample_index,
                depth: path.depth + 1,
                path_key: mix64(path.path_key.wrapping_mul(4) + kind),
            });
        }
    };
    // See-through part of a partly opaque surface: continue unchanged.
    if inputs.opacity < 1.0 {
        let through = Ray::new(
            interaction.spawn_origin(path.ray.direction),
            path.ray.direction,
        );
        spawn(
            through,
            path.differential,
            path.weight * (1.0 - inputs.opacity),
            1,
        );
    }
    let opaque_weight = path.weight * inputs.opacity;
    // Whitted: I = local + kr R + kt T, with Fresnel dividing a
    // transmissive surface's kt between its reflection and refraction.
    let mut reflection_weight = material.mirror;
    if material.transmission != Vec3::ZERO {
        let (eta, relative_ior) = if interaction.front_face {
            (1.0 / material.ior, material.ior)
        } else {
            (material.ior, 1.0 / material.ior)
        };
        let cos_incident = (-path.ray.direction).dot(n);
        let reflectance = fresnel_dielectric(cos_incident, relative_ior);
        reflection_weight += material.transmission * reflectance;
        if let Some((ray, differential)) =
            refracted_path(interaction, &path.ray, &differential, eta)
        {
            spawn(
                ray,
                Some(differential),
                opaque_weight * material.transmission * (1.0 - reflectance),
                2,
            );
        }
    }
    if reflection_weight != Vec3::ZERO {
        let (ray, differential) = reflected_path(interaction, &path.ray, &differential);
        spawn(
            ray,
            Some(differential),
            opaque_weight * reflection_weight,
            3,
        );
    }
}
