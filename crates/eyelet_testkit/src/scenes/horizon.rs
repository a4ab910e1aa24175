//! A textured floor to the horizon: the scene that shows whether minification is filtered
//! (mipmaps, trilinear) or aliases, and whether the reference picks the GPU's levels.

use eyelet_scene::{
    FilterMode, Material, Mesh, Sampler, ShadingModel, Texture, Transform, WrapMode,
};
use glam::{DVec3, Vec2, Vec3};

use super::{TestScene, material};

/// The floor's side in metres.
pub const FLOOR_SIZE: f32 = 400.0;
/// How many times the checkerboard repeats along each side of the floor (one copy every
/// 2 m).
pub const FLOOR_REPEATS: f32 = 200.0;

/// A `size × size` checkerboard of `cell`-texel squares between two sRGB greys (and a
/// little colour), trilinear, repeating: the highest-frequency pattern a texture can hold
/// at `cell = 1`.
#[must_use]
pub fn checkerboard(size: u32, cell: u32) -> Texture {
    let mut rgba = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let dark = ((x / cell) + (y / cell)).is_multiple_of(2);
            rgba.extend(if dark {
                [30, 40, 60, 255]
            } else {
                [235, 225, 200, 255]
            });
        }
    }
    let sampler = Sampler {
        wrap_u: WrapMode::Repeat,
        wrap_v: WrapMode::Repeat,
        mag_filter: FilterMode::Linear,
        min_filter: FilterMode::Linear,
        mipmap_filter: Some(FilterMode::Linear),
    };
    Texture::new(size, size, rgba, sampler).expect("size matches")
}

/// A 400 m floor under the eye, 64×64 checkerboard of 4-texel squares repeating every
/// 2 m, seen at eye height to the horizon: near the feet a texel covers several pixels,
/// towards the horizon hundreds of texels fall in one pixel. Lambert under a low
/// directional light and the default ambient.
#[must_use]
pub fn horizon_floor() -> TestScene {
    let mut s = TestScene::new("horizon floor");
    let tex = s.texture(checkerboard(64, 4));
    let plane = Mesh::plane(FLOOR_SIZE);
    let uvs: Vec<Vec2> = plane
        .uvs()
        .expect("a plane has UVs")
        .iter()
        .map(|uv| *uv * FLOOR_REPEATS)
        .collect();
    let floor = plane.with_uvs(uvs).expect("one UV per vertex");
    s.add(
        floor,
        Material {
            base_color_texture: Some(tex),
            ..material(ShadingModel::Lambert, Vec3::ONE, 0.0, 1.0)
        },
        Transform::from_xyz(0.0, 0.0, 0.0),
    );
    s.directional_light(DVec3::new(0.3, -0.6, -1.0), Vec3::ONE, 0.8);
    s.update();
    s
}
