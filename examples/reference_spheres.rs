//! A small lit scene — three spheres on a plane, two coloured point lights and ambient —
//! gathered and rendered by the f64 reference renderer to one PNG per eye.
//!
//! ```text
//! cargo run --release --example reference_spheres -- --out out/reference --size 256
//! ```

use std::path::PathBuf;

use anyhow::Context;
use bevy_ecs::schedule::Schedule;
use bevy_ecs::world::World;
use clap::Parser;
use eyelet::reference::{RenderSettings, SceneAssets, render};
use eyelet::scene::*;
use glam::{DQuat, DVec3, DVec4, Vec3};

#[derive(Parser)]
struct Args {
    /// Where to write left.png and right.png.
    #[arg(long, default_value = "out/reference_spheres")]
    out: PathBuf,
    /// Width and height of each eye image, pixels.
    #[arg(long, default_value_t = 256)]
    size: u32,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let mut world = World::new();
    init_scene(&mut world);

    let sphere = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::uv_sphere(0.3, 48, 24))?;
    let floor = world
        .resource_mut::<Assets<Mesh>>()
        .insert(Mesh::plane(6.0))?;
    let mut materials = world.resource_mut::<Assets<Material>>();
    let plastic = materials.insert(Material {
        ns: 8.0,
        ks: Vec3::splat(0.5),
        ..Material::new(ShadingModel::Phong, Vec3::new(0.8, 0.1, 0.1))
    })?;
    let satin = materials.insert(Material {
        ns: 40.0,
        ..Material::new(ShadingModel::BlinnPhong, Vec3::new(0.1, 0.6, 0.2))
    })?;
    let metal = materials.insert(Material {
        ns: 150.0,
        ..Material::new(ShadingModel::Phong, Vec3::new(0.3, 0.3, 0.35))
    })?;
    let ground = materials.insert(Material::new(ShadingModel::Lambert, Vec3::splat(0.5)))?;

    for (x, material) in [(-0.8, plastic), (0.0, satin), (0.8, metal)] {
        world.spawn((
            Mesh3d(sphere),
            Material3d(material),
            Transform::from_xyz(x, 1.3, -2.5),
        ));
    }
    world.spawn((
        Mesh3d(floor),
        Material3d(ground),
        Transform::from_xyz(0.0, 1.0, -2.5),
    ));
    let warm = PointLight {
        color: Vec3::new(1.0, 0.6, 0.3),
        intensity: 6.0,
        range: None,
    };
    let cool = PointLight {
        color: Vec3::new(0.3, 0.5, 1.0),
        intensity: 6.0,
        range: None,
    };
    world.spawn((warm, Transform::from_xyz(-1.5, 2.5, -1.5)));
    world.spawn((cool, Transform::from_xyz(1.5, 2.2, -1.0)));
    world.insert_resource(AmbientLight {
        color: Vec3::ONE,
        intensity: 0.08,
    });
    world.insert_resource(StereoView::from_head(
        DVec3::new(0.0, 1.6, 0.0),
        DQuat::from_rotation_x(-0.15),
        0.063,
        Fov::symmetric(70f64.to_radians(), 70f64.to_radians()),
    ));

    let mut schedule = Schedule::default();
    add_scene_systems(&mut schedule);
    schedule.run(&mut world);

    let assets = SceneAssets::from_world(&world).context("scene assets missing")?;
    let settings = RenderSettings {
        width: args.size,
        height: args.size,
        clear_color: DVec4::new(0.02, 0.02, 0.03, 1.0),
        ..RenderSettings::new(args.size, args.size)
    };
    let eyes = render(world.resource::<GatheredFrame>(), &assets, &settings)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    for (eye, name) in eyes.iter().zip(["left", "right"]) {
        let path = args.out.join(format!("{name}.png"));
        image::save_buffer(
            &path,
            &eye.to_rgba8_bytes(),
            eye.width,
            eye.height,
            image::ColorType::Rgba8,
        )
        .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
