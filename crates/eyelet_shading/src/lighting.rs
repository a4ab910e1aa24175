//! The lighting model: the notes' Phong illumination model, made numerically safe.
//!
//! ```text
//! L = emissive + kA·La + Σ_i Li·att_i·spot_i·( kD·max(N·Li, 0)
//!                                            + kS·gate(N·Li)·max(c_i, 0)^ns )
//! Phong:       c_i = R·V,  R = 2N(N·L) − L
//! Blinn-Phong: c_i = N·H,  H = normalize(L + V)
//! gate(x)    = smoothstep(0, SPECULAR_GATE_WIDTH, x) = t²(3 − 2t),  t = clamp(x / width, 0, 1)
//! ```
//!
//! The notes' `max(cos(α)^ns, 0)` takes the power first, which is NaN for a negative cosine
//! and a fractional exponent; here the cosine is clamped first ([`f64::specular_power`]).
//! The notes light the specular term only where `N·L > 0`; as a hard step that gate turns
//! rounding noise in `N·L` into full-strength speckle when a light lies in a surface's plane,
//! so specular fades in smoothly over `0 < N·L < SPECULAR_GATE_WIDTH`
//! ([`f64::specular_gate`]).
//! Defined edge values, each tested:
//! - `N·L ≤ 0`: neither diffuse nor specular from that light; `N·L ≥ SPECULAR_GATE_WIDTH`:
//!   the full specular;
//! - `ns = 0`: `max(c, 0)^0 = 1`, so the lit side gets the full `kS` (times the gate); a
//!   negative `ns` is treated as 0;
//! - `|L + V| < HALFWAY_EPSILON`: Blinn-Phong's specular is 0, also for `ns = 0` (there is
//!   no halfway direction to raise to any power; the viewer is then behind the lit side);
//! - a zero-length normal: no diffuse and no specular (only ambient and emissive);
//! - a point or spot light's distance is clamped to [`MIN_LIGHT_DISTANCE`], and a light at the
//!   shaded point has no direction and contributes nothing, so the result is finite.
//!
//! Point and spot falloff follow KHR_lights_punctual: inverse square with the range window
//! `clamp(1 − (d/range)⁴, 0, 1)`, and a squared linear ramp between the outer and inner cone.
//! Colours are linear RGB; a light's `radiance` is its colour times its intensity.

pub use crate::vector::HALFWAY_EPSILON;

/// Point and spot distances are clamped to this many metres before the inverse square.
pub const MIN_LIGHT_DISTANCE: f64 = 1e-3;

/// The smallest `cos(inner) − cos(outer)` a spot cone's ramp divides by (KHR_lights_punctual).
pub const MIN_CONE_COS_DELTA: f64 = 1e-3;

/// The `N·L` at which the specular gate ([`f64::specular_gate`]) is fully open: specular
/// fades in over the first `asin(0.01) ≈ 0.57°` of a light's elevation above the surface.
///
/// Wide enough that the gate, whose slope is at most `1.5 / SPECULAR_GATE_WIDTH = 150`,
/// turns `N·L`'s rounding (1e-7 in f32, and that much off the plane for a light placed in
/// it) into 1.5e-5 of a highlight, and 1e-4 of difference between renderers into 1.5%;
/// narrow enough that only light at grazing incidence, whose diffuse term is then below 1%
/// of its full value, loses specular: none of the accuracy scenes changed by a pixel.
pub const SPECULAR_GATE_WIDTH: f64 = 0.01;

/// Which equations shade a surface.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ShadingModel {
    /// `kD + emissive`: the base colour as it is, no lights.
    Unlit,
    /// Ambient and diffuse: `kA·La + Σ Li·kD·max(N·L, 0)`.
    Lambert,
    /// Ambient, diffuse and the notes' mirror-direction specular `max(R·V, 0)^ns`.
    Phong,
    /// Ambient, diffuse and the halfway-vector specular `max(N·H, 0)^ns`.
    #[default]
    BlinnPhong,
}

impl ShadingModel {
    /// The number the shaders switch on (`shaders/lighting.wgsl`).
    #[must_use]
    pub const fn index(self) -> u32 {
        self as u32
    }
}

