//! The hidden area: pixels the headset's lenses never show are covered with depth at the
//! near plane before any item is drawn, as the GPU renderer does, so nothing shades them
//! and they keep the clear colour.

use eyelet_scene::GatheredView;
use glam::DVec2;

use crate::image::Coverage;
use crate::merge::Target;
use crate::raster::rasterize;

/// Covers `view`'s hidden triangles (normalized device coordinates) in `target`.
pub fn cover_hidden_area(target: &mut Target, view: &GatheredView) {
    let (w, h) = (target.width(), target.height());
    let screen = |ndc: glam::Vec2| {
        let ndc = ndc.as_dvec2();
        DVec2::new(
            (ndc.x + 1.0) * 0.5 * f64::from(w),
            (1.0 - ndc.y) * 0.5 * f64::from(h),
        )
    };
    for tri in view.hidden.chunks_exact(3) {
        let p = [screen(tri[0]), screen(tri[1]), screen(tri[2])];
        rasterize(p, w, h, |x, y, _| target.hide(x, y));
    }
}

impl Coverage {
    /// The pixel is in the headset's hidden area.
    pub const HIDDEN: Self = Self {
        item: u32::MAX - 1,
        triangle: u32::MAX - 1,
    };
}
