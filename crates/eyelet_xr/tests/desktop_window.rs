//! The desktop window on a real X server: what the window shows, read back from the server
//! (`GetImage`), equals the eye image it was given. Runs on whichever software adapter
//! `WGPU_BACKEND` picks (lavapipe with `vulkan`, llvmpipe through EGL with `gl`).
//!
//! winit allows one event loop per process, on the main thread, so this binary has no test
//! harness: `main` runs the checks in turn on one [`Desktop`] and one device, prints what
//! each expected and got when it fails, and ends with a `N passed, N failed` line. Without
//! `DISPLAY` it starts its own `Xvfb` (and stops it at the end); without `Xvfb` it fails
//! with a message saying what to install.

mod support;

use std::process::ExitCode;

use eyelet_render::{EyeTargets, GpuContext};
use eyelet_xr::desktop::{
    Blit, Desktop, Mirror, ViewMode, dpi::PhysicalSize, winit_window::Window,
};
use support::{Frame, X11, expected_window, eye_pattern, first_difference};

/// Pixels per eye: small, as every GPU test here.
const EYE: (u32, u32) = (96, 64);

type Check = fn(&mut Desktop, &GpuContext, &X11) -> Result<(), String>;

fn main() -> ExitCode {
    let server = match support::Xvfb::ensure() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("desktop_window: {e}");
            return ExitCode::FAILURE;
        }
    };
    let run = || -> Result<(u32, u32), String> {
        let mut desktop = Desktop::new().map_err(|e| e.to_string())?;
        let gpu = desktop
            .gpu_context()
            .map_err(|e| format!("these tests need a GPU adapter: {e}"))?;
        println!(
            "desktop_window on {} ({})",
            gpu.caps.adapter_name,
            gpu.backend_name()
        );
        let x11 = X11::connect()?;
        let checks: &[(&str, Check)] = &[
            (
                "blit_keeps_bytes_into_srgb_and_unorm_targets",
                blit_keeps_bytes_into_srgb_and_unorm_targets,
            ),
            (
                "mirror_blit_shows_each_mode_exactly",
                mirror_blit_shows_each_mode_exactly,
            ),
            (
                "resize_letterboxes_and_zero_size_skips",
                resize_letterboxes_and_zero_size_skips,
            ),
        ];
        let (mut passed, mut failed) = (0, 0);
        for (name, check) in checks {
            match check(&mut desktop, &gpu, &x11) {
                Ok(()) => {
                    println!("test {name} ... ok");
                    passed += 1;
                }
                Err(e) => {
                    println!("test {name} ... FAILED\n  {}", e.replace('\n', "\n  "));
                    failed += 1;
                }
            }
        }
        Ok((passed, failed))
    };
    let result = run();
    drop(server);
    match result {
        Ok((passed, failed)) => {
            println!("{passed} passed, {failed} failed");
            if failed == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("desktop_window: {e}");
            println!("0 passed, 1 failed");
            ExitCode::FAILURE
        }
    }
}

fn open(desktop: &mut Desktop, size: (u32, u32)) -> Result<std::sync::Arc<Window>, String> {
    desktop
        .open_window(
            Window::default_attributes()
                .with_title("eyelet test")
                .with_inner_size(PhysicalSize::new(size.0, size.1))
                .with_resizable(true),
        )
        .map_err(|e| e.to_string())
}

/// A 2-layer sRGB texture holding a known pattern per eye (every 8-bit value in each
/// channel, the eyes and the top and bottom told apart), as a headset's eye image would be.
struct PatternEyes {
    _texture: wgpu::Texture,
    targets: EyeTargets,
    images: [Frame; 2],
}

