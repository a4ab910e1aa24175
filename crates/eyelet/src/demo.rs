//! `eyelet demo`: a small lit scene run in any of the runner's modes, to check a machine's
//! set-up (does the headset answer, does a window open) without writing any code.

use glam::{DVec3, Vec3};

use crate::prelude::*;

/// Spheres of rising shininess on a floor, lit by a warm and a cool point light and a dim
/// sun, in front of the default head.
pub fn app() -> Result<App, crate::Error> {
    let mut app = App::new();
    let floor = app.add_mesh(Mesh::plane(6.0))?;
    let stone = app.add_material(Material::new(ShadingModel::Lambert, Vec3::splat(0.45)))?;
    app.world_mut()
        .spawn((Mesh3d(floor), Material3d(stone), Transform::default()));
    let sphere = app.add_mesh(Mesh::uv_sphere(0.25, 32, 16))?;
    for (i, ns) in [8.0, 32.0, 128.0].into_iter().enumerate() {
        let material = app.add_material(Material {
            ns,
            ks: Vec3::splat(0.6),
            ..Material::new(ShadingModel::BlinnPhong, Vec3::new(0.7, 0.2, 0.15))
        })?;
        let x = (i as f64 - 1.0) * 0.7;
        app.world_mut().spawn((
            Mesh3d(sphere),
            Material3d(material),
            Transform::from_xyz(x, 1.4, -2.0),
        ));
    }
    let world = app.world_mut();
    for (at, color) in [
        (DVec3::new(-1.2, 2.4, -1.0), Vec3::new(1.0, 0.85, 0.6)),
        (DVec3::new(1.4, 1.2, -0.8), Vec3::new(0.5, 0.7, 1.0)),
    ] {
        world.spawn((
            PointLight {
                color,
                intensity: 5.0,
                range: None,
            },
            Transform::from_translation(at),
        ));
    }
    world.spawn((
        DirectionalLight {
            color: Vec3::ONE,
            illuminance: 0.3,
        },
        Transform::default().looking_at(DVec3::new(-0.3, -1.0, -0.4), DVec3::Y),
    ));
    Ok(app)
}
