//! Asset stores: validation, handles, change stamps; an asset in use is not removed, and
//! one removed behind the scene's back is reported once, never dropped silently.

mod common;

use bevy_ecs::prelude::*;
use common::warnings::warnings_during;
use common::*;
use eyelet_scene::*;
use glam::{Vec3, Vec4};

#[test]
fn invalid_mesh_is_refused_with_its_reason_and_store_is_unchanged() {
    let mut meshes = Assets::<Mesh>::default();
    let good = meshes.insert(Mesh::cube(1.0)).unwrap();
    let stamp = meshes.stamp();
    let err = Mesh::new(vec![Vec3::ZERO; 3], vec![Vec3::Z; 3], vec![0, 1, 7]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid mesh: index 2 is 7, but there are only 3 vertices"
    );
    let err = Mesh::new(vec![Vec3::ZERO; 3], vec![Vec3::Z; 2], vec![0, 1, 2]).unwrap_err();
    assert!(
        err.to_string().contains("3 positions but 2 normals"),
        "{err}"
    );
    let err = Mesh::new(vec![Vec3::NAN; 3], vec![Vec3::Z; 3], vec![0, 1, 2]).unwrap_err();
    assert!(
        err.to_string().contains("position 0 is not finite"),
        "{err}"
    );
    let err = Mesh::cube(1.0).with_colors(vec![Vec4::ONE; 3]).unwrap_err();
    assert!(
        err.to_string().contains("24 positions but 3 colours"),
        "{err}"
    );
    assert_eq!(meshes.stamp(), stamp);
    assert_eq!(meshes.get(good).unwrap().triangle_count(), 12);
}

#[test]
fn failed_replace_and_modify_keep_the_old_asset() {
    let mut materials = Assets::<Material>::default();
    let h = materials.insert(Material::default()).unwrap();
    let err = materials.modify(h, |m| m.ns = f32::NAN).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid material: ns must be finite and >= 0"
    );
    assert_eq!(materials.get(h).unwrap().ns, 32.0);
    let bad = Material {
        ks: Vec3::new(-1.0, 0.0, 0.0),
        ..Material::default()
    };
    assert!(materials.replace(h, bad).is_err());
    assert_eq!(materials.get(h), Some(&Material::default()));
}

#[test]
fn removed_handle_never_resolves_to_a_reused_slot() {
    let mut textures = Assets::<Texture>::default();
    let t = || Texture::new(1, 1, vec![255; 4], Sampler::default()).unwrap();
    let a = textures.insert(t()).unwrap();
    let before = textures.stamp();
    assert!(textures.remove(a).is_some());
    let b = textures.insert(t()).unwrap();
    assert_eq!(a.index(), b.index(), "the slot is reused");
    assert!(textures.get(a).is_none(), "the stale handle resolved");
    assert!(textures.get(b).is_some());
    assert_eq!(textures.changed_since(before).collect::<Vec<_>>(), vec![b]);
    assert!(textures.remove(a).is_none(), "removing twice");
    assert!(matches!(
        textures.replace(a, t()),
        Err(AssetError::UnknownHandle { kind: "texture" })
    ));
}

#[test]
fn a_store_keeps_no_removal_history_however_many_assets_come_and_go() {
    // Consumers find removed assets by their handles no longer resolving, so the store
    // need not remember removals: its size stays that of its live assets.
    let mut meshes = Assets::<Mesh>::default();
    let keep = meshes.insert(Mesh::cube(1.0)).unwrap();
    for _ in 0..10_000 {
        let h = meshes.insert(Mesh::cube(1.0)).unwrap();
        meshes.remove(h);
    }
    assert_eq!(meshes.len(), 1);
    assert_eq!(meshes.slot_count(), 2, "one slot reused 10,000 times");
    assert!(meshes.contains(keep));
}

#[test]
fn texture_with_wrong_byte_count_is_refused() {
    let err = Texture::new(2, 2, vec![0; 15], Sampler::default()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid texture: 2×2 RGBA8 needs 16 bytes, got 15"
    );
    assert!(Texture::new(0, 2, vec![], Sampler::default()).is_err());
}

#[test]
fn primitive_meshes_are_valid_and_wind_outwards() {
    for mesh in [
        Mesh::cube(1.0),
        Mesh::uv_sphere(1.0, 16, 8),
        Mesh::plane(2.0),
        Mesh::quad(1.0, 2.0),
    ] {
        mesh.validate().unwrap();
        let p = mesh.positions();
        let n = mesh.normals();
        for tri in mesh.indices().chunks(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
            let face = (p[b] - p[a]).cross(p[c] - p[a]);
            let avg = n[a] + n[b] + n[c];
            assert!(
                face.dot(avg) > 0.0,
                "triangle {tri:?} winds against its normals"
            );
        }
    }
}

