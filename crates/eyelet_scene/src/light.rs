//! Lights. Colours are linear RGB; a light shines along its entity's −Z axis
//! ([`GlobalTransform::forward`](crate::GlobalTransform::forward)) and sits at its position.
//! Units follow KHR_lights_punctual: directional in lux, point and spot in candela.

use bevy_ecs::component::Component;
use bevy_ecs::resource::Resource;
use glam::Vec3;

use crate::Transform;

/// The ambient term's `La`: `color × intensity`, added through each material's `kA`.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct AmbientLight {
    /// Linear colour.
    pub color: Vec3,
    /// Scale of `color`.
    pub intensity: f32,
}

impl Default for AmbientLight {
    fn default() -> Self {
        Self {
            color: Vec3::ONE,
            intensity: 0.05,
        }
    }
}

/// One exposure scale applied to the radiance before the clamp to [0, 1], in both renderers.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Exposure(pub f32);

impl Default for Exposure {
    fn default() -> Self {
        Self(1.0)
    }
}

/// A light infinitely far away shining along the entity's −Z axis (the sun).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(Transform)]
pub struct DirectionalLight {
    /// Linear colour.
    pub color: Vec3,
    /// Illuminance in lux.
    pub illuminance: f32,
}

impl Default for DirectionalLight {
    /// White, 1 lux: a Lambert surface facing it at kd 1 shows 1 (before exposure).
    fn default() -> Self {
        Self {
            color: Vec3::ONE,
            illuminance: 1.0,
        }
    }
}

/// A light at the entity's position shining in all directions.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(Transform)]
pub struct PointLight {
    /// Linear colour.
    pub color: Vec3,
    /// Luminous intensity in candela.
    pub intensity: f32,
    /// Metres beyond which it gives nothing (`None`: unlimited, inverse square only).
    pub range: Option<f32>,
}

impl Default for PointLight {
    /// White, 1 candela, unlimited range.
    ///
    /// ```
    /// use eyelet_scene::PointLight;
    /// let lantern = PointLight { intensity: 2.0, range: Some(6.0), ..Default::default() };
    /// assert_eq!(lantern.color, glam::Vec3::ONE);
    /// ```
    fn default() -> Self {
        Self {
            color: Vec3::ONE,
            intensity: 1.0,
            range: None,
        }
    }
}

/// A point light limited to a cone around the entity's −Z axis, with a smooth edge between
/// the inner and the outer cone angle.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(Transform)]
pub struct SpotLight {
    /// Linear colour.
    pub color: Vec3,
    /// Luminous intensity in candela.
    pub intensity: f32,
    /// Metres beyond which it gives nothing (`None`: unlimited).
    pub range: Option<f32>,
    /// Half-angle (radians) inside which the light is at full intensity.
    pub inner_cone_angle: f32,
    /// Half-angle (radians) outside which it gives nothing.
    pub outer_cone_angle: f32,
}

impl Default for SpotLight {
    /// White, 1 candela, unlimited range, full inside 0.3 rad (17°) fading out to π/4 (45°),
    /// the cone angles of KHR_lights_punctual's defaults (0 and π/4) with a visible core.
    /// A spot shines along its entity's −Z: aim it with
    /// [`Transform::looking_at`](crate::Transform::looking_at).
    ///
    /// ```
    /// use eyelet_scene::{SpotLight, Transform};
    /// use glam::DVec3;
    /// let spot = (
    ///     SpotLight { intensity: 8.0, ..Default::default() },
    ///     Transform::from_xyz(0.0, 3.0, 0.0).looking_at(DVec3::new(0.0, 0.0, -2.0), DVec3::Y),
    /// );
    /// assert!(spot.0.inner_cone_angle < spot.0.outer_cone_angle);
    /// ```
    fn default() -> Self {
        Self {
            color: Vec3::ONE,
            intensity: 1.0,
            range: None,
            inner_cone_angle: 0.3,
            outer_cone_angle: std::f32::consts::FRAC_PI_4,
        }
    }
}

/// Why [`gather`](crate::gather) leaves a light out of the frame: a field holds a value the
/// lighting model has no meaning for (NaN, an infinity, a negative intensity or colour, cone
/// angles out of order). Such a light is skipped and logged, never turned into black.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{field}` is {value}: {rule}")]
pub struct InvalidLight {
    /// The field, as the component names it (`"intensity"`, `"color"`, `"range"`, …), or
    /// `"transform"` for the light's placement.
    pub field: &'static str,
    /// The value found, as text.
    pub value: String,
    /// What a valid value is.
    pub rule: &'static str,
}

