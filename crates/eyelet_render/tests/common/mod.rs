//! What the GPU tests share: one device per test binary, rendering helpers, and the
//! reference comparison. Each test binary uses some of them.
#![allow(dead_code)]

use std::sync::OnceLock;

use eyelet_render::{
    EyeImage, EyeImageF32, EyeTextures, FrameStats, GpuContext, RenderError, Renderer,
    RendererSettings, StereoMode, read_eyes, read_eyes_f32,
};
use eyelet_scene::{Material, ShadingModel};
use eyelet_testkit::compare::{Comparison, Thresholds, compare_with_reference};
use eyelet_testkit::scenes::TestScene;
use glam::Vec3;

/// Test images are this many pixels a side.
pub const SIZE: u32 = 192;

/// The one device of this test binary (many GL/EGL instances in one process are fragile).
/// Fails the test, loudly, when there is no adapter.
pub fn ctx() -> &'static GpuContext {
    static CTX: OnceLock<Result<GpuContext, RenderError>> = OnceLock::new();
    match CTX.get_or_init(GpuContext::headless) {
        Ok(ctx) => ctx,
        Err(e) => panic!(
            "GPU tests need an adapter and none was found on WGPU_BACKEND={:?}: {e}",
            std::env::var("WGPU_BACKEND").unwrap_or_default()
        ),
    }
}

/// Renders `scene`'s current frame with a fresh renderer into `size × size` targets of
/// `format`; returns the renderer (for its stats) and the targets.
pub fn render_with(
    scene: &TestScene,
    settings: RendererSettings,
    size: u32,
    format: wgpu::TextureFormat,
) -> (Renderer, EyeTextures) {
    let ctx = ctx();
    let mut renderer = Renderer::new(ctx, settings);
    let eyes = EyeTextures::new(ctx, size, size, format).expect("eye textures");
    renderer
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap_or_else(|e| panic!("{}: render failed: {e}", scene.name));
    (renderer, eyes)
}

/// Both eyes of `scene` as sRGB8, and the renderer that drew them (its stats and keys).
pub fn render_images(scene: &TestScene, settings: RendererSettings) -> (Renderer, [EyeImage; 2]) {
    let (r, eyes) = render_with(scene, settings, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb);
    let images = read_eyes(ctx(), &eyes.texture).expect("readback");
    (r, images)
}

/// Both eyes of `scene` as sRGB8, with the frame's stats.
pub fn render_srgb(scene: &TestScene, settings: RendererSettings) -> ([EyeImage; 2], FrameStats) {
    let (r, images) = render_images(scene, settings);
    (images, r.stats().clone())
}

/// Fails with both eyes' largest difference unless `a` and `b` are the same, pixel for
/// pixel; `what` names the comparison.
pub fn assert_same_images(what: &str, a: &[EyeImage; 2], b: &[EyeImage; 2]) {
    for eye in 0..2 {
        let max = eyelet_testkit::compare::max_difference(&a[eye].rgba8, &b[eye].rgba8);
        assert_eq!(
            max, 0,
            "{what}, eye {eye}: expected the same image, max difference {max}/255"
        );
    }
}

/// Both eyes of `scene` rendered into an `Rgba16Float` target.
pub fn render_f16(scene: &TestScene) -> [EyeImageF32; 2] {
    let (_, eyes) = render_with(
        scene,
        RendererSettings::default(),
        SIZE,
        wgpu::TextureFormat::Rgba16Float,
    );
    read_eyes_f32(ctx(), &eyes.texture).expect("readback")
}

/// The reference's settings for `size × size` eyes, cleared as the GPU renderer clears.
pub fn reference_settings(size: u32) -> eyelet_reference::RenderSettings {
    let mut settings = eyelet_reference::RenderSettings::new(size, size);
    settings.clear_color = RendererSettings::default().clear_color;
    settings
}