fn pattern_eyes(gpu: &GpuContext) -> Result<PatternEyes, String> {
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("pattern eyes"),
        size: wgpu::Extent3d {
            width: EYE.0,
            height: EYE.1,
            depth_or_array_layers: 2,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let images = [eye_pattern(EYE, 0), eye_pattern(EYE, 1)];
    for (layer, image) in images.iter().enumerate() {
        gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: layer as u32,
                },
                aspect: wgpu::TextureAspect::All,
            },
            image.rgba.as_flattened(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(EYE.0 * 4),
                rows_per_image: Some(EYE.1),
            },
            wgpu::Extent3d {
                width: EYE.0,
                height: EYE.1,
                depth_or_array_layers: 1,
            },
        );
    }
    let targets = EyeTargets::from_texture(&texture).map_err(|e| e.to_string())?;
    Ok(PatternEyes {
        _texture: texture,
        targets,
        images,
    })
}

/// The blit into an sRGB and into a plain UNORM target (surfaces may be either) keeps the
/// eye image's bytes, for every 8-bit value, in each mode; no window involved.
fn blit_keeps_bytes_into_srgb_and_unorm_targets(
    _: &mut Desktop,
    gpu: &GpuContext,
    _: &X11,
) -> Result<(), String> {
    let eyes = pattern_eyes(gpu)?;
    for format in [
        wgpu::TextureFormat::Rgba8UnormSrgb,
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureFormat::Bgra8Unorm,
    ] {
        let blit = Blit::new(gpu, format).map_err(|e| e.to_string())?;
        for mode in [ViewMode::Left, ViewMode::Right, ViewMode::Both] {
            let size = mode.content_size(EYE.0, EYE.1);
            let got = support::blit_offscreen(gpu, &blit, &eyes.targets, mode, size)?;
            let want = expected_window(&eyes.images, mode, size);
            if let Some(d) = first_difference(&want, &got) {
                return Err(format!("{mode:?} into {format:?}: {d}"));
            }
        }
    }
    Ok(())
}

/// Each view mode in a window of exactly its content's size shows the eye images' bytes.
fn mirror_blit_shows_each_mode_exactly(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    let eyes = pattern_eyes(gpu)?;
    for mode in [ViewMode::Left, ViewMode::Right, ViewMode::Both] {
        let size = mode.content_size(EYE.0, EYE.1);
        let window = open(desktop, size)?;
        let mut mirror = Mirror::new(gpu, window.clone(), mode).map_err(|e| e.to_string())?;
        let want = expected_window(&eyes.images, mode, size);
        let got = x11.until_shown(desktop, &window, &want, || {
            mirror.show(gpu, &eyes.targets).map_err(|e| e.to_string())
        })?;
        if let Some(d) = first_difference(&want, &got) {
            return Err(format!(
                "{mode:?} (surface {:?}): the window differs from the eye image: {d}",
                mirror.window().format()
            ));
        }
    }
    Ok(())
}

/// A window made wider than the content keeps the eye at scale 1 between black bars; a
/// zero size (minimized) presents nothing.
fn resize_letterboxes_and_zero_size_skips(
    desktop: &mut Desktop,
    gpu: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    let eyes = pattern_eyes(gpu)?;
    let window = open(desktop, EYE)?;
    let mut mirror = Mirror::new(gpu, window.clone(), ViewMode::Left).map_err(|e| e.to_string())?;
    let wide = (EYE.0 * 2, EYE.1);
    let _ = window.request_inner_size(PhysicalSize::new(wide.0, wide.1));
    support::wait_for_resize(desktop, &window, wide, |w, h| mirror.resize(gpu, w, h))?;
    if mirror.window().size() != wide {
        return Err(format!(
            "after the resize the surface is {:?}, expected {wide:?}",
            mirror.window().size()
        ));
    }
    let want = expected_window(&eyes.images, ViewMode::Left, wide);
    let got = x11.until_shown(desktop, &window, &want, || {
        mirror.show(gpu, &eyes.targets).map_err(|e| e.to_string())
    })?;
    if let Some(d) = first_difference(&want, &got) {
        return Err(format!("letterboxed {wide:?}: {d}"));
    }
    mirror.resize(gpu, 0, 0);
    let shown = mirror.show(gpu, &eyes.targets).map_err(|e| e.to_string())?;
    if shown {
        return Err("a zero-size (minimized) window presented a frame; expected none".into());
    }
    Ok(())
}
