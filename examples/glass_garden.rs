//! A garden of tinted glass panes (alpha blend) among leaves (alpha mask), drawn in the right
//! order from wherever you stand: blended surfaces are sorted back to front each frame. Push
//! the right thumbstick forward to teleport 1 m ahead.
//!
//! ```text
//! cargo run --release --example glass_garden -- --mode headless --frames 60 --out out/garden
//! ```
//!
//! Headless, the mock headset looks around, teleports twice and turns back.

use clap::Parser;
use eyelet::prelude::*;

/// The rate the script is timed at: 60 frames are two seconds.
pub const SCRIPT_HZ: f64 = 30.0;
/// How far one push of the stick teleports, metres.
pub const TELEPORT: f64 = 1.0;
/// When the scripted stick pushes are, seconds.
pub const PUSHES: [f64; 2] = [0.5, 1.2];

#[derive(Parser)]
#[command(about = "Tinted glass and leaves, ordered from every head position; the stick teleports")]
pub struct Args {
    #[command(flatten)]
    pub run: RunArgs,
}

/// Whether the stick was pushed last frame (one teleport per push).
#[derive(Resource, Default)]
pub struct Stick {
    /// Pushed forward last frame.
    pub pushed: bool,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let stats = build()?.run(&args.run)?;
    println!("rendered {} frames", stats.len());
    Ok(())
}

/// The garden, its teleport system and the scripted look-around.
pub fn build() -> Result<App, eyelet::Error> {
    let mut app = App::new();
    *app.rig_mut() = script();
    app.clear_color(glam::DVec4::new(0.45, 0.62, 0.85, 1.0));
    ground(&mut app)?;
    panes(&mut app)?;
    leaves(&mut app)?;
    let world = app.world_mut();
    world.spawn((
        DirectionalLight {
            illuminance: 0.9,
            ..Default::default()
        },
        Transform::default().looking_at(DVec3::new(0.4, -1.0, -0.6), DVec3::Y),
    ));
    world.spawn((
        PointLight {
            color: Vec3::new(1.0, 0.85, 0.7),
            intensity: 3.0,
            range: Some(10.0),
        },
        Transform::from_xyz(1.5, 2.5, -2.0),
    ));
    *world.resource_mut::<AmbientLight>() = AmbientLight {
        color: Vec3::new(0.7, 0.8, 1.0),
        intensity: 0.15,
    };
    world.init_resource::<Stick>();
    app.add_systems(teleport);
    Ok(app)
}

fn ground(app: &mut App) -> Result<(), eyelet::Error> {
    let mesh = app.add_mesh(Mesh::plane(14.0))?;
    let grass = app.add_material(Material::new(
        ShadingModel::Lambert,
        Vec3::new(0.25, 0.35, 0.15),
    ))?;
    app.world_mut().spawn((
        Mesh3d(mesh),
        Material3d(grass),
        Transform::from_xyz(0.0, 0.0, -3.0),
    ));
    Ok(())
}

