//! Every model and variant renders headless on the GPU (whichever backend `WGPU_BACKEND`
//! selects) and with the f64 reference, and the two agree at >= 50 dB on pixels away from
//! edges, with the files' own samplers (minified faces use `min_filter` in both: the
//! reference picks the filter from each pixel's 2×2-quad UV footprint); plus the
//! model-specific looks of issue 8 (texture, vertex colours, alpha modes, wrap modes).
//! Images are 128 px a side. Without an adapter the tests fail with the reason.

mod common;

use std::sync::OnceLock;

use bevy_ecs::world::World;
use common::*;
use eyelet_gltf::GltfScene;
use eyelet_render::{
    EyeImage, EyeTextures, GpuContext, RenderError, Renderer, RendererSettings, read_eyes,
};
use eyelet_scene::*;
use eyelet_testkit::compare::{
    Comparison, Thresholds, compare, compare_with_reference, coverage_id, reference_coverage,
};
use eyelet_testkit::scenes::{EYE_HEIGHT, TestScene};
use glam::{DQuat, DVec3, Vec3};

const SIZE: u32 = 128;

/// An error above this many 1/255 steps next to a triangle edge inside an item marks a
/// crease pixel (see [`compare_inside_items`]).
const CREASE: u8 = 16;

fn ctx() -> &'static GpuContext {
    static CTX: OnceLock<Result<GpuContext, RenderError>> = OnceLock::new();
    match CTX.get_or_init(GpuContext::headless) {
        Ok(ctx) => ctx,
        Err(e) => panic!(
            "GPU tests need an adapter and none was found on WGPU_BACKEND={:?}: {e}",
            std::env::var("WGPU_BACKEND").unwrap_or_default()
        ),
    }
}

/// `scene` spawned into a test world, scaled to a 0.5 m radius, turned (`turn`) and placed
/// 0.9 m in front of the default view, so it fills most of the view; lit by the file's lights, or by a key
/// light and a fill light when it has none.
fn staged(name: &str, scene: &GltfScene, turn: DQuat) -> TestScene {
    staged_at(name, scene, turn, 0.9)
}

/// [`staged`] at `distance` metres.
fn staged_at(name: &str, scene: &GltfScene, turn: DQuat, distance: f64) -> TestScene {
    let mut t = TestScene::new(name);
    let spawned = scene.spawn(&mut t.world).unwrap_or_else(|e| panic!("{e}"));
    let (lo, hi) = scene.bounds(scene.default_scene).expect("bounds");
    let (center, radius) = ((lo + hi) / 2.0, ((hi - lo).length() / 2.0).max(1e-6));
    let scale = 0.5 / radius;
    let target = DVec3::new(0.0, EYE_HEIGHT, -distance);
    let placement = Transform {
        translation: target - turn * (center * scale),
        rotation: turn,
        scale: DVec3::splat(scale),
    };
    t.world.entity_mut(spawned.root).insert(placement);
    if spawned.lights.is_empty() {
        t.directional_light(DVec3::new(-0.4, -0.6, -1.0), Vec3::ONE, 2.0);
        t.point_light(
            DVec3::new(1.0, EYE_HEIGHT + 1.0, 0.0),
            Vec3::new(1.0, 0.95, 0.9),
            1.5,
            None,
        );
    }
    t.update();
    t
}

fn three_quarter() -> DQuat {
    DQuat::from_rotation_x(0.35) * DQuat::from_rotation_y(-0.6)
}

fn render(scene: &TestScene) -> [EyeImage; 2] {
    let ctx = ctx();
    let mut renderer = Renderer::new(ctx, RendererSettings::default());
    let eyes = EyeTextures::new(ctx, SIZE, SIZE, wgpu::TextureFormat::Rgba8UnormSrgb)
        .expect("eye textures");
    renderer
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .unwrap_or_else(|e| panic!("{}: render failed: {e}", scene.name));
    read_eyes(ctx, &eyes.texture).expect("readback")
}

fn reference(scene: &TestScene) -> [eyelet_reference::EyeImage; 2] {
    let mut settings = eyelet_reference::RenderSettings::new(SIZE, SIZE);
    settings.clear_color = RendererSettings::default().clear_color;
    eyelet_testkit::mask::reference(scene, &settings)
        .unwrap_or_else(|e| panic!("{}: reference failed: {e}", scene.name))
}

/// Compares a GPU eye with the reference's on DESIGN.md's mask: pixels whose 3×3
/// neighbourhood in the reference has one draw item and one triangle.
fn compare_by_triangle(gpu: &EyeImage, reference: &eyelet_reference::EyeImage) -> Comparison {
    compare_with_reference(&gpu.rgba8, reference, true)
}

