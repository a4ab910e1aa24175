//! Occlusion culling: per eye, a coarse depth buffer of the biggest near occluders, against
//! which every item's bounds are tested before it is gathered.
//!
//! Conservative, so nothing visible ever disappears:
//! - only meshes whose coverage is exactly known occlude (boxes and rectangles: see
//!   [`OccluderShape`]), only when opaque (not masked or blended), and only when every corner
//!   is beyond the near plane;
//! - a cell of the buffer counts as covered only when the whole cell lies inside one
//!   occluder's silhouette (the convex hull of its projected corners), and it holds the
//!   farthest depth that occluder's front faces can have anywhere in the cell (the minimum,
//!   in reversed-Z, of each front face's plane at the cell's four corners: depth along a plane
//!   is affine in screen space, so its extremes over a cell are at the corners);
//! - an item is hidden only when every cell its projected bounds touch holds an occluder
//!   depth nearer than the nearest corner of its bounds, by a relative margin far above the
//!   GPU's depth rounding (the projected bounds: the screen rectangle of the bounds' box in
//!   view space, which holds the bounds' projected corners).
//!
//! The price of exactness: occluders do not merge. A cell on the seam between two abutting
//! occluders is covered by neither, so the work is done by big occluders (walls, floors,
//! large boxes), and a block of small abutting cubes hides little of itself.

use bevy_ecs::resource::Resource;
use glam::{DAffine3, DVec2, DVec3};

use crate::{Aabb, EyeView, OccluderShape, WorldBounds};

/// How occlusion culling runs (a resource; [`cull`](crate::cull) uses the defaults when it
/// is absent).
///
/// ```
/// use eyelet_scene::OcclusionCulling;
/// let off = OcclusionCulling { enabled: false, ..OcclusionCulling::default() };
/// assert!(OcclusionCulling::default().enabled && !off.enabled);
/// ```
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct OcclusionCulling {
    /// Whether items hidden behind occluders are skipped.
    pub enabled: bool,
    /// Cells per side of each eye's buffer (rounded up to a power of two, 8 to 1024).
    pub resolution: u32,
    /// At most this many occluders a frame, the biggest on screen first.
    pub max_occluders: usize,
    /// The smallest angular size (bounds radius ÷ distance) an occluder may have: smaller
    /// ones cost more to draw into the buffer than they hide.
    pub min_occluder_size: f64,
}

impl Default for OcclusionCulling {
    fn default() -> Self {
        Self {
            enabled: true,
            resolution: 64,
            max_occluders: 32,
            min_occluder_size: 0.05,
        }
    }
}

/// What occlusion culling did in the last frame (a resource written by
/// [`cull`](crate::cull)).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OcclusionStats {
    /// Occluders drawn into the buffers (counted once for both eyes).
    pub occluders: u32,
    /// Items in view of an eye but hidden from both by occluders.
    pub occluded: u32,
}

/// How much nearer than an item's nearest point an occluder must be (relative, reversed-Z):
/// far above f32 depth rounding (~1e-7), far below any visible gap.
const DEPTH_MARGIN: f64 = 1e-5;

/// One eye's coarse occlusion buffer: reversed-Z depths (`near / distance`, 0 = nothing),
/// the full-resolution level first, then each level the minimum (farthest) of four cells.
#[derive(Debug, Default)]
pub struct OcclusionBuffer {
    resolution: usize,
    levels: Vec<Vec<f64>>,
    view_from_world: DAffine3,
    /// `(r + l, r − l, u + d, u − d)` of the eye's tangents, for NDC.
    tangents: [f64; 4],
    near: f64,
    occluders: u32,
    /// Scratch: the depth at each grid corner of the occluder being drawn (−∞ outside it).
    corners: Vec<f64>,
}

impl OcclusionBuffer {
    /// Clears the buffer for `eye` with `resolution` cells per side.
    pub fn reset(&mut self, eye: &EyeView, near: f64, resolution: u32) {
        let res = resolution.clamp(8, 1024).next_power_of_two() as usize;
        if self.resolution != res {
            self.resolution = res;
            self.levels = std::iter::successors(Some(res), |&r| (r > 1).then_some(r / 2))
                .map(|r| vec![0.0; r * r])
                .collect();
        }
        for level in &mut self.levels {
            level.fill(0.0);
        }
        self.view_from_world = eye.world_from_view().inverse();
        let (l, r, u, d) = eye.fov.tangents();
        self.tangents = [r + l, r - l, u + d, u - d];
        self.near = near;
        self.occluders = 0;
    }

    /// How many occluders were drawn since the last reset.
    #[must_use]
    pub fn occluders(&self) -> u32 {
        self.occluders
    }

