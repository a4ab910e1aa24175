//! Scenes whose placements test the normal matrix: non-uniform and mirrored scale, on their
//! own and inherited through a parent.

use bevy_ecs::hierarchy::ChildOf;
use eyelet_scene::{Material, Mesh, ShadingModel, Transform};
use glam::{DQuat, DVec3, Vec3};

use super::{TestScene, at, material};

fn shiny(kd: Vec3) -> Material {
    material(ShadingModel::BlinnPhong, kd, 0.6, 40.0)
}

/// A grey wall behind, so most compared pixels are away from the objects' many edges.
fn wall(s: &mut TestScene) {
    let grey = material(ShadingModel::Lambert, Vec3::splat(0.4), 0.0, 1.0);
    s.add(Mesh::quad(12.0, 12.0), grey, at(0.0, 0.0, -6.0));
}

/// Spheres and a cube squashed and stretched along different axes, turned, lit from the
/// side: with the model matrix's linear part instead of its inverse-transpose, the normals
/// and so the shading and highlights would move.
#[must_use]
pub fn non_uniform_scale() -> TestScene {
    let mut s = TestScene::new("non-uniform scale");
    wall(&mut s);
    let sphere = s.mesh(Mesh::uv_sphere(0.4, 12, 6));
    let turn = DQuat::from_euler(glam::EulerRot::YXZ, 0.7, 0.3, 0.2);
    for (i, scale) in [
        DVec3::new(2.2, 0.5, 1.0),
        DVec3::new(0.6, 1.8, 0.8),
        DVec3::new(1.2, 1.2, 0.3),
    ]
    .into_iter()
    .enumerate()
    {
        let m = s.material(shiny(Vec3::new(0.3 + 0.3 * i as f32, 0.6, 0.8)));
        s.spawn(
            sphere,
            m,
            at(-1.4 + 1.4 * i as f64, 0.0, -3.5)
                .with_rotation(turn)
                .with_scale(scale),
        );
    }
    s.add(
        Mesh::cube(0.6),
        shiny(Vec3::new(0.9, 0.5, 0.2)),
        at(0.0, -1.1, -3.0)
            .with_rotation(DQuat::from_euler(glam::EulerRot::YXZ, 0.5, 0.6, 0.0))
            .with_scale(DVec3::new(2.0, 0.4, 1.0)),
    );
    s.point_light(DVec3::new(2.0, 3.0, -1.5), Vec3::ONE, 8.0, None);
    s.directional_light(DVec3::new(-0.4, -0.3, -1.0), Vec3::splat(0.6), 0.6);
    s.update();
    s
}

/// Mirrored placements: one negative scale axis (front faces wind clockwise), two (not
/// mirrored), and a mirrored parent whose child is mirrored back, all non-uniform.
#[must_use]
pub fn mirrored_scale() -> TestScene {
    let mut s = TestScene::new("mirrored scale");
    wall(&mut s);
    let sphere = s.mesh(Mesh::uv_sphere(0.5, 12, 6));
    let cube = s.mesh(Mesh::cube(0.7));
    let turn = DQuat::from_euler(glam::EulerRot::YXZ, 0.6, 0.4, 0.0);
    let a = s.material(shiny(Vec3::new(0.8, 0.3, 0.3)));
    let b = s.material(shiny(Vec3::new(0.3, 0.8, 0.3)));
    let c = s.material(shiny(Vec3::new(0.3, 0.4, 0.9)));
    s.spawn(
        sphere,
        a,
        at(-1.4, 0.4, -3.5)
            .with_rotation(turn)
            .with_scale(DVec3::new(-1.6, 0.8, 1.0)),
    );
    s.spawn(
        cube,
        b,
        at(0.0, 0.4, -3.5)
            .with_rotation(turn)
            .with_scale(DVec3::new(-1.0, -1.4, 1.0)),
    );
    let parent = s.spawn(
        cube,
        c,
        at(1.4, 0.4, -3.5)
            .with_rotation(turn)
            .with_scale(DVec3::new(1.0, 1.0, -0.8)),
    );
    let child = s.spawn(
        sphere,
        a,
        Transform::from_xyz(0.0, -1.6, 0.0).with_scale(DVec3::new(0.6, 1.0, -1.2)),
    );
    s.world.entity_mut(child).insert(ChildOf(parent));
    s.point_light(DVec3::new(1.5, 3.0, -1.0), Vec3::ONE, 8.0, None);
    s.directional_light(DVec3::new(0.3, -0.4, -1.0), Vec3::splat(0.5), 0.5);
    s.update();
    s
}