/// Where the lighting model is evaluated: per pixel (Phong shading, the exact one) or per
/// vertex (Gouraud shading: lit at the vertices, the result interpolated across each
/// triangle), which trades highlights that fall between vertices for vertex-stage work.
///
/// Per vertex the light is split so textures still vary per pixel ([`f64::vertex_light`]):
/// the vertex stage sums `D = kA·La + Σ Li·att·spot·kD·max(N·L, 0)` and
/// `S = Σ Li·att·spot·kS·gate·max(c, 0)^ns` with the material's own `kA`, `kD` (base
/// colour) and `kS`, and each fragment gives `emissive + base·D + S`, where `base` is the
/// interpolated texture × vertex colour. Specular is therefore not tinted by the texture,
/// as per pixel it is not either. Unlit surfaces are the same at either rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LightingRate {
    /// Lit per fragment from the interpolated normal and position.
    #[default]
    PerPixel,
    /// Lit per vertex, interpolated (Gouraud).
    PerVertex,
}

/// What kind of light a [`f64::Light`] is; the GPU packs it as [`LightKind::index`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightKind {
    /// Parallel light along `direction`, no falloff (the sun). Intensity in lux.
    Directional,
    /// Light from `position` in all directions. Intensity in candela.
    Point,
    /// A point light limited to a cone around `direction`. Intensity in candela.
    Spot,
}

impl LightKind {
    /// The number the shaders switch on.
    #[must_use]
    pub const fn index(self) -> u32 {
        self as u32
    }
}