/// Compares inside draw items, across their triangle edges, where both renderers
/// interpolate the same vertex values: the triangle mask leaves nothing of a dense mesh at
/// 128 px (the Duck's triangles are about a pixel wide). A pixel next to a triangle edge
/// with an error above [`CREASE`] is a crease pixel the two rasterizers gave to
/// different triangles (f32 against f64 edge functions): it is left out and counted.
/// Returns the comparison and the count of crease pixels left out.
fn compare_inside_items(
    gpu: &EyeImage,
    reference: &eyelet_reference::EyeImage,
) -> (Comparison, usize) {
    let (w, h) = (reference.width as usize, reference.height as usize);
    let cov = &reference.coverage;
    let mut coverage = reference_coverage(cov, false);
    let mut creases = 0;
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let (g, r) = (gpu.rgba8[i], reference.srgb8[i]);
            if !cov[i].is_covered() || (0..3).all(|k| g[k].abs_diff(r[k]) <= CREASE) {
                continue;
            }
            let near_edge = (y.saturating_sub(1)..(y + 2).min(h))
                .flat_map(|yy| (x.saturating_sub(1)..(x + 2).min(w)).map(move |xx| yy * w + xx))
                .any(|j| {
                    cov[j].is_covered()
                        && cov[j].item == cov[i].item
                        && cov[j].triangle != cov[i].triangle
                });
            if near_edge {
                coverage[i] = coverage_id(u32::MAX - 1, i as u32);
                creases += 1;
            }
        }
    }
    (
        compare(
            &gpu.rgba8,
            &reference.srgb8,
            &coverage,
            gpu.width,
            gpu.height,
        ),
        creases,
    )
}

/// The GPU's and the reference's images of a staged model: inside draw items against the
/// default thresholds (but for the share of covered pixels compared: 40 %, as models with
/// many small parts have many item edges), at most 0.5 % of covered pixels crease pixels,
/// and, where the triangle mask leaves anything, >= 50 dB there too. Returns the reference
/// images and the worse eye's PSNR inside items.
fn check(
    name: &str,
    scene: &TestScene,
    failures: &mut Vec<String>,
) -> ([eyelet_reference::EyeImage; 2], f64) {
    let gpu = render(scene);
    let reference = reference(scene);
    dump(name, &gpu, &reference);
    let items = Thresholds {
        min_share: 0.4,
        ..Thresholds::default()
    };
    let mut worst = f64::INFINITY;
    for eye in 0..2 {
        let (c, creases) = compare_inside_items(&gpu[eye], &reference[eye]);
        let t = compare_by_triangle(&gpu[eye], &reference[eye]);
        eprintln!(
            "{name} eye {eye}: inside items {c}, {creases} crease pixels\n    away from triangle edges {t}"
        );
        worst = worst.min(c.psnr_db);
        if c.compared == 0 {
            failures.push(format!("{name} eye {eye}: nothing compared"));
        }
        if let Err(e) = c.check(&items) {
            failures.push(format!("{name} eye {eye}: {e}"));
        }
        if creases as f64 > 0.005 * c.covered as f64 {
            failures.push(format!(
                "{name} eye {eye}: {creases} crease pixels of {} covered",
                c.covered
            ));
        }
        if t.compared > 0 && t.psnr_db < 50.0 {
            failures.push(format!("{name} eye {eye}: away from triangle edges {t}"));
        }
    }
    (reference, worst)
}

/// With `EYELET_GLTF_DUMP=DIR`, writes each eye's GPU and reference images and their
/// difference (8× the largest channel error, in red) as PNGs.
fn dump(name: &str, gpu: &[EyeImage; 2], reference: &[eyelet_reference::EyeImage; 2]) {
    let Some(dir) = std::env::var_os("EYELET_GLTF_DUMP") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).unwrap();
    let stem = name.replace(['/', ' '], "_");
    for eye in 0..2 {
        let save = |tag: &str, bytes: Vec<u8>| {
            let path = dir.join(format!("{stem}_{eye}_{tag}.png"));
            image::RgbaImage::from_raw(SIZE, SIZE, bytes)
                .unwrap()
                .save(path)
                .unwrap();
        };
        save("gpu", gpu[eye].rgba8.concat());
        save("ref", reference[eye].srgb8.concat());
        let diff: Vec<u8> = gpu[eye]
            .rgba8
            .iter()
            .zip(&reference[eye].srgb8)
            .flat_map(|(a, b)| {
                let e = (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0);
                [e.saturating_mul(8), 0, 0, 255]
            })
            .collect();
        save("diff", diff);
    }
}

