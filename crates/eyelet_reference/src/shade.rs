//! The fragment stage: one pixel's colour from its interpolated varyings, with the same
//! lighting equations as the GPU (`eyelet_shading::lighting::f64`).
//!
//! ```text
//! base   = texture(uv) · vertex colour                  (linear RGBA; 1 where absent)
//! alpha  = clamp(base.a · material.base_color.a, 0, 1)
//! N      = normalize(interpolated normal)
//! N      = perturb_normal(N, interpolated tangent, map_normal(normal map(uv), scale))
//!          (with a normal map), then negated on the back of a double-sided face
//! V      = normalize(eye − world position)
//! s      = material.surface(base.rgb); s.kA ·= occlusion_factor(occlusion map(uv).r,
//!          strength) (with an occlusion map); s.emissive ·= emissive texture(uv).rgb
//! rgb    = expose(shade(model, s, N, V, p, La, lights), exposure)
//! ```
//!
//! The maps are `eyelet_shading::surface_maps`; every texture is sampled with the same
//! footprint, each with its own sampler.
//!
//! [`Material::surface`] multiplies `base` by the material's base colour itself (for `kD`,
//! and by `kA` for the ambient term), so the base colour is applied once, there. Every step
//! is NaN-safe: zero normals and view vectors normalize to zero (the lighting model then
//! gives ambient and emissive only), `expose` clamps to [0, 1] with NaN to 0, and so does
//! the alpha clamp.
//!
//! Per vertex (Gouraud, [`LightingRate::PerVertex`](eyelet_shading::LightingRate)) the
//! vertex stage has lit each vertex with the material's own colours
//! ([`vertex_lights`](crate::vertex::vertex_lights)) and the fragment takes
//! `rgb = expose(emissive + base·D + S)` from the interpolated sums `D` and `S`.

use eyelet_scene::{DrawPass, Material, ShadingModel};
use eyelet_shading::lighting::f64 as l64;
use eyelet_shading::surface_maps::f64 as maps;
use glam::{DVec2, DVec3, DVec4};

use crate::interpolate::Varyings;
use crate::sample::Sampled;
use crate::srgb::clamp01;

/// Everything the fragment stage needs for one draw item.
#[derive(Clone, Debug)]
pub struct Shader<'a> {
    /// The lighting equations (the item's pipeline feature).
    pub model: ShadingModel,
    /// The item's material.
    pub material: &'a Material,
    /// The base-colour texture, decoded, if the item is textured.
    pub texture: Option<&'a Sampled>,
    /// The other maps the item samples, decoded.
    pub maps: Maps<'a>,
    /// The lights that reach the item, world space.
    pub lights: Vec<l64::Light>,
    /// `La`, linear.
    pub ambient: DVec3,
    /// The exposure scale before the clamp.
    pub exposure: f64,
    /// Opaque, mask or blend.
    pub pass: DrawPass,
    /// The alpha-mask cutoff (only read for [`DrawPass::Mask`]).
    pub cutoff: f64,
}

/// The decoded normal, occlusion and emissive maps of a draw item (each only where its
/// features sample it).
#[derive(Clone, Copy, Debug, Default)]
pub struct Maps<'a> {
    /// Linear tangent-space normal map.
    pub normal: Option<&'a Sampled>,
    /// Linear occlusion map (R).
    pub occlusion: Option<&'a Sampled>,
    /// sRGB emissive texture.
    pub emissive: Option<&'a Sampled>,
}

impl<'a> Maps<'a> {
    /// The maps in the order the footprint check walks them.
    pub fn iter(&self) -> impl Iterator<Item = &'a Sampled> {
        [self.normal, self.occlusion, self.emissive]
            .into_iter()
            .flatten()
    }
}

/// One texture at `uv` with the pixel's footprint (magnifying without one).
fn sample(t: &Sampled, uv: DVec2, footprint: Option<(DVec2, DVec2)>) -> DVec4 {
    match footprint {
        Some((dx, dy)) => t.sample_footprint(uv, dx, dy),
        None => t.sample(uv),
    }
}

