//! The mock headset: a [`MockRig`] (scripted head, hands, eyes and clock) plus the 2-layer
//! sRGB eye texture it owns, read back to CPU images at the end of every frame, as a real
//! headset's compositor would take the image instead.

use eyelet_render::{EyeImage, EyeTargets, EyeTextures, GpuContext};

use crate::{FrameViews, Headset, MockRig, XrError};

/// A headset with no hardware: a [`MockRig`] says where the eyes are each frame, on a fixed
/// clock, and [`end_frame`](Headset::end_frame) reads both eye layers back, so tests and
/// batch renders see exactly what a user would have been shown.
///
/// ```no_run
/// use eyelet_xr::{Headset, MockHeadset, MockRig};
/// let gpu = eyelet_render::GpuContext::headless()?;
/// let mut headset = MockHeadset::new(&gpu, MockRig::default(), 256, 256)?;
/// let views = headset.begin_frame()?.expect("the mock never skips a frame");
/// assert_eq!(views.time.frame, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct MockHeadset {
    gpu: GpuContext,
    rig: MockRig,
    textures: EyeTextures,
    next_frame: u64,
    in_frame: bool,
    images: Option<[EyeImage; 2]>,
}

impl MockHeadset {
    /// A mock with `width × height` pixels per eye (an `Rgba8UnormSrgb` texture of 2 layers),
    /// driven by `rig`. Refused when the rig is invalid or the size is 0 or beyond the
    /// device's limit.
    pub fn new(gpu: &GpuContext, rig: MockRig, width: u32, height: u32) -> Result<Self, XrError> {
        rig.validate()?;
        let textures = EyeTextures::new(gpu, width, height, wgpu::TextureFormat::Rgba8UnormSrgb)?;
        Ok(Self {
            gpu: gpu.clone(),
            rig,
            textures,
            next_frame: 0,
            in_frame: false,
            images: None,
        })
    }

    /// The script this mock follows.
    #[must_use]
    pub fn rig(&self) -> &MockRig {
        &self.rig
    }

    /// The number of the frame the next [`begin_frame`](Headset::begin_frame) starts.
    #[must_use]
    pub fn next_frame(&self) -> u64 {
        self.next_frame
    }

    /// Both eyes of the last ended frame, left then right; `None` before the first.
    #[must_use]
    pub fn images(&self) -> Option<&[EyeImage; 2]> {
        self.images.as_ref()
    }

    /// Takes both eyes of the last ended frame, leaving `None`.
    pub fn take_images(&mut self) -> Option<[EyeImage; 2]> {
        self.images.take()
    }
}

impl Headset for MockHeadset {
    /// Predicts the next frame from the script; the mock never skips a frame. Beginning a
    /// frame twice without ending it is refused.
    fn begin_frame(&mut self) -> Result<Option<FrameViews>, XrError> {
        if self.in_frame {
            return Err(XrError::FrameOrder(
                "begin_frame called twice without end_frame",
            ));
        }
        self.in_frame = true;
        Ok(Some(self.rig.frame(self.next_frame)))
    }

    fn eye_targets(&self) -> &EyeTargets {
        self.textures.targets()
    }

    /// Reads both layers back (waiting for the GPU) and keeps them as [`images`](Self::images).
    fn end_frame(&mut self) -> Result<(), XrError> {
        if !self.in_frame {
            return Err(XrError::FrameOrder("end_frame called without begin_frame"));
        }
        self.images = Some(eyelet_render::read_eyes(&self.gpu, &self.textures.texture)?);
        self.in_frame = false;
        self.next_frame += 1;
        Ok(())
    }
}
