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
//! The normal map (tangent space, with its `scale`), the occlusion map (its R channel with
//! `strength`, on the ambient term only) and the emissive texture are drawn
//! (`eyelet_shading::surface_maps`). Normal and occlusion maps are linear data, the emissive
//! texture is sRGB colour; a glTF texture used both ways is decoded once per encoding. eyelet
//! draws one UV set per primitive, with its transform baked into the UVs: a map that reads
//! another `TEXCOORD_n` or another `KHR_texture_transform` than the base colour texture is
//! ignored with one warning. Metallic-roughness textures are not drawn (kS and ns are per
//! material): they are ignored with one warning.

use eyelet_scene::{AlphaMode, Material, ShadingModel, TextureEncoding};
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
    /// Index into [`GltfScene::textures`](crate::GltfScene::textures) of the normal map
    /// (linear), if it is drawn.
    pub normal_texture: Option<usize>,
    /// Of the occlusion map (linear), if it is drawn.
    pub occlusion_texture: Option<usize>,
    /// Of the emissive texture (sRGB), if it is drawn.
    pub emissive_texture: Option<usize>,
}

/// A texture reference's UV set and transform: `tex_coord`, overridden by the transform's
/// own `texCoord` when it has one.
fn uv_use(tex_coord: u32, transform: Option<&serde_json::Value>) -> (u32, UvTransform) {
    let Some(t) = transform else {
        return (tex_coord, UvTransform::default());
    };
    let pair = |key: &str, default: [f32; 2]| {
        t.get(key)
            .and_then(|v| v.as_array())
            .filter(|a| a.len() == 2)
            .map_or(Vec2::from_array(default), |a| {
                let f = |i: usize| a[i].as_f64().unwrap_or(default[i] as f64) as f32;
                Vec2::new(f(0), f(1))
            })
    };
    let set = t
        .get("texCoord")
        .and_then(|v| v.as_u64())
        .map_or(tex_coord, |v| v.min(u32::MAX as u64) as u32);
    (
        set,
        UvTransform {
            offset: pair("offset", [0.0, 0.0]),
            rotation: t.get("rotation").and_then(|v| v.as_f64()).unwrap_or(0.0) as f32,
            scale: pair("scale", [1.0, 1.0]),
        },
    )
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

/// Converts material `m`. `texture_slot` maps a glTF texture index and the encoding it is
/// read with to the scene's texture list (registering it); `ignored` collects the features
/// not drawn, for one warning.
pub(crate) fn load_material(
    m: &gltf::Material<'_>,
    texture_slot: &mut dyn FnMut(usize, TextureEncoding) -> usize,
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
    // The base colour texture decides the primitive's UV set and transform; without one,
    // the first map that is present does.
    let mut uv: Option<(u32, UvTransform)> = None;
    let mut base_color_texture = None;
    if let Some(info) = pbr.base_color_texture() {
        let t = info.texture_transform().map(|t| UvTransform {
            offset: Vec2::from_array(t.offset()),
            rotation: t.rotation(),
            scale: Vec2::from_array(t.scale()),
        });
        let set = info
            .texture_transform()
            .and_then(|t| t.tex_coord())
            .unwrap_or(info.tex_coord());
        uv = Some((set, t.unwrap_or_default()));
        base_color_texture = Some(texture_slot(info.texture().index(), TextureEncoding::Srgb));
    }
    const TRANSFORM: &str = "KHR_texture_transform";
    let normal = m.normal_texture().map(|n| {
        let (set, t) = uv_use(n.tex_coord(), n.extension_value(TRANSFORM));
        (n.texture().index(), n.scale(), set, t)
    });
    let occlusion = m.occlusion_texture().map(|o| {
        let (set, t) = uv_use(o.tex_coord(), o.extension_value(TRANSFORM));
        (o.texture().index(), o.strength(), set, t)
    });
    let emissive_map = m.emissive_texture().map(|e| {
        let t = e.texture_transform().map(|t| UvTransform {
            offset: Vec2::from_array(t.offset()),
            rotation: t.rotation(),
            scale: Vec2::from_array(t.scale()),
        });
        let set = e
            .texture_transform()
            .and_then(|t| t.tex_coord())
            .unwrap_or(e.tex_coord());
        (e.texture().index(), set, t.unwrap_or_default())
    });
    let mut same_uvs = |set: u32, t: UvTransform, what: &'static str| -> bool {
        let (want_set, want_t) = *uv.get_or_insert((set, t));
        let same = want_set == set && want_t == t;
        if !same && !ignored.contains(&what) {
            ignored.push(what);
        }
        same
    };
    let mut normal_texture = None;
    let mut normal_scale = 1.0;
    if let Some((index, scale, set, t)) = normal {
        if !scale.is_finite() {
            return fail(
                ErrorKind::Material,
                format!("{ptr}/normalTexture/scale"),
                "scale must be finite",
            );
        }
        if same_uvs(
            set,
            t,
            "normal textures reading other UVs than the base colour texture",
        ) {
            normal_texture = Some(texture_slot(index, TextureEncoding::Linear));
            normal_scale = scale;
        }
    }
    let mut occlusion_texture = None;
    let mut occlusion_strength = 1.0;
    if let Some((index, strength, set, t)) = occlusion {
        if !(0.0..=1.0).contains(&strength) {
            return fail(
                ErrorKind::Material,
                format!("{ptr}/occlusionTexture/strength"),
                "strength must be in [0, 1]",
            );
        }
        if same_uvs(
            set,
            t,
            "occlusion textures reading other UVs than the base colour texture",
        ) {
            occlusion_texture = Some(texture_slot(index, TextureEncoding::Linear));
            occlusion_strength = strength;
        }
    }
    let mut emissive_texture = None;
    if let Some((index, set, t)) = emissive_map
        && same_uvs(
            set,
            t,
            "emissive textures reading other UVs than the base colour texture",
        )
    {
        emissive_texture = Some(texture_slot(index, TextureEncoding::Srgb));
    }
    let (uv_set, uv_transform) = uv.unwrap_or_default();
    let what = "metallic-roughness textures";
    if pbr.metallic_roughness_texture().is_some() && !ignored.contains(&what) {
        ignored.push(what);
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
        normal_texture: None,
        normal_scale,
        occlusion_texture: None,
        occlusion_strength,
        emissive_texture: None,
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
        normal_texture,
        occlusion_texture,
        emissive_texture,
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