    /// A view-space point's position in cell units (x right, y up) and its reversed-Z depth,
    /// or `None` at or before the near plane.
    fn project(&self, view: DVec3) -> Option<(DVec2, f64)> {
        let t = -view.z;
        if t.is_nan() || t <= self.near || !t.is_finite() {
            return None;
        }
        let [rl_sum, rl, ud_sum, ud] = self.tangents;
        let ndc = DVec2::new(
            (2.0 * view.x / t - rl_sum) / rl,
            (2.0 * view.y / t - ud_sum) / ud,
        );
        Some(((ndc + 1.0) * 0.5 * self.resolution as f64, self.near / t))
    }

    /// Draws an occluder: `local` (its mesh's bounds) of `shape`, placed by `world_from_local`
    /// (whose normals map by `normal_from_local`). A rectangle seen from behind counts only
    /// when `double_sided`. Skipped (not drawn, which is always safe) when any corner is at
    /// or before the near plane, or when the eye is inside a box.
    pub fn add_occluder(
        &mut self,
        world_from_local: &DAffine3,
        local: &Aabb,
        shape: OccluderShape,
        double_sided: bool,
    ) {
        let view_from_local = self.view_from_world * *world_from_local;
        let normal_from_local = view_from_local.matrix3.inverse().transpose();
        let (min, max) = (local.min.as_dvec3(), local.max.as_dvec3());
        let corner = |i: usize| {
            DVec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        let mut points = [DVec2::ZERO; 8];
        for (i, p) in points.iter_mut().enumerate() {
            match self.project(view_from_local.transform_point3(corner(i))) {
                Some((cell, _)) => *p = cell,
                None => return,
            }
        }
        // Front faces as view-space planes (unit normal n, n·q at a point q of the face).
        let mut planes = [(DVec3::ZERO, 0.0); 6];
        let mut count = 0;
        let mut face = |axis: usize, positive: bool| {
            let mut n_local = DVec3::ZERO;
            n_local[axis] = if positive { 1.0 } else { -1.0 };
            let n = (normal_from_local * n_local).normalize_or_zero();
            let mut q_local = (min + max) * 0.5;
            q_local[axis] = if positive { max[axis] } else { min[axis] };
            let q = view_from_local.transform_point3(q_local);
            let nq = n.dot(q);
            // The eye (the view-space origin) is in front of the face: n·(0 − q) > 0.
            if nq < 0.0 {
                planes[count] = (n, nq);
                count += 1;
            } else if double_sided && nq > 0.0 && shape != OccluderShape::Box {
                planes[count] = (-n, -nq);
                count += 1;
            }
        };
        match shape {
            OccluderShape::Box => {
                for axis in 0..3 {
                    face(axis, false);
                    face(axis, true);
                }
            }
            OccluderShape::Rectangle { axis, positive } => face(axis, positive),
        }
        if count == 0 {
            return;
        }
        let hull = convex_hull(&mut points);
        self.fill(&points[..hull], &planes[..count]);
        self.occluders += 1;
    }

    /// Covers every cell wholly inside the convex polygon `hull` (counter-clockwise) with the
    /// farthest depth any of `planes` has at the cell's corners.
    fn fill(&mut self, hull: &[DVec2], planes: &[(DVec3, f64)]) {
        if hull.len() < 3 {
            return;
        }
        let res = self.resolution;
        let (lo, hi) = hull.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let x0 = (lo.x.ceil().max(0.0) as usize).min(res);
        let y0 = (lo.y.ceil().max(0.0) as usize).min(res);
        let x1 = (hi.x.floor().max(0.0) as usize).min(res);
        let y1 = (hi.y.floor().max(0.0) as usize).min(res);
        if x1 <= x0 || y1 <= y0 {
            return;
        }
        let (w, h) = (x1 - x0 + 1, y1 - y0 + 1);
        self.corners.clear();
        self.corners.resize(w * h, f64::NEG_INFINITY);
        let [rl_sum, rl, ud_sum, ud] = self.tangents;
        for j in 0..h {
            for i in 0..w {
                let p = DVec2::new((x0 + i) as f64, (y0 + j) as f64);
                let inside = (0..hull.len()).all(|k| {
                    let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
                    (b - a).perp_dot(p - a) > 1e-9 * res as f64
                });
                if !inside {
                    continue;
                }
                // The view ray through this grid corner, (tan x, tan y, −1).
                let ndc = p / res as f64 * 2.0 - 1.0;
                let ray = DVec3::new(
                    (ndc.x * rl + rl_sum) * 0.5,
                    (ndc.y * ud + ud_sum) * 0.5,
                    -1.0,
                );
                self.corners[j * w + i] = planes
                    .iter()
                    .map(|&(n, nq)| self.near * n.dot(ray) / nq)
                    .fold(f64::INFINITY, f64::min);
            }
        }
        let cells = &mut self.levels[0];
        for j in 0..h - 1 {
            for i in 0..w - 1 {
                let c = &self.corners;
                let d = c[j * w + i]
                    .min(c[j * w + i + 1])
                    .min(c[(j + 1) * w + i])
                    .min(c[(j + 1) * w + i + 1]);
                // −∞ (a corner outside) fails the comparison: the cell stays as it was.
                let cell = &mut cells[(y0 + j) * res + x0 + i];
                if d > *cell {
                    *cell = d;
                }
            }
        }
    }

    /// Builds the coarser levels from the first; call after the last occluder.
    pub fn finish(&mut self) {
        for k in 1..self.levels.len() {
            let (fine, coarse) = self.levels.split_at_mut(k);
            let (fine, coarse) = (&fine[k - 1], &mut coarse[0]);
            let r = self.resolution >> k;
            for y in 0..r {
                for x in 0..r {
                    let at = |dx: usize, dy: usize| fine[(2 * y + dy) * 2 * r + 2 * x + dx];
                    coarse[y * r + x] = at(0, 0).min(at(1, 0)).min(at(0, 1)).min(at(1, 1));
                }
            }
        }
    }

    /// Whether `bounds` is wholly behind occluders from this eye. `false` whenever that is
    /// not certain: no occluders, a corner at or before the near plane, off screen.
    #[must_use]
    pub fn hides(&self, bounds: &WorldBounds) -> bool {
        if self.occluders == 0 {
            return false;
        }
        // The bounds' own box in view space (centre ± the half-axes' absolute sums), whose
        // screen rectangle holds the bounds' eight projected corners: five divisions instead
        // of projecting each corner (an eighth of the work, and the test runs per item and
        // eye every frame the head moves). Its nearest depth is the corners' nearest exactly.
        let m = &self.view_from_world.matrix3;
        let c = self.view_from_world.transform_point3(bounds.center);
        let h = bounds.half_extents;
        let e = m.x_axis.abs() * h.x + m.y_axis.abs() * h.y + m.z_axis.abs() * h.z;
        let (t_min, t_max) = (-(c.z + e.z), -(c.z - e.z));
        // NaN fails too.
        if !(t_min > self.near && t_max.is_finite()) {
            return false;
        }
        // The least and the greatest of 2·v / t over t in t_min..=t_max.
        let least = |v: f64| 2.0 * v / if v < 0.0 { t_min } else { t_max };
        let greatest = |v: f64| 2.0 * v / if v > 0.0 { t_min } else { t_max };
        let (x_lo, x_hi) = (least(c.x - e.x), greatest(c.x + e.x));
        let (y_lo, y_hi) = (least(c.y - e.y), greatest(c.y + e.y));
        if !(x_lo.is_finite() && x_hi.is_finite() && y_lo.is_finite() && y_hi.is_finite()) {
            return false;
        }
        let [rl_sum, rl, ud_sum, ud] = self.tangents;
        let res = self.resolution as f64;
        let cell = |s: f64, sum: f64, span: f64| ((s - sum) / span + 1.0) * 0.5 * res;
        let (lo, hi) = (
            DVec2::new(cell(x_lo, rl_sum, rl), cell(y_lo, ud_sum, ud)),
            DVec2::new(cell(x_hi, rl_sum, rl), cell(y_hi, ud_sum, ud)),
        );
        let nearest = self.near / t_min;
        if !(lo.x < res && lo.y < res && hi.x > 0.0 && hi.y > 0.0) {
            return false;
        }
        // floor and ceil by truncation, on values clamped to 0..=res (no libm calls).
        let floor = |v: f64| v.max(0.0) as usize;
        let ceil = |v: f64| {
            let v = v.min(res);
            let t = v as usize;
            t + usize::from((t as f64) < v)
        };
        let (x0, y0) = (floor(lo.x), floor(lo.y));
        let x1 = ceil(hi.x).max(x0 + 1) - 1;
        let y1 = ceil(hi.y).max(y0 + 1) - 1;
        // The finest level where the cells x0..=x1, y0..=y1 span at most two per side.
        let mut k = 0;
        while (x1 >> k) - (x0 >> k) > 1 || (y1 >> k) - (y0 >> k) > 1 {
            k += 1;
        }
        let r = self.resolution >> k;
        let level = &self.levels[k];
        let needed = nearest * (1.0 + DEPTH_MARGIN);
        for y in y0 >> k..=y1 >> k {
            for x in x0 >> k..=x1 >> k {
                if level[y * r + x] <= needed {
                    return false;
                }
            }
        }
        true
    }
}

/// Sorts `points` into their convex hull, counter-clockwise (Andrew's monotone chain), and
/// returns how many of the first points it has.
fn convex_hull(points: &mut [DVec2; 8]) -> usize {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let mut hull = [DVec2::ZERO; 16];
    let mut n = 0;
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    for pass in 0..2 {
        let start = n;
        for k in 0..8 {
            let p = if pass == 0 { points[k] } else { points[7 - k] };
            while n >= start + 2 && cross(hull[n - 2], hull[n - 1], p) <= 0.0 {
                n -= 1;
            }
            hull[n] = p;
            n += 1;
        }
        // The last point of each chain is the first of the other.
        n -= 1;
    }
    let n = n.min(8);
    points[..n].copy_from_slice(&hull[..n]);
    n
}
