//! Why a frame could not be rendered. Each refusal names the draw item it is about, so a
//! test that builds frames by hand sees which part of its frame is inconsistent.

use glam::DVec4;

/// The largest image side the reference renders, in pixels: the size of a wgpu texture's
/// default `max_texture_dimension_2d`, and a bound that keeps the buffers allocatable.
pub const MAX_DIMENSION: u32 = 8192;

/// A frame, its assets or the settings could not be rendered. Nothing is drawn then.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// The frame does not hold exactly a left and a right view.
    #[error("the frame has {0} views; the reference renders exactly two (left, right)")]
    ViewCount(usize),
    /// A value of the frame has no meaning: a NaN or infinite ambient or exposure, an eye
    /// pose that is not finite, an invalid field of view or near plane
    /// ([`GatheredFrame::validate`](eyelet_scene::GatheredFrame::validate)).
    #[error("invalid frame: {0}")]
    Frame(#[from] eyelet_scene::FrameError),
    /// The view handed to [`render_view`](crate::render_view) is unusable.
    #[error("invalid view: {0}")]
    View(#[from] eyelet_scene::InvalidView),
    /// The image size is zero or above [`MAX_DIMENSION`].
    #[error("image size {width}x{height} is outside 1..={MAX_DIMENSION} per side")]
    InvalidSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// The clear colour has a NaN or infinite channel.
    #[error("clear colour {0} is not finite")]
    NonFiniteClearColor(DVec4),
    /// An item's mesh handle does not resolve in the mesh store.
    #[error("draw item {item}: its mesh is not in the mesh store")]
    MissingMesh {
        /// Index into the frame's items.
        item: usize,
    },
    /// An item's material handle does not resolve in the material store.
    #[error("draw item {item}: its material is not in the material store")]
    MissingMaterial {
        /// Index into the frame's items.
        item: usize,
    },
    /// An item's texture handle does not resolve in the texture store.
    #[error("draw item {item}: its texture is not in the texture store")]
    MissingTexture {
        /// Index into the frame's items.
        item: usize,
    },
    /// An item is textured but its mesh has no texture coordinates.
    #[error("draw item {item}: textured, but its mesh has no UVs")]
    MissingUvs {
        /// Index into the frame's items.
        item: usize,
    },
    /// An item's triangle refers to a vertex the mesh does not have.
    #[error("draw item {item}: triangle {triangle} uses vertex {vertex}, but the mesh has {len}")]
    VertexIndex {
        /// Index into the frame's items.
        item: usize,
        /// Triangle index in the mesh.
        triangle: usize,
        /// The vertex index it uses.
        vertex: u32,
        /// The mesh's vertex count.
        len: usize,
    },
    /// An item's light list is not a range of the frame's light indices.
    #[error(
        "draw item {item}: light list {start}..{end} is outside the frame's {len} light indices"
    )]
    LightRange {
        /// Index into the frame's items.
        item: usize,
        /// Start of the range.
        start: u32,
        /// End of the range.
        end: u32,
        /// Length of `GatheredFrame::light_indices`.
        len: usize,
    },
    /// An item's light list names a light the frame does not have.
    #[error("draw item {item}: light index {index} is outside the frame's {len} lights")]
    LightIndex {
        /// Index into the frame's items.
        item: usize,
        /// The light index.
        index: u32,
        /// Length of `GatheredFrame::lights`.
        len: usize,
    },
}
