//! Materials: glTF's metallic-roughness model mapped onto the notes' Blinn-Phong numbers
//! (`kA`, `kD`, `kS`, `ns`), plus emissive (with `KHR_materials_emissive_strength`),
//! `alphaMode` / `alphaCutoff`, `doubleSided`, `KHR_materials_unlit` and the base colour
//! texture with its `KHR_texture_transform`.
//!
//! The mapping ([`blinn_phong_from_pbr`]), with `a = roughness²` (the usual perceptual
//! remapping):
//!
//! ```text
//! ns = clamp(2 / a² − 2, 1, 10⁴)                  Blinn-Phong exponent of a GGX lobe of width a
//! kS = mix(0.04, baseColor.rgb, metallic)          dielectrics reflect 4 %, metals their colour
//! kD = baseColor.rgb · (1 − metallic)              metals have no diffuse
//! kA = baseColor.rgb                               ambient sees the surface's colour
//! ```
//!
//! Normal, occlusion, emissive and metallic-roughness textures are not drawn yet (the
//! lighting model has no term for them): they are ignored with a warning.

use eyelet_scene::{AlphaMode, Material, ShadingModel};
use glam::{Vec2, Vec3, Vec4};

use crate::error::{At, ErrorKind, fail};

/// `KHR_texture_transform` as a map of texture coordinates:
/// `uv' = offset + R(rotation) · (scale ⊙ uv)`, with the extension's rotation matrix
/// (`u' = cos·u + sin·v`, `v' = −sin·u + cos·v`).
///
/// ```
/// use eyelet_gltf::UvTransform;
/// let t = UvTransform { offset: glam::Vec2::new(0.5, 0.0), scale: glam::Vec2::splat(2.0), rotation: 0.0 };
/// assert_eq!(t.apply(glam::Vec2::new(1.0, 1.0)), glam::Vec2::new(2.5, 2.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// Added last, in UV units.
    pub offset: Vec2,
    /// Radians, counter-clockwise in UV space.
    pub rotation: f32,
    /// Applied first, per axis.
    pub scale: Vec2,
}

impl Default for UvTransform {
    fn default() -> Self {
        Self {
            offset: Vec2::ZERO,
            rotation: 0.0,
            scale: Vec2::ONE,
        }
    }
}

impl UvTransform {
    /// The transformed coordinate.
    #[must_use]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let s = uv * self.scale;
        let (sin, cos) = self.rotation.sin_cos();
        self.offset + Vec2::new(cos * s.x + sin * s.y, -sin * s.x + cos * s.y)
    }
}

/// A glTF material as eyelet draws it.
#[derive(Clone, Debug)]
pub struct GltfMaterial {
    /// The material's `name`, if any.
    pub name: Option<String>,
    /// The numbers; its `base_color_texture` is set when the scene is spawned.
    pub material: Material,
    /// Index into [`GltfScene::textures`](crate::GltfScene::textures) of the base colour texture.
    pub base_color_texture: Option<usize>,
    /// Which `TEXCOORD_n` the base colour texture reads, and its transform.
    pub uv_set: u32,
    /// `KHR_texture_transform` of the base colour texture (identity without one).
    pub uv_transform: UvTransform,
}

/// The Blinn-Phong numbers `(kD with alpha, kS, ns)` of a metallic-roughness surface (see
/// the module's table). Inputs are clamped to [0, 1]; roughness 0 gives the largest
/// exponent, 10⁴, and roughness 1 the smallest, 1.
///
/// ```
/// use glam::{Vec3, Vec4};
/// let (kd, ks, ns) = eyelet_gltf::blinn_phong_from_pbr(Vec4::new(1.0, 0.5, 0.0, 1.0), 0.0, 0.5);
/// assert_eq!(kd, Vec4::new(1.0, 0.5, 0.0, 1.0));
/// assert_eq!(ks, Vec3::splat(0.04));
/// assert!((ns - 30.0).abs() < 1e-3); // a = 0.25: 2/0.0625 − 2
/// ```
#[must_use]
pub fn blinn_phong_from_pbr(base: Vec4, metallic: f32, roughness: f32) -> (Vec4, Vec3, f32) {
    let metallic = metallic.clamp(0.0, 1.0);
    let a = roughness.clamp(0.0, 1.0).powi(2);
    let ns = if a > 0.0 {
        (2.0 / (a * a) - 2.0).clamp(1.0, 1e4)
    } else {
        1e4
    };
    let rgb = base.truncate();
    let ks = Vec3::splat(0.04).lerp(rgb, metallic);
    ((rgb * (1.0 - metallic)).extend(base.w), ks, ns)
}

