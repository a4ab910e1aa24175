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
/// The most accessor elements all primitives of a file may read together (attributes and
/// indices, 64 Mi): many primitives can share one large accessor, or use accessors without a
/// buffer view, which need no bytes in the file.
pub const MAX_TOTAL_ELEMENTS: u64 = 1 << 26;
/// The most texels all decoded textures of a file may hold together (256 Mi: 1 GiB of RGBA8):
/// a compressed image can be small in the file and huge decoded.
pub const MAX_TOTAL_TEXELS: u64 = 1 << 28;
