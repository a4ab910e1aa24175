//! The test scenes, each built through [`TestScene`] and already updated.

use bevy_ecs::prelude::*;
use eyelet_scene::{AlphaMode, AmbientLight, Material, Mesh, ShadingModel, SpotLight, Transform};
use eyelet_shading::lighting::SPECULAR_GATE_WIDTH;
use glam::{DQuat, DVec3, Vec2, Vec3, Vec4};

use super::{EYE_HEIGHT, TestScene, at, material, pattern_texture};

/// A wall behind everything: a 12 m quad 6 m ahead facing the viewer.
fn wall(scene: &mut TestScene, m: Material) -> Entity {
    scene.add(Mesh::quad(12.0, 12.0), m, at(0.0, 0.0, -6.0))
}

/// A wall and a turned cube lit by a point and a directional light, in one shading model.
#[must_use]
pub fn shading(model: ShadingModel) -> TestScene {
    let mut s = TestScene::new(format!("shading {model:?}"));
    wall(
        &mut s,
        material(model, Vec3::new(0.55, 0.6, 0.7), 0.5, 24.0),
    );
    let turn = DQuat::from_euler(glam::EulerRot::YXZ, 0.6, 0.45, 0.0);
    s.add(
        Mesh::cube(1.0),
        Material {
            emissive: Vec3::new(0.02, 0.0, 0.0),
            ..material(model, Vec3::new(0.8, 0.3, 0.2), 0.6, 40.0)
        },
        at(0.4, -0.1, -3.5).with_rotation(turn),
    );
    s.point_light(
        DVec3::new(1.0, 2.8, -3.0),
        Vec3::new(1.0, 0.95, 0.9),
        6.0,
        None,
    );
    s.directional_light(DVec3::new(-0.3, -0.5, -1.0), Vec3::ONE, 0.5);
    s.update();
    s
}

/// A quad with a smooth base-colour texture, lit.
#[must_use]
pub fn textured_quad() -> TestScene {
    let mut s = TestScene::new("textured quad");
    let tex = s.texture(pattern_texture(8, |_, _| 1.0));
    wall(
        &mut s,
        material(ShadingModel::Lambert, Vec3::splat(0.4), 0.0, 1.0),
    );
    s.add(
        Mesh::quad(4.0, 4.0),
        Material {
            base_color_texture: Some(tex),
            ..material(ShadingModel::BlinnPhong, Vec3::ONE, 0.3, 16.0)
        },
        at(0.0, 0.0, -3.0).with_rotation(DQuat::from_rotation_y(0.3)),
    );
    s.directional_light(DVec3::new(0.2, -0.3, -1.0), Vec3::ONE, 0.9);
    s.update();
    s
}

/// A quad whose corners are red, green, blue and white.
#[must_use]
pub fn vertex_colors() -> TestScene {
    let mut s = TestScene::new("vertex colours");
    wall(
        &mut s,
        material(ShadingModel::Lambert, Vec3::splat(0.4), 0.0, 1.0),
    );
    let quad = Mesh::quad(4.0, 4.0);
    let mesh = Mesh::new(
        quad.positions().to_vec(),
        quad.normals().to_vec(),
        quad.indices().to_vec(),
    )
    .and_then(|m| {
        m.with_colors(vec![
            Vec4::new(1.0, 0.1, 0.1, 1.0),
            Vec4::new(0.1, 1.0, 0.1, 1.0),
            Vec4::new(0.1, 0.1, 1.0, 1.0),
            Vec4::new(1.0, 1.0, 1.0, 1.0),
        ])
    })
    .expect("valid");
    s.add(
        mesh,
        material(ShadingModel::Phong, Vec3::splat(0.9), 0.4, 12.0),
        at(0.0, 0.0, -3.0),
    );
    s.point_light(DVec3::new(-0.5, 2.2, -1.5), Vec3::ONE, 3.0, None);
    s.update();
    s
}

