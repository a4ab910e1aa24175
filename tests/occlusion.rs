//! Occlusion culling never hides anything visible (issue 9, item 4): scenes rendered with
//! and without it give the same pixels, in the f64 reference renderer over many random
//! scenes and on the GPU in a dense one, while most hidden items are skipped.

use eyelet::render::{EyeTextures, Renderer, RendererSettings, read_eyes};
use eyelet::scene::*;
use eyelet_reference::{RenderSettings, render};
use eyelet_testkit::scenes::TestScene;
use glam::{DQuat, DVec3, Vec3};

mod common;

/// A small deterministic generator (xorshift64*), so a failing case can be replayed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn set_occlusion(s: &mut TestScene, enabled: bool) {
    s.world.insert_resource(OcclusionCulling {
        enabled,
        ..OcclusionCulling::default()
    });
    s.update();
}

/// Walls (some double-sided, some facing away) and rotated boxes between the head and a
/// cloud of small cubes and spheres, seen from a jittered head: case `seed`.
fn random_scene(seed: u64) -> TestScene {
    let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let mut s = TestScene::new(format!("random occluders {seed}"));
    s.directional_light(DVec3::new(-0.3, -1.0, -0.5), Vec3::ONE, 2.0);
    s.point_light(
        DVec3::new(0.5, 2.5, -3.0),
        Vec3::new(1.0, 0.8, 0.6),
        8.0,
        None,
    );
    for k in 0..rng.range(1.0, 4.0) as usize {
        let at = DVec3::new(
            rng.range(-2.0, 2.0),
            rng.range(0.6, 2.6),
            rng.range(-6.0, -2.5),
        );
        let turn = DQuat::from_euler(
            glam::EulerRot::YXZ,
            rng.range(-1.2, 1.2),
            rng.range(-0.4, 0.4),
            0.0,
        );
        let material = Material {
            double_sided: k % 2 == 1,
            base_color: Vec3::new(0.3, 0.5, 0.7).extend(1.0),
            ..Material::default()
        };
        let mesh = if rng.next() < 0.5 {
            Mesh::quad(rng.range(0.5, 3.0) as f32, rng.range(0.5, 3.0) as f32)
        } else {
            Mesh::cube(rng.range(0.3, 1.5) as f32)
        };
        s.add(
            mesh,
            material,
            Transform::from_translation(at).with_rotation(turn),
        );
    }
    let cube = s.mesh(Mesh::cube(0.25));
    let ball = s.mesh(Mesh::uv_sphere(0.15, 12, 6));
    let red = s.material(Material::new(ShadingModel::Phong, Vec3::new(0.8, 0.2, 0.1)));
    for i in 0..40 {
        let at = DVec3::new(
            rng.range(-4.0, 4.0),
            rng.range(0.0, 3.2),
            rng.range(-12.0, -3.0),
        );
        let mesh = if i % 3 == 0 { ball } else { cube };
        s.spawn(mesh, red, Transform::from_translation(at));
    }
    let head = DVec3::new(rng.range(-0.3, 0.3), 1.6 + rng.range(-0.2, 0.2), 0.0);
    let look = DQuat::from_rotation_y(rng.range(-0.3, 0.3));
    s.world.insert_resource(StereoView::from_head(
        head,
        look,
        0.063,
        Fov::symmetric(90f64.to_radians(), 90f64.to_radians()),
    ));
    s.update();
    s
}

fn reference_images(s: &TestScene, size: u32) -> [Vec<glam::DVec4>; 2] {
    let images = render(s.frame(), &s.assets(), &RenderSettings::new(size, size))
        .unwrap_or_else(|e| panic!("{}: reference refused: {e}", s.name));
    images.map(|i| i.linear)
}

