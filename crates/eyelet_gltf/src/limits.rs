//! The sizes eyelet accepts, each checked before anything of that size is allocated, so a
//! small file cannot claim gigabytes (a 2 GB image header in a 1 kB file is refused).

/// The largest `.gltf`, `.glb`, buffer file or image file read, bytes (1 GiB).
pub const MAX_FILE_BYTES: u64 = 1 << 30;
/// The largest buffer `byteLength`, bytes (1 GiB).
pub const MAX_BUFFER_BYTES: u64 = 1 << 30;
/// The largest accessor `count` (16 Mi elements: an index read through `f32`, as sparse
/// indices are, stays exact).
pub const MAX_ELEMENTS: usize = 1 << 24;
/// The largest texture side, texels.
pub const MAX_TEXTURE_SIDE: u32 = 16384;
/// The most texels in one texture (64 Mi: 256 MiB of RGBA8).
pub const MAX_TEXELS: u64 = 1 << 26;