/// glTF's default material for primitives without one: white, but as a dielectric
/// (metallic 0, not the spec's 1) so vertex colours show through `kD` — eyelet's `kS`
/// is not multiplied by vertex colours or textures.
#[must_use]
pub fn default_material() -> Material {
    let (kd, ks, ns) = blinn_phong_from_pbr(Vec4::ONE, 0.0, 1.0);
    Material {
        model: ShadingModel::BlinnPhong,
        base_color: kd,
        ka: Vec3::ONE,
        ks,
        ns,
        ..Material::default()
    }
}

/// Converts material `m`. `texture_slot` maps a glTF texture index to the scene's texture
/// list (registering it); `ignored` collects the features not drawn, for one warning.
pub(crate) fn load_material(
    m: &gltf::Material<'_>,
    texture_slot: &mut dyn FnMut(usize) -> usize,
    ignored: &mut Vec<&'static str>,
) -> Result<GltfMaterial, At> {
    let i = m.index().unwrap_or(0);
    let ptr = format!("/materials/{i}");
    let pbr = m.pbr_metallic_roughness();
    let base = Vec4::from_array(pbr.base_color_factor());
    let (metallic, roughness) = (pbr.metallic_factor(), pbr.roughness_factor());
    let finite = base.is_finite() && metallic.is_finite() && roughness.is_finite();
    if !finite || base.min_element() < 0.0 {
        return fail(
            ErrorKind::Material,
            format!("{ptr}/pbrMetallicRoughness"),
            "baseColorFactor, metallicFactor and roughnessFactor must be finite and non-negative",
        );
    }
    let (kd, ks, ns) = blinn_phong_from_pbr(base, metallic, roughness);
    let strength = m.emissive_strength().unwrap_or(1.0);
    let emissive = Vec3::from_array(m.emissive_factor()) * strength;
    if !emissive.is_finite() || emissive.min_element() < 0.0 {
        return fail(
            ErrorKind::Material,
            format!("{ptr}/emissiveFactor"),
            "emissive must be finite and non-negative",
        );
    }
    let alpha_mode = match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
        gltf::material::AlphaMode::Mask => AlphaMode::Mask(m.alpha_cutoff().unwrap_or(0.5)),
        gltf::material::AlphaMode::Blend => AlphaMode::Blend,
    };
    let (mut uv_set, mut uv_transform, mut base_color_texture) = (0, UvTransform::default(), None);
    if let Some(info) = pbr.base_color_texture() {
        uv_set = info.tex_coord();
        if let Some(t) = info.texture_transform() {
            uv_transform = UvTransform {
                offset: Vec2::from_array(t.offset()),
                rotation: t.rotation(),
                scale: Vec2::from_array(t.scale()),
            };
            uv_set = t.tex_coord().unwrap_or(uv_set);
        }
        base_color_texture = Some(texture_slot(info.texture().index()));
    }
    for (present, what) in [
        (m.normal_texture().is_some(), "normal textures"),
        (m.occlusion_texture().is_some(), "occlusion textures"),
        (m.emissive_texture().is_some(), "emissive textures"),
        (
            pbr.metallic_roughness_texture().is_some(),
            "metallic-roughness textures",
        ),
    ] {
        if present && !ignored.contains(&what) {
            ignored.push(what);
        }
    }
    let material = Material {
        model: if m.unlit() {
            ShadingModel::Unlit
        } else {
            ShadingModel::BlinnPhong
        },
        base_color: kd,
        ka: base.truncate(),
        ks,
        ns,
        emissive,
        base_color_texture: None,
        alpha_mode,
        double_sided: m.double_sided(),
    };
    eyelet_scene::Asset::validate(&material)
        .map_err(|e| At::new(ErrorKind::Material, ptr.clone(), e.to_string()))?;
    Ok(GltfMaterial {
        name: m.name().map(str::to_string),
        material,
        base_color_texture,
        uv_set,
        uv_transform,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metals_lose_their_diffuse_and_reflect_their_colour() {
        let (kd, ks, ns) = blinn_phong_from_pbr(Vec4::new(0.9, 0.6, 0.2, 1.0), 1.0, 1.0);
        assert_eq!(kd.truncate(), Vec3::ZERO);
        assert_eq!(ks, Vec3::new(0.9, 0.6, 0.2));
        assert_eq!(ns, 1.0);
    }

    #[test]
    fn a_mirror_gets_the_largest_exponent() {
        assert_eq!(blinn_phong_from_pbr(Vec4::ONE, 0.0, 0.0).2, 1e4);
        assert_eq!(blinn_phong_from_pbr(Vec4::ONE, 0.0, 0.01).2, 1e4);
    }

    #[test]
    fn uv_rotation_follows_the_extension() {
        let t = UvTransform {
            rotation: std::f32::consts::FRAC_PI_2,
            ..UvTransform::default()
        };
        let r = t.apply(Vec2::new(1.0, 0.0));
        assert!((r - Vec2::new(0.0, -1.0)).length() < 1e-6, "{r}");
    }
}