/// A wall under `n` coloured point and spot lights (every fourth a spot) with short ranges
/// half a metre in front of it, a dim directional light, and
/// small cubes that only some of the lights reach. (The wall faces the viewer: on a floor
/// seen at a grazing angle the GPU's snapping of vertices to its subpixel grid moves each
/// light's pool of light by more than the lighting's gradient allows.)
#[must_use]
pub fn many_lights(n: usize) -> TestScene {
    let mut s = TestScene::new(format!("{n} lights and a sun"));
    let grey = material(ShadingModel::BlinnPhong, Vec3::splat(0.6), 0.3, 20.0);
    wall(&mut s, grey);
    let cube = s.mesh(Mesh::cube(0.4));
    let cube_mat = s.material(material(
        ShadingModel::Phong,
        Vec3::new(0.7, 0.7, 0.5),
        0.5,
        30.0,
    ));
    for i in 0..4 {
        let x = -1.5 + i as f64;
        s.spawn(
            cube,
            cube_mat,
            at(x, -1.0 + 0.6 * i as f64, -4.6).with_rotation(DQuat::from_rotation_y(0.4)),
        );
    }
    let rows = n.div_ceil(8);
    for i in 0..n {
        let (col, row) = ((i % 8) as f64, (i / 8) as f64);
        let hue = i as f32 / n as f32;
        let color = Vec3::new(
            0.5 + 0.5 * (hue * std::f32::consts::TAU).cos(),
            0.5 + 0.5 * (hue * std::f32::consts::TAU + 2.1).cos(),
            0.5 + 0.5 * (hue * std::f32::consts::TAU + 4.2).cos(),
        );
        let y = EYE_HEIGHT + (row - (rows as f64 - 1.0) / 2.0) * 1.0;
        let p = DVec3::new(-3.5 + col, y, -5.4);
        // Every fourth light a spot, so the kinds interleave in spawn order and the
        // renderer's per-kind light runs (and each instance's light mask) are exercised.
        if i % 4 == 3 {
            let spot = SpotLight {
                color,
                intensity: 0.3,
                range: Some(1.6),
                inner_cone_angle: 0.3,
                outer_cone_angle: 0.7,
            };
            s.spot_light(p, p + DVec3::new(0.2, -0.1, -1.0), spot);
        } else {
            s.point_light(p, color, 0.2, Some(1.6));
        }
    }
    s.directional_light(DVec3::new(0.1, -0.2, -1.0), Vec3::splat(0.4), 0.3);
    s.update();
    s
}

/// A spot light on a wall, its cone's soft edge in view.
#[must_use]
pub fn spot_cone() -> TestScene {
    let mut s = TestScene::new("spot cone edge");
    let m = material(ShadingModel::BlinnPhong, Vec3::splat(0.7), 0.2, 10.0);
    s.add(Mesh::quad(12.0, 12.0), m, at(0.0, 0.0, -4.0));
    s.spot_light(
        DVec3::new(0.0, EYE_HEIGHT, -0.5),
        DVec3::new(0.3, EYE_HEIGHT, -4.0),
        SpotLight {
            color: Vec3::new(1.0, 0.9, 0.7),
            intensity: 12.0,
            range: Some(20.0),
            inner_cone_angle: 0.25,
            outer_cone_angle: 0.4,
        },
    );
    s.update();
    s
}

/// A masked quad (alpha from a smooth texture, cutoff 0.5) in front of a wall.
#[must_use]
pub fn alpha_mask() -> TestScene {
    let mut s = TestScene::new("alpha mask");
    let tex = s.texture(pattern_texture(8, |u, v| {
        let d = Vec2::new(u - 0.5, v - 0.5).length();
        1.6 - 3.0 * d
    }));
    wall(
        &mut s,
        material(ShadingModel::Lambert, Vec3::new(0.3, 0.5, 0.3), 0.0, 1.0),
    );
    s.add(
        Mesh::quad(4.0, 4.0),
        Material {
            base_color_texture: Some(tex),
            alpha_mode: AlphaMode::Mask(0.5),
            ..material(ShadingModel::Lambert, Vec3::ONE, 0.0, 1.0)
        },
        at(0.0, 0.0, -3.0),
    );
    s.directional_light(DVec3::new(0.0, -0.2, -1.0), Vec3::ONE, 0.9);
    s.update();
    s
}

