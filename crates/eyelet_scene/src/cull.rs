//! Visibility and stereo frustum culling, once for both eyes.

use bevy_ecs::change_detection::DetectChangesMut;
use bevy_ecs::component::Component;
use bevy_ecs::query::{Changed, Or, With};
use bevy_ecs::system::{Local, ParamSet, Query, Res};
use bevy_ecs::world::{Mut, Ref};
use glam::{DVec3, DVec4};

use crate::changed::{any_changed, rows};
use crate::{EyeView, StereoView, WorldBounds};

/// Whether the user wants an entity drawn. Hidden entities are never gathered.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[component(summary_tick)]
pub enum Visibility {
    /// Drawn when in view.
    #[default]
    Visible,
    /// Never drawn.
    Hidden,
}

/// Whether an entity is in view of at least one eye this frame. Written by [`cull`].
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
#[component(summary_tick)]
pub struct ViewVisibility(pub bool);

/// One eye's view volume as five inward-facing planes `(n, d)` with `n·p + d ≥ 0` inside:
/// near, left, right, top, bottom (the far plane is at infinity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    /// The planes, world space.
    pub planes: [DVec4; 5],
}

impl Frustum {
    /// The frustum of `eye` with the near plane at `near` metres.
    #[must_use]
    pub fn from_eye(eye: &EyeView, near: f64) -> Self {
        let f = eye.fov;
        let q = eye.orientation;
        let plane = |n_view: DVec3, through: DVec3| {
            let n = (q * n_view).normalize();
            n.extend(-n.dot(through))
        };
        let p = eye.position;
        let forward = q * DVec3::NEG_Z;
        Self {
            planes: [
                plane(DVec3::NEG_Z, p + forward * near),
                plane(DVec3::new(f.angle_left.cos(), 0.0, f.angle_left.sin()), p),
                plane(
                    DVec3::new(-f.angle_right.cos(), 0.0, -f.angle_right.sin()),
                    p,
                ),
                plane(DVec3::new(0.0, -f.angle_up.cos(), -f.angle_up.sin()), p),
                plane(DVec3::new(0.0, f.angle_down.cos(), f.angle_down.sin()), p),
            ],
        }
    }

    /// Whether the box `bounds` is at least partly inside (conservative: a box near a corner
    /// may be kept although outside).
    #[must_use]
    pub fn intersects(&self, bounds: &WorldBounds) -> bool {
        self.planes.iter().all(|pl| {
            let n = pl.truncate();
            let r = bounds.half_extents.dot(n.abs());
            n.dot(bounds.center) + pl.w >= -r
        })
    }
}

/// Marks each [`Visibility::Visible`] entity whose [`WorldBounds`] meet either eye's frustum
/// as in view. Runs once per frame for both eyes; writes only entities whose answer changed.
/// When the view is as last frame, only entities whose bounds or visibility changed are
/// tested again.
#[allow(clippy::type_complexity)]
pub fn cull(
    view: Res<StereoView>,
    scan: Query<(Ref<Visibility>, Ref<WorldBounds>), With<ViewVisibility>>,
    mut queries: ParamSet<(
        Query<(&Visibility, &WorldBounds, &mut ViewVisibility)>,
        Query<
            (&Visibility, &WorldBounds, &mut ViewVisibility),
            Or<(Changed<WorldBounds>, Changed<Visibility>)>,
        >,
    )>,
    mut last: Local<Option<[Frustum; 2]>>,
) {
    let frusta = view.eyes.map(|eye| Frustum::from_eye(&eye, view.near));
    let test =
        |(visibility, bounds, mut seen): (&Visibility, &WorldBounds, Mut<ViewVisibility>)| {
            let visible =
                *visibility == Visibility::Visible && frusta.iter().any(|f| f.intersects(bounds));
            seen.set_if_neq(ViewVisibility(visible));
        };
    if *last == Some(frusta) {
        let mut chunks = scan.contiguous_iter().expect("table components");
        if chunks.any(|(visibility, bounds)| any_changed(&[rows(visibility), rows(bounds)])) {
            queries.p1().iter_mut().for_each(test);
        }
    } else {
        queries.p0().iter_mut().for_each(test);
    }
    *last = Some(frusta);
}
