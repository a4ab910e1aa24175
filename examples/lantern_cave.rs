//! A dark cave lit by what you carry: a lantern (a point light) in the left hand, and glowing
//! crystals (emissive Blinn-Phong with a small point light each, 32 lights in all) on wet
//! rock. Pull the right trigger near a crystal to pick it up; release it to put it down.
//!
//! ```text
//! cargo run --release --example lantern_cave -- --mode headless --frames 60 --out out/cave
//! ```
//!
//! Headless, the mock headset walks into the cave on a script, reaches for the crystal on the
//! ledge, lifts it and puts it down further along.

use std::f64::consts::FRAC_PI_2;

use clap::Parser;
use eyelet::prelude::*;

/// The rate the scripted walk is timed at: 60 frames are two seconds.
pub const SCRIPT_HZ: f64 = 30.0;
/// When the right trigger is pulled and released, seconds.
pub const PICK_AT: f64 = 0.9;
/// See [`PICK_AT`].
pub const DROP_AT: f64 = 1.6;
/// How near (metres) the right hand must be to a crystal to pick it up.
pub const REACH: f64 = 0.3;

#[derive(Parser)]
#[command(about = "A dark cave, a lantern in your left hand, crystals to pick up")]
pub struct Args {
    #[command(flatten)]
    pub run: RunArgs,
}

/// The lantern the left hand carries.
#[derive(Component)]
pub struct Lantern;

/// A crystal the right hand can pick up.
#[derive(Component)]
pub struct Crystal;

/// The crystal in the right hand, and whether the trigger was down last frame.
#[derive(Resource, Default)]
pub struct Grip {
    /// The crystal held.
    pub held: Option<Entity>,
    /// The trigger was pulled last frame.
    pub pulled: bool,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let stats = build()?.run(&args.run)?;
    println!("rendered {} frames", stats.len());
    Ok(())
}

/// The cave, its systems and the scripted walk.
pub fn build() -> Result<App, eyelet::Error> {
    let mut app = App::new();
    let rig = script();
    let ledge = rig.input_at(PICK_AT).hand(Hand::Right).grip.position;
    *app.rig_mut() = rig;
    cave(&mut app)?;
    crystals(&mut app, ledge)?;
    lantern(&mut app)?;
    let world = app.world_mut();
    world.init_resource::<Grip>();
    *world.resource_mut::<AmbientLight>() = AmbientLight {
        color: Vec3::new(0.6, 0.7, 1.0),
        intensity: 0.02,
    };
    app.add_systems((carry_lantern, pick_and_drop));
    Ok(app)
}

/// Wet rock: dark, with a tight bright highlight.
fn rock() -> Material {
    Material {
        ks: Vec3::splat(0.45),
        ns: 60.0,
        ..Material::new(ShadingModel::BlinnPhong, Vec3::new(0.2, 0.17, 0.14))
    }
}

/// Floor, ceiling and four walls of a 6 m × 3 m × 8 m chamber, facing inwards.
fn cave(app: &mut App) -> Result<(), eyelet::Error> {
    let rock = app.add_material(rock())?;
    let floor = app.add_mesh(Mesh::quad(6.0, 8.0))?;
    let side = app.add_mesh(Mesh::quad(8.0, 3.0))?;
    let end = app.add_mesh(Mesh::quad(6.0, 3.0))?;
    let x = |a: f64| DQuat::from_rotation_x(a);
    let y = |a: f64| DQuat::from_rotation_y(a);
    let walls = [
        (floor, DVec3::new(0.0, 0.0, -1.0), x(-FRAC_PI_2)),
        (floor, DVec3::new(0.0, 3.0, -1.0), x(FRAC_PI_2)),
        (side, DVec3::new(-3.0, 1.5, -1.0), y(FRAC_PI_2)),
        (side, DVec3::new(3.0, 1.5, -1.0), y(-FRAC_PI_2)),
        (end, DVec3::new(0.0, 1.5, -5.0), DQuat::IDENTITY),
        (end, DVec3::new(0.0, 1.5, 3.0), y(2.0 * FRAC_PI_2)),
    ];
    for (mesh, at, rotation) in walls {
        app.world_mut().spawn((
            Mesh3d(mesh),
            Material3d(rock),
            Transform::from_translation(at).with_rotation(rotation),
        ));
    }
    Ok(())
}

