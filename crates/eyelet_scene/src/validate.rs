//! Validation of a gathered frame: the values that enter every pixel (ambient, exposure, the
//! two eye views, the lights) must mean something, or rendering fails with a [`FrameError`]
//! that names the field. Both renderers call [`GatheredFrame::validate`] first, so a NaN
//! exposure or eye pose is an error, never a black or empty image that both renderers agree
//! on (and that an accuracy comparison would call a perfect match).
//!
//! [`gather`](crate::gather) itself skips invalid lights (see [`InvalidLight`]); the light
//! check here is for frames built by hand.

use bevy_ecs::entity::Entity;
use glam::{DMat3, DVec3};

use crate::{GatheredFrame, GatheredLight, GatheredView, InvalidLight};

/// Why a gathered frame cannot be rendered. Nothing is drawn then.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// `ambient` (`La`, colour × intensity) has a NaN, infinite or negative channel, or one
    /// too large for the GPU's f32.
    #[error("`ambient` is {0}: every channel must be finite (in f32) and ≥ 0")]
    Ambient(DVec3),
    /// The exposure scale is NaN, infinite (in f32) or negative (0 is allowed: a fade to
    /// black).
    #[error("`exposure` is {0}: must be finite (in f32) and ≥ 0")]
    Exposure(f64),
    /// The render origin is not finite.
    #[error("`render_origin` is {0}: must be finite")]
    RenderOrigin(DVec3),
    /// An eye view is unusable.
    #[error("view {eye}: {source}")]
    View {
        /// Index into the frame's views (0 left, 1 right).
        eye: usize,
        /// What is wrong with it.
        source: InvalidView,
    },
    /// A light is unusable (a hand-built frame: `gather` skips such lights).
    #[error("light {index} (entity {entity}): {source}")]
    Light {
        /// Index into the frame's lights.
        index: usize,
        /// The light's entity.
        entity: Entity,
        /// What is wrong with it.
        source: InvalidLight,
    },
}

impl FrameError {
    /// The offending field as a path into the frame: `"ambient"`, `"exposure"`,
    /// `"views[1].fov"`, `"lights[0].radiance"`, ….
    #[must_use]
    pub fn field(&self) -> String {
        match self {
            Self::Ambient(_) => "ambient".into(),
            Self::Exposure(_) => "exposure".into(),
            Self::RenderOrigin(_) => "render_origin".into(),
            Self::View { eye, source } => format!("views[{eye}].{}", source.field),
            Self::Light { index, source, .. } => format!("lights[{index}].{}", source.field),
        }
    }
}

/// Why an eye view cannot be rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{field}` is {value}: {rule}")]
pub struct InvalidView {
    /// `"position"`, `"orientation"`, `"fov"`, `"near"`, or a derived matrix.
    pub field: &'static str,
    /// The value found, as text.
    pub value: String,
    /// What a valid value is.
    pub rule: &'static str,
}

/// How far `R·Rᵀ` of a view's rotation may be from the identity: an f32 unit quaternion
/// widened to f64 is within about 1e-7.
const ORTHONORMAL_TOLERANCE: f64 = 1e-5;

impl GatheredView {
    /// `Ok` when the pose is finite with a unit rotation, the field of view is valid
    /// ([`Fov::is_valid`](eyelet_shading::Fov::is_valid): finite angles within ±π/2, left <
    /// right, down < up), `near` is finite and positive, and the matrices built from them
    /// are finite in f64 and f32.
    pub fn validate(&self) -> Result<(), InvalidView> {
        let fail = |field, value: String, rule| Err(InvalidView { field, value, rule });
        if !self.position.is_finite() {
            return fail("position", format!("{}", self.position), "must be finite");
        }
        let rotation = DMat3::from_mat4(self.view_from_world);
        let orthonormal =
            (rotation * rotation.transpose()).abs_diff_eq(DMat3::IDENTITY, ORTHONORMAL_TOLERANCE);
        if !self.view_from_world.is_finite() || !orthonormal {
            return fail(
                "orientation",
                format!("view_from_world {}", self.view_from_world),
                "must be a finite unit quaternion",
            );
        }
        if !self.fov.is_valid() {
            return fail(
                "fov",
                format!("{:?}", self.fov),
                "angles must be finite and within ±π/2, left < right and down < up",
            );
        }
        if !(self.near.is_finite() && self.near > 0.0) {
            return fail("near", self.near.to_string(), "must be finite and > 0");
        }
        if !self.clip_from_world.is_finite() || !self.clip_from_view.is_finite() {
            return fail(
                "clip_from_world",
                format!("{}", self.clip_from_world),
                "must be finite (it is built from the pose, fov and near)",
            );
        }
        if !self.clip_from_origin.is_finite() || !self.position_from_origin.is_finite() {
            return fail(
                "clip_from_origin",
                format!("{}", self.clip_from_origin),
                "must be finite in f32 (the eye is too far from the render origin)",
            );
        }
        Ok(())
    }
}

