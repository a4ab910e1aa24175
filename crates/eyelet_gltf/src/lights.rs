//! `KHR_lights_punctual` lights as eyelet's light components.
//!
//! Units carry over unchanged, because eyelet's lights use the extension's: a directional
//! light's `intensity` is illuminance in lux ([`DirectionalLight::illuminance`]), a point or
//! spot light's is luminous intensity in candela ([`PointLight::intensity`]), falling off
//! with the inverse square inside `range` (metres; absent = unlimited). Colours are linear
//! RGB. A light shines along its node's −Z axis, as in eyelet. The extension's defaults
//! apply: intensity 1, colour white, `innerConeAngle` 0, `outerConeAngle` π/4. A
//! directional light's `range` has no meaning and is ignored.

use eyelet_scene::{DirectionalLight, PointLight, SpotLight};
use glam::Vec3;
use gltf::khr_lights_punctual::Kind;

use crate::error::{At, ErrorKind, fail};

/// One light of the file, as the component its node's entity gets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// `"directional"`.
    Directional(DirectionalLight),
    /// `"point"`.
    Point(PointLight),
    /// `"spot"`.
    Spot(SpotLight),
}

/// A light and its `name`.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfLight {
    /// The light's `name`, if any.
    pub name: Option<String>,
    /// The component.
    pub light: Light,
}

/// Reads every light of the document, checking each against the extension's rules (an
/// unused light too).
pub(crate) fn load_lights(doc: &gltf::Document) -> Result<Vec<GltfLight>, At> {
    let Some(lights) = doc.lights() else {
        return Ok(Vec::new());
    };
    lights.map(|l| load_light(&l)).collect()
}

fn load_light(l: &gltf::khr_lights_punctual::Light<'_>) -> Result<GltfLight, At> {
    let ptr = format!("/extensions/KHR_lights_punctual/lights/{}", l.index());
    let color = Vec3::from_array(l.color());
    let intensity = l.intensity();
    if !color.is_finite() || color.min_element() < 0.0 {
        return fail(
            ErrorKind::Light,
            format!("{ptr}/color"),
            format!("color {color} must be finite and non-negative"),
        );
    }
    if !intensity.is_finite() || intensity < 0.0 {
        return fail(
            ErrorKind::Light,
            format!("{ptr}/intensity"),
            format!("intensity {intensity} must be finite and ≥ 0"),
        );
    }
    let range = l.range();
    if let Some(r) = range
        && !matches!(l.kind(), Kind::Directional)
        && !(r.is_finite() && r > 0.0)
    {
        return fail(
            ErrorKind::Light,
            format!("{ptr}/range"),
            format!("range {r} must be finite and > 0"),
        );
    }
    let light = match l.kind() {
        Kind::Directional => Light::Directional(DirectionalLight {
            color,
            illuminance: intensity,
        }),
        Kind::Point => Light::Point(PointLight {
            color,
            intensity,
            range,
        }),
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let (inner, outer) = (inner_cone_angle, outer_cone_angle);
            let half_pi = std::f32::consts::FRAC_PI_2;
            if !(inner.is_finite() && inner >= 0.0) {
                return fail(
                    ErrorKind::Light,
                    format!("{ptr}/spot/innerConeAngle"),
                    format!("spot angles: innerConeAngle ({inner}) must be ≥ 0"),
                );
            }
            if !(outer.is_finite() && outer > inner && outer <= half_pi) {
                return fail(
                    ErrorKind::Light,
                    format!("{ptr}/spot/outerConeAngle"),
                    format!(
                        "spot angles: outerConeAngle ({outer}) must be greater than innerConeAngle ({inner}) and at most π/2"
                    ),
                );
            }
            Light::Spot(SpotLight {
                color,
                intensity,
                range,
                inner_cone_angle: inner,
                outer_cone_angle: outer,
            })
        }
    };
    Ok(GltfLight {
        name: l.name().map(str::to_string),
        light,
    })
}