/// 31 crystals in clusters along the walls, each with its own short-range light, and one on
/// the ledge at `ledge`, where the scripted hand reaches.
fn crystals(app: &mut App, ledge: DVec3) -> Result<(), eyelet::Error> {
    let shape = app.add_mesh(Mesh::uv_sphere(1.0, 6, 4))?;
    let colours = [
        Vec3::new(0.3, 0.9, 1.0),
        Vec3::new(0.8, 0.3, 1.0),
        Vec3::new(0.3, 1.0, 0.5),
    ];
    let materials = colours
        .iter()
        .map(|&c| {
            app.add_material(Material {
                emissive: c * 0.8,
                ks: Vec3::splat(0.8),
                ns: 120.0,
                ..Material::new(ShadingModel::BlinnPhong, c * 0.25)
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut spots = vec![ledge];
    for i in 0..30 {
        let side = if i % 2 == 0 { -2.85 } else { 2.85 };
        let along = 2.0 - (i / 2) as f64 * 0.45;
        let height = 0.15 + ((i * 7) % 5) as f64 * 0.35;
        spots.push(DVec3::new(side, height, along));
    }
    for (i, at) in spots.into_iter().enumerate() {
        let colour = colours[i % 3];
        app.world_mut().spawn((
            Crystal,
            Mesh3d(shape),
            Material3d(materials[i % 3]),
            Transform::from_translation(at)
                .with_rotation(DQuat::from_rotation_z(0.3 * (i as f64).sin()))
                .with_scale(DVec3::new(0.04, 0.11, 0.04)),
            PointLight {
                color: colour,
                intensity: 0.25,
                range: Some(2.5),
            },
        ));
    }
    Ok(())
}

/// The lantern: a warm light in a small glowing glass.
fn lantern(app: &mut App) -> Result<(), eyelet::Error> {
    let glass = app.add_mesh(Mesh::uv_sphere(0.05, 16, 8))?;
    let warm = Vec3::new(1.0, 0.75, 0.45);
    let flame = app.add_material(Material::new(ShadingModel::Unlit, warm))?;
    app.world_mut().spawn((
        Lantern,
        Mesh3d(glass),
        Material3d(flame),
        PointLight {
            color: warm,
            intensity: 1.5,
            range: Some(8.0),
        },
    ));
    Ok(())
}

/// The lantern hangs a hand's breadth below the left grip.
pub fn carry_lantern(input: Res<Input>, mut lanterns: Query<&mut Transform, With<Lantern>>) {
    let hand = input.hand(Hand::Left);
    if !hand.tracked {
        return;
    }
    for mut t in &mut lanterns {
        t.translation = hand.grip.transform_point(DVec3::new(0.0, -0.1, 0.0));
    }
}

/// Pulling the right trigger picks up the nearest crystal in reach; while it is pulled the
/// crystal follows the grip; releasing it leaves the crystal where it is.
pub fn pick_and_drop(
    input: Res<Input>,
    mut grip: ResMut<Grip>,
    mut crystals: Query<(Entity, &mut Transform), With<Crystal>>,
) {
    let hand = input.hand(Hand::Right);
    let pulled = hand.tracked && hand.trigger > 0.5;
    let at = hand.grip.position;
    if pulled && !grip.pulled {
        grip.held = crystals
            .iter()
            .map(|(e, t)| (e, t.translation.distance(at)))
            .filter(|(_, d)| *d < REACH)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(e, _)| e);
    }
    if !pulled {
        grip.held = None;
    }
    grip.pulled = pulled;
    if let Some((_, mut t)) = grip.held.and_then(|e| crystals.get_mut(e).ok()) {
        t.translation = at;
    }
}

/// The scripted walk: into the cave, the right hand reaching down to the ledge, lifting the
/// crystal and putting it down further along, the left hand holding the lantern up.
pub fn script() -> MockRig {
    let key = |time: f64, position: DVec3, yaw: f64| Keyframe {
        time,
        pose: Pose::from_yaw(position, yaw),
    };
    let head = Path::new(vec![
        key(0.0, DVec3::new(0.0, 1.6, 2.2), 0.0),
        key(0.9, DVec3::new(0.0, 1.6, 0.8), 0.15),
        key(1.6, DVec3::new(0.1, 1.6, 0.2), -0.1),
        key(2.0, DVec3::new(0.1, 1.6, 0.0), -0.2),
    ])
    .expect("valid keyframes");
    // Hands relative to the head.
    let hand = |p: DVec3| Pose::new(p, DQuat::IDENTITY);
    let right = Path::new(vec![
        Keyframe {
            time: 0.0,
            pose: hand(DVec3::new(0.25, -0.45, -0.3)),
        },
        Keyframe {
            time: PICK_AT,
            pose: hand(DVec3::new(0.3, -0.6, -0.5)),
        },
        Keyframe {
            time: 1.3,
            pose: hand(DVec3::new(0.2, -0.25, -0.45)),
        },
        Keyframe {
            time: DROP_AT,
            pose: hand(DVec3::new(0.35, -0.5, -0.55)),
        },
    ])
    .expect("valid keyframes");
    let left = Path::still(hand(DVec3::new(-0.25, -0.2, -0.4)));
    let mut rig = MockRig::new(head);
    rig.hands = [Some(left), Some(right)];
    rig.clock = FrameClock::hz(SCRIPT_HZ).expect("a positive rate");
    rig.controls = vec![
        ControlKey::new(PICK_AT, Hand::Right, Control::Trigger, 1.0),
        ControlKey::new(DROP_AT, Hand::Right, Control::Trigger, 0.0),
    ];
    rig
}
