//! A scene for the normal, occlusion and emissive maps (`eyelet_shading::surface_maps`): a
//! textured, normal-mapped and occlusion-mapped panel, a normal-mapped sphere with computed
//! tangents, and a mirrored cube with an emissive texture and occlusion but no base colour
//! texture (so its pipeline binds the maps without group 1). The maps are smooth and
//! magnified, so both renderers filter the same few texels.

use eyelet_scene::{
    AmbientLight, FilterMode, Material, Mesh, Sampler, ShadingModel, Texture, TextureEncoding,
    Transform, WrapMode,
};
use glam::{DQuat, DVec3, Vec3};

use super::{TestScene, at, material, pattern_texture};

/// glTF's default: repeat, trilinear (the maps' mipmaps are linear data, averaged as stored).
const TRILINEAR_REPEAT: Sampler = Sampler {
    wrap_u: WrapMode::Repeat,
    wrap_v: WrapMode::Repeat,
    mag_filter: FilterMode::Linear,
    min_filter: FilterMode::Linear,
    mipmap_filter: Some(FilterMode::Linear),
};

/// An `n × n` linear tangent-space normal map of the bumps
/// `h = a·sin(2πu)·sin(2πv)`: texel `(n + 1)/2` with `n = normalize(−∂h/∂u, ∂h/∂v, 1)`
/// (+Y is up the image, v runs down).
#[must_use]
pub fn bump_normal_map(n: u32, a: f32) -> Texture {
    let tau = std::f32::consts::TAU;
    let mut rgba = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let (u, v) = ((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
            let du = a * tau * (tau * u).cos() * (tau * v).sin();
            let dv = a * tau * (tau * u).sin() * (tau * v).cos();
            let normal = Vec3::new(-du, dv, 1.0).normalize();
            let byte = |c: f32| ((c * 0.5 + 0.5) * 255.0).round() as u8;
            rgba.extend([byte(normal.x), byte(normal.y), byte(normal.z), 255]);
        }
    }
    Texture::new(n, n, rgba, TRILINEAR_REPEAT)
        .expect("size matches")
        .with_encoding(TextureEncoding::Linear)
}

/// An `n × n` linear occlusion map: R falls from 1 at the centre to 0.2 at the corners.
#[must_use]
pub fn occlusion_map(n: u32) -> Texture {
    let mut rgba = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let (u, v) = ((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
            let d2 = (u - 0.5).powi(2) + (v - 0.5).powi(2);
            let ao = (1.0 - 1.6 * d2).clamp(0.2, 1.0);
            rgba.extend([(ao * 255.0).round() as u8, 0, 0, 255]);
        }
    }
    Texture::new(n, n, rgba, TRILINEAR_REPEAT)
        .expect("size matches")
        .with_encoding(TextureEncoding::Linear)
}

/// The maps scene (see the module docs).
#[must_use]
pub fn surface_maps() -> TestScene {
    let mut s = TestScene::new("normal, occlusion and emissive maps");
    s.world.resource_mut::<AmbientLight>().intensity = 0.35;
    let base = s.texture(pattern_texture(8, |_, _| 1.0));
    let bumps = s.texture(bump_normal_map(64, 0.03));
    let ao = s.texture(occlusion_map(8));
    let glow = s.texture(pattern_texture(4, |_, _| 1.0));
    let wall = Mesh::quad(12.0, 12.0);
    s.add(
        wall,
        material(ShadingModel::Lambert, Vec3::splat(0.4), 0.0, 1.0),
        at(0.0, 0.0, -6.0),
    );
    let panel = Mesh::quad(2.4, 2.4)
        .with_generated_tangents()
        .expect("the quad has UVs");
    s.add(
        panel,
        Material {
            base_color_texture: Some(base),
            normal_texture: Some(bumps),
            normal_scale: 1.0,
            occlusion_texture: Some(ao),
            occlusion_strength: 0.8,
            ..material(ShadingModel::BlinnPhong, Vec3::ONE, 0.25, 12.0)
        },
        at(-0.6, 0.1, -3.2).with_rotation(DQuat::from_rotation_y(0.35)),
    );
    let sphere = Mesh::uv_sphere(0.45, 32, 16)
        .with_generated_tangents()
        .expect("the sphere has UVs");
    s.add(
        sphere,
        Material {
            normal_texture: Some(bumps),
            normal_scale: 0.7,
            ..material(ShadingModel::Phong, Vec3::new(0.7, 0.55, 0.4), 0.3, 10.0)
        },
        at(0.9, -0.3, -2.8),
    );
    let cube = Transform {
        scale: DVec3::new(-1.0, 1.0, 1.0),
        ..at(0.9, 0.75, -3.4).with_rotation(DQuat::from_euler(glam::EulerRot::YXZ, 0.5, 0.4, 0.0))
    };
    s.add(
        Mesh::cube(0.5),
        Material {
            emissive: Vec3::new(0.3, 0.2, 0.1),
            emissive_texture: Some(glow),
            occlusion_texture: Some(ao),
            occlusion_strength: 1.0,
            ..material(ShadingModel::Lambert, Vec3::new(0.3, 0.5, 0.6), 0.0, 1.0)
        },
        cube,
    );
    s.point_light(
        DVec3::new(0.8, 2.6, -1.6),
        Vec3::new(1.0, 0.95, 0.9),
        1.2,
        None,
    );
    s.directional_light(DVec3::new(-0.4, -0.3, -1.0), Vec3::ONE, 0.4);
    s.update();
    s
}