/// The reference's images of `scene`.
pub fn reference(scene: &TestScene, size: u32) -> [eyelet_reference::EyeImage; 2] {
    eyelet_testkit::mask::reference(scene, &reference_settings(size))
        .unwrap_or_else(|e| panic!("{}: reference failed: {e}", scene.name))
}

/// Compares a GPU eye with the reference's.
pub fn compare_eye(gpu: &EyeImage, reference: &eyelet_reference::EyeImage) -> Comparison {
    compare_with_reference(&gpu.rgba8, reference, true)
}

/// Default settings with one pass per eye forced.
pub fn two_pass() -> RendererSettings {
    RendererSettings {
        stereo: StereoMode::TwoPass,
        ..Default::default()
    }
}

/// Default settings with one multiview pass forced wherever the device has the feature.
pub fn force_multiview() -> RendererSettings {
    RendererSettings {
        stereo: StereoMode::ForceMultiview,
        ..Default::default()
    }
}

/// Whether this binary's device is on the GL backend.
pub fn is_gl() -> bool {
    ctx().caps.backend == wgpu::Backend::Gl
}

/// A Blinn-Phong material of base colour `kd`.
pub fn blinn(kd: Vec3) -> Material {
    Material::new(ShadingModel::BlinnPhong, kd)
}

/// Fails unless both eyes of `images` match the reference render of `scene` at `min_db` or
/// better, naming the scene, the eye and the comparison.
pub fn check_against_reference(scene: &TestScene, images: &[EyeImage; 2], min_db: f64) {
    let reference = reference(scene, SIZE);
    for eye in 0..2 {
        let c = compare_eye(&images[eye], &reference[eye]);
        assert!(
            c.psnr_db >= min_db,
            "{} eye {eye}: expected >= {min_db} dB against the reference, got {c:?}",
            scene.name
        );
    }
}

/// The four corners of the tangent square `[-t, t]²`, each cut by a triangle `c` wide: a
/// hidden area.
pub fn corners(t: f32, c: f32) -> eyelet_scene::HiddenMesh {
    let mut v = Vec::new();
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        v.push(glam::Vec2::new(sx * t, sy * t));
        v.push(glam::Vec2::new(sx * (t - c), sy * t));
        v.push(glam::Vec2::new(sx * t, sy * (t - c)));
    }
    eyelet_scene::HiddenMesh::new(v, (0..12).collect()).unwrap()
}

/// A renderer and targets kept across frames.
pub struct Kept {
    pub renderer: Renderer,
    pub eyes: EyeTextures,
}

impl Kept {
    pub fn new(size: u32) -> Self {
        Self::with(size, RendererSettings::default())
    }

    pub fn with(size: u32, settings: RendererSettings) -> Self {
        let ctx = ctx();
        Self {
            renderer: Renderer::new(ctx, settings),
            eyes: EyeTextures::new(ctx, size, size, wgpu::TextureFormat::Rgba8UnormSrgb)
                .expect("eye textures"),
        }
    }

    pub fn render(&mut self, s: &mut TestScene) -> FrameStats {
        s.update();
        self.renderer
            .render(s.frame(), &s.assets(), self.eyes.targets())
            .unwrap_or_else(|e| panic!("{}: {e}", s.name))
            .clone()
    }

    pub fn images(&self) -> [EyeImage; 2] {
        eyelet_render::read_eyes(ctx(), &self.eyes.texture).expect("readback")
    }
}

/// Asserts both of the kept renderer's eyes match the reference of `s`'s current frame.
pub fn assert_matches_reference(kept: &Kept, s: &TestScene, step: &str, t: &Thresholds) {
    let gpu = kept.images();
    let reference = reference(s, SIZE);
    for eye in 0..2 {
        let c = compare_eye(&gpu[eye], &reference[eye]);
        eprintln!("{step}, eye {eye}: {c}");
        if let Err(e) = c.check(t) {
            panic!("{step}, eye {eye}: GPU differs from the reference: {e}");
        }
    }
}

