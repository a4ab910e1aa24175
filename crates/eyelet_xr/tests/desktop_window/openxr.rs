//! The mirror of a real OpenXR headset (Monado's null compositor and simulated HMD,
//! `shared/tools/README.md`): its surface comes from the runtime's Vulkan instance, and the
//! window shows, frame by frame, the eye images the runtime was handed. Runs when
//! `XR_RUNTIME_JSON` names a runtime (and must then pass); otherwise says it did not run.

use super::*;
use eyelet_render::{EyeImage, read_eyes};
use eyelet_xr::openxr::{OpenXrHeadset, OpenXrSettings};
use eyelet_xr::{EyeSink, Headset};

/// A sink that reads the acquired swapchain image back, then lets the mirror blit it.
struct Tap<'a> {
    mirror: &'a mut Mirror,
    images: Option<[EyeImage; 2]>,
}

impl EyeSink for Tap<'_> {
    fn eyes_rendered(
        &mut self,
        gpu: &GpuContext,
        targets: &EyeTargets,
    ) -> Result<(), eyelet_xr::XrError> {
        self.images = Some(read_eyes(gpu, targets.array.texture())?);
        self.mirror.eyes_rendered(gpu, targets)
    }
}

pub(crate) fn openxr_mirror_shows_what_the_runtime_was_given(
    desktop: &mut Desktop,
    _: &GpuContext,
    x11: &X11,
) -> Result<(), String> {
    if std::env::var_os("XR_RUNTIME_JSON").is_none() {
        println!("  XR_RUNTIME_JSON not set: the OpenXR mirror check did not run");
        return Ok(());
    }
    let e = |e: eyelet_xr::XrError| e.to_string();
    let mut headset = OpenXrHeadset::new(&OpenXrSettings {
        app_name: "eyelet desktop mirror test".into(),
        eye_size: Some((128, 96)),
        ..Default::default()
    })
    .map_err(e)?;
    let gpu = headset.gpu().clone();
    let size = headset.eye_size();
    let (mut world, mut schedule) = scene();
    let mut frames = FrameLoop::new(&gpu, Default::default());
    let mut mirror =
        Mirror::open(desktop, &gpu, "eyelet openxr mirror", size, ViewMode::Both).map_err(e)?;
    mirror.set_minimized_wait(Duration::ZERO);
    let id = x11_window(mirror.window().window())?;
    let content = ViewMode::Both.content_size(size.0, size.1);
    let (mut rendered, mut matched, mut exiting) = (0, 0, false);
    let mut last_difference = None;
    for _ in 0..400 {
        mirror.pump(desktop, &gpu, |_| None).map_err(e)?;
        let mut tap = Tap {
            mirror: &mut mirror,
            images: None,
        };
        let step = frames
            .step(&mut world, &mut schedule, &mut headset, Some(&mut tap))
            .map_err(e)?;
        let images = tap.images.take();
        match step {
            Step::Exit => break,
            Step::Skipped(_) => continue,
            Step::Rendered(_) => rendered += 1,
        }
        let Some(images) = images else {
            return Err("a rendered frame reached the mirror without eye images".into());
        };
        // The window is mapped after a few frames; from then on every frame must match.
        let want = expected_window(&frames_of(&images), ViewMode::Both, content);
        let got = x11.wait_for(id, &want)?;
        match first_difference(&want, &got) {
            None => matched += 1,
            Some(d) if matched > 0 => return Err(format!("OpenXR frame {rendered}: {d}")),
            Some(d) => last_difference = Some(d),
        }
        if matched >= 5 && !exiting {
            headset.request_exit().map_err(e)?;
            exiting = true;
        }
    }
    if matched < 5 || !exiting {
        return Err(format!(
            "expected 5 OpenXR frames shown exactly and the session ended; {matched} matched \
             of {rendered} rendered (last difference: {last_difference:?})"
        ));
    }
    println!(
        "  OpenXR ({}): {matched} of {rendered} frames shown exactly",
        headset.name()
    );
    Ok(())
}
