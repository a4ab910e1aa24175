//! Placement: [`Transform`] is an entity's placement relative to its parent (or the world, for
//! a root), written by users; [`GlobalTransform`] is its world placement, written only by
//! [`propagate_transforms`](crate::propagate_transforms).
//!
//! Both are f64, so a scene 10,000 km from the origin keeps sub-millimetre placement; the
//! GPU sees f32 only relative to the [`RenderOrigin`](crate::RenderOrigin).

use bevy_ecs::component::Component;
use glam::{DAffine3, DMat3, DQuat, DVec3};

/// Placement relative to the parent: translation in metres, rotation, scale (applied in the
/// order scale, rotate, translate). Users write it; parentage is bevy's `ChildOf`.
///
/// ```
/// use eyelet_scene::Transform;
/// use glam::DVec3;
/// let t = Transform::from_xyz(1.0, 2.0, 3.0).with_scale(DVec3::splat(2.0));
/// assert_eq!(t.to_affine().transform_point3(DVec3::X), DVec3::new(3.0, 2.0, 3.0));
/// ```
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(GlobalTransform)]
#[component(summary_tick)]
pub struct Transform {
    /// Position in the parent's space, metres.
    pub translation: DVec3,
    /// Orientation; keep it unit length ([`Transform::rotate`] does).
    pub rotation: DQuat,
    /// Scale along the local axes; negative values mirror.
    pub scale: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// No translation, rotation or scale.
    pub const IDENTITY: Self = Self {
        translation: DVec3::ZERO,
        rotation: DQuat::IDENTITY,
        scale: DVec3::ONE,
    };

    /// A transform that only translates, to `(x, y, z)` metres.
    #[must_use]
    pub fn from_xyz(x: f64, y: f64, z: f64) -> Self {
        Self::from_translation(DVec3::new(x, y, z))
    }

    /// A transform that only translates.
    #[must_use]
    pub fn from_translation(translation: DVec3) -> Self {
        Self {
            translation,
            ..Self::IDENTITY
        }
    }

    /// This transform with `rotation`.
    #[must_use]
    pub fn with_rotation(self, rotation: DQuat) -> Self {
        Self { rotation, ..self }
    }

    /// This transform with `scale`.
    #[must_use]
    pub fn with_scale(self, scale: DVec3) -> Self {
        Self { scale, ..self }
    }

    /// This transform turned so that its −Z axis points at `target` with +Y as close to `up`
    /// as possible. If `target` is at the translation or along `up`, the rotation is kept.
    #[must_use]
    pub fn looking_at(self, target: DVec3, up: DVec3) -> Self {
        let forward = (target - self.translation).normalize_or_zero();
        let right = forward.cross(up).normalize_or_zero();
        if forward == DVec3::ZERO || right == DVec3::ZERO {
            return self;
        }
        let up = right.cross(forward);
        let rotation = DQuat::from_mat3(&DMat3::from_cols(right, up, -forward)).normalize();
        Self { rotation, ..self }
    }

    /// Applies the rotation `delta` after the current one and renormalizes, so chaining many
    /// small deltas cannot drift away from unit length.
    pub fn rotate(&mut self, delta: DQuat) {
        self.rotation = (delta * self.rotation).normalize();
    }

    /// The local −Z axis in the parent's space: where a light or camera points.
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        self.rotation * DVec3::NEG_Z
    }

    /// The affine map from local space to the parent's space.
    #[must_use]
    pub fn to_affine(&self) -> DAffine3 {
        DAffine3::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// World placement: the product of the [`Transform`]s from the root down. Written by
/// [`propagate_transforms`](crate::propagate_transforms); read it, do not write it.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[component(summary_tick)]
pub struct GlobalTransform(pub DAffine3);

/// `a != b`, the translations compared first: a moved entity's usually differ, so the
/// answer comes after three numbers, not after the linear part's nine (the derived
/// comparison's order). The same answer, NaN and signed zeros included.
#[inline]
pub(crate) fn placement_differs(a: &DAffine3, b: &DAffine3) -> bool {
    a.translation != b.translation || a.matrix3 != b.matrix3
}

impl Default for GlobalTransform {
    fn default() -> Self {
        Self(DAffine3::IDENTITY)
    }
}

impl GlobalTransform {
    /// The world position of the local origin, metres.
    #[must_use]
    pub fn translation(&self) -> DVec3 {
        self.0.translation
    }

    /// The affine map from local to world space.
    #[must_use]
    pub fn affine(&self) -> DAffine3 {
        self.0
    }

    /// The local −Z axis in world space, normalized (zero if the scale collapses it).
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        self.0.matrix3.mul_vec3(DVec3::NEG_Z).normalize_or_zero()
    }

    /// The normal matrix: the inverse-transpose of the linear part, so normals stay
    /// perpendicular under non-uniform and negative scale. A singular matrix (a zero scale)
    /// has no inverse and gives the zero matrix, which shades as a zero normal.
    #[must_use]
    pub fn normal_matrix(&self) -> DMat3 {
        let m = self.0.matrix3;
        let det = m.determinant();
        if det == 0.0 || !det.is_finite() {
            return DMat3::ZERO;
        }
        m.inverse().transpose()
    }

    /// Whether the placement mirrors (negative determinant): triangles then wind the other way.
    #[must_use]
    pub fn is_mirrored(&self) -> bool {
        self.0.matrix3.determinant() < 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::placement_differs;
    use glam::{DAffine3, DMat3, DVec3};

    #[test]
    fn placement_differs_answers_as_the_derived_comparison_does() {
        let base = DAffine3::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0, 4.0, 5.0, 6.0,
        ]);
        let mut moved = base;
        moved.translation.x += 0.01;
        let mut turned = base;
        turned.matrix3 = DMat3::from_rotation_y(0.5) * base.matrix3;
        let mut negative_zero = base;
        negative_zero.matrix3.x_axis.y = -0.0;
        let mut nan = base;
        nan.translation.z = f64::NAN;
        let mut nan_linear = base;
        nan_linear.matrix3.z_axis.x = f64::NAN;
        for (a, b) in [
            (base, base),
            (base, moved),
            (base, turned),
            (base, negative_zero),
            (nan, nan),
            (base, nan),
            (nan_linear, nan_linear),
            (DAffine3::from_translation(DVec3::ZERO), DAffine3::IDENTITY),
        ] {
            assert_eq!(placement_differs(&a, &b), a != b, "{a:?} against {b:?}");
        }
    }
}
