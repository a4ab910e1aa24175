//! eyelet's test kit, for tests, accuracy checks and benchmarks — not for engine users:
//!
//! - [`scenes`]: scenes built through the real scene API, one per feature the renderers must
//!   agree on ([`scenes::TestScene`] is the harness);
//! - [`compare`]: a rendered image against the reference's, on pixels away from edges, as
//!   DESIGN.md measures accuracy;
//! - [`mask`]: alpha-mask decisions judged on the masked items' whole footprint, contour
//!   included, which [`compare`] cannot see.
//!
//! It depends on the reference renderer (the oracle) but not on the GPU renderer, so the GPU
//! renderer's tests, `eyelet accuracy` and the benchmarks all use one copy of each scene and
//! one metric of each kind.
//!
//! ```
//! let scene = eyelet_testkit::scenes::shading(eyelet_scene::ShadingModel::Phong);
//! assert!(!scene.frame().items.is_empty());
//! ```

pub mod compare;
pub mod mask;
pub mod scenes;
