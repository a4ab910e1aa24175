//! OpenXR's poses and fields of view as the engine's types: `XrPosef` (a position in metres
//! and a unit quaternion `x, y, z, w`, in a right-handed space with +Y up whose views look
//! down −Z, the engine's convention exactly) becomes a [`Pose`], `XrFovf` (four angles in
//! radians, left and down negative) a [`Fov`], and an `XrView` an [`EyeView`], whose
//! view-projection the renderer builds as `reverse_z_infinite(fov, near) ·
//! inverse(world_from_view)`.

use eyelet_scene::{EyeView, Fov};
use glam::{DMat4, DQuat, DVec3};
use openxr as xr;

use crate::Pose;

/// An `XrPosef` as a [`Pose`]; `None` when a component is not finite or the quaternion is
/// zero (a runtime's invalid pose). The orientation is renormalized (the runtime's is unit
/// only to float precision).
#[must_use]
pub fn pose(p: &xr::Posef) -> Option<Pose> {
    let position = DVec3::new(
        f64::from(p.position.x),
        f64::from(p.position.y),
        f64::from(p.position.z),
    );
    let q = DQuat::from_xyzw(
        f64::from(p.orientation.x),
        f64::from(p.orientation.y),
        f64::from(p.orientation.z),
        f64::from(p.orientation.w),
    );
    if !position.is_finite() || !q.is_finite() || q.length_squared() < 1e-12 {
        return None;
    }
    Some(Pose {
        position,
        orientation: q.normalize(),
    })
}

/// A [`Pose`] as an `XrPosef` (for the projection layer's views and reference spaces).
#[must_use]
pub fn to_posef(p: &Pose) -> xr::Posef {
    let q = p.orientation.as_quat();
    let v = p.position.as_vec3();
    xr::Posef {
        orientation: xr::Quaternionf {
            x: q.x,
            y: q.y,
            z: q.z,
            w: q.w,
        },
        position: xr::Vector3f {
            x: v.x,
            y: v.y,
            z: v.z,
        },
    }
}

/// An `XrFovf` as a [`Fov`] (the same four angles, widened to f64).
#[must_use]
pub fn fov(f: &xr::Fovf) -> Fov {
    Fov {
        angle_left: f64::from(f.angle_left),
        angle_right: f64::from(f.angle_right),
        angle_up: f64::from(f.angle_up),
        angle_down: f64::from(f.angle_down),
    }
}

/// An `XrView` located in the world's reference space as an [`EyeView`]; `None` when the
/// pose is invalid or the field of view degenerate ([`Fov::is_valid`]).
#[must_use]
pub fn eye_view(view: &xr::View) -> Option<EyeView> {
    let p = pose(&view.pose)?;
    let fov = fov(&view.fov);
    fov.is_valid().then_some(EyeView {
        position: p.position,
        orientation: p.orientation,
        fov,
    })
}