/// Three overlapping blended quads in front of an opaque wall.
#[must_use]
pub fn alpha_blend() -> TestScene {
    let mut s = TestScene::new("alpha blend");
    wall(
        &mut s,
        material(ShadingModel::Lambert, Vec3::new(0.5, 0.5, 0.5), 0.0, 1.0),
    );
    for (i, (color, alpha)) in [
        (Vec3::new(0.9, 0.2, 0.2), 0.5),
        (Vec3::new(0.2, 0.9, 0.2), 0.4),
        (Vec3::new(0.2, 0.3, 0.9), 0.6),
    ]
    .into_iter()
    .enumerate()
    {
        let f = i as f64;
        s.add(
            Mesh::quad(2.5, 2.5),
            Material {
                base_color: color.extend(alpha),
                alpha_mode: AlphaMode::Blend,
                ..material(ShadingModel::Lambert, color, 0.0, 1.0)
            },
            at(-0.8 + 0.8 * f, 0.5 - 0.5 * f, -2.5 - 0.7 * f),
        );
    }
    s.directional_light(DVec3::new(0.1, -0.2, -1.0), Vec3::ONE, 0.8);
    s.update();
    s
}

/// Double-sided quads seen from behind, a single-sided one seen from behind (culled), and a
/// mirrored cube (clockwise front faces).
#[must_use]
pub fn double_sided() -> TestScene {
    let mut s = TestScene::new("double sided");
    wall(
        &mut s,
        material(ShadingModel::Lambert, Vec3::splat(0.35), 0.0, 1.0),
    );
    let two = Material {
        double_sided: true,
        ..material(
            ShadingModel::BlinnPhong,
            Vec3::new(0.9, 0.6, 0.2),
            0.4,
            20.0,
        )
    };
    // Its front faces away from the viewer: the back is drawn, lit with the flipped normal.
    s.add(
        Mesh::quad(2.0, 2.0),
        two.clone(),
        at(-1.2, 0.6, -3.0).with_rotation(DQuat::from_rotation_y(std::f64::consts::PI - 0.4)),
    );
    s.add(
        Mesh::quad(2.0, 2.0),
        two,
        at(1.2, 0.6, -3.0).with_rotation(DQuat::from_rotation_y(0.5)),
    );
    // Single-sided and facing away: culled, the wall shows through.
    s.add(
        Mesh::quad(1.5, 1.5),
        material(ShadingModel::Lambert, Vec3::new(0.1, 0.9, 0.1), 0.0, 1.0),
        at(0.0, -1.0, -2.8).with_rotation(DQuat::from_rotation_y(std::f64::consts::PI)),
    );
    // Mirrored: negative scale along x.
    s.add(
        Mesh::cube(0.9),
        material(ShadingModel::Phong, Vec3::new(0.3, 0.5, 0.9), 0.5, 30.0),
        at(1.0, -1.0, -3.2)
            .with_rotation(DQuat::from_euler(glam::EulerRot::YXZ, 0.5, 0.4, 0.0))
            .with_scale(DVec3::new(-1.0, 1.0, 1.0)),
    );
    s.point_light(DVec3::new(0.0, 2.5, -1.0), Vec3::ONE, 3.0, None);
    s.update();
    s
}

