//! The scenes `eyelet bench tradeoff` measures time against error on, each built with the
//! shading model of every material and the tessellation of its spheres as parameters (the
//! suite's content axes; the renderer's settings are the others):
//!
//! - [`lit_spheres`]: nine shiny spheres before a wall, one point light and a sun: curved
//!   surfaces, where per-vertex lighting and coarse tessellation show;
//! - [`textured_room`]: a textured floor to the horizon (200 m, its texture repeated every
//!   2 m), a textured back wall, two spheres, a point light and a sun;
//! - [`two_hundred_lights`]: a tiled wall and spheres lit by 200 short-range point lights,
//!   so that the per-item light cap ([`MaxLightsPerItem`](eyelet_scene::MaxLightsPerItem)) bites.

use eyelet_scene::{Material, Mesh, ShadingModel};
use glam::{DVec3, Vec2, Vec3};

use super::{TestScene, at, pattern_texture};

/// The content a tradeoff scene is built with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Content {
    /// Every lit material's shading model.
    pub model: ShadingModel,
    /// Sectors around each sphere (stacks are half as many).
    pub sectors: u32,
}

impl Default for Content {
    /// Blinn-Phong, 32 × 16 spheres.
    fn default() -> Self {
        Self {
            model: ShadingModel::BlinnPhong,
            sectors: 32,
        }
    }
}

fn shiny(model: ShadingModel, kd: Vec3, ks: f32, ns: f32) -> Material {
    Material {
        model,
        base_color: kd.extend(1.0),
        ka: Vec3::splat(0.3),
        ks: Vec3::splat(ks),
        ns,
        ..Material::default()
    }
}

fn sphere(c: Content, radius: f32) -> Mesh {
    Mesh::uv_sphere(radius, c.sectors, (c.sectors / 2).max(2))
}

/// Nine spheres in a 3 × 3 grid 3 m ahead, before a wall.
#[must_use]
pub fn lit_spheres(c: Content) -> TestScene {
    let mut s = TestScene::new("lit spheres");
    s.add(
        Mesh::quad(12.0, 12.0),
        shiny(c.model, Vec3::splat(0.5), 0.2, 10.0),
        at(0.0, 0.0, -5.0),
    );
    let mesh = s.mesh(sphere(c, 0.35));
    for i in 0..9 {
        let (x, y) = ((i % 3) as f64 - 1.0, (i / 3) as f64 - 1.0);
        let kd = Vec3::new(0.3 + 0.2 * (i % 3) as f32, 0.4, 0.7 - 0.2 * (i / 3) as f32);
        let m = s.material(shiny(c.model, kd, 0.6, 8.0 * (1 + i) as f32));
        s.spawn(mesh, m, at(x * 0.9, y * 0.9, -3.0));
    }
    s.point_light(
        DVec3::new(1.2, 2.6, -1.8),
        Vec3::new(1.0, 0.95, 0.85),
        5.0,
        None,
    );
    s.directional_light(DVec3::new(-0.3, -0.5, -1.0), Vec3::ONE, 0.4);
    s.update();
    s
}