impl GatheredLight {
    /// `Ok` when both copies (f64 world, f32 origin-relative) have a finite, non-negative
    /// radiance, a finite position and direction, a range that is not NaN and finite cone
    /// cosines. `gather` checks the components first, so what fails here is the placement
    /// (a NaN transform) or a radiance too large for f32.
    pub fn validate(&self) -> Result<(), InvalidLight> {
        let (w, o) = (&self.world, &self.origin);
        let fail = |field, value: String, rule| Err(InvalidLight { field, value, rule });
        if !(w.radiance.is_finite() && o.radiance.is_finite() && w.radiance.min_element() >= 0.0) {
            return fail(
                "radiance",
                format!("{}", w.radiance),
                "colour × intensity must be finite (in f32) and ≥ 0",
            );
        }
        if !(w.position.is_finite() && o.position.is_finite()) {
            return fail(
                "position",
                format!("{}", w.position),
                "the light's transform must be finite",
            );
        }
        if !(w.direction.is_finite() && o.direction.is_finite()) {
            return fail(
                "direction",
                format!("{}", w.direction),
                "the light's transform must be finite",
            );
        }
        if w.range.is_nan() || o.range.is_nan() {
            return fail("range", w.range.to_string(), "must not be NaN");
        }
        let cones = [
            w.cos_inner,
            w.cos_outer,
            o.cos_inner as f64,
            o.cos_outer as f64,
        ];
        if !cones.iter().all(|c| c.is_finite()) {
            return fail(
                "cone",
                format!("cos_inner {}, cos_outer {}", w.cos_inner, w.cos_outer),
                "the cone cosines must be finite",
            );
        }
        Ok(())
    }
}

impl GatheredFrame {
    /// `Ok` when the frame can be rendered: ambient finite (in f32) and non-negative,
    /// exposure finite and non-negative, the render origin finite, every view valid
    /// ([`GatheredView::validate`]) and every light valid ([`GatheredLight::validate`]).
    /// The number of views is the renderer's business (the reference also renders one).
    ///
    /// ```
    /// use eyelet_scene::GatheredFrame;
    /// let mut frame = GatheredFrame::default();
    /// assert!(frame.validate().is_ok());
    /// frame.exposure = f64::NAN;
    /// assert_eq!(frame.validate().unwrap_err().field(), "exposure");
    /// ```
    pub fn validate(&self) -> Result<(), FrameError> {
        let a = self.ambient;
        if !(a.is_finite() && a.as_vec3().is_finite() && a.min_element() >= 0.0) {
            return Err(FrameError::Ambient(a));
        }
        let e = self.exposure;
        if !(e.is_finite() && (e as f32).is_finite() && e >= 0.0) {
            return Err(FrameError::Exposure(self.exposure));
        }
        if !self.render_origin.is_finite() {
            return Err(FrameError::RenderOrigin(self.render_origin));
        }
        for (eye, view) in self.views.iter().enumerate() {
            view.validate()
                .map_err(|source| FrameError::View { eye, source })?;
        }
        for (index, light) in self.lights.iter().enumerate() {
            light.validate().map_err(|source| FrameError::Light {
                index,
                entity: light.entity,
                source,
            })?;
        }
        Ok(())
    }
}
