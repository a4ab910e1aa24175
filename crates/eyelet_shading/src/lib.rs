//! The math of eyelet, with no ECS and no GPU: the lighting model of the course notes made
//! numerically safe ([`lighting`]), the notes' vector operations ([`vector`]) and the per-eye
//! projections a headset needs ([`projection`]), the normal, occlusion and emissive maps
//! ([`surface_maps`]), and the sRGB transfer functions ([`srgb`], f64 only: the GPU's sRGB
//! formats apply them in hardware).
//!
//! Every function exists twice, in [`f64`](lighting::f64) for the reference renderer and in
//! [`f32`](lighting::f32) for the GPU path, generated from one source so that the two are the
//! same equations term by term (and `shaders/lighting.wgsl` follows them line by line).

pub mod lighting;
pub mod projection;
pub mod srgb;
pub mod surface_maps;
pub mod vector;

pub use lighting::{LightKind, LightingRate, ShadingModel};
pub use projection::Fov;
