//! The notes' Figure 1.5 as a gallery you walk along: spheres from plastic (shininess 5–10)
//! to metal (100–200), the top row shaded with Phong (`R·V`), the bottom row with
//! Blinn-Phong (`N·H`, which needs a higher `ns` for the same highlight), a plaque under each
//! column naming its exponent, lit by two coloured point lights and ambient. The right
//! hand's primary button (A) swaps the rows' models; the left thumbstick walks.
//!
//! ```text
//! cargo run --release --example shininess_gallery -- --mode headless --frames 60 --out out/gallery
//! ```
//!
//! Headless, the mock headset walks along the gallery with the stick and presses A once.

use clap::Parser;
use eyelet::prelude::*;

/// Shininess per column, left to right: plastic, in between, metal.
pub const SHININESS: [f32; 6] = [5.0, 10.0, 25.0, 50.0, 100.0, 200.0];
/// The rate the script is timed at: 60 frames are two seconds.
pub const SCRIPT_HZ: f64 = 30.0;
/// When the scripted A press is, seconds.
pub const PRESS_AT: f64 = 1.0;
/// Walking speed at full stick, metres per second.
pub const WALK_SPEED: f64 = 0.6;

#[derive(Parser)]
#[command(about = "Spheres from plastic to metal, Phong above Blinn-Phong (notes, Figure 1.5)")]
pub struct Args {
    #[command(flatten)]
    pub run: RunArgs,
}

/// A gallery sphere: its row's model swaps with the A button.
#[derive(Component)]
pub struct Exhibit;

/// Whether A was down last frame, and how many times the rows were swapped.
#[derive(Resource, Default)]
pub struct Toggle {
    /// A was down last frame.
    pub down: bool,
    /// Swaps so far.
    pub swaps: u32,
}

fn main() -> anyhow::Result<()> {
    run(Args::parse())
}

/// Builds the gallery and runs it as `args` say.
pub fn run(args: Args) -> anyhow::Result<()> {
    let stats = build()?.run(&args.run)?;
    println!("wrote {} frames to {}", stats.len(), args.run.out.display());
    Ok(())
}

/// The gallery, its systems and the scripted walk.
pub fn build() -> Result<App, eyelet::Error> {
    let mut app = App::new();
    *app.rig_mut() = script();
    let sphere = app.add_mesh(Mesh::uv_sphere(0.2, 48, 24))?;
    let plaque = app.add_mesh(Mesh::quad(0.3, 0.15))?;
    let rows = [
        (ShadingModel::Phong, 1.85),
        (ShadingModel::BlinnPhong, 1.35),
    ];
    for (i, &ns) in SHININESS.iter().enumerate() {
        let x = (i as f64 - 2.5) * 0.45;
        for (model, y) in rows {
            let material = app.add_material(Material {
                ns,
                ks: Vec3::splat(0.7),
                ..Material::new(model, Vec3::new(0.55, 0.12, 0.1))
            })?;
            app.world_mut().spawn((
                Exhibit,
                Mesh3d(sphere),
                Material3d(material),
                Transform::from_xyz(x, y, -1.7),
            ));
        }
        let label = app.add_texture(label_texture(ns as u32))?;
        let plate = app.add_material(Material {
            base_color_texture: Some(label),
            ..Material::new(ShadingModel::Lambert, Vec3::ONE)
        })?;
        app.world_mut().spawn((
            Mesh3d(plaque),
            Material3d(plate),
            Transform::from_xyz(x, 1.0, -1.7).with_rotation(DQuat::from_rotation_x(-0.4)),
        ));
    }
    let world = app.world_mut();
    world.spawn((
        PointLight {
            color: Vec3::new(1.0, 0.85, 0.6),
            intensity: 6.0,
            range: None,
        },
        Transform::from_xyz(-1.5, 2.8, -0.8),
    ));
    world.spawn((
        PointLight {
            color: Vec3::new(0.4, 0.6, 1.0),
            intensity: 4.0,
            range: None,
        },
        Transform::from_xyz(1.8, 0.9, -0.6),
    ));
    *world.resource_mut::<AmbientLight>() = AmbientLight {
        color: Vec3::ONE,
        intensity: 0.06,
    };
    world.init_resource::<Toggle>();
    app.add_systems((swap_models, walk));
    Ok(app)
}

