//! Readback: both layers of an eye texture copied to the CPU, as RGBA8 (the sRGB bytes a
//! user sees) or, from an `Rgba16Float` target, as f32 for NaN/Inf scans.

use std::sync::{Arc, Mutex};

use crate::{GpuContext, RenderError};

/// One eye's image read back as RGBA8, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EyeImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The texels as stored (sRGB-encoded colour for an sRGB target).
    pub rgba8: Vec<[u8; 4]>,
}

/// One eye's image read back from an `Rgba16Float` target, widened to f32.
#[derive(Clone, Debug, PartialEq)]
pub struct EyeImageF32 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGBA, row-major from the top-left pixel.
    pub rgba: Vec<[f32; 4]>,
}

impl EyeImageF32 {
    /// The number of channels that are NaN or infinite.
    #[must_use]
    pub fn non_finite(&self) -> usize {
        self.rgba
            .iter()
            .flatten()
            .filter(|c| !c.is_finite())
            .count()
    }
}

/// Copies both layers of `texture` (2 layers, `COPY_SRC`) into one buffer and maps it.
/// Returns the bytes of each layer with rows packed (`width × texel` bytes each).
pub(crate) fn read_layers(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
) -> Result<[Vec<u8>; 2], RenderError> {
    if ctx.draws_nothing() {
        return Err(RenderError::Readback(
            crate::device::NOOP_DRAWS_NOTHING.into(),
        ));
    }
    if texture.depth_or_array_layers() < 2 {
        return Err(RenderError::InvalidTargets(
            "readback needs a 2-layer texture".into(),
        ));
    }
    let texel = texture
        .format()
        .block_copy_size(None)
        .ok_or_else(|| RenderError::Readback(format!("{:?} cannot be copied", texture.format())))?;
    let (w, h) = (texture.width(), texture.height());
    let row = w * texel;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let layer_bytes = padded as u64 * h as u64;
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("eyelet readback"),
        size: layer_bytes * 2,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("eyelet readback"),
        });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 2,
        },
    );
    ctx.queue.submit([encoder.finish()]);
    map_for_reading(ctx, &buffer).map_err(RenderError::Readback)?;
    let out = {
        let view = buffer
            .slice(..)
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let layer = |l: u64| {
            let mut bytes = Vec::with_capacity((row * h) as usize);
            for y in 0..h as u64 {
                let at = (l * layer_bytes + y * padded as u64) as usize;
                bytes.extend_from_slice(&view[at..at + row as usize]);
            }
            bytes
        };
        [layer(0), layer(1)]
    };
    buffer.unmap();
    buffer.destroy();
    Ok(out)
}

/// Reads both eyes of an 8-bit RGBA texture (`Rgba8UnormSrgb`, `Rgba8Unorm`; a BGRA
/// format is swizzled to RGBA).
pub fn read_eyes(ctx: &GpuContext, texture: &wgpu::Texture) -> Result<[EyeImage; 2], RenderError> {
    use wgpu::TextureFormat as F;
    let bgra = match texture.format() {
        F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
        F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
        f => {
            return Err(RenderError::Readback(format!(
                "read_eyes reads 8-bit RGBA, not {f:?} (use read_eyes_f32)"
            )));
        }
    };
    let layers = read_layers(ctx, texture)?;
    let image = |bytes: &Vec<u8>| EyeImage {
        width: texture.width(),
        height: texture.height(),
        rgba8: bytes
            .chunks_exact(4)
            .map(|c| {
                if bgra {
                    [c[2], c[1], c[0], c[3]]
                } else {
                    [c[0], c[1], c[2], c[3]]
                }
            })
            .collect(),
    };
    Ok([image(&layers[0]), image(&layers[1])])
}

/// Reads both eyes of an `Rgba16Float` texture, each half widened to f32.
pub fn read_eyes_f32(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
) -> Result<[EyeImageF32; 2], RenderError> {
    if texture.format() != wgpu::TextureFormat::Rgba16Float {
        return Err(RenderError::Readback(format!(
            "read_eyes_f32 reads Rgba16Float, not {:?}",
            texture.format()
        )));
    }
    let layers = read_layers(ctx, texture)?;
    let image = |bytes: &Vec<u8>| EyeImageF32 {
        width: texture.width(),
        height: texture.height(),
        rgba: bytes
            .chunks_exact(8)
            .map(|c| {
                let h = |i: usize| half::f16::from_le_bytes([c[i], c[i + 1]]).to_f32();
                [h(0), h(2), h(4), h(6)]
            })
            .collect(),
    };
    Ok([image(&layers[0]), image(&layers[1])])
}

/// Maps `buffer` for reading and waits until the mapping is done. Another thread polling the
/// same device may be the one running the map callback, a moment after the queue went idle:
/// wait for it (bounded) rather than report a lost mapping. On failure the pending mapping
/// is cancelled, so the buffer is never left mapped behind the caller's back.
pub(crate) fn map_for_reading(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<(), String> {
    let done: Arc<Mutex<Option<Result<(), String>>>> = Arc::default();
    let d = done.clone();
    buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        if let Ok(mut s) = d.lock() {
            *s = Some(r.map_err(|e| e.to_string()));
        }
    });
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    let result = loop {
        if let Err(e) = ctx.wait_idle() {
            break Err(e.to_string());
        }
        if let Some(r) = done.lock().ok().and_then(|mut s| s.take()) {
            break r;
        }
        if std::time::Instant::now() > deadline {
            break Err("the buffer was never mapped".into());
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    };
    if result.is_err() {
        buffer.unmap();
    }
    result
}