/// Two renderers kept across frames, alike but for a setting, each drawing into targets of
/// its own: every frame, both must draw the same draws and the same images. Both draw
/// every frame (`reuse_still_frames` off), so that a still frame tests the setting, not
/// the reuse (`tests/reuse.rs` tests that).
pub struct Twin {
    pub a: Renderer,
    pub b: Renderer,
    pub eyes: [EyeTextures; 2],
}

impl Twin {
    pub fn new(a: RendererSettings, b: RendererSettings) -> Self {
        let eyes = || {
            EyeTextures::new(ctx(), SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
                .expect("eye textures")
        };
        let drawing = |s| RendererSettings {
            reuse_still_frames: false,
            ..s
        };
        Self {
            a: Renderer::new(ctx(), drawing(a)),
            b: Renderer::new(ctx(), drawing(b)),
            eyes: [eyes(), eyes()],
        }
    }

    /// Runs the scene's systems once, renders the frame with both renderers, and fails
    /// unless their draw calls and images are the same; returns their stats (a, b).
    pub fn step(&mut self, s: &mut TestScene, step: &str) -> (FrameStats, FrameStats) {
        s.update();
        let render = |r: &mut Renderer, eyes: &EyeTextures| {
            r.render(s.frame(), &s.assets(), eyes.targets())
                .unwrap_or_else(|e| panic!("{step}: {e}"))
                .clone()
        };
        let a = render(&mut self.a, &self.eyes[0]);
        let b = render(&mut self.b, &self.eyes[1]);
        eprintln!(
            "{step}: {} draws; buffer binds {} / {}, replayed draws {} / {}",
            a.draw_calls, a.buffer_binds, b.buffer_binds, a.replayed_draws, b.replayed_draws
        );
        assert_eq!(
            a.draw_calls, b.draw_calls,
            "{step}: both renderers make the same draws"
        );
        assert_same_images(step, &self.images(0), &self.images(1));
        (a, b)
    }

    /// The images of renderer 0 (`a`) or 1 (`b`).
    pub fn images(&self, which: usize) -> [EyeImage; 2] {
        read_eyes(ctx(), &self.eyes[which].texture).expect("readback")
    }
}

/// `n` cubes of two materials in rows of four, 4 m ahead, and a textured quad behind them:
/// several pipelines, bind groups and meshes. Returns the cubes and the quad.
pub fn cubes_and_a_quad(
    s: &mut TestScene,
    n: usize,
) -> (Vec<bevy_ecs::entity::Entity>, bevy_ecs::entity::Entity) {
    use eyelet_scene::{Mesh, Transform};
    let cube = s.mesh(Mesh::cube(0.4));
    let materials = [
        blinn(Vec3::new(0.9, 0.3, 0.2)),
        blinn(Vec3::new(0.2, 0.5, 0.9)),
    ]
    .map(|m| s.material(m));
    let cubes = (0..n)
        .map(|i| {
            let t =
                Transform::from_xyz((i % 4) as f64 * 0.6 - 0.9, 1.0 + (i / 4) as f64 * 0.6, -4.0);
            s.spawn(cube, materials[i % 2], t)
        })
        .collect();
    let texture = s.texture(eyelet_testkit::scenes::pattern_texture(16, |_, _| 1.0));
    let quad = s.add(
        Mesh::quad(1.5, 1.5),
        Material {
            base_color_texture: Some(texture),
            ..blinn(Vec3::ONE)
        },
        Transform::from_xyz(0.0, 1.6, -5.0),
    );
    (cubes, quad)
}

/// A `size × size` 2-layer depth texture the renderer can keep each eye's depth in
/// (`EyeTargets::with_depth`), readable by copy.
pub fn depth_texture(size: u32) -> wgpu::Texture {
    ctx().device.create_texture(&wgpu::TextureDescriptor {
        label: Some("test depth"),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: eyelet_render::DEPTH_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}