/// The clip-from-world matrix of `eye` with the renderer's reversed-Z infinite projection.
#[must_use]
pub fn view_projection(eye: &EyeView, near: f64) -> DMat4 {
    eyelet_shading::projection::reverse_z_infinite(&eye.fov, near)
        * DMat4::from(eye.world_from_view().inverse())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    fn posef(position: [f32; 3], q: DQuat) -> xr::Posef {
        let q = q.as_quat();
        xr::Posef {
            orientation: xr::Quaternionf {
                x: q.x,
                y: q.y,
                z: q.z,
                w: q.w,
            },
            position: xr::Vector3f {
                x: position[0],
                y: position[1],
                z: position[2],
            },
        }
    }

    /// A world point `distance` metres along the view direction at the given tangents, per
    /// OpenXR's definition of the view: from the eye, along the pose's rotation of
    /// `(tan x, tan y, −1)`.
    fn along(p: &xr::Posef, tan_x: f64, tan_y: f64, distance: f64) -> DVec3 {
        let q = DQuat::from_xyzw(
            f64::from(p.orientation.x),
            f64::from(p.orientation.y),
            f64::from(p.orientation.z),
            f64::from(p.orientation.w),
        )
        .normalize();
        let eye = DVec3::new(
            f64::from(p.position.x),
            f64::from(p.position.y),
            f64::from(p.position.z),
        );
        eye + q * (DVec3::new(tan_x, tan_y, -1.0) * distance)
    }

    #[test]
    fn an_asymmetric_openxr_view_matches_the_shading_projection() {
        // Monado's simulated HMD's left eye is symmetric; these angles are not, as a real
        // headset's (wider towards the temple and downwards).
        let xr_fov = xr::Fovf {
            angle_left: -0.91,
            angle_right: 0.62,
            angle_up: 0.71,
            angle_down: -0.83,
        };
        let q = DQuat::from_euler(glam::EulerRot::YXZ, 0.4, -0.2, 0.05);
        let view = xr::View {
            pose: posef([0.3, 1.62, -0.7], q),
            fov: xr_fov,
        };
        let eye = eye_view(&view).expect("a valid view");
        assert_eq!(eye.fov, fov(&xr_fov));
        let near = 0.05;
        let m = view_projection(&eye, near);
        // The same matrix from eyelet_shading's projection and the eye's placement.
        let direct = eyelet_shading::projection::reverse_z_infinite(&eye.fov, near)
            * DMat4::from_rotation_translation(eye.orientation, eye.position).inverse();
        assert!(m.abs_diff_eq(direct, 1e-9), "{m} vs {direct}");
        let (l, r, u, d) = (
            f64::from(xr_fov.angle_left).tan(),
            f64::from(xr_fov.angle_right).tan(),
            f64::from(xr_fov.angle_up).tan(),
            f64::from(xr_fov.angle_down).tan(),
        );
        // Each edge of the OpenXR frustum lands on the matching clip edge, at any distance;
        // the near plane maps to depth 1 and far away towards 0 (reversed-Z, infinite far).
        for dist in [0.05, 1.0, 40.0] {
            let ndc = |p: DVec3| {
                let c = m * DVec4::from((p, 1.0));
                c.truncate() / c.w
            };
            let cases = [
                (ndc(along(&view.pose, l, 0.0, dist)).x, -1.0),
                (ndc(along(&view.pose, r, 0.0, dist)).x, 1.0),
                (ndc(along(&view.pose, 0.0, u, dist)).y, 1.0),
                (ndc(along(&view.pose, 0.0, d, dist)).y, -1.0),
                (ndc(along(&view.pose, l, u, dist)).x, -1.0),
                (ndc(along(&view.pose, r, d, dist)).y, -1.0),
                (ndc(along(&view.pose, 0.0, 0.0, dist)).z, near / dist),
            ];
            for (i, (got, want)) in cases.into_iter().enumerate() {
                assert!(
                    (got - want).abs() < 1e-5,
                    "case {i} at {dist} m: {got} != {want}"
                );
            }
        }
    }

    #[test]
    fn invalid_runtime_poses_and_fovs_are_refused() {
        let mut p = posef([0.0, 1.6, 0.0], DQuat::IDENTITY);
        assert!(pose(&p).is_some());
        p.orientation = xr::Quaternionf {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 0.0,
        };
        assert!(
            pose(&p).is_none(),
            "a zero quaternion (untracked) is no pose"
        );
        p.orientation.w = 1.0;
        p.position.x = f32::NAN;
        assert!(pose(&p).is_none());
        let view = xr::View {
            pose: posef([0.0; 3], DQuat::IDENTITY),
            fov: xr::Fovf {
                angle_left: 0.5,
                angle_right: -0.5,
                angle_up: 0.5,
                angle_down: -0.5,
            },
        };
        assert!(eye_view(&view).is_none(), "left right of right");
    }

    #[test]
    fn poses_round_trip_through_posef() {
        let p = Pose {
            position: DVec3::new(0.25, 1.5, -2.0),
            orientation: DQuat::from_rotation_y(0.7),
        };
        let back = pose(&to_posef(&p)).unwrap();
        assert!(back.position.abs_diff_eq(p.position, 1e-6));
        assert!(back.orientation.abs_diff_eq(p.orientation, 1e-6));
    }
}
