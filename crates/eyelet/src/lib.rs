//! eyelet: a small, fast and exact engine for VR-style scenes.
//!
//! This umbrella crate re-exports the engine's crates under one name.

pub use eyelet_reference as reference;
pub use eyelet_scene as scene;
pub use eyelet_shading as shading;
