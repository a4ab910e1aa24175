//! The scenes the suites measure, built through the scene API like every test scene.
//!
//! The skip suite's *wall*: a 12 m wall 5 m ahead that fills both eyes' views (so every
//! pixel is shaded and fragment work shows) and 16 cubes before it, Lambert, opaque,
//! untextured, one light; each feature changes only what it names.

use bevy_ecs::prelude::*;
use eyelet_scene::{
    AlphaMode, HiddenArea, HiddenMesh, Material, Material3d, Mesh, Mesh3d, OcclusionCulling,
    PointLight, ShadingModel, Transform,
};
use eyelet_testkit::scenes::{EYE_HEIGHT, TestScene, pattern_texture};
use glam::{DVec3, Vec2, Vec3};

/// What the wall scene's materials and lights use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// A base-colour texture on the wall and the cubes.
    pub textured: bool,
    /// The cubes' alpha mode (masked cubes take a texture whose alpha has holes).
    pub cubes_alpha: AlphaMode,
    /// Every material's shading model.
    pub model: ShadingModel,
    /// Point lights of unlimited range between the cubes and the wall.
    pub lights: usize,
}

impl Default for Look {
    fn default() -> Self {
        Self {
            textured: false,
            cubes_alpha: AlphaMode::Opaque,
            model: ShadingModel::Lambert,
            lights: 1,
        }
    }
}

/// A feature placed where no eye sees it: what a scene that does not use it still holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unused {
    /// Nothing extra.
    None,
    /// One cube with this look's materials, behind the viewer.
    CubeBehind(Look),
    /// This many extra point lights 50 m behind the viewer, each with a 1 m range.
    LightsOutOfReach(usize),
    /// This many extra cubes behind the viewer.
    CubesBehind(usize),
}

fn material(
    look: &Look,
    kd: Vec3,
    texture: Option<eyelet_scene::Handle<eyelet_scene::Texture>>,
) -> Material {
    Material {
        model: look.model,
        base_color: kd.extend(if look.cubes_alpha == AlphaMode::Blend {
            0.5
        } else {
            1.0
        }),
        ks: Vec3::splat(0.4),
        ns: 24.0,
        base_color_texture: texture,
        ..Material::default()
    }
}

/// The wall scene with `look`, and `unused` out of view.
#[must_use]
pub fn wall(look: Look, unused: Unused) -> TestScene {
    let mut s = TestScene::new("wall");
    let opaque = Look {
        cubes_alpha: AlphaMode::Opaque,
        ..look
    };
    let wall_texture = look
        .textured
        .then(|| s.texture(pattern_texture(64, |_, _| 1.0)));
    s.add(
        Mesh::quad(12.0, 12.0),
        material(&opaque, Vec3::splat(0.6), wall_texture),
        Transform::from_xyz(0.0, EYE_HEIGHT, -5.0),
    );
    cubes_n(&mut s, &look, 0.0, 16);
    match unused {
        Unused::None => {}
        // One cube of `other`'s look at z = +3.5, behind the eyes.
        Unused::CubeBehind(other) => cubes_n(&mut s, &other, 7.0, 1),
        Unused::LightsOutOfReach(n) => {
            for i in 0..n {
                let at = DVec3::new(i as f64, EYE_HEIGHT, 50.0);
                s.point_light(at, Vec3::ONE, 1.0, Some(1.0));
            }
        }
        Unused::CubesBehind(n) => block(&mut s, n, |_| true),
    }
    for i in 0..look.lights {
        let (x, y) = ((i % 8) as f64 - 3.5, (i / 8 % 8) as f64 - 3.5);
        let at = DVec3::new(x * 0.9, EYE_HEIGHT + y * 0.9, -4.3);
        s.point_light(at, Vec3::ONE, 2.0 / look.lights as f32, None);
    }
    s.directional_light(DVec3::new(-0.2, -0.3, -1.0), Vec3::splat(0.3), 0.3);
    s.update();
    s
}

