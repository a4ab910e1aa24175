//! Meshes in shared buffers (`RendererSettings::share_mesh_buffers`): many meshes bind their
//! buffers once a pass, and every frame draws what a renderer giving each mesh buffers of
//! its own draws, through removals that leave holes, meshes that take them, meshes edited
//! in place, a scene outgrowing its first buffers and a forgotten upload.

mod common;

use bevy_ecs::prelude::*;
use common::*;
use eyelet_render::RendererSettings;
use eyelet_scene::*;
use eyelet_testkit::scenes::{TestScene, pattern_texture};
use glam::{DVec3, Vec3, Vec4};

/// Two renderers kept across frames, alike but for `share_mesh_buffers` (on in `a`); their
/// step returns both renderers' stats (shared, own).
fn twin(settings: RendererSettings) -> Twin {
    let with = |share_mesh_buffers| RendererSettings {
        share_mesh_buffers,
        ..settings
    };
    Twin::new(with(true), with(false))
}

/// A shelf of `n` cubes of different sizes (a mesh each, one material), a textured quad
/// (uvs), a vertex-coloured cube and a normal-mapped sphere (tangents): four sets of
/// attributes, so four kinds of shared buffers.
fn scene(n: usize) -> (TestScene, Vec<(Entity, Handle<Mesh>)>) {
    let mut s = TestScene::new("shared mesh buffers");
    let red = s.material(blinn(Vec3::new(0.9, 0.3, 0.2)));
    let cubes = (0..n)
        .map(|i| {
            let mesh = s.mesh(Mesh::cube(0.12 + 0.01 * (i % 9) as f32));
            let t = Transform::from_xyz(
                (i % 8) as f64 * 0.3 - 1.05,
                0.9 + (i / 8) as f64 * 0.3,
                -4.0,
            );
            (s.spawn(mesh, red, t), mesh)
        })
        .collect();
    let texture = s.texture(pattern_texture(16, |u, v| 0.5 + 0.5 * (u * v)));
    s.add(
        Mesh::quad(0.8, 0.8),
        Material {
            base_color_texture: Some(texture),
            ..blinn(Vec3::ONE)
        },
        Transform::from_xyz(-0.6, 1.3, -3.0),
    );
    let cube = Mesh::cube(0.3);
    let colors = (0..cube.positions().len())
        .map(|i| Vec4::new((i % 3) as f32 * 0.5, 0.6, 1.0 - (i % 2) as f32 * 0.5, 1.0))
        .collect();
    s.add(
        cube.with_colors(colors).expect("one colour a vertex"),
        blinn(Vec3::ONE),
        Transform::from_xyz(0.6, 1.3, -3.0),
    );
    let bumps = (0..16)
        .flat_map(|i| [128 + (i % 4) as u8 * 20, 128, 255, 255])
        .collect();
    let normals = Texture::new(4, 4, bumps, Sampler::default())
        .expect("a 4 x 4 normal map")
        .with_encoding(TextureEncoding::Linear);
    let normals = s.texture(normals);
    let sphere = Mesh::uv_sphere(0.25, 12, 8)
        .with_generated_tangents()
        .expect("tangents");
    s.add(
        sphere,
        Material {
            normal_texture: Some(normals),
            ..blinn(Vec3::new(0.4, 0.8, 0.4))
        },
        Transform::from_xyz(0.0, 2.0, -3.0),
    );
    s.directional_light(DVec3::new(0.2, -0.5, -1.0), Vec3::ONE, 2.0);
    (s, cubes)
}