#[test]
fn reference_images_are_identical_with_and_without_occlusion_culling_in_random_scenes() {
    let size = 48;
    let (mut occluded, mut gathered) = (0, 0);
    for seed in 0..40 {
        let mut s = random_scene(seed);
        set_occlusion(&mut s, false);
        let without = reference_images(&s, size);
        let all = s.frame().items.len();
        set_occlusion(&mut s, true);
        let with = reference_images(&s, size);
        let stats = *s.world.resource::<OcclusionStats>();
        assert_eq!(
            all - s.frame().items.len(),
            stats.occluded as usize,
            "seed {seed}: gathered items and the occluded count disagree"
        );
        for eye in 0..2 {
            let differing = (with[eye].iter().zip(&without[eye]))
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(
                differing, 0,
                "seed {seed}, eye {eye}: {differing} pixels changed when {} hidden items were \
                 skipped ({} occluders)",
                stats.occluded, stats.occluders
            );
        }
        occluded += stats.occluded;
        gathered += all;
    }
    eprintln!("occluded {occluded} of {gathered} in-view items over 40 random scenes");
    // The cases must exercise the culling, not only its absence.
    assert!(
        occluded * 10 > gathered as u32,
        "only {occluded} of {gathered} in-view items were occluded over all cases"
    );
}

/// A 6 m wall 4 m ahead with `n` cubes in a block behind it, and a row of cubes in front of
/// it and beside it that stay visible.
fn dense_scene(n: usize) -> TestScene {
    let mut s = TestScene::new("wall before a block");
    s.directional_light(DVec3::new(-0.4, -1.0, -0.6), Vec3::ONE, 2.5);
    s.add(
        Mesh::quad(6.0, 4.0),
        Material::new(ShadingModel::Lambert, Vec3::new(0.4, 0.4, 0.5)),
        Transform::from_xyz(0.0, 1.6, -4.0),
    );
    let cube = s.mesh(Mesh::cube(0.3));
    let green = s.material(Material::new(
        ShadingModel::BlinnPhong,
        Vec3::new(0.2, 0.7, 0.3),
    ));
    let side = (n as f64).cbrt().ceil() as usize;
    for i in 0..n {
        let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
        let at = DVec3::new(
            x as f64 * 0.5 - 2.5,
            y as f64 * 0.4 + 0.2,
            -6.0 - z as f64 * 0.5,
        );
        s.spawn(cube, green, Transform::from_translation(at));
    }
    for x in [-1.0, 0.0, 1.0, 3.8] {
        s.spawn(
            cube,
            green,
            Transform::from_xyz(x, 1.4, if x > 3.0 { -6.0 } else { -2.0 }),
        );
    }
    s.update();
    s
}

#[test]
fn gpu_images_are_identical_with_and_without_occlusion_culling_behind_a_wall() {
    let gpu = common::gpu();
    let size = 96;
    let mut s = dense_scene(1000);
    let run = |s: &mut TestScene, enabled: bool| {
        set_occlusion(s, enabled);
        let eyes = EyeTextures::new(gpu, size, size, wgpu::TextureFormat::Rgba8UnormSrgb).unwrap();
        let mut r = Renderer::new(gpu, RendererSettings::default());
        let instances = r
            .render(s.frame(), &s.assets(), eyes.targets())
            .unwrap()
            .instances;
        let images = read_eyes(gpu, &eyes.texture).unwrap();
        (images.map(|i| i.rgba8), instances)
    };
    let (without, all) = run(&mut s, false);
    let (with, drawn) = run(&mut s, true);
    assert_eq!(
        with, without,
        "the GPU images changed with occlusion culling on"
    );
    let occluded = s.world.resource::<OcclusionStats>().occluded;
    assert!(
        occluded >= 900 && drawn + occluded == all,
        "expected ≥ 900 of the 1,000 hidden cubes skipped, {all} instances before: skipped \
         {occluded}, drew {drawn}"
    );
    let reference = render(s.frame(), &s.assets(), &RenderSettings::new(size, size)).unwrap();
    for (eye, image) in reference.iter().enumerate() {
        let c = eyelet_testkit::compare::compare_with_reference(&with[eye], image, false);
        assert!(
            c.psnr_db >= 50.0,
            "eye {eye}: {:.1} dB against the reference, expected ≥ 50 ({c:?})",
            c.psnr_db
        );
    }
}