/// `n` (≤ 16) of the 16 cubes in a 4 × 4 grid 3.5 m ahead, moved by `dz` along z.
fn cubes_n(s: &mut TestScene, look: &Look, dz: f64, n: usize) {
    let texture = match look.cubes_alpha {
        // Alpha from a ring: the cubes' faces have holes where the wall shows through.
        AlphaMode::Mask(_) => Some(s.texture(pattern_texture(32, |u, v| {
            let d = Vec2::new(u - 0.5, v - 0.5).length();
            if (0.2..0.4).contains(&d) { 0.0 } else { 1.0 }
        }))),
        _ => look
            .textured
            .then(|| s.texture(pattern_texture(64, |_, _| 1.0))),
    };
    let cube = s.mesh(Mesh::cube(0.4));
    let m = s.material(Material {
        alpha_mode: look.cubes_alpha,
        ..material(look, Vec3::new(0.7, 0.5, 0.3), texture)
    });
    for i in 0..n.min(16) {
        let (x, y) = ((i % 4) as f64 - 1.5, (i / 4) as f64 - 1.5);
        s.spawn(
            cube,
            m,
            Transform::from_xyz(x * 0.8, EYE_HEIGHT + y * 0.8, -3.5 + dz),
        );
    }
}

/// `n` 0.3 m cubes in a block 8 m ahead (as `eyelet_testkit::scenes::cubes` lays them);
/// those for which `behind(i)` holds are mirrored behind the viewer (z > 0), outside both
/// eyes' views.
pub fn block(s: &mut TestScene, n: usize, behind: impl Fn(usize) -> bool) {
    let mesh = s.mesh(Mesh::cube(0.3));
    let m = s.material(Material::new(
        ShadingModel::Lambert,
        Vec3::new(0.3, 0.6, 0.4),
    ));
    let side = (n as f64).cbrt().ceil() as usize;
    for i in 0..n {
        let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
        let z = -8.0 - z as f64 * 0.6;
        let t = Transform::from_xyz(
            (x as f64 - side as f64 / 2.0) * 0.6,
            EYE_HEIGHT + (y as f64 - side as f64 / 2.0) * 0.6,
            if behind(i) { -z } else { z },
        );
        s.spawn(mesh, m, t);
    }
}

/// `n` cubes in a block ahead, `behind(i)` of them behind the viewer, one light.
#[must_use]
pub fn block_scene(n: usize, behind: impl Fn(usize) -> bool) -> TestScene {
    let mut s = TestScene::new(format!("{n} cubes"));
    block(&mut s, n, behind);
    s.directional_light(DVec3::new(-0.3, -0.6, -1.0), Vec3::ONE, 1.0);
    s.update();
    s
}

/// `n` meshes, each its own draw: cubes of `n` sizes (a glTF scene's many small meshes) on
/// a wall 5 m ahead, in four materials, one light; still.
#[must_use]
pub fn mesh_shelf(n: usize) -> TestScene {
    let mut s = TestScene::new(format!("{n} meshes"));
    let colours = [Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE];
    let materials = colours.map(|c| s.material(Material::new(ShadingModel::Lambert, c * 0.7)));
    let side = (n as f64).sqrt().ceil() as usize;
    for i in 0..n {
        let mesh = s.mesh(Mesh::cube(0.1 + 0.05 * i as f32 / n as f32));
        let (x, y) = ((i % side) as f64, (i / side) as f64);
        let t = Transform::from_xyz(
            (x - side as f64 / 2.0) * 0.2,
            EYE_HEIGHT + (y - side as f64 / 2.0) * 0.2,
            -5.0,
        );
        s.spawn(mesh, materials[i % 4], t);
    }
    s.directional_light(DVec3::new(-0.3, -0.6, -1.0), Vec3::ONE, 1.0);
    s.update();
    s
}

/// [`block_scene`] with a lantern: a point light of 3 m range at the middle of the block's
/// near face, which [`move_lights`] carries.
#[must_use]
pub fn lantern_block_scene(n: usize) -> TestScene {
    let mut s = block_scene(n, |_| false);
    s.name = format!("{n} cubes and a lantern");
    let at = DVec3::new(0.0, EYE_HEIGHT, -8.0);
    s.point_light(at, Vec3::new(1.0, 0.8, 0.5), 2.0, Some(3.0));
    s.update();
    s
}