/// A press of the right hand's primary button swaps Phong and Blinn-Phong on every exhibit.
pub fn swap_models(
    input: Res<Input>,
    mut toggle: ResMut<Toggle>,
    exhibits: Query<&Material3d, With<Exhibit>>,
    mut materials: ResMut<Assets<Material>>,
) {
    let down = input.hand(Hand::Right).buttons[0];
    if down && !toggle.down {
        for m in &exhibits {
            let _ = materials.modify(m.0, |m| {
                m.model = match m.model {
                    ShadingModel::Phong => ShadingModel::BlinnPhong,
                    _ => ShadingModel::Phong,
                };
            });
        }
        toggle.swaps += 1;
    }
    toggle.down = down;
}

/// The left thumbstick walks: forward and sideways relative to the head, level.
pub fn walk(input: Res<Input>, time: Res<FrameTime>, mut origin: ResMut<TrackingOrigin>) {
    let stick = input.hand(Hand::Left).thumbstick.as_dvec2();
    if stick == glam::DVec2::ZERO {
        return;
    }
    let level = |v: DVec3| DVec3::new(v.x, 0.0, v.z).normalize_or_zero();
    let (forward, right) = (level(input.head.forward()), level(input.head.right()));
    origin.0.position += (forward * stick.y + right * stick.x) * WALK_SPEED * time.delta;
}

/// Digits 0–9 of a 3 × 5 pixel font: five rows, top first, of three bits (4 is the left pixel).
const DIGITS: [[u8; 5]; 10] = [
    [7, 5, 5, 5, 7],
    [2, 6, 2, 2, 7],
    [7, 1, 7, 4, 7],
    [7, 1, 7, 1, 7],
    [5, 5, 7, 1, 1],
    [7, 4, 7, 1, 7],
    [7, 4, 7, 5, 7],
    [7, 1, 1, 1, 1],
    [7, 5, 7, 5, 7],
    [7, 5, 7, 1, 7],
];

/// A plaque reading `n` in dark digits on a light ground, 4 texels per font pixel.
pub fn label_texture(n: u32) -> Texture {
    let digits: Vec<usize> = n.to_string().bytes().map(|b| (b - b'0') as usize).collect();
    let (w, h) = (64u32, 32u32);
    let scale = 4;
    let text_w = digits.len() as u32 * 4 * scale - scale;
    let (x0, y0) = ((w - text_w) / 2, (h - 5 * scale) / 2);
    let mut rgba = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            let ink = x >= x0 && y >= y0 && {
                let (cx, cy) = ((x - x0) / scale, (y - y0) / scale);
                let (d, col) = ((cx / 4) as usize, cx % 4);
                cy < 5
                    && col < 3
                    && d < digits.len()
                    && DIGITS[digits[d]][cy as usize] & (4 >> col) != 0
            };
            rgba.extend(if ink {
                [30, 25, 20, 255]
            } else {
                [225, 215, 190, 255]
            });
        }
    }
    Texture::new(w, h, rgba, Sampler::default()).expect("size matches")
}

/// Walking along the gallery with the left stick, looking at the spheres, pressing A.
pub fn script() -> MockRig {
    let head = Path::new(vec![
        Keyframe {
            time: 0.0,
            pose: Pose::from_yaw(DVec3::new(-0.6, 1.6, 0.4), 0.15),
        },
        Keyframe {
            time: 2.0,
            pose: Pose::from_yaw(DVec3::new(-0.6, 1.6, 0.4), -0.2),
        },
    ])
    .expect("valid keyframes");
    let mut rig = MockRig::new(head);
    rig.clock = FrameClock::hz(SCRIPT_HZ).expect("a positive rate");
    rig.controls = vec![
        // Sidestep right along the gallery for a second and a half.
        ControlKey::new(0.1, Hand::Left, Control::StickX, 1.0),
        ControlKey::new(1.6, Hand::Left, Control::StickX, 0.0),
        ControlKey::new(PRESS_AT, Hand::Right, Control::Primary, 1.0),
        ControlKey::new(PRESS_AT + 0.2, Hand::Right, Control::Primary, 0.0),
    ];
    rig
}
