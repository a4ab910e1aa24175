//! Scenes built through the real scene API (a bevy `World`, [`init_scene`],
//! [`add_scene_systems`]) for tests, accuracy runs and benchmarks: each shading model,
//! a textured quad, vertex colours, many lights, a spot cone's edge, alpha mask, alpha blend,
//! double-sided faces, lights grazing shiny quads, a textured floor to the horizon, normal /
//! occlusion / emissive maps, and the edge cases of the lighting model.
//!
//! Every scene is seen from the default [`StereoView`](eyelet_scene::StereoView) (head at 1.6 m, looking along −Z,
//! 90° × 90° field of view) and has already run its systems once.
//!
//! This module is the harness ([`TestScene`] and its helpers); the scenes are built in
//! `features.rs`, `placement.rs`, `horizon.rs` and `maps.rs`.

mod features;
mod horizon;
mod maps;
mod placement;
pub mod tradeoff;

use bevy_ecs::prelude::*;
use eyelet_scene::{
    Assets, DirectionalLight, FilterMode, GatheredFrame, Handle, Material, Material3d, Mesh,
    Mesh3d, PointLight, Sampler, SceneAssets, ShadingModel, SpotLight, Texture, Transform,
    WrapMode, add_scene_systems, init_scene,
};
use glam::{DVec3, Vec3};

pub use features::{
    accuracy_scenes, alpha_blend, alpha_mask, cubes, double_sided, edge_cases, grazing_specular,
    inside_view, many_lights, shading, spot_cone, textured_quad, vertex_colors,
};
pub use horizon::{FLOOR_REPEATS, FLOOR_SIZE, checkerboard, horizon_floor};
pub use maps::{bump_normal_map, occlusion_map, surface_maps};
pub use placement::{mirrored_scale, non_uniform_scale};

/// A world with the scene systems, ready to render after [`update`](Self::update).
pub struct TestScene {
    /// A short name for reports.
    pub name: String,
    /// The world; change it and call [`update`](Self::update).
    pub world: World,
    schedule: Schedule,
}

impl TestScene {
    /// An empty scene (the default ambient light, no other lights).
    #[must_use]
    pub fn new(name: impl Into<String>) -> Self {
        let mut world = World::new();
        init_scene(&mut world);
        let mut schedule = Schedule::default();
        add_scene_systems(&mut schedule);
        Self {
            name: name.into(),
            world,
            schedule,
        }
    }

    /// Runs the scene systems once (propagate, bounds, cull, gather).
    ///
    /// First it ends the previous frame as a bevy `App` and `FrameLoop::step` do
    /// (`World::clear_trackers`): removal messages older than a frame are dropped, so a
    /// long loop of spawns and despawns keeps flat memory. Change detection needs no help:
    /// each system compares change ticks with its own last run, whatever happened between.
    pub fn update(&mut self) -> &mut Self {
        self.world.clear_trackers();
        self.schedule.run(&mut self.world);
        self
    }

    /// The gathered frame of the last [`update`](Self::update).
    #[must_use]
    pub fn frame(&self) -> &GatheredFrame {
        self.world.resource::<GatheredFrame>()
    }

    /// The asset stores.
    #[must_use]
    pub fn assets(&self) -> SceneAssets<'_> {
        SceneAssets::from_world(&self.world).expect("init_scene inserted the stores")
    }

    /// Stores a mesh.
    pub fn mesh(&mut self, mesh: Mesh) -> Handle<Mesh> {
        self.world
            .resource_mut::<Assets<Mesh>>()
            .insert(mesh)
            .expect("test meshes are valid")
    }

    /// Stores a material.
    pub fn material(&mut self, material: Material) -> Handle<Material> {
        self.world
            .resource_mut::<Assets<Material>>()
            .insert(material)
            .expect("test materials are valid")
    }

    /// Stores a texture.
    pub fn texture(&mut self, texture: Texture) -> Handle<Texture> {
        self.world
            .resource_mut::<Assets<Texture>>()
            .insert(texture)
            .expect("test textures are valid")
    }

    /// Spawns a mesh entity.
    pub fn spawn(
        &mut self,
        mesh: Handle<Mesh>,
        material: Handle<Material>,
        transform: Transform,
    ) -> Entity {
        self.world
            .spawn((Mesh3d(mesh), Material3d(material), transform))
            .id()
    }

    /// Spawns `mesh` with a new material.
    pub fn add(&mut self, mesh: Mesh, material: Material, transform: Transform) -> Entity {
        let (m, mat) = (self.mesh(mesh), self.material(material));
        self.spawn(m, mat, transform)
    }

    /// Spawns a point light.
    pub fn point_light(
        &mut self,
        at: DVec3,
        color: Vec3,
        intensity: f32,
        range: Option<f32>,
    ) -> Entity {
        self.world
            .spawn((
                PointLight {
                    color,
                    intensity,
                    range,
                },
                Transform::from_translation(at),
            ))
            .id()
    }

    /// Spawns a directional light shining along `direction`.
    pub fn directional_light(&mut self, direction: DVec3, color: Vec3, illuminance: f32) -> Entity {
        let t = Transform::IDENTITY.looking_at(direction, pick_up(direction));
        self.world
            .spawn((DirectionalLight { color, illuminance }, t))
            .id()
    }

    /// Spawns a spot light at `at` aimed at `target`.
    pub fn spot_light(&mut self, at: DVec3, target: DVec3, light: SpotLight) -> Entity {
        let t = Transform::from_translation(at).looking_at(target, pick_up(target - at));
        self.world.spawn((light, t)).id()
    }
}

fn pick_up(direction: DVec3) -> DVec3 {
    if direction.normalize_or_zero().y.abs() > 0.99 {
        DVec3::Z
    } else {
        DVec3::Y
    }
}

/// The eye height of the default view.
pub const EYE_HEIGHT: f64 = 1.6;

fn at(x: f64, y: f64, z: f64) -> Transform {
    Transform::from_xyz(x, EYE_HEIGHT + y, z)
}

fn material(model: ShadingModel, kd: Vec3, ks: f32, ns: f32) -> Material {
    Material {
        model,
        base_color: kd.extend(1.0),
        ka: Vec3::ONE,
        ks: Vec3::splat(ks),
        ns,
        ..Material::default()
    }
}

/// A smooth `n × n` RGBA8 pattern (sRGB colour, alpha from `alpha(x, y)`), bilinear, repeat.
#[must_use]
pub fn pattern_texture(n: u32, alpha: impl Fn(f32, f32) -> f32) -> Texture {
    let mut rgba = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let (u, v) = ((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
            let r = 40.0 + 200.0 * u;
            let g = 60.0 + 160.0 * v;
            let b = 200.0 - 150.0 * (u * v);
            let a = 255.0 * alpha(u, v).clamp(0.0, 1.0);
            rgba.extend([r as u8, g as u8, b as u8, a.round() as u8]);
        }
    }
    Texture::new(
        n,
        n,
        rgba,
        Sampler {
            wrap_u: WrapMode::Repeat,
            wrap_v: WrapMode::Repeat,
            mag_filter: FilterMode::Linear,
            min_filter: FilterMode::Linear,
            mipmap_filter: Some(FilterMode::Linear),
        },
    )
    .expect("size matches")
}
