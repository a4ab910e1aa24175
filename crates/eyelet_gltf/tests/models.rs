//! Every model and variant in `$EYELET_ASSETS/gltf` loads; its node, mesh, primitive and
//! triangle counts and its bounds match what the file's JSON says (computed independently
//! from the accessors' min/max and the node transforms); it spawns into a World; and the
//! model-specific checks of issue 8 that need no GPU.

mod common;

use bevy_ecs::name::Name;
use bevy_ecs::world::World;
use common::*;
use eyelet_gltf::{GltfScene, Light};
use eyelet_scene::*;

fn loaded(path: &std::path::Path) -> GltfScene {
    eyelet_gltf::load(path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_model_loads_with_the_counts_and_bounds_its_file_gives() {
    let Some(root) = assets() else { return };
    let files = model_files(&root);
    assert!(files.len() >= 15, "expected every variant, found {files:?}");
    for path in files {
        let scene = loaded(&path);
        let want = expected(&path);
        let got = scene.summary(scene.default_scene);
        eprintln!("{}: {got:?}", path.strip_prefix(&root).unwrap().display());
        let name = path.display();
        assert_eq!(got.nodes, want.nodes, "{name}: nodes");
        assert_eq!(got.meshes, want.meshes, "{name}: meshes");
        assert_eq!(got.primitives, want.primitives, "{name}: primitives");
        assert_eq!(got.triangles, want.triangles, "{name}: triangles");
        assert_eq!(got.lights, want.lights, "{name}: lights");
        let (lo, hi) = scene
            .bounds(scene.default_scene)
            .expect("a model draws something");
        let (wlo, whi) = want.bounds.expect("the JSON has bounds");
        let tol = 1e-4 * (whi - wlo).length().max(1.0);
        assert!(
            (lo - wlo).abs().max_element() < tol && (hi - whi).abs().max_element() < tol,
            "{name}: bounds {lo}..{hi}, the file says {wlo}..{whi}"
        );
    }
}

#[test]
fn every_model_spawns_one_entity_per_node_and_primitive_under_a_root() {
    let Some(root) = assets() else { return };
    for path in model_files(&root) {
        let scene = loaded(&path);
        let mut world = World::new();
        init_scene(&mut world);
        let spawned = scene.spawn(&mut world).unwrap_or_else(|e| panic!("{e}"));
        let s = scene.summary(scene.default_scene);
        let named = world.query::<&Name>().iter(&world).count();
        assert_eq!(named, 1 + s.nodes + s.primitives, "{}", path.display());
        let drawn = world.query::<&Mesh3d>().iter(&world).count();
        assert_eq!(drawn, s.primitives, "{}", path.display());
        assert_eq!(spawned.primitives.len(), s.primitives);
        assert_eq!(spawned.lights.len(), s.lights);
        for e in spawned.nodes.iter().flatten() {
            assert!(
                world.get::<bevy_ecs::hierarchy::ChildOf>(*e).is_some(),
                "every node hangs under the root"
            );
            assert!(world.get::<Name>(*e).is_some());
        }
    }
}

fn model(root: &std::path::Path, rel: &str) -> GltfScene {
    loaded(&root.join(rel))
}

#[test]
fn box_textured_has_its_texture_in_every_variant_including_the_npot_one() {
    let Some(root) = assets() else { return };
    for (rel, size, levels) in [
        ("BoxTextured/glTF-Binary/BoxTextured.glb", 256, 9),
        ("BoxTextured/glTF/BoxTextured.gltf", 211, 8),
        ("BoxTextured/glTF-Embedded/BoxTextured.gltf", 211, 8),
    ] {
        let s = model(&root, rel);
        assert_eq!(s.textures.len(), 1, "{rel}");
        assert_eq!(
            (s.textures[0].width(), s.textures[0].height()),
            (size, size),
            "{rel}"
        );
        let last = s.textures[0].levels().last().map(|l| (l.width, l.height));
        assert_eq!(
            (s.textures[0].level_count(), last),
            (levels, Some((1, 1))),
            "{rel}: expected a mipmap chain of {levels} levels down to 1×1"
        );
        assert_eq!(s.materials[0].base_color_texture, Some(0), "{rel}");
        assert!(s.meshes[0].primitives[0].mesh.uvs().is_some(), "{rel}: UVs");
    }
}

#[test]
fn vertex_colour_models_carry_their_colours() {
    let Some(root) = assets() else { return };
    for rel in [
        "BoxVertexColors/glTF-Embedded/BoxVertexColors.gltf",
        "VertexColorTest/glTF/VertexColorTest.gltf",
    ] {
        let s = model(&root, rel);
        let coloured: Vec<_> = s
            .meshes
            .iter()
            .flat_map(|m| &m.primitives)
            .filter_map(|p| p.mesh.colors())
            .collect();
        assert!(!coloured.is_empty(), "{rel}: no vertex colours");
        let distinct: std::collections::HashSet<[u32; 4]> = coloured
            .iter()
            .flat_map(|c| c.iter())
            .map(|c| c.to_array().map(f32::to_bits))
            .collect();
        assert!(distinct.len() > 2, "{rel}: colours {distinct:?}");
    }
}

#[test]
fn sparse_accessor_values_are_applied() {
    let Some(root) = assets() else { return };
    let s = model(&root, "SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf");
    let p = s.meshes[0].primitives[0].mesh.positions();
    // The base data is a flat grid at y ≤ 1; the sparse part lifts vertices 8, 10 and 12
    // to (1, 2), (3, 3) and (5, 4). (No normals: flat shading unwelds the vertices.)
    let mut lifted: Vec<[i32; 3]> = p
        .iter()
        .filter(|v| v.y > 1.5)
        .map(|v| v.to_array().map(|c| c as i32))
        .collect();
    lifted.sort();
    lifted.dedup();
    assert_eq!(lifted, vec![[1, 2, 0], [3, 3, 0], [5, 4, 0]], "{p:?}");
}

#[test]
fn the_milk_truck_wheels_sit_where_the_hierarchy_puts_them() {
    let Some(root) = assets() else { return };
    for rel in [
        "CesiumMilkTruck/glTF/CesiumMilkTruck.gltf",
        "CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb",
    ] {
        let s = model(&root, rel);
        let json = json_of(&root.join(rel));
        let nodes = json["nodes"].as_array().unwrap();
        // The wheels are the two nodes sharing a mesh; each hangs under a node whose matrix
        // places the axle, under the truck's root node.
        let wheel_mesh = nodes[2]["mesh"].as_u64().unwrap() as usize;
        let mut wheels = Vec::new();
        s.walk(s.default_scene, &mut |i, placed| {
            if s.nodes[i].mesh == Some(wheel_mesh) {
                wheels.push((i, placed.translation));
            }
        });
        assert_eq!(wheels.len(), 2, "{rel}: two wheel nodes");
        for (i, at) in wheels {
            let parent = nodes.iter().position(|n| {
                n["children"]
                    .as_array()
                    .is_some_and(|c| c.iter().any(|c| c.as_u64() == Some(i as u64)))
            });
            let m = &nodes[parent.unwrap()]["matrix"];
            let axle = glam::DVec3::new(
                m[12].as_f64().unwrap(),
                m[13].as_f64().unwrap(),
                m[14].as_f64().unwrap(),
            );
            assert!(
                (at - axle).length() < 1e-6,
                "{rel}: wheel node {i} at {at}, its axle at {axle}"
            );
        }
    }
}

#[test]
fn sphere_lights_are_the_files_kinds_and_values() {
    let Some(root) = assets() else { return };
    let s = model(&root, "DracoSphereLights/sphere_lights.gltf");
    assert_eq!(s.lights.len(), 4);
    let Light::Spot(saber) = s.lights[0].light else {
        panic!("{:?}", s.lights[0])
    };
    assert_eq!(s.lights[0].name.as_deref(), Some("Blue Lightsaber"));
    assert_eq!((saber.intensity, saber.range), (3.0, Some(100.0)));
    assert_eq!((saber.inner_cone_angle, saber.outer_cone_angle), (0.2, 0.8));
    assert_eq!(saber.color, glam::Vec3::new(0.72, 0.71, 1.0));
    let Light::Point(star) = s.lights[1].light else {
        panic!("{:?}", s.lights[1])
    };
    assert_eq!((star.intensity, star.range), (5.0, Some(1000.0)));
    let Light::Directional(arc) = s.lights[2].light else {
        panic!("{:?}", s.lights[2])
    };
    assert_eq!(
        (arc.illuminance, arc.color),
        (1.0, glam::Vec3::splat(0.9)),
        "the default intensity"
    );
    let Light::Spot(plain) = s.lights[3].light else {
        panic!("{:?}", s.lights[3])
    };
    assert_eq!(
        (plain.inner_cone_angle, plain.outer_cone_angle),
        (0.0, std::f32::consts::FRAC_PI_4)
    );
    assert_eq!((plain.intensity, plain.range), (1.0, None));
    // Spawned: four light entities, the kinds on the nodes the file puts them on.
    let mut world = World::new();
    init_scene(&mut world);
    let spawned = s.spawn(&mut world).unwrap();
    assert_eq!(spawned.lights.len(), 4);
    assert!(world.get::<SpotLight>(spawned.nodes[1].unwrap()).is_some());
    assert!(
        world
            .get::<DirectionalLight>(spawned.nodes[2].unwrap())
            .is_some()
    );
    assert!(world.get::<SpotLight>(spawned.nodes[3].unwrap()).is_some());
    assert!(world.get::<PointLight>(spawned.nodes[4].unwrap()).is_some());
    // The saber shines along its node's rotated −Z (the file's quaternion), its children too.
    let mut schedule = bevy_ecs::schedule::Schedule::default();
    add_scene_systems(&mut schedule);
    schedule.run(&mut world);
    let q = glam::DQuat::from_xyzw(
        -0.13959079166529637,
        -0.6590063691119785,
        -0.12632793024247307,
        0.7281938412213848,
    )
    .normalize();
    for node in [1, 2, 3, 4] {
        let forward = world
            .get::<GlobalTransform>(spawned.nodes[node].unwrap())
            .unwrap()
            .forward();
        assert!(
            (forward - q * glam::DVec3::NEG_Z).length() < 1e-6,
            "node {node} shines along {forward}, not {}",
            q * glam::DVec3::NEG_Z
        );
    }
}

#[test]
fn alpha_blend_mode_test_has_its_three_modes() {
    let Some(root) = assets() else { return };
    let s = model(
        &root,
        "AlphaBlendModeTest/glTF-Binary/AlphaBlendModeTest.glb",
    );
    let mode = |name: &str| {
        s.materials
            .iter()
            .find(|m| m.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("{name}"))
            .material
            .alpha_mode
    };
    assert_eq!(mode("MatOpaque"), AlphaMode::Opaque);
    assert_eq!(mode("MatBlend"), AlphaMode::Blend);
    assert_eq!(mode("MatCutoffDefault"), AlphaMode::Mask(0.5));
    assert_eq!(mode("MatCutoff25"), AlphaMode::Mask(0.25));
    assert_eq!(mode("MatCutoff75"), AlphaMode::Mask(0.75));
    let bed = s
        .materials
        .iter()
        .find(|m| m.name.as_deref() == Some("MatBed"))
        .unwrap();
    assert!(!bed.material.double_sided);
    assert!(
        s.materials
            .iter()
            .filter(|m| m.name.as_deref() != Some("MatBed"))
            .all(|m| m.material.double_sided)
    );
}

#[test]
fn texture_settings_test_keeps_each_samplers_wrap_modes() {
    let Some(root) = assets() else { return };
    let s = model(&root, "TextureSettingsTest/glTF/TextureSettingsTest.gltf");
    let wraps: std::collections::HashSet<(WrapMode, WrapMode)> = s
        .textures
        .iter()
        .map(|t| (t.sampler.wrap_u, t.sampler.wrap_v))
        .collect();
    for want in [
        (WrapMode::Repeat, WrapMode::Repeat),
        (WrapMode::Repeat, WrapMode::ClampToEdge),
        (WrapMode::ClampToEdge, WrapMode::Repeat),
        (WrapMode::Repeat, WrapMode::MirroredRepeat),
        (WrapMode::MirroredRepeat, WrapMode::Repeat),
    ] {
        assert!(wraps.contains(&want), "{want:?} missing from {wraps:?}");
    }
}