macro_rules! lighting_model {
    ($t:ty, $v:ty, $vec:ident) => {
        use super::*;
        use crate::vector::$vec::{halfway, reflect};

        /// The material numbers the lighting model reads, all linear.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Surface {
            /// Ambient reflectance `kA`.
            pub ka: $v,
            /// Diffuse reflectance `kD` (the base colour, texture and vertex colour applied).
            pub kd: $v,
            /// Specular reflectance `kS`.
            pub ks: $v,
            /// Shininess `ns`: 5–10 looks like plastic, 100–200 like metal.
            pub ns: $t,
            /// Light the surface emits itself, added unlit.
            pub emissive: $v,
        }

        /// One light, in the space the shaded point is given in.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Light {
            /// Directional, point or spot.
            pub kind: LightKind,
            /// Linear colour times intensity.
            pub radiance: $v,
            /// Where a point or spot light is (ignored for directional).
            pub position: $v,
            /// The unit direction the light shines along (directional and spot).
            pub direction: $v,
            /// Distance beyond which a point or spot light gives nothing; infinite (or ≤ 0)
            /// for no limit.
            pub range: $t,
            /// `cos(inner cone angle)`: full intensity inside it (spot only).
            pub cos_inner: $t,
            /// `cos(outer cone angle)`: nothing outside it (spot only).
            pub cos_outer: $t,
        }

        /// The light arriving at a point: the unit direction towards the light and the
        /// factor (`att·spot`) that scales its radiance there.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Incident {
            /// Unit vector from the point towards the light; zero when there is none.
            pub l: $v,
            /// Distance attenuation times cone factor.
            pub scale: $t,
        }

        /// `max(c, 0)^ns` with the clamp *before* the power.
        ///
        /// `ns ≤ 0` gives 1 (`x^0 = 1`, also for `x = 0`); a cosine at or below 0 gives 0 for
        /// any positive `ns`. The cosine is also clamped to 1 so rounding above 1 cannot blow
        /// up a large exponent.
        #[must_use]
        #[inline]
        pub fn specular_power(c: $t, ns: $t) -> $t {
            if !(ns > 0.0) {
                return 1.0;
            }
            let c = c.min(1.0);
            if !(c > 0.0) {
                return 0.0;
            }
            c.powf(ns)
        }

        /// KHR_lights_punctual's distance falloff: `clamp(1 − (d/range)⁴, 0, 1) / d²`, with
        /// `d` clamped to [`MIN_LIGHT_DISTANCE`]. A non-positive or infinite range has no window.
        #[must_use]
        #[inline]
        pub fn range_attenuation(distance: $t, range: $t) -> $t {
            let d = distance.max(MIN_LIGHT_DISTANCE as $t);
            let window = if range > 0.0 && range.is_finite() {
                let r = d / range;
                let r2 = r * r;
                (1.0 - r2 * r2).clamp(0.0, 1.0)
            } else {
                1.0
            };
            window / (d * d)
        }

        /// KHR_lights_punctual's cone: a squared linear ramp from 0 at the outer cone to 1 at
        /// the inner cone. `cos_angle` is the cosine between the spot direction and the
        /// direction from the light to the point.
        #[must_use]
        #[inline]
        pub fn spot_factor(cos_angle: $t, cos_inner: $t, cos_outer: $t) -> $t {
            let scale = 1.0 / (cos_inner - cos_outer).max(MIN_CONE_COS_DELTA as $t);
            let offset = -cos_outer * scale;
            let t = (cos_angle * scale + offset).clamp(0.0, 1.0);
            t * t
        }

        /// The direction to `light` from point `p` and the factor its radiance arrives with.
        #[must_use]
        #[inline]
        pub fn incident(light: &Light, p: $v) -> Incident {
            match light.kind {
                LightKind::Directional => Incident {
                    l: (-light.direction).normalize_or_zero(),
                    scale: 1.0,
                },
                LightKind::Point | LightKind::Spot => {
                    let to_light = light.position - p;
                    let distance = to_light.length();
                    let l = to_light.normalize_or_zero();
                    let mut scale = range_attenuation(distance, light.range);
                    if light.kind == LightKind::Spot {
                        let cos_angle = light.direction.dot(-l);
                        scale *= spot_factor(cos_angle, light.cos_inner, light.cos_outer);
                    }
                    Incident { l, scale }
                }
            }
        }

        /// The specular gate `smoothstep(0, SPECULAR_GATE_WIDTH, N·L)`: 0 for `N·L ≤ 0` (no
        /// highlight on the unlit side, also for NaN), 1 from [`SPECULAR_GATE_WIDTH`] up, and
        /// `t²(3 − 2t)` with `t = N·L / SPECULAR_GATE_WIDTH` between, continuous with a
        /// continuous slope, so rounding in `N·L` cannot switch a highlight on or off.
        #[must_use]
        #[inline]
        pub fn specular_gate(n_dot_l: $t) -> $t {
            if !(n_dot_l > 0.0) {
                return 0.0;
            }
            let t = (n_dot_l / SPECULAR_GATE_WIDTH as $t).min(1.0);
            t * t * (3.0 - 2.0 * t)
        }

        /// Lambert's cosine `max(N·L, 0)`: 0 for light from behind the surface.
        #[must_use]
        #[inline]
        pub fn diffuse_term(n: $v, l: $v) -> $t {
            n.dot(l).max(0.0)
        }

        /// The notes' Phong specular `max(R·V, 0)^ns` with `R = 2N(N·L) − L`, times
        /// [`specular_gate`]`(N·L)` (none on the unlit side, fading in at grazing light).
        #[must_use]
        #[inline]
        pub fn phong_specular(n: $v, l: $v, v: $v, ns: $t) -> $t {
            let gate = specular_gate(n.dot(l));
            if gate == 0.0 {
                return 0.0;
            }
            gate * specular_power(reflect(n, l).dot(v), ns)
        }

        /// Blinn-Phong's specular `max(N·H, 0)^ns` with the unit halfway vector, times
        /// [`specular_gate`]`(N·L)`; 0 where `L + V ≈ 0` (there is no halfway direction).
        #[must_use]
        #[inline]
        pub fn blinn_phong_specular(n: $v, l: $v, v: $v, ns: $t) -> $t {
            let gate = specular_gate(n.dot(l));
            if gate == 0.0 {
                return 0.0;
            }
            let h = halfway(l, v);
            if h == <$v>::ZERO {
                return 0.0;
            }
            gate * specular_power(n.dot(h), ns)
        }

        /// One light's contribution to the radiance leaving `p` towards the viewer.
        ///
        /// `n` is the surface normal and `v` the direction to the viewer; both are normalized
        /// here (a zero normal gives no contribution).
        #[must_use]
        pub fn shade_light(
            model: ShadingModel,
            surface: &Surface,
            n: $v,
            v: $v,
            p: $v,
            light: &Light,
        ) -> $v {
            let n = n.normalize_or_zero();
            let v = v.normalize_or_zero();
            let inc = incident(light, p);
            let specular = match model {
                ShadingModel::Unlit => return <$v>::ZERO,
                ShadingModel::Lambert => 0.0,
                ShadingModel::Phong => phong_specular(n, inc.l, v, surface.ns),
                ShadingModel::BlinnPhong => blinn_phong_specular(n, inc.l, v, surface.ns),
            };
            let diffuse = diffuse_term(n, inc.l);
            light.radiance * inc.scale * (surface.kd * diffuse + surface.ks * specular)
        }

        /// The radiance leaving `p` towards the viewer under `ambient` (`La`) and `lights`.
        ///
        /// Unlit gives `kD + emissive`; the others `emissive + kA·La + Σ shade_light`.
        #[must_use]
        pub fn shade<'a>(
            model: ShadingModel,
            surface: &Surface,
            n: $v,
            v: $v,
            p: $v,
            ambient: $v,
            lights: impl IntoIterator<Item = &'a Light>,
        ) -> $v {
            if model == ShadingModel::Unlit {
                return surface.kd + surface.emissive;
            }
            let mut sum = surface.emissive + surface.ka * ambient;
            for light in lights {
                sum += shade_light(model, surface, n, v, p, light);
            }
            sum
        }

        /// Per-vertex (Gouraud) lighting at one vertex, split as [`LightingRate::PerVertex`]
        /// says: `diffuse` is `kA·La + Σ Li·att·spot·kD·max(N·L, 0)` and `specular` the sum
        /// of the specular terms, from `surface` as the material gives it (no texture or
        /// vertex colour; its `emissive` is not read). Unlit gives zero for both. Each is
        /// the sum [`shade`] adds up, term for term, so [`vertex_lit`] with the same base at
        /// every vertex equals `shade` there.
        #[must_use]
        pub fn vertex_light<'a>(
            model: ShadingModel,
            surface: &Surface,
            n: $v,
            v: $v,
            p: $v,
            ambient: $v,
            lights: impl IntoIterator<Item = &'a Light>,
        ) -> VertexLight {
            if model == ShadingModel::Unlit {
                return VertexLight {
                    diffuse: <$v>::ZERO,
                    specular: <$v>::ZERO,
                };
            }
            let n = n.normalize_or_zero();
            let v = v.normalize_or_zero();
            let mut out = VertexLight {
                diffuse: surface.ka * ambient,
                specular: <$v>::ZERO,
            };
            for light in lights {
                let inc = incident(light, p);
                let specular = match model {
                    ShadingModel::Phong => phong_specular(n, inc.l, v, surface.ns),
                    ShadingModel::BlinnPhong => blinn_phong_specular(n, inc.l, v, surface.ns),
                    _ => 0.0,
                };
                let arriving = light.radiance * inc.scale;
                out.diffuse += arriving * surface.kd * diffuse_term(n, inc.l);
                out.specular += arriving * surface.ks * specular;
            }
            out
        }

        /// A fragment's radiance from interpolated [`VertexLight`] sums: `emissive +
        /// base·diffuse + specular`, `base` being texture × vertex colour (linear).
        #[must_use]
        #[inline]
        pub fn vertex_lit(light: &VertexLight, base: $v, emissive: $v) -> $v {
            emissive + base * light.diffuse + light.specular
        }

        /// The light a vertex receives, as [`vertex_light`] splits it.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct VertexLight {
            /// `kA·La` plus the diffuse terms: multiplied by the fragment's base colour.
            pub diffuse: $v,
            /// The specular terms: added as they are.
            pub specular: $v,
        }

        /// The display value of a linear radiance: one exposure scale, then a clamp to
        /// [0, 1] (no tone curve). NaN becomes 0.
        #[must_use]
        #[inline]
        pub fn expose(radiance: $v, exposure: $t) -> $v {
            let x = radiance * exposure;
            <$v>::new(clamp01(x.x), clamp01(x.y), clamp01(x.z))
        }

        #[inline]
        fn clamp01(x: $t) -> $t {
            // `max` returns the non-NaN operand, so NaN maps to 0 as on the GPU's saturate.
            x.max(0.0).min(1.0)
        }
    };
}

/// The lighting model in `f64`, for the reference renderer.
// `!(x > 0.0)` is deliberate throughout: it sends NaN down the safe branch.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub mod f64 {
    use glam::DVec3;
    lighting_model!(f64, DVec3, f64);
}

/// The lighting model in `f32`, for the GPU path and `shaders/lighting.wgsl`.
// `!(x > 0.0)` is deliberate throughout: it sends NaN down the safe branch.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub mod f32 {
    use glam::Vec3;
    lighting_model!(f32, Vec3, f32);
}

#[cfg(test)]
mod tests;