/// [`block_scene`] with a square wall 4 m ahead hiding the whole block (4.4 m, or wider for
/// a block wider than 10 cubes): occlusion culling's case. `occlusion` switches it on or off.
#[must_use]
pub fn walled_block_scene(n: usize, occlusion: bool) -> TestScene {
    let mut s = TestScene::new(format!("{n} cubes behind a wall"));
    block(&mut s, n, |_| false);
    // Seen from the eyes, the block's nearest layer (8 m away, 0.6 m per cube) spans half as
    // much at the wall's 4 m: 0.3 m per cube, and a margin for the eyes' offsets.
    let side = (n as f64).cbrt().ceil() as f32;
    let wall = (0.3 * side + 1.4).max(4.4);
    s.add(
        Mesh::quad(wall, wall),
        Material::new(ShadingModel::Lambert, Vec3::new(0.5, 0.45, 0.4)),
        Transform::from_xyz(-0.3, EYE_HEIGHT, -4.0),
    );
    s.directional_light(DVec3::new(-0.3, -0.6, -1.0), Vec3::ONE, 1.0);
    with_occlusion(&mut s, occlusion);
    s
}

/// Switches occlusion culling in `s` on or off and runs its systems.
pub fn with_occlusion(s: &mut TestScene, enabled: bool) {
    s.world.insert_resource(OcclusionCulling {
        enabled,
        ..OcclusionCulling::default()
    });
    s.update();
}

/// Moves every mesh entity by ±1 cm along x, alternating, so every transform changes each
/// frame.
pub fn move_all(world: &mut World, frame: u64) {
    let dx = if frame.is_multiple_of(2) { 0.01 } else { -0.01 };
    let mut q = world.query_filtered::<&mut Transform, With<Mesh3d>>();
    for mut t in q.iter_mut(world) {
        t.translation.x += dx;
    }
}

/// Despawns 1% of the mesh entities (at least one) each frame and spawns as many again in
/// their places, with their mesh and material.
pub fn churn(world: &mut World, _frame: u64) {
    let mut q = world.query::<(Entity, &Mesh3d, &Material3d, &Transform)>();
    let k = (q.iter(world).len() / 100).max(1);
    let victims: Vec<_> = q
        .iter(world)
        .take(k)
        .map(|(e, mesh, mat, t)| (e, mesh.0, mat.0, *t))
        .collect();
    for (e, mesh, mat, t) in victims {
        world.despawn(e);
        world.spawn((Mesh3d(mesh), Material3d(mat), t));
    }
}

/// Moves every point light by ±1 cm along x, alternating: a lantern carried through a still
/// scene, whose light changes every frame and nothing else does.
pub fn move_lights(world: &mut World, frame: u64) {
    let dx = if frame.is_multiple_of(2) { 0.01 } else { -0.01 };
    let mut q = world.query_filtered::<&mut Transform, With<PointLight>>();
    for mut t in q.iter_mut(world) {
        t.translation.x += dx;
    }
}

/// Turns the head 0.2 rad left and back, alternating: past the turn at which every item's
/// sort depth is recomputed (`TURN_SLACK`), each frame; a look around a still scene.
pub fn turn_head(world: &mut World, frame: u64) {
    let angle = if frame.is_multiple_of(2) { 0.2 } else { -0.2 };
    let mut view = world.resource_mut::<eyelet_scene::StereoView>();
    let head = view.head_position();
    let turn = glam::DQuat::from_rotation_y(angle);
    for eye in &mut view.eyes {
        eye.position = head + turn * (eye.position - head);
        eye.orientation = turn * eye.orientation;
    }
}

/// A lens-shaped visibility mask like those OpenXR runtimes (Monado among them) hand a
/// headset's app: each eye hides what lies outside an ellipse inscribed in its field of
/// view (`half` = the tangents of the half-angles), as a ring of `segments` quads out to
/// twice the field's edge. About 1 − π/4 ≈ 21% of each eye's pixels.
#[must_use]
pub fn lens_mask(half: Vec2, segments: u32) -> HiddenArea {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for k in 0..segments {
        let a = k as f32 / segments as f32 * std::f32::consts::TAU;
        let d = Vec2::new(a.cos(), a.sin()) * half;
        vertices.push(d);
        vertices.push(d * 2.0);
        let (i, j) = (2 * k, 2 * ((k + 1) % segments));
        indices.extend([i, i + 1, j, j, i + 1, j + 1]);
    }
    let mesh = HiddenMesh::new(vertices, indices).expect("a finite, well-indexed ring");
    HiddenArea {
        eyes: [mesh.clone(), mesh],
    }
}