impl Shader<'_> {
    /// The fragment's linear RGBA, exposed and clamped to [0, 1], or `None` when an
    /// alpha-masked fragment is discarded (`alpha < cutoff`).
    ///
    /// `front_facing` is false only for the back of a double-sided face, which is lit with
    /// the flipped normal. Opaque and kept masked fragments have alpha 1.
    ///
    /// `footprint` is the pixel's UV steps one pixel right and one pixel down, which pick the
    /// texture's minification or magnification filter ([`Sampled::sample_footprint`]);
    /// `None` magnifies.
    ///
    /// `vertex_lit` is the interpolated per-vertex light where the item is lit per vertex
    /// (Gouraud): the radiance is then `emissive + base·diffuse + specular` and the normal
    /// is not read.
    #[must_use]
    pub fn shade(
        &self,
        v: &Varyings,
        footprint: Option<(DVec2, DVec2)>,
        front_facing: bool,
        eye: DVec3,
        vertex_lit: Option<&l64::VertexLight>,
    ) -> Option<DVec4> {
        let texel = self
            .texture
            .map_or(DVec4::ONE, |t| sample(t, v.uv, footprint));
        let base = texel * v.color;
        let alpha = clamp01(base.w * self.material.base_color.w as f64);
        let alpha = match self.pass {
            DrawPass::Opaque => 1.0,
            DrawPass::Mask if alpha < self.cutoff => return None,
            DrawPass::Mask => 1.0,
            DrawPass::Blend => alpha,
        };
        let mut surface = self.material.surface(base.truncate());
        if let Some(t) = self.maps.occlusion {
            let ao = sample(t, v.uv, footprint).x;
            surface.ka *= maps::occlusion_factor(ao, self.material.occlusion_strength as f64);
        }
        if let Some(t) = self.maps.emissive {
            surface.emissive *= sample(t, v.uv, footprint).truncate();
        }
        if let Some(lit) = vertex_lit {
            // Lit at the vertices: the normal and occlusion maps, which vary inside a
            // triangle, do not apply; the emissive map does (as on the GPU).
            let radiance = l64::vertex_lit(lit, base.truncate(), surface.emissive);
            return Some(l64::expose(radiance, self.exposure).extend(alpha));
        }
        let mut n = v.normal.normalize_or_zero();
        if let Some(t) = self.maps.normal {
            let texel = sample(t, v.uv, footprint).truncate();
            let m = maps::map_normal(texel, self.material.normal_scale as f64);
            n = maps::perturb_normal(n, v.tangent, m);
        }
        if !front_facing {
            n = -n;
        }
        let view = (eye - v.position).normalize_or_zero();
        let radiance = l64::shade(
            self.model,
            &surface,
            n,
            view,
            v.position,
            self.ambient,
            &self.lights,
        );
        Some(l64::expose(radiance, self.exposure).extend(alpha))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eyelet_shading::LightKind;
    use glam::{DVec2, Vec3, Vec4};

    fn varyings(normal: DVec3) -> Varyings {
        Varyings {
            position: DVec3::new(0.0, 0.0, -2.0),
            normal,
            uv: DVec2::ZERO,
            color: DVec4::ONE,
            tangent: DVec4::ZERO,
        }
    }

    fn shader(material: &Material, pass: DrawPass) -> Shader<'_> {
        Shader {
            model: material.model,
            material,
            texture: None,
            maps: Maps::default(),
            lights: vec![l64::Light {
                kind: LightKind::Directional,
                radiance: DVec3::ONE,
                position: DVec3::ZERO,
                direction: DVec3::NEG_Z,
                range: f64::INFINITY,
                cos_inner: 1.0,
                cos_outer: 1.0,
            }],
            ambient: DVec3::splat(0.25),
            exposure: 1.0,
            pass,
            cutoff: 0.5,
        }
    }

    #[test]
    fn back_of_a_double_sided_face_is_lit_with_the_flipped_normal() {
        let m = Material::new(ShadingModel::Lambert, Vec3::splat(0.5));
        let s = shader(&m, DrawPass::Opaque);
        // The light shines along -Z, so a normal of -Z faces away from it; flipped it faces it.
        let front = s
            .shade(&varyings(DVec3::NEG_Z), None, true, DVec3::ZERO, None)
            .unwrap();
        let back = s
            .shade(&varyings(DVec3::NEG_Z), None, false, DVec3::ZERO, None)
            .unwrap();
        assert!(
            (front.x - 0.25).abs() < 1e-12,
            "unlit side: expected 0.25, got {}",
            front.x
        );
        assert!(
            (back.x - 0.75).abs() < 1e-12,
            "flipped: expected 0.75, got {}",
            back.x
        );
    }

    #[test]
    fn mask_discards_below_the_cutoff_and_keeps_the_rest_opaque() {
        let mut m = Material::new(ShadingModel::Unlit, Vec3::ONE);
        m.base_color = Vec4::new(1.0, 1.0, 1.0, 0.4);
        assert_eq!(
            shader(&m, DrawPass::Mask).shade(&varyings(DVec3::Z), None, true, DVec3::ZERO, None),
            None
        );
        m.base_color.w = 0.6;
        let kept =
            shader(&m, DrawPass::Mask).shade(&varyings(DVec3::Z), None, true, DVec3::ZERO, None);
        assert_eq!(
            kept.map(|c| c.w),
            Some(1.0),
            "kept masked fragments are opaque"
        );
        let blended =
            shader(&m, DrawPass::Blend).shade(&varyings(DVec3::Z), None, true, DVec3::ZERO, None);
        let a = blended.map(|c| c.w).unwrap();
        assert!(
            (a - 0.6).abs() < 1e-7,
            "blend keeps alpha: expected 0.6, got {a}"
        );
    }

    #[test]
    fn zero_normal_and_eye_at_the_point_stay_finite() {
        let m = Material {
            ns: 0.0,
            ..Material::default()
        };
        let s = shader(&m, DrawPass::Opaque);
        let c = s
            .shade(
                &varyings(DVec3::ZERO),
                None,
                true,
                DVec3::new(0.0, 0.0, -2.0),
                None,
            )
            .unwrap();
        assert!(c.is_finite(), "got {c}");
    }
}
