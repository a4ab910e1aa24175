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