fn load(path: &std::path::Path) -> GltfScene {
    eyelet_gltf::load(path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_model_renders_on_the_gpu_as_the_reference_does() {
    let Some(root) = assets() else { return };
    let mut failures = Vec::new();
    let mut table = Vec::new();
    for path in model_files(&root) {
        let rel = path.strip_prefix(&root).unwrap().display().to_string();
        let scene = staged(&rel, &load(&path), three_quarter());
        let (_, psnr) = check(&rel, &scene, &mut failures);
        table.push(format!("{rel:<60} {psnr:>7.2} dB"));
    }
    eprintln!(
        "GPU ({:?}) vs reference inside items, worse eye:\n{}",
        ctx().caps.backend,
        table.join("\n")
    );
    assert!(
        failures.is_empty(),
        "GPU differs from the reference:\n{}",
        failures.join("\n")
    );
}

/// The reference's covered pixels, sRGB8.
fn covered_colours(img: &eyelet_reference::EyeImage) -> Vec<[u8; 4]> {
    img.coverage
        .iter()
        .zip(&img.srgb8)
        .filter(|(c, _)| c.is_covered())
        .map(|(_, p)| *p)
        .collect()
}

fn distinct_colours(pixels: &[[u8; 4]]) -> usize {
    let mut q: Vec<[u8; 3]> = pixels
        .iter()
        .map(|p| [p[0] / 16, p[1] / 16, p[2] / 16])
        .collect();
    q.sort();
    q.dedup();
    q.len()
}

#[test]
fn textures_and_vertex_colours_show() {
    let Some(root) = assets() else { return };
    let mut failures = Vec::new();
    let plain = staged(
        "Box",
        &load(&root.join("Box/glTF/Box.gltf")),
        three_quarter(),
    );
    let (plain_ref, _) = check("Box", &plain, &mut failures);
    let flat = distinct_colours(&covered_colours(&plain_ref[0]));
    for rel in [
        "BoxTextured/glTF/BoxTextured.gltf",
        "BoxTextured/glTF-Binary/BoxTextured.glb",
        "BoxVertexColors/glTF-Embedded/BoxVertexColors.gltf",
        "VertexColorTest/glTF/VertexColorTest.gltf",
    ] {
        let scene = staged(rel, &load(&root.join(rel)), three_quarter());
        let (r, _) = check(rel, &scene, &mut failures);
        let n = distinct_colours(&covered_colours(&r[0]));
        eprintln!("{rel}: {n} distinct colours (plain Box: {flat})");
        if n < flat * 3 {
            failures.push(format!(
                "{rel}: {n} distinct colours, plain Box has {flat}: no pattern shows"
            ));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn alpha_blend_mode_test_draws_its_three_modes_distinctly() {
    let Some(root) = assets() else { return };
    let scene = load(&root.join("AlphaBlendModeTest/glTF-Binary/AlphaBlendModeTest.glb"));
    let staged = staged("AlphaBlendModeTest", &scene, DQuat::IDENTITY);
    let passes: std::collections::HashSet<DrawPass> = staged
        .frame()
        .items
        .iter()
        .map(|i| i.features.pass)
        .collect();
    for pass in [DrawPass::Opaque, DrawPass::Mask, DrawPass::Blend] {
        assert!(passes.contains(&pass), "no {pass:?} item in {passes:?}");
    }
    let mut failures = Vec::new();
    let (blended, _) = check("AlphaBlendModeTest", &staged, &mut failures);
    // The same model with every material opaque looks different: the modes do something.
    let mut opaque = staged_with(&scene, |m| m.alpha_mode = AlphaMode::Opaque);
    opaque.update();
    let (all_opaque, _) = check("AlphaBlendModeTest all opaque", &opaque, &mut failures);
    let differing = blended[0]
        .srgb8
        .iter()
        .zip(&all_opaque[0].srgb8)
        .filter(|(a, b)| a != b)
        .count();
    eprintln!("{differing} pixels differ from the all-opaque rendering");
    if differing < (SIZE * SIZE / 50) as usize {
        failures.push(format!(
            "only {differing} pixels change when every material is opaque"
        ));
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

fn staged_with(scene: &GltfScene, edit: impl Fn(&mut Material)) -> TestScene {
    let mut s = scene.clone();
    for m in &mut s.materials {
        edit(&mut m.material);
    }
    staged("edited", &s, DQuat::IDENTITY)
}

/// DracoSphereLights has a normal map (with the file's TANGENTs): the GPU matches the
/// reference with it, and the same model without it shades differently on much of the
/// sphere. The file's map is nearly flat (R 124–129, G 126–129, B 253–255: a tilt of at
/// most ~1.5 %), so most pixels change by a step or two, not more.
#[test]
fn sphere_lights_normal_map_changes_the_shading_and_matches_the_reference() {
    let Some(root) = assets() else { return };
    let scene = load(&root.join("DracoSphereLights/sphere_lights.gltf"));
    assert!(
        scene.materials.iter().any(|m| m.normal_texture.is_some()),
        "the file's normal map was not loaded"
    );
    let prims = scene.meshes.iter().flat_map(|m| &m.primitives);
    assert!(
        prims.clone().all(|p| p.mesh.tangents().is_some()),
        "a normal-mapped primitive has no tangents"
    );
    let mapped = staged("sphere_lights", &scene, three_quarter());
    assert!(
        mapped
            .frame()
            .items
            .iter()
            .any(|i| i.features.normal_mapped),
        "no item is drawn normal-mapped"
    );
    let mut failures = Vec::new();
    let (with_map, psnr) = check("sphere_lights", &mapped, &mut failures);
    let mut plain = scene.clone();
    for m in &mut plain.materials {
        m.normal_texture = None;
    }
    let plain = staged(
        "sphere_lights without its normal map",
        &plain,
        three_quarter(),
    );
    let (without, _) = check("sphere_lights without map", &plain, &mut failures);
    let covered = with_map[0]
        .coverage
        .iter()
        .filter(|c| c.is_covered())
        .count();
    let changed = (0..with_map[0].srgb8.len())
        .filter(|&i| with_map[0].coverage[i].is_covered())
        .filter(|&i| {
            let (a, b) = (with_map[0].srgb8[i], without[0].srgb8[i]);
            (0..3).any(|k| a[k] != b[k])
        })
        .count();
    eprintln!(
        "normal map: {psnr:.2} dB against the reference; {changed} of {covered} covered pixels \
         change without it"
    );
    // Measured: 186 of 1425 (13 %) on lavapipe.
    if (changed as f64) < 0.1 * covered as f64 {
        failures.push(format!(
            "the normal map changes only {changed} of {covered} covered pixels"
        ));
    }
    // The same map with glTF's `scale` at 30 (tilts up to ~40 %): a fifth of the sphere
    // changes by more than 4/255 in the reference (measured: 366 of 1425 on lavapipe's
    // coverage; the GPU then matched at 56.5 dB, p99.9 up to 3).
    let mut strong = scene.clone();
    for m in &mut strong.materials {
        m.material.normal_scale = 30.0;
    }
    let strong = staged("sphere_lights scale 30", &strong, three_quarter());
    let strong = reference(&strong);
    let changed_a_lot = (0..strong[0].srgb8.len())
        .filter(|&i| strong[0].coverage[i].is_covered() && without[0].coverage[i].is_covered())
        .filter(|&i| (0..3).any(|k| strong[0].srgb8[i][k].abs_diff(without[0].srgb8[i][k]) > 4))
        .count();
    eprintln!("scale 30: {changed_a_lot} of {covered} pixels change by more than 4/255");
    if (changed_a_lot as f64) < 0.2 * covered as f64 {
        failures.push(format!(
            "at scale 30 only {changed_a_lot} of {covered} pixels change by more than 4/255"
        ));
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn texture_settings_test_wrap_modes_match_the_reference() {
    let Some(root) = assets() else { return };
    let scene = load(&root.join("TextureSettingsTest/glTF/TextureSettingsTest.gltf"));
    // Close up: the model is a wide panel of small quads.
    let staged = staged_at("TextureSettingsTest", &scene, DQuat::IDENTITY, 0.45);
    let mut failures = Vec::new();
    check("TextureSettingsTest", &staged, &mut failures);
    // The same with every texture repeating differs: the wrap modes reach both renderers.
    let mut repeat = scene.clone();
    for t in &mut repeat.textures {
        t.sampler.wrap_u = WrapMode::Repeat;
        t.sampler.wrap_v = WrapMode::Repeat;
    }
    let repeat = staged_at("repeating", &repeat, DQuat::IDENTITY, 0.45);
    let a = reference(&staged);
    let b = reference(&repeat);
    let differing = a[0]
        .srgb8
        .iter()
        .zip(&b[0].srgb8)
        .filter(|(x, y)| x != y)
        .count();
    eprintln!("{differing} pixels differ when every texture repeats");
    if differing < 100 {
        failures.push(format!("wrap modes change only {differing} pixels"));
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn a_failed_spawn_into_a_rendering_world_changes_nothing() {
    let Some(root) = assets() else { return };
    let scene = load(&root.join("Box/glTF/Box.gltf"));
    let mut w = World::new();
    init_scene(&mut w);
    scene.spawn(&mut w).unwrap();
    let n = w.query::<()>().iter(&w).count();
    assert!(scene.spawn_scene(&mut w, 3).is_err());
    assert_eq!(w.query::<()>().iter(&w).count(), n);
}
