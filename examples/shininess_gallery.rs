//! The notes' Figure 1.5 as a gallery: a row of spheres from plastic (shininess 5–10) to
//! metal (100–200), the top row shaded with Phong (`R·V`), the bottom row with Blinn-Phong
//! (`N·H`, which needs a higher `ns` for the same highlight), lit by two coloured point
//! lights and ambient.
//!
//! ```text
//! cargo run --release --example shininess_gallery -- --mode headless --frames 3 --out out/gallery
//! ```

use clap::Parser;
use eyelet::prelude::*;

/// Shininess per column, left to right: plastic, in between, metal.
const SHININESS: [f32; 6] = [5.0, 10.0, 25.0, 50.0, 100.0, 200.0];

#[derive(Parser)]
#[command(about = "Spheres from plastic to metal, Phong above Blinn-Phong (notes, Figure 1.5)")]
pub struct Args {
    #[command(flatten)]
    pub run: RunArgs,
}

fn main() -> anyhow::Result<()> {
    run(Args::parse())
}

/// Builds the gallery and runs it as `args` say (`tests/readme.rs` calls this with the
/// README's command line).
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut app = App::new();

    let sphere = app.add_mesh(Mesh::uv_sphere(0.2, 48, 24))?;
    let rows = [
        (ShadingModel::Phong, 1.85),
        (ShadingModel::BlinnPhong, 1.35),
    ];
    for (model, y) in rows {
        for (i, &ns) in SHININESS.iter().enumerate() {
            let material = app.add_material(Material {
                ns,
                ks: Vec3::splat(0.7),
                ..Material::new(model, Vec3::new(0.55, 0.12, 0.1))
            })?;
            let x = (i as f64 - 2.5) * 0.45;
            let at = Transform::from_xyz(x, y, -1.7);
            app.world_mut()
                .spawn((Mesh3d(sphere), Material3d(material), at));
        }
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

    let stats = app.run(&args.run)?;
    println!("wrote {} frames to {}", stats.len(), args.run.out.display());
    Ok(())
}