#[test]
fn meshes_in_shared_buffers_draw_what_meshes_with_buffers_of_their_own_draw() {
    for settings in [two_pass(), force_multiview()] {
        let (mut s, mut cubes) = scene(24);
        let mut pair = twin(settings);
        let (shared, own) = pair.step(&mut s, "first frame");
        // Own buffers: at least an index buffer and positions a mesh; shared: one set of
        // buffers for the 24 cubes, and one for each other kind of attributes.
        assert!(
            own.buffer_binds >= 2 * 27 * own.passes,
            "each mesh binds its buffers: {own:?}"
        );
        assert!(
            shared.buffer_binds <= 4 * 6 * shared.passes,
            "shared buffers are bound a few times a pass, expected <= {}: {shared:?}",
            4 * 6 * shared.passes
        );

        // Removed meshes leave holes; a smaller mesh takes one, a larger one goes after.
        for (e, mesh) in cubes.drain(4..7) {
            s.world.despawn(e);
            s.world
                .resource_mut::<Assets<Mesh>>()
                .remove(mesh)
                .expect("removed");
        }
        pair.step(&mut s, "three cubes and their meshes removed");
        let blue = s.material(blinn(Vec3::new(0.2, 0.4, 0.9)));
        let small = s.mesh(Mesh::quad(0.2, 0.2));
        let large = s.mesh(Mesh::uv_sphere(0.15, 10, 6));
        s.spawn(small, blue, Transform::from_xyz(-0.3, 0.6, -3.5));
        s.spawn(large, blue, Transform::from_xyz(0.3, 0.6, -3.5));
        pair.step(&mut s, "a quad and a sphere added");

        // A mesh edited in place, to one with more vertices: it moves elsewhere.
        let (_, edited) = cubes[0];
        s.world
            .resource_mut::<Assets<Mesh>>()
            .replace(edited, Mesh::uv_sphere(0.1, 12, 8))
            .expect("replaced");
        pair.step(&mut s, "a cube's mesh replaced by a sphere");

        // More vertices than the first buffers hold (a sphere of 16 x 12 has 221): further
        // buffers, bound where the draws reach them.
        for i in 0..30 {
            let mesh = s.mesh(Mesh::uv_sphere(0.05 + 0.002 * i as f32, 16, 12));
            let t = Transform::from_xyz(
                (i % 10) as f64 * 0.25 - 1.1,
                0.4,
                -2.5 - (i / 10) as f64 * 0.3,
            );
            s.spawn(mesh, blue, t);
        }
        let (shared, own) = pair.step(&mut s, "30 spheres added");
        assert!(
            shared.buffer_binds < own.buffer_binds / 4,
            "shared buffers bind far less: {} against {}",
            shared.buffer_binds,
            own.buffer_binds
        );

        // Forgotten uploads go up again, to new places.
        pair.a.invalidate();
        pair.b.invalidate();
        pair.step(&mut s, "invalidated");
        let (shared, _) = pair.step(&mut s, "still after invalidating");
        assert!(shared.draw_calls > 0);
        check_against_reference(&s, &pair.images(0), 40.0);
    }
}

#[test]
fn a_mesh_edited_to_nothing_and_back_draws_again() {
    let (mut s, cubes) = scene(3);
    let mut pair = twin(RendererSettings::default());
    pair.step(&mut s, "first frame");
    let (_, mesh) = cubes[1];
    let empty = Mesh::new(Vec::new(), Vec::new(), Vec::new()).expect("an empty mesh is valid");
    let before = pair.step(&mut s, "before the edit").0.draw_calls;
    s.world
        .resource_mut::<Assets<Mesh>>()
        .replace(mesh, empty)
        .expect("replaced");
    let (st, _) = pair.step(&mut s, "the cube's mesh emptied");
    // The cube has a mesh of its own, so a batch of its own: one draw a pass fewer.
    assert_eq!(
        st.draw_calls + st.passes,
        before,
        "an empty mesh draws nothing: {} draws in {} passes, {before} before",
        st.draw_calls,
        st.passes
    );
    s.world
        .resource_mut::<Assets<Mesh>>()
        .replace(mesh, Mesh::cube(0.2))
        .expect("replaced");
    pair.step(&mut s, "the cube back");
    check_against_reference(&s, &pair.images(0), 40.0);
}

#[test]
fn a_mesh_edited_every_frame_keeps_its_place_and_its_draws_replay() {
    let mut s = TestScene::new("a mesh edited every frame");
    let blue = s.material(blinn(Vec3::new(0.2, 0.4, 0.9)));
    let cube = s.mesh(Mesh::cube(0.3));
    s.spawn(cube, blue, Transform::from_xyz(0.0, 1.6, -2.0));
    s.directional_light(DVec3::new(0.2, -0.5, -1.0), Vec3::ONE, 2.0);
    let mut pair = twin(RendererSettings::default());
    pair.step(&mut s, "first frame");
    pair.step(&mut s, "still");
    // A deforming mesh: the same vertex count every frame, new positions.
    for i in 1..5 {
        s.world
            .resource_mut::<Assets<Mesh>>()
            .replace(cube, Mesh::cube(0.3 + 0.02 * i as f32))
            .expect("replaced");
        let (shared, own) = pair.step(&mut s, &format!("edit {i}"));
        assert!(shared.asset_bytes > 0, "edit {i}: the new vertices go up");
        assert_eq!(
            shared.replayed_draws, shared.draw_calls,
            "edit {i}: in shared buffers the mesh goes back to its range, so the draws repeat: {shared:?}"
        );
        assert_eq!(
            own.replayed_draws, 0,
            "edit {i}: with buffers of its own, each edit makes new ones: {own:?}"
        );
    }
    check_against_reference(&s, &pair.images(0), 40.0);
}
