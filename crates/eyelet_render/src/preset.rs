//! Named points on the measured speed-against-error front (`eyelet bench tradeoff`, README
//! "Performance and accuracy"): [`Preset::Fast`], [`Preset::Balanced`] (the default) and
//! [`Preset::Exact`]. A preset sets what the engine itself decides per frame: the lighting
//! rate, MSAA and the per-item light cap; the eye targets' size and format are the headset's
//! (its swapchain), and a mesh's tessellation is its author's.
//!
//! ```
//! use eyelet_render::{LightingRate, Preset, RendererSettings};
//!
//! let mut settings = RendererSettings::default();
//! Preset::Fast.apply(&mut settings);
//! assert_eq!(settings.lighting, LightingRate::PerVertex);
//! assert_eq!("exact".parse::<Preset>(), Ok(Preset::Exact));
//! assert_eq!(Preset::default(), Preset::Balanced);
//! ```

use std::fmt;
use std::str::FromStr;

use eyelet_scene::{LightingRate, MaxLightsPerItem};

use crate::RendererSettings;

/// A named choice of the settings that trade GPU time for accuracy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Preset {
    /// Lit per vertex, one sample, at most 8 lights per item: the fastest of the settings a
    /// preset sets (about half of balanced's GPU time over the tradeoff scenes, a sixth on
    /// the one whose items 200 lights reach; README "Presets"), at a visible cost:
    /// highlights between vertices are lost and crowded items lose their faintest lights
    /// (17–25 dB against the best reference).
    Fast,
    /// Lit per pixel, one sample, at most 64 lights per item: what the renderer does by
    /// default, at least 50 dB against the best reference on every tradeoff scene.
    #[default]
    Balanced,
    /// Lit per pixel, 4× MSAA, every light that reaches an item (up to 1,024): smooth edges
    /// and no light ever cut, for about twice balanced's GPU time.
    Exact,
}

/// The text a [`Preset`] did not parse from.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown preset {0:?}: expected fast, balanced or exact")]
pub struct UnknownPreset(pub String);

impl Preset {
    /// Every preset, fastest first.
    pub const ALL: [Preset; 3] = [Preset::Fast, Preset::Balanced, Preset::Exact];

    /// The preset's name as the command line spells it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Fast => "fast",
            Self::Balanced => "balanced",
            Self::Exact => "exact",
        }
    }

    /// Per-pixel or per-vertex lighting.
    #[must_use]
    pub const fn lighting(self) -> LightingRate {
        match self {
            Self::Fast => LightingRate::PerVertex,
            Self::Balanced | Self::Exact => LightingRate::PerPixel,
        }
    }

    /// Samples per pixel.
    #[must_use]
    pub const fn sample_count(self) -> u32 {
        match self {
            Self::Fast | Self::Balanced => 1,
            Self::Exact => 4,
        }
    }

    /// The most lights one draw item is shaded with (the gather resource).
    #[must_use]
    pub const fn max_lights_per_item(self) -> MaxLightsPerItem {
        match self {
            Self::Fast => MaxLightsPerItem(8),
            Self::Balanced => MaxLightsPerItem(64),
            Self::Exact => MaxLightsPerItem(1024),
        }
    }

    /// Sets the preset's fields of `settings`, keeping the rest (clear colour, stereo mode,
    /// waiting for the GPU).
    pub fn apply(self, settings: &mut RendererSettings) {
        settings.lighting = self.lighting();
        settings.sample_count = self.sample_count();
    }

    /// `base` with the preset applied.
    #[must_use]
    pub fn settings(self, base: RendererSettings) -> RendererSettings {
        let mut s = base;
        self.apply(&mut s);
        s
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = UnknownPreset;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| UnknownPreset(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balanced_is_the_default_and_the_renderers_default_settings() {
        assert_eq!(Preset::default(), Preset::Balanced);
        let d = RendererSettings::default();
        assert_eq!(
            Preset::Balanced.settings(d),
            d,
            "balanced changes no default"
        );
        assert_eq!(
            Preset::Balanced.max_lights_per_item(),
            MaxLightsPerItem::default(),
            "balanced keeps the default light cap"
        );
    }

    #[test]
    fn presets_map_to_their_settings_and_keep_the_rest() {
        let base = RendererSettings {
            clear_color: glam::DVec4::new(0.1, 0.2, 0.3, 1.0),
            stereo: crate::StereoMode::TwoPass,
            ..RendererSettings::default()
        };
        let fast = Preset::Fast.settings(base);
        assert_eq!(
            (fast.lighting, fast.sample_count),
            (LightingRate::PerVertex, 1)
        );
        let exact = Preset::Exact.settings(base);
        assert_eq!(
            (exact.lighting, exact.sample_count),
            (LightingRate::PerPixel, 4)
        );
        for p in Preset::ALL {
            let s = p.settings(base);
            assert_eq!(
                (s.clear_color, s.stereo),
                (base.clear_color, base.stereo),
                "{p}"
            );
        }
        let caps: Vec<u32> = Preset::ALL
            .iter()
            .map(|p| p.max_lights_per_item().0)
            .collect();
        assert!(caps.windows(2).all(|w| w[0] < w[1]), "{caps:?}");
    }

    #[test]
    fn presets_parse_from_their_names_and_refuse_others() {
        for p in Preset::ALL {
            assert_eq!(p.name().parse(), Ok(p));
            assert_eq!(p.name().to_uppercase().parse(), Ok(p));
        }
        let e = "quick".parse::<Preset>().unwrap_err();
        assert!(e.to_string().contains("fast, balanced or exact"), "{e}");
    }
}