/// The lighting model's edge cases in one frame: `ns = 0`, a zero normal, a light at the
/// surface, a spot cone with equal angles, an extreme exposure, a zero-scale placement,
/// normal maps on zero tangents and on zero normals.
/// Only its finiteness is tested (its values are defined but not smooth).
#[must_use]
pub fn edge_cases() -> TestScene {
    let mut s = TestScene::new("edge cases");
    let flat = Mesh::quad(3.0, 3.0);
    let zero_normals = Mesh::new(
        flat.positions().to_vec(),
        vec![Vec3::ZERO; 4],
        flat.indices().to_vec(),
    )
    .expect("valid");
    s.add(
        zero_normals,
        material(ShadingModel::BlinnPhong, Vec3::ONE, 1.0, 0.0),
        at(-1.6, 0.0, -3.0),
    );
    s.add(
        Mesh::quad(3.0, 3.0),
        material(ShadingModel::Phong, Vec3::ONE, 1.0, 0.0),
        at(1.6, 0.0, -3.0),
    );
    s.add(
        Mesh::uv_sphere(0.5, 12, 6),
        material(ShadingModel::BlinnPhong, Vec3::ONE, 1.0, 1e4),
        at(0.0, -1.2, -2.5).with_scale(DVec3::new(1.0, 0.0, 1.0)),
    );
    // Normal maps on degenerate frames: zero tangents on a quad, and zero normals with
    // tangents (both fall back to the geometric normal, which for the second is zero).
    let bumps = s.texture(super::bump_normal_map(8, 0.05));
    let mapped = Material {
        normal_texture: Some(bumps),
        normal_scale: 3.0,
        ..material(ShadingModel::BlinnPhong, Vec3::ONE, 1.0, 0.0)
    };
    let zero_tangents = Mesh::quad(1.0, 1.0)
        .with_tangents(vec![glam::Vec4::ZERO; 4])
        .expect("valid");
    s.add(zero_tangents, mapped.clone(), at(-1.6, 1.4, -3.0));
    let unnormal = Mesh::new(
        flat.positions().to_vec(),
        vec![Vec3::ZERO; 4],
        flat.indices().to_vec(),
    )
    .and_then(|m| m.with_uvs(flat.uvs().expect("quad UVs").to_vec()))
    .and_then(|m| m.with_tangents(vec![glam::Vec4::new(1.0, 0.0, 0.0, 1.0); 4]))
    .expect("valid");
    s.add(
        unnormal,
        mapped,
        at(1.6, 1.4, -3.5).with_scale(DVec3::splat(0.3)),
    );
    wall(&mut s, material(ShadingModel::Lambert, Vec3::ONE, 0.0, 1.0));
    // A light exactly on the right quad's surface, and one on the wall.
    s.point_light(DVec3::new(1.6, EYE_HEIGHT, -3.0), Vec3::ONE, 1e3, None);
    s.point_light(DVec3::new(0.0, EYE_HEIGHT, -6.0), Vec3::ONE, 5.0, Some(0.0));
    s.spot_light(
        DVec3::new(0.0, EYE_HEIGHT, 0.0),
        DVec3::new(0.0, EYE_HEIGHT, -6.0),
        SpotLight {
            color: Vec3::ONE,
            intensity: 50.0,
            range: None,
            inner_cone_angle: 0.3,
            outer_cone_angle: 0.3,
        },
    );
    // Light and view opposite: behind the viewer, shining at it.
    s.directional_light(DVec3::new(0.0, 0.0, 1.0), Vec3::ONE, 1.0);
    s.world.resource_mut::<AmbientLight>().intensity = 0.2;
    s.world.resource_mut::<eyelet_scene::Exposure>().0 = 1e6;
    s.update();
    s
}

/// A cube, a sphere and a small quad, all well inside both eyes' views (no triangle needs
/// clipping).
#[must_use]
pub fn inside_view() -> TestScene {
    let mut s = TestScene::new("inside the view");
    s.add(
        Mesh::cube(0.8),
        material(
            ShadingModel::BlinnPhong,
            Vec3::new(0.8, 0.4, 0.2),
            0.5,
            30.0,
        ),
        at(-0.7, 0.0, -3.0).with_rotation(DQuat::from_euler(glam::EulerRot::YXZ, 0.5, 0.4, 0.0)),
    );
    s.add(
        Mesh::uv_sphere(0.5, 24, 12),
        material(ShadingModel::Phong, Vec3::new(0.2, 0.5, 0.8), 0.6, 50.0),
        at(0.7, 0.0, -3.0),
    );
    s.add(
        Mesh::quad(1.0, 1.0),
        material(ShadingModel::Lambert, Vec3::new(0.3, 0.8, 0.3), 0.0, 1.0),
        at(0.0, 0.9, -3.5),
    );
    s.point_light(DVec3::new(0.5, 2.5, -1.5), Vec3::ONE, 4.0, None);
    s.update();
    s
}

