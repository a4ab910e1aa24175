//! Images and their comparison: the eye pattern, what a window should show of two eyes,
//! the first difference, an offscreen blit read back, and waiting for a resize.

use super::*;

/// How long a window may take to show a presented frame before a check gives up.
pub const SHOW_TIMEOUT: Duration = Duration::from_secs(5);

/// An RGBA8 image, row-major from the top-left pixel (alpha is not compared: X has none).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<[u8; 4]>,
}

impl Frame {
    pub fn black(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            rgba: vec![[0, 0, 0, 255]; (width * height) as usize],
        }
    }

    pub fn at(&self, x: u32, y: u32) -> [u8; 4] {
        self.rgba[(y * self.width + x) as usize]
    }
}

/// A pattern that covers every 8-bit value in each channel and differs between the eyes
/// and between the top and bottom rows.
pub fn eye_pattern(size: (u32, u32), eye: u8) -> Frame {
    let (w, h) = size;
    let rgba = (0..h)
        .flat_map(|y| {
            (0..w).map(move |x| {
                let i = y * w + x;
                [
                    (i % 256) as u8,
                    ((x * 7 + y * 3) % 256) as u8 ^ (eye * 0x80),
                    (y * 255 / (h - 1).max(1)) as u8,
                    255,
                ]
            })
        })
        .collect();
    Frame {
        width: w,
        height: h,
        rgba,
    }
}

/// What a window of `size` pixels shows of `eyes` in `mode`, where the letterboxed
/// rectangle is at scale 1 (the only case compared exactly): black around it.
pub fn expected_window(eyes: &[Frame; 2], mode: ViewMode, size: (u32, u32)) -> Frame {
    let (ew, eh) = (eyes[0].width, eyes[0].height);
    let content = mode.content_size(ew, eh);
    let mut out = Frame::black(size.0, size.1);
    let Some(rect) = letterbox(size, content) else {
        return out;
    };
    assert_eq!(
        (rect.width, rect.height),
        content,
        "expected_window compares at scale 1 only"
    );
    for y in 0..eh {
        for x in 0..content.0 {
            let eye = (mode.first_layer() + x / ew) as usize;
            let p = eyes[eye].at(x % ew, y);
            out.rgba[((rect.y + y) * size.0 + rect.x + x) as usize] = p;
        }
    }
    out
}

/// `None` when the images have the same size and RGB everywhere; else where and how they
/// differ.
pub fn first_difference(want: &Frame, got: &Frame) -> Option<String> {
    if (want.width, want.height) != (got.width, got.height) {
        return Some(format!(
            "expected a {}x{} image, got {}x{}",
            want.width, want.height, got.width, got.height
        ));
    }
    let rgb = |p: [u8; 4]| [p[0], p[1], p[2]];
    let differing: Vec<usize> = (0..want.rgba.len())
        .filter(|&i| rgb(want.rgba[i]) != rgb(got.rgba[i]))
        .collect();
    let &first = differing.first()?;
    let (x, y) = (first as u32 % want.width, first as u32 / want.width);
    let max = differing
        .iter()
        .flat_map(|&i| (0..3).map(move |c| (i, c)))
        .map(|(i, c)| want.rgba[i][c].abs_diff(got.rgba[i][c]))
        .max()
        .unwrap_or(0);
    Some(format!(
        "{} of {} pixels differ (max {max}/255); first at ({x}, {y}): expected {:?}, got {:?}",
        differing.len(),
        want.rgba.len(),
        rgb(want.rgba[first]),
        rgb(got.rgba[first])
    ))
}

/// Blits `targets` in `mode` into a texture of the blit's format and `size`, read back.
pub fn blit_offscreen(
    gpu: &GpuContext,
    blit: &Blit,
    targets: &EyeTargets,
    mode: ViewMode,
    size: (u32, u32),
) -> Result<Frame, String> {
    let format = blit.format();
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("blit target"),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    let row = (size.0 * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("blit readback"),
        size: u64::from(row * size.1),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    blit.encode(gpu, &mut encoder, targets, mode, &view, size)
        .map_err(|e| e.to_string())?;
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(size.1),
            },
        },
        wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([encoder.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(format!("blit into {format:?}: {e}"));
    }
    buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    gpu.wait_idle().map_err(|e| e.to_string())?;
    let data = buffer
        .slice(..)
        .get_mapped_range()
        .map_err(|e| format!("mapping the blit readback: {e:?}"))?
        .to_vec();
    let bgra = matches!(
        format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    let rgba = (0..size.1 as usize)
        .flat_map(|y| {
            let data = &data;
            (0..size.0 as usize).map(move |x| {
                let o = y * row as usize + x * 4;
                let p = [data[o], data[o + 1], data[o + 2], data[o + 3]];
                if bgra { [p[2], p[1], p[0], p[3]] } else { p }
            })
        })
        .collect();
    Ok(Frame {
        width: size.0,
        height: size.1,
        rgba,
    })
}
