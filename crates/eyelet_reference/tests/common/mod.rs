//! Scene set-up shared by the integration tests: a real bevy World with eyelet's scene
//! systems, rendered through the public API.

#![allow(dead_code)]

use bevy_ecs::prelude::*;
use eyelet_reference::{EyeImage, RenderSettings, SceneAssets, render};
use eyelet_scene::*;
use glam::{DQuat, DVec2, DVec3, DVec4, Vec3, Vec4};

/// A 90° × 90° field of view: one tangent unit is `width / 2` pixels.
pub fn fov90() -> Fov {
    Fov::symmetric(90f64.to_radians(), 90f64.to_radians())
}

/// A world with the scene resources, the given eyes, no ambient light and exposure 1.
pub struct Scene {
    pub world: World,
    schedule: Schedule,
}

impl Scene {
    /// Eyes `ipd` apart around the origin, looking down −Z.
    pub fn new(ipd: f64) -> Self {
        Self::with_view(StereoView::from_head(
            DVec3::ZERO,
            DQuat::IDENTITY,
            ipd,
            fov90(),
        ))
    }

    pub fn with_view(view: StereoView) -> Self {
        let mut world = World::new();
        init_scene(&mut world);
        world.insert_resource(view);
        world.insert_resource(AmbientLight {
            color: Vec3::ONE,
            intensity: 0.0,
        });
        let mut schedule = Schedule::default();
        add_scene_systems(&mut schedule);
        Self { world, schedule }
    }

    pub fn ambient(&mut self, intensity: f32) -> &mut Self {
        self.world.insert_resource(AmbientLight {
            color: Vec3::ONE,
            intensity,
        });
        self
    }

    pub fn exposure(&mut self, e: f32) -> &mut Self {
        self.world.insert_resource(Exposure(e));
        self
    }

    pub fn mesh(&mut self, m: Mesh) -> Handle<Mesh> {
        self.world
            .resource_mut::<Assets<Mesh>>()
            .insert(m)
            .expect("valid mesh")
    }

    pub fn material(&mut self, m: Material) -> Handle<Material> {
        self.world
            .resource_mut::<Assets<Material>>()
            .insert(m)
            .expect("valid material")
    }

    pub fn texture(&mut self, t: Texture) -> Handle<Texture> {
        self.world
            .resource_mut::<Assets<Texture>>()
            .insert(t)
            .expect("valid texture")
    }

    /// Spawns a mesh with a material at `transform`.
    pub fn spawn(&mut self, mesh: Mesh, material: Material, transform: Transform) -> Entity {
        let mesh = self.mesh(mesh);
        let material = self.material(material);
        self.world
            .spawn((Mesh3d(mesh), Material3d(material), transform))
            .id()
    }

    pub fn spawn_light(&mut self, bundle: impl Bundle) -> Entity {
        self.world.spawn(bundle).id()
    }

    /// Runs the scene systems and returns the gathered frame.
    pub fn frame(&mut self) -> GatheredFrame {
        self.schedule.run(&mut self.world);
        self.world.resource::<GatheredFrame>().clone()
    }

    /// Runs the scene systems and renders both eyes at `size × size`, cleared to `clear`.
    pub fn render_cleared(&mut self, size: u32, clear: DVec4) -> [EyeImage; 2] {
        let frame = self.frame();
        let assets = SceneAssets::from_world(&self.world).expect("asset stores");
        let settings = RenderSettings {
            width: size,
            height: size,
            clear_color: clear,
            ..RenderSettings::new(size, size)
        };
        render(&frame, &assets, &settings).expect("render")
    }

    /// [`render_cleared`](Self::render_cleared) with opaque black.
    pub fn render(&mut self, size: u32) -> [EyeImage; 2] {
        self.render_cleared(size, DVec4::new(0.0, 0.0, 0.0, 1.0))
    }
}

/// An unlit material of linear colour `rgb` and alpha `a`.
pub fn unlit(rgb: Vec3, a: f32) -> Material {
    let mut m = Material::new(ShadingModel::Unlit, rgb);
    m.base_color = rgb.extend(a);
    m
}

pub fn rgba(r: f32, g: f32, b: f32, a: f32) -> Vec4 {
    Vec4::new(r, g, b, a)
}

/// The view-space direction through the centre of pixel `(x, y)` for a symmetric 90° view of
/// `size × size` pixels (z = −1).
pub fn pixel_ray(x: u32, y: u32, size: u32) -> DVec3 {
    let s = size as f64;
    DVec3::new(
        (x as f64 + 0.5) / s * 2.0 - 1.0,
        1.0 - (y as f64 + 0.5) / s * 2.0,
        -1.0,
    )
}

/// Every pixel `(x, y, index)` of an image.
pub fn pixels(img: &EyeImage) -> impl Iterator<Item = (u32, u32, usize)> + '_ {
    (0..img.height)
        .flat_map(move |y| (0..img.width).map(move |x| (x, y, (y * img.width + x) as usize)))
}

pub fn covered_count(img: &EyeImage) -> usize {
    img.coverage.iter().filter(|c| c.is_covered()).count()
}

/// The mean pixel-centre position of the covered pixels.
pub fn centroid(img: &EyeImage) -> DVec2 {
    let mut sum = DVec2::ZERO;
    let mut n = 0.0;
    for (x, y, i) in pixels(img) {
        if img.coverage[i].is_covered() {
            sum += DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            n += 1.0;
        }
    }
    sum / n
}

/// Asserts two colours agree per channel within `tol`, with both in the message.
#[track_caller]
pub fn assert_close(got: DVec4, want: DVec4, tol: f64, what: &str) {
    let err = (got - want).abs().max_element();
    assert!(
        err <= tol,
        "{what}: expected {want}, got {got} (error {err:e} > {tol:e})"
    );
}

/// The linear value of an 8-bit sRGB code.
pub fn decode(c: u8) -> f64 {
    eyelet_reference::srgb::srgb_to_linear(c as f64 / 255.0)
}

/// The decoded RGB (alpha 1) of texel `(i, j)` of `rgba8` with `width` texels per row.
pub fn texel_rgb(rgba8: &[u8], width: u32, i: u32, j: u32) -> DVec4 {
    let k = ((j * width + i) * 4) as usize;
    DVec4::new(
        decode(rgba8[k]),
        decode(rgba8[k + 1]),
        decode(rgba8[k + 2]),
        1.0,
    )
}