/// Two shiny quads on one tilted plane below the eyes, Phong (ns = 64) and Blinn-Phong
/// (ns = 200), each lit from beyond its far edge by a point light exactly in the plane (in
/// f64) and by one a little above it, whose `N·L` over the quad (0.5 to 1.3 times
/// [`SPECULAR_GATE_WIDTH`]) lies on the specular gate's ramp. The in-plane lights' `N·L` is
/// rounding noise around 0 in both renderers, which a hard gate on `N·L > 0` turned into
/// full-strength speckle; seen from near the mirror direction, as here, that is a highlight.
#[must_use]
pub fn grazing_specular() -> TestScene {
    let mut s = TestScene::new("grazing specular");
    // A backdrop beyond the point lights' range, lit by the sun only.
    s.add(
        Mesh::quad(40.0, 40.0),
        material(ShadingModel::Lambert, Vec3::splat(0.3), 0.0, 1.0),
        at(0.0, 0.0, -16.0),
    );
    let tilt = DQuat::from_rotation_y(0.25) * DQuat::from_rotation_x(0.14);
    let centre = DVec3::new(0.0, EYE_HEIGHT - 0.9, -2.6);
    let n = tilt * DVec3::Y;
    let in_plane = |x: f64| centre + tilt * DVec3::new(x, 0.0, 0.0);
    // The head's foot on the plane: an in-plane light's highlight lies on the line from it
    // through the light (where the view's azimuth is opposite the light's).
    let head = DVec3::new(0.0, EYE_HEIGHT, 0.0);
    let foot = head - n * (head - centre).dot(n);
    for (x, model, ns) in [
        (-1.05, ShadingModel::Phong, 64.0),
        (1.05, ShadingModel::BlinnPhong, 200.0),
    ] {
        s.add(
            Mesh::plane(2.0),
            material(model, Vec3::new(0.2, 0.25, 0.3), 1.0, ns),
            Transform::from_translation(in_plane(x)).with_rotation(tilt),
        );
        // In the plane, 4 m beyond the quad's centre.
        let along = (in_plane(x) - foot).normalize();
        s.point_light(in_plane(x) + along * 4.0, Vec3::ONE, 400.0, Some(7.0));
        // 3 m beyond a point 0.4 m to the side, raised to N·L = 0.8 widths seen from there.
        let beside = in_plane(x + 0.4);
        let along = (beside - foot).normalize();
        let above = beside + along * 3.0 + n * (0.8 * SPECULAR_GATE_WIDTH * 3.0);
        s.point_light(above, Vec3::new(1.0, 0.8, 0.6), 400.0, Some(7.0));
    }
    s.directional_light(DVec3::new(0.2, -1.0, -0.6), Vec3::splat(0.6), 0.4);
    s.update();
    s
}

/// The scenes the GPU is compared with the reference on, each already updated.
#[must_use]
pub fn accuracy_scenes() -> Vec<TestScene> {
    vec![
        shading(ShadingModel::Unlit),
        shading(ShadingModel::Lambert),
        shading(ShadingModel::Phong),
        shading(ShadingModel::BlinnPhong),
        textured_quad(),
        vertex_colors(),
        many_lights(40),
        spot_cone(),
        alpha_mask(),
        alpha_blend(),
        double_sided(),
        super::non_uniform_scale(),
        super::mirrored_scale(),
        grazing_specular(),
        super::horizon_floor(),
        super::surface_maps(),
    ]
}

/// `count` unit-spaced 0.3 m cubes in a block ahead of the viewer, sharing one mesh and
/// cycling through `materials`.
#[must_use]
pub fn cubes(count: usize, materials: &[Material]) -> TestScene {
    let mut s = TestScene::new(format!("{count} cubes"));
    let mesh = s.mesh(Mesh::cube(0.3));
    let mats: Vec<_> = materials.iter().map(|m| s.material(m.clone())).collect();
    let side = (count as f64).cbrt().ceil() as usize;
    for i in 0..count {
        let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
        let t = Transform::from_xyz(
            (x as f64 - side as f64 / 2.0) * 0.6,
            EYE_HEIGHT + (y as f64 - side as f64 / 2.0) * 0.6,
            -8.0 - z as f64 * 0.6,
        );
        s.spawn(mesh, mats[i % mats.len()], t);
    }
    s.directional_light(DVec3::new(-0.3, -0.6, -1.0), Vec3::ONE, 1.0);
    s.update();
    s
}
