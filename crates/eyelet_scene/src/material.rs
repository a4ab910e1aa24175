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
/// shows the surface's pattern too. `ks`, `ns` and `emissive` are not textured.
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
    /// `base` (texture times vertex colour, linear; `DVec3::ONE` for none).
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