#[test]
fn a_used_asset_is_not_removed_and_a_removed_one_is_reported_once_not_silently_dropped() {
    let mut s = Scene::new();
    let (mesh, material) = {
        let mut q = s.world.query::<(&Mesh3d, &Material3d)>();
        let (m, mat) = q.single(&s.world).unwrap();
        (m.0, mat.0)
    };
    assert_eq!(
        remove_mesh(&mut s.world, mesh),
        Err(AssetError::InUse {
            kind: "mesh",
            users: 1,
            by: "entities"
        })
    );
    assert!(matches!(
        remove_material(&mut s.world, material),
        Err(AssetError::InUse { users: 1, .. })
    ));
    assert_eq!(
        s.frame().items.len(),
        1,
        "refused removals leave the cube drawn"
    );

    // Removed behind the scene's back, straight from the store: not drawn, said once.
    s.world.resource_mut::<Assets<Mesh>>().remove(mesh);
    let ((), warnings) = warnings_during(|| {
        assert!(s.frame().items.is_empty());
        assert!(s.frame().items.is_empty());
    });
    let about: Vec<_> = warnings
        .iter()
        .filter(|w| w.contains("was removed"))
        .collect();
    assert_eq!(
        about.len(),
        1,
        "expected one warning naming the mesh, got {warnings:?}"
    );
    assert!(about[0].contains("mesh"), "{}", about[0]);
}

#[test]
fn a_texture_a_material_samples_is_not_removed() {
    let mut world = World::new();
    init_scene(&mut world);
    let texture = world
        .resource_mut::<Assets<Texture>>()
        .insert(Texture::new(1, 1, vec![255; 4], Sampler::default()).unwrap())
        .unwrap();
    let material = world
        .resource_mut::<Assets<Material>>()
        .insert(Material {
            base_color_texture: Some(texture),
            ..Material::default()
        })
        .unwrap();
    assert!(matches!(
        remove_texture(&mut world, texture),
        Err(AssetError::InUse {
            by: "materials",
            ..
        })
    ));
    remove_material(&mut world, material).expect("no entity uses the material");
    remove_texture(&mut world, texture).expect("no material samples the texture now");
    assert!(matches!(
        remove_texture(&mut world, texture),
        Err(AssetError::UnknownHandle { kind: "texture" })
    ));
}

#[test]
fn a_normal_map_on_a_mesh_without_tangents_is_skipped_with_one_warning() {
    let mut s = Scene::new();
    let map = s
        .world
        .resource_mut::<Assets<Texture>>()
        .insert(
            Texture::new(1, 1, vec![128, 128, 255, 255], Sampler::default())
                .unwrap()
                .with_encoding(TextureEncoding::Linear),
        )
        .unwrap();
    let material = s
        .world
        .resource_mut::<Assets<Material>>()
        .insert(Material {
            normal_texture: Some(map),
            ..Material::default()
        })
        .unwrap();
    let plain = s
        .world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(0.5))
        .unwrap();
    let tangent = s
        .world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::cube(0.5).with_generated_tangents().unwrap())
        .unwrap();
    let bad = s
        .world
        .spawn((
            Mesh3d(plain),
            Material3d(material),
            Transform::from_xyz(-0.6, 1.6, -2.0),
        ))
        .id();
    s.world.spawn((
        Mesh3d(tangent),
        Material3d(material),
        Transform::from_xyz(0.6, 1.6, -2.0),
    ));
    let mut frame = GatheredFrame::default();
    let ((), logged) = warnings_during(|| {
        for _ in 0..3 {
            frame = s.frame();
        }
    });
    assert_eq!(
        logged.len(),
        1,
        "expected one warning over 3 frames, got {logged:?}"
    );
    assert!(
        logged[0].contains(&bad.to_string()) && logged[0].contains("tangents"),
        "expected the warning to name entity {bad} and tangents, got {:?}",
        logged[0]
    );
    let mapped: Vec<bool> = frame
        .items
        .iter()
        .filter(|i| i.material == material)
        .map(|i| i.features.normal_mapped && i.maps.normal == Some(map))
        .collect();
    assert_eq!(mapped.len(), 2, "both cubes are drawn");
    assert_eq!(
        mapped.iter().filter(|&&m| m).count(),
        1,
        "only the cube with tangents is normal-mapped: {mapped:?}"
    );
}