const NON_NEGATIVE: &str = "must be finite and ≥ 0";

fn non_negative(field: &'static str, v: f32) -> Result<(), InvalidLight> {
    if v.is_finite() && v >= 0.0 {
        return Ok(());
    }
    Err(InvalidLight {
        field,
        value: v.to_string(),
        rule: NON_NEGATIVE,
    })
}

fn color(c: Vec3) -> Result<(), InvalidLight> {
    if c.is_finite() && c.min_element() >= 0.0 {
        return Ok(());
    }
    Err(InvalidLight {
        field: "color",
        value: format!("{c}"),
        rule: "every channel must be finite and ≥ 0",
    })
}

/// A range may be anything but NaN: `None`, an infinity or a non-positive value is unlimited.
fn range(r: Option<f32>) -> Result<(), InvalidLight> {
    match r {
        Some(r) if r.is_nan() => Err(InvalidLight {
            field: "range",
            value: r.to_string(),
            rule: "must not be NaN (None, ≤ 0 or infinite: unlimited)",
        }),
        _ => Ok(()),
    }
}

impl DirectionalLight {
    /// `Ok` when the colour and the illuminance are finite and non-negative.
    ///
    /// ```
    /// use eyelet_scene::DirectionalLight;
    /// let sun = DirectionalLight { color: glam::Vec3::ONE, illuminance: f32::NAN };
    /// assert_eq!(sun.validate().unwrap_err().field, "illuminance");
    /// ```
    pub fn validate(&self) -> Result<(), InvalidLight> {
        color(self.color)?;
        non_negative("illuminance", self.illuminance)
    }
}

impl PointLight {
    /// `Ok` when the colour and the intensity are finite and non-negative and the range is
    /// not NaN.
    pub fn validate(&self) -> Result<(), InvalidLight> {
        color(self.color)?;
        non_negative("intensity", self.intensity)?;
        range(self.range)
    }
}

impl SpotLight {
    /// `Ok` when the colour and the intensity are finite and non-negative, the range is not
    /// NaN, and `0 ≤ inner_cone_angle ≤ outer_cone_angle ≤ π/2` (KHR_lights_punctual's rule;
    /// equal angles give a hard edge).
    pub fn validate(&self) -> Result<(), InvalidLight> {
        color(self.color)?;
        non_negative("intensity", self.intensity)?;
        range(self.range)?;
        let half_pi = std::f32::consts::FRAC_PI_2;
        let (inner, outer) = (self.inner_cone_angle, self.outer_cone_angle);
        let angle = |v: f32| v.is_finite() && (0.0..=half_pi).contains(&v);
        if !angle(outer) {
            return Err(InvalidLight {
                field: "outer_cone_angle",
                value: outer.to_string(),
                rule: "must be finite and in [0, π/2] radians",
            });
        }
        if !angle(inner) || inner > outer {
            return Err(InvalidLight {
                field: "inner_cone_angle",
                value: inner.to_string(),
                rule: "must be finite and in [0, outer_cone_angle] radians",
            });
        }
        Ok(())
    }
}

/// The light entities [`gather`](crate::gather) refused, so that each is logged once when it
/// becomes invalid, not every frame it stays so. One that turns valid and later invalid again
/// is logged again; one despawned is forgotten.
#[derive(Debug, Default)]
pub struct RefusedLights {
    /// Refused in the previous frame (already logged).
    previous: std::collections::HashSet<bevy_ecs::entity::Entity>,
    /// Refused so far this frame.
    current: std::collections::HashSet<bevy_ecs::entity::Entity>,
}

impl RefusedLights {
    /// Whether the light `entity` (of `kind`) may be gathered: `true` when `check` is `Ok`;
    /// otherwise `false`, with a warning the first frame of a run of refusals.
    pub(crate) fn admit(
        &mut self,
        entity: bevy_ecs::entity::Entity,
        kind: &str,
        check: Result<(), InvalidLight>,
    ) -> bool {
        let Err(e) = check else {
            return true;
        };
        if !self.previous.contains(&entity) {
            tracing::warn!(%entity, kind, "{kind} light {entity} skipped: {e}");
        }
        self.current.insert(entity);
        false
    }

    /// Closes the frame: this frame's refusals become those already logged.
    pub(crate) fn end_frame(&mut self) {
        std::mem::swap(&mut self.previous, &mut self.current);
        self.current.clear();
    }
}
