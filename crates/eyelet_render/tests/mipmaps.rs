//! Mipmaps on the GPU, on whichever backend `WGPU_BACKEND` selects: the textured floor to the
//! horizon matches the reference's trilinear filtering, aliases without mipmaps, and the
//! chain costs about a third more texture memory.

mod common;

use common::*;
use eyelet_render::RendererSettings;
use eyelet_testkit::compare::Thresholds;
use eyelet_testkit::scenes as test_scenes;

fn no_mipmaps() -> RendererSettings {
    RendererSettings {
        mipmaps: false,
        ..Default::default()
    }
}

#[test]
fn a_floor_to_the_horizon_matches_the_trilinear_reference() {
    let scene = test_scenes::horizon_floor();
    let (gpu, stats) = render_srgb(&scene, RendererSettings::default());
    let reference = reference(&scene, SIZE);
    let mut failures = Vec::new();
    for eye in 0..2 {
        let c = compare_eye(&gpu[eye], &reference[eye]);
        eprintln!("[{}] horizon floor, mipmaps, eye {eye}: {c}", stats.backend);
        // 60.7 dB on lavapipe and llvmpipe; 55 leaves room for other drivers' rounding.
        let bar = Thresholds {
            min_psnr_db: 55.0,
            ..Thresholds::default()
        };
        if let Err(e) = c.check(&bar) {
            failures.push(format!("eye {eye}: {e}"));
        }
    }
    assert!(
        failures.is_empty(),
        "the mipmapped floor differs from the reference (expected >= 55 dB):\n{}",
        failures.join("\n")
    );
}

#[test]
fn without_mipmaps_the_floor_aliases_against_the_trilinear_reference() {
    let scene = test_scenes::horizon_floor();
    let reference = reference(&scene, SIZE);
    let (with, stats) = render_srgb(&scene, RendererSettings::default());
    let (without, _) = render_srgb(&scene, no_mipmaps());
    for eye in 0..2 {
        let on = compare_eye(&with[eye], &reference[eye]);
        let off = compare_eye(&without[eye], &reference[eye]);
        eprintln!(
            "[{}] horizon floor eye {eye} against the mipmapped reference: mipmaps on {:.2} dB, off {:.2} dB",
            stats.backend, on.psnr_db, off.psnr_db
        );
        assert!(
            off.psnr_db < on.psnr_db - 15.0 && off.psnr_db < 40.0,
            "eye {eye}: expected level 0 alone to alias (below 40 dB and 15 dB under the \
             mipmapped {:.2} dB), got {:.2} dB",
            on.psnr_db,
            off.psnr_db
        );
    }
}

#[test]
fn without_mipmaps_the_gpu_matches_the_reference_sampling_level_0() {
    let scene = test_scenes::horizon_floor();
    let mut settings = reference_settings(SIZE);
    settings.mipmaps = false;
    let reference = eyelet_testkit::mask::reference(&scene, &settings).expect("reference");
    let (gpu, stats) = render_srgb(&scene, no_mipmaps());
    for eye in 0..2 {
        let c = compare_eye(&gpu[eye], &reference[eye]);
        eprintln!(
            "[{}] horizon floor, mipmaps off in both, eye {eye}: {c}",
            stats.backend
        );
        // Aliased texels differ wherever the two renderers' UVs round differently, so only
        // the PSNR is held to a bar, lower than the mipmapped one.
        assert!(
            c.psnr_db > 25.0,
            "eye {eye}: expected the level-0 images to agree above 25 dB, got {c}"
        );
    }
}

#[test]
fn the_mipmap_chain_adds_about_a_third_to_texture_memory() {
    let scene = test_scenes::horizon_floor();
    let (on, _) = render_with(
        &scene,
        RendererSettings::default(),
        SIZE,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    );
    let (off, _) = render_with(
        &scene,
        no_mipmaps(),
        SIZE,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    );
    // Attachments are the same in both, so the difference is the chain: 64×64 RGBA8 is
    // 16,384 bytes, its levels 1..6 are 5,460 more.
    let extra = on.gpu_bytes().textures - off.gpu_bytes().textures;
    eprintln!(
        "texture bytes: mipmaps {} vs level 0 only {} (+{extra})",
        on.gpu_bytes().textures,
        off.gpu_bytes().textures
    );
    assert_eq!(
        extra, 5_460,
        "expected levels 1..6 of 64×64 RGBA8, got +{extra} bytes"
    );
}

#[test]
fn switching_mipmaps_off_reuploads_level_0_alone() {
    let scene = test_scenes::horizon_floor();
    let (mut r, eyes) = render_with(
        &scene,
        RendererSettings::default(),
        SIZE,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    );
    let with = r.gpu_bytes().textures;
    r.set_settings(no_mipmaps());
    let stats = r
        .render(scene.frame(), &scene.assets(), eyes.targets())
        .expect("render")
        .clone();
    assert_eq!(
        stats.asset_bytes, 16_384,
        "expected level 0 of the 64×64 texture re-uploaded, got {} bytes",
        stats.asset_bytes
    );
    assert_eq!(r.gpu_bytes().textures, with - 5_460);
}