/// Panes of four tints standing along the path at different depths and angles, so that
/// from most places several overlap.
fn panes(app: &mut App) -> Result<(), eyelet::Error> {
    let mesh = app.add_mesh(Mesh::quad(1.2, 1.6))?;
    let tints = [
        Vec4::new(0.3, 0.5, 1.0, 0.35),
        Vec4::new(1.0, 0.7, 0.2, 0.4),
        Vec4::new(1.0, 0.35, 0.5, 0.3),
        Vec4::new(0.3, 0.9, 0.5, 0.35),
    ];
    let materials = tints
        .iter()
        .map(|&tint| {
            app.add_material(Material {
                base_color: tint,
                ks: Vec3::splat(0.9),
                ns: 200.0,
                alpha_mode: AlphaMode::Blend,
                double_sided: true,
                ..Material::new(ShadingModel::BlinnPhong, tint.truncate())
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let places = [
        (-0.6, -2.0, 0.3),
        (0.5, -2.6, -0.4),
        (-0.2, -3.4, 0.1),
        (0.9, -4.2, 0.6),
        (-1.0, -4.8, -0.5),
        (0.2, -5.6, 0.0),
        (-0.5, -6.5, 0.4),
        (0.8, -7.2, -0.2),
    ];
    for (i, (x, z, yaw)) in places.into_iter().enumerate() {
        app.world_mut().spawn((
            Mesh3d(mesh),
            Material3d(materials[i % tints.len()]),
            Transform::from_xyz(x, 0.8, z).with_rotation(DQuat::from_rotation_y(yaw)),
        ));
    }
    Ok(())
}

/// A leaf: green, veined, its outline cut out of the square by alpha 0 (two arcs meeting at
/// the tips).
fn leaf_texture() -> Texture {
    let n = 32u32;
    let mut rgba = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let u = (x as f32 + 0.5) / n as f32 * 2.0 - 1.0;
            let v = (y as f32 + 0.5) / n as f32 * 2.0 - 1.0;
            let half_width = 0.55 * (1.0 - v * v);
            let inside = u.abs() < half_width;
            let vein = u.abs() < 0.06;
            let g = if vein {
                200
            } else {
                120 + (40.0 * (1.0 - v)) as u8
            };
            rgba.extend([40, g, 30, if inside { 255 } else { 0 }]);
        }
    }
    Texture::new(n, n, rgba, Sampler::default()).expect("size matches")
}

/// Clusters of leaves on three shrubs beside the path.
fn leaves(app: &mut App) -> Result<(), eyelet::Error> {
    let texture = app.add_texture(leaf_texture())?;
    let mesh = app.add_mesh(Mesh::quad(0.35, 0.6))?;
    let leaf = app.add_material(Material {
        base_color_texture: Some(texture),
        alpha_mode: AlphaMode::Mask(0.5),
        double_sided: true,
        ks: Vec3::splat(0.2),
        ns: 20.0,
        ..Material::new(ShadingModel::BlinnPhong, Vec3::ONE)
    })?;
    for (cx, cz) in [(-1.6, -2.8), (1.7, -3.8), (-1.4, -5.8)] {
        for i in 0..9 {
            let a = i as f64 * 0.7;
            let at = DVec3::new(
                cx + 0.25 * a.cos(),
                0.4 + 0.12 * i as f64,
                cz + 0.25 * a.sin(),
            );
            app.world_mut().spawn((
                Mesh3d(mesh),
                Material3d(leaf),
                Transform::from_translation(at).with_rotation(DQuat::from_euler(
                    glam::EulerRot::YXZ,
                    a,
                    0.5,
                    0.2,
                )),
            ));
        }
    }
    Ok(())
}

/// A push of the right thumbstick forward moves the tracking origin 1 m along the way the
/// head faces (level), once per push.
pub fn teleport(input: Res<Input>, mut stick: ResMut<Stick>, mut origin: ResMut<TrackingOrigin>) {
    let pushed = input.hand(Hand::Right).thumbstick.y > 0.7;
    if pushed && !stick.pushed {
        let f = input.head.forward();
        if let Some(level) = DVec3::new(f.x, 0.0, f.z).try_normalize() {
            origin.0.position += level * TELEPORT;
        }
    }
    stick.pushed = pushed;
}

/// Standing at the garden's gate: look left, right, push the stick twice, turn back.
pub fn script() -> MockRig {
    let key = |time: f64, yaw: f64| Keyframe {
        time,
        pose: Pose::from_yaw(DVec3::new(0.0, 1.6, 1.5), yaw),
    };
    let head = Path::new(vec![
        key(0.0, 0.0),
        key(0.4, 0.25),
        key(0.9, -0.2),
        key(1.5, 0.0),
        key(2.0, 0.4),
    ])
    .expect("valid keyframes");
    let mut rig = MockRig::new(head);
    rig.clock = FrameClock::hz(SCRIPT_HZ).expect("a positive rate");
    for at in PUSHES {
        rig.controls
            .push(ControlKey::new(at, Hand::Right, Control::StickY, 1.0));
        rig.controls
            .push(ControlKey::new(at + 0.2, Hand::Right, Control::StickY, 0.0));
    }
    rig
}
