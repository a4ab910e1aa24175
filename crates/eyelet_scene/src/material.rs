//! Materials: the numbers of the lighting model plus how a surface is drawn.

use eyelet_shading::ShadingModel;
use eyelet_shading::lighting::f64::Surface;
use glam::{DVec3, Vec3, Vec4};

use crate::{Asset, AssetError, Handle, Texture};

/// How a surface's alpha is used (glTF `alphaMode`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// Alpha is ignored; the surface is fully opaque.
    #[default]
    Opaque,
    /// Fragments with alpha below the cutoff are discarded, the rest are opaque.
    Mask(f32),
    /// Alpha-blended over what is behind: `src·a + dst·(1 − a)`, drawn back to front.
    Blend,
}

/// A surface's look: the lighting model's numbers (linear colours) and its draw state.
///
/// The base colour (`kd` with alpha) is multiplied by the base-colour texture and the vertex
/// colours; `ka` is multiplied by the same texture and vertex colours, so ambient light
/// shows the surface's pattern too. `ks` and `ns` are not textured.
///
/// The other maps (all read with the mesh's UVs, like the base colour texture):
/// - `normal_texture`, linear, tangent space: the shading normal is
///   `normalize(T·m.x + B·m.y + N·m.z)` with `m = (2·texel.rgb − 1)·(normal_scale,
///   normal_scale, 1)` and `B = w·(N × T)` (glTF's rule); it needs the mesh's tangents
///   ([`Mesh::with_tangents`](crate::Mesh::with_tangents) or
///   [`generate_tangents`](crate::generate_tangents)) and is not used without them;
/// - `occlusion_texture`, linear, its R channel `ao` scales the ambient term only:
///   `kA·La·(1 + occlusion_strength·(ao − 1))`;
/// - `emissive_texture`, sRGB, multiplies `emissive`.
///
/// ```
/// use eyelet_scene::{Material, ShadingModel};
/// let metal = Material { model: ShadingModel::Phong, ns: 150.0, ..Material::default() };
/// assert_eq!(metal.ks, glam::Vec3::ONE);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Which equations shade it.
    pub model: ShadingModel,
    /// `kD` and alpha, linear RGBA.
    pub base_color: Vec4,
    /// `kA`, linear RGB.
    pub ka: Vec3,
    /// `kS`, linear RGB.
    pub ks: Vec3,
    /// Shininess `ns` (≥ 0; the notes ask > 1, 0 is defined as a flat `kS`).
    pub ns: f32,
    /// Emitted radiance, linear RGB, added unlit.
    pub emissive: Vec3,
    /// Optional sRGB base-colour texture, sampled with the mesh's UVs.
    pub base_color_texture: Option<Handle<Texture>>,
    /// Optional linear tangent-space normal map (glTF `normalTexture`).
    pub normal_texture: Option<Handle<Texture>>,
    /// Scales the normal map's x and y (glTF `normalTexture.scale`; finite).
    pub normal_scale: f32,
    /// Optional linear occlusion map (glTF `occlusionTexture`): R darkens the ambient term.
    pub occlusion_texture: Option<Handle<Texture>>,
    /// How much of the occlusion map applies, 0 (none) to 1 (all; glTF `strength`).
    pub occlusion_strength: f32,
    /// Optional sRGB emissive texture (glTF `emissiveTexture`), multiplying `emissive`.
    pub emissive_texture: Option<Handle<Texture>>,
    /// Opaque, masked or blended.
    pub alpha_mode: AlphaMode,
    /// Whether back faces are drawn (lit with the flipped normal).
    pub double_sided: bool,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            model: ShadingModel::BlinnPhong,
            base_color: Vec4::new(0.8, 0.8, 0.8, 1.0),
            ka: Vec3::splat(1.0),
            ks: Vec3::splat(1.0),
            ns: 32.0,
            emissive: Vec3::ZERO,
            base_color_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive_texture: None,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
        }
    }
}

impl Material {
    /// A material of `model` with base colour `kd` (linear RGB, opaque) and the defaults.
    #[must_use]
    pub fn new(model: ShadingModel, kd: Vec3) -> Self {
        Self {
            model,
            base_color: kd.extend(1.0),
            ..Self::default()
        }
    }

    /// The lighting model's [`Surface`] in f64 where the base colour has been multiplied by
    /// `base` (texture times vertex colour, linear; `DVec3::ONE` for none). The occlusion and
    /// emissive maps are applied by the renderer on top
    /// ([`eyelet_shading::surface_maps`]).
    #[must_use]
    pub fn surface(&self, base: DVec3) -> Surface {
        Surface {
            ka: self.ka.as_dvec3() * base,
            kd: self.base_color.truncate().as_dvec3() * base,
            ks: self.ks.as_dvec3(),
            ns: self.ns as f64,
            emissive: self.emissive.as_dvec3(),
        }
    }
}

impl Material {
    /// Every texture the material names (base colour, normal, occlusion, emissive).
    pub fn textures(&self) -> impl Iterator<Item = Handle<Texture>> + '_ {
        [
            self.base_color_texture,
            self.normal_texture,
            self.occlusion_texture,
            self.emissive_texture,
        ]
        .into_iter()
        .flatten()
    }
}

impl Asset for Material {
    const KIND: &'static str = "material";

    fn validate(&self) -> Result<(), AssetError> {
        let bad = |what: &str| Err(AssetError::InvalidMaterial(what.to_string()));
        if !self.base_color.is_finite() || self.base_color.min_element() < 0.0 {
            return bad("base_color must be finite and non-negative");
        }
        if !self.ka.is_finite() || self.ka.min_element() < 0.0 {
            return bad("ka must be finite and non-negative");
        }
        if !self.ks.is_finite() || self.ks.min_element() < 0.0 {
            return bad("ks must be finite and non-negative");
        }
        if !self.emissive.is_finite() || self.emissive.min_element() < 0.0 {
            return bad("emissive must be finite and non-negative");
        }
        if !self.ns.is_finite() || self.ns < 0.0 {
            return bad("ns must be finite and >= 0");
        }
        if !self.normal_scale.is_finite() {
            return bad("normal_scale must be finite");
        }
        if !(0.0..=1.0).contains(&self.occlusion_strength) {
            return bad("occlusion_strength must be in [0, 1]");
        }
        if let AlphaMode::Mask(cutoff) = self.alpha_mode
            && !cutoff.is_finite()
        {
            return bad("alpha mask cutoff must be finite");
        }
        Ok(())
    }
}

/// The material an entity is drawn with (alongside a [`Mesh3d`](crate::Mesh3d)).
#[derive(bevy_ecs::component::Component, Clone, Copy, Debug, PartialEq, Eq)]
#[component(summary_tick)]
pub struct Material3d(pub Handle<Material>);