/// A `size` m square floor facing +Y in `cells × cells` quads, its UVs repeating every
/// `tile` metres.
fn floor(size: f32, cells: u32, tile: f32) -> Mesh {
    let (mut positions, mut uvs) = (Vec::new(), Vec::new());
    for i in 0..=cells {
        for j in 0..=cells {
            let (x, z) = (
                (j as f32 / cells as f32 - 0.5) * size,
                (i as f32 / cells as f32 - 0.5) * size,
            );
            positions.push(Vec3::new(x, 0.0, z));
            uvs.push(Vec2::new(x / tile, z / tile));
        }
    }
    let row = cells + 1;
    let mut indices = Vec::new();
    for i in 0..cells {
        for j in 0..cells {
            let (a, b) = (i * row + j, (i + 1) * row + j);
            indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    let normals = vec![Vec3::Y; positions.len()];
    Mesh::new(positions, normals, indices)
        .and_then(|m| m.with_uvs(uvs))
        .expect("a well-formed grid")
}

/// A textured floor to the horizon, a textured back wall, two spheres.
#[must_use]
pub fn textured_room(c: Content) -> TestScene {
    let mut s = TestScene::new("textured room");
    let texture = s.texture(pattern_texture(64, |_, _| 1.0));
    let floor_material = Material {
        base_color_texture: Some(texture),
        ..shiny(c.model, Vec3::splat(0.9), 0.3, 16.0)
    };
    s.add(floor(200.0, 40, 2.0), floor_material, at(0.0, -1.6, -100.0));
    let wall_material = Material {
        base_color_texture: Some(texture),
        ..shiny(c.model, Vec3::splat(0.8), 0.1, 8.0)
    };
    s.add(Mesh::quad(8.0, 4.0), wall_material, at(0.0, 0.4, -9.0));
    let ball = s.mesh(sphere(c, 0.5));
    for (x, kd) in [
        (-1.0, Vec3::new(0.8, 0.3, 0.2)),
        (1.1, Vec3::new(0.2, 0.5, 0.8)),
    ] {
        let m = s.material(shiny(c.model, kd, 0.5, 32.0));
        s.spawn(ball, m, at(x, -1.1, -4.0));
    }
    s.point_light(DVec3::new(0.0, 3.5, -3.0), Vec3::ONE, 8.0, None);
    s.directional_light(DVec3::new(0.4, -0.6, -1.0), Vec3::new(1.0, 0.95, 0.8), 0.5);
    s.update();
    s
}

/// A wall of 12 × 12 one-metre tiles and 15 spheres lit by 200 point lights of 1.5 m
/// range in a 20 × 10 grid between them: each tile and sphere is reached by about 40 to 50
/// of the lights, so light caps below that cut visible light.
#[must_use]
pub fn two_hundred_lights(c: Content) -> TestScene {
    let mut s = TestScene::new("200 lights");
    let tile = s.mesh(Mesh::quad(1.0, 1.0));
    let grey = s.material(shiny(c.model, Vec3::splat(0.6), 0.3, 20.0));
    for i in 0..144 {
        let (x, y) = ((i % 12) as f64 - 5.5, (i / 12) as f64 - 5.5);
        s.spawn(tile, grey, at(x, y, -5.0));
    }
    let mesh = s.mesh(sphere(c, 0.3));
    let m = s.material(shiny(c.model, Vec3::new(0.7, 0.7, 0.6), 0.5, 30.0));
    for i in 0..15 {
        let (x, y) = ((i % 5) as f64 - 2.0, (i / 5) as f64 - 1.0);
        s.spawn(mesh, m, at(x * 0.9, y * 0.9, -3.5));
    }
    for i in 0..200 {
        let (col, row) = ((i % 20) as f64, (i / 20) as f64);
        let hue = i as f32 / 200.0 * std::f32::consts::TAU;
        let color = Vec3::new(
            0.5 + 0.5 * hue.cos(),
            0.5 + 0.5 * (hue + 2.1).cos(),
            0.5 + 0.5 * (hue + 4.2).cos(),
        );
        let p = DVec3::new(
            -4.75 + col * 0.5,
            super::EYE_HEIGHT - 2.25 + row * 0.5,
            -4.2,
        );
        s.point_light(p, color, 0.1, Some(1.5));
    }
    s.directional_light(DVec3::new(0.1, -0.2, -1.0), Vec3::splat(0.3), 0.3);
    s.update();
    s
}

/// The three scenes with `content`.
#[must_use]
pub fn tradeoff_scenes(content: Content) -> Vec<TestScene> {
    vec![
        lit_spheres(content),
        textured_room(content),
        two_hundred_lights(content),
    ]
}
