//! The runner's command line ([`RunArgs`]) and the choice of headset: `--mode auto` tries
//! OpenXR, then a desktop window where a display exists, then the mock headset, and says in
//! one line per choice why.

use std::path::PathBuf;

/// How to show the scene.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// OpenXR where a runtime answers, else a desktop window where there is a display, else
    /// the mock headset headless.
    Auto,
    /// An OpenXR headset; fails with one line saying why when there is none.
    Xr,
    /// A desktop window: the flatscreen view (keyboard and mouse are the head and right hand).
    Desktop,
    /// The scripted mock headset (or a `--replay`ed recording), images written to `--out`.
    Headless,
}

/// The command-line flags every eyelet example shares (flatten them into a clap parser).
#[derive(clap::Args, Clone, Debug, PartialEq, Eq)]
pub struct RunArgs {
    /// How to run: auto, xr, desktop or headless.
    #[arg(long, value_enum, default_value = "auto")]
    pub mode: Mode,
    /// How many frames to render; 0 runs until the window is closed or the session ends.
    #[arg(long, default_value_t = 90)]
    pub frames: u64,
    /// Where headless runs write `frame_NNNN_{left,right}.png` and `stats.json`.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Pixels per eye, `N` (square) or `WxH`; default 256 (in xr mode: the runtime's
    /// recommended size).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Records every frame's head, eye views and hand input to this file.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Replays a recording headless instead of the scripted mock (headless or auto mode).
    #[arg(long)]
    pub replay: Option<PathBuf>,
    /// The renderer's speed-against-accuracy preset: fast, balanced (the default) or exact
    /// (README, "Performance and accuracy"); unset keeps the app's own settings.
    #[arg(long)]
    pub preset: Option<eyelet_render::Preset>,
}

impl RunArgs {
    /// Headless defaults: `frames` frames of `size` pixels per eye written to `out`.
    #[must_use]
    pub fn headless(frames: u64, size: (u32, u32), out: impl Into<PathBuf>) -> Self {
        Self {
            mode: Mode::Headless,
            frames,
            out: out.into(),
            size: Some(size),
            record: None,
            replay: None,
            preset: None,
        }
    }

    /// The eye size for the mock and the window: `--size`, else 256 × 256.
    #[must_use]
    pub fn eye_size(&self) -> (u32, u32) {
        self.size.unwrap_or((256, 256))
    }
}

/// Parses `N` or `WxH` into a non-zero pixel size.
pub(crate) fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let num = |t: &str| match t.trim().parse::<u32>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!(
            "size '{s}' must be N or WxH with positive integers"
        )),
    };
    match s.split_once(['x', 'X']) {
        Some((w, h)) => Ok((num(w)?, num(h)?)),
        None => num(s).map(|n| (n, n)),
    }
}

/// Whether a desktop window could open: the display a window would use, or why there is
/// none.
pub(crate) fn display() -> Result<String, String> {
    for var in ["WAYLAND_DISPLAY", "DISPLAY"] {
        if let Ok(v) = std::env::var(var)
            && !v.is_empty()
        {
            return Ok(format!("{var}={v}"));
        }
    }
    Err("no display (DISPLAY and WAYLAND_DISPLAY are unset)".into())
}

/// Prints one line saying which way `--mode auto` went and why.
pub(crate) fn say(line: &str) {
    eprintln!("eyelet: {line}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        run: RunArgs,
    }

    #[test]
    fn size_parses_square_and_rectangular_and_refuses_zero() {
        assert_eq!(parse_size("256"), Ok((256, 256)));
        assert_eq!(parse_size("320x200"), Ok((320, 200)));
        assert!(parse_size("0").is_err());
        assert!(parse_size("12xq").is_err());
    }

    #[test]
    fn flags_parse_with_auto_as_the_default_mode() {
        let cli = Cli::parse_from(["x"]);
        assert_eq!(cli.run.mode, Mode::Auto);
        assert_eq!((cli.run.frames, cli.run.size), (90, None));
        let cli = Cli::parse_from([
            "x", "--mode", "xr", "--frames", "0", "--size", "320x240", "--record", "a.eyrec",
        ]);
        assert_eq!(cli.run.mode, Mode::Xr);
        assert_eq!(cli.run.size, Some((320, 240)));
        assert_eq!(cli.run.record, Some(PathBuf::from("a.eyrec")));
        assert!(Cli::try_parse_from(["x", "--mode", "openxr"]).is_err());
    }

    #[test]
    fn preset_parses_by_name_and_is_unset_by_default() {
        assert_eq!(Cli::parse_from(["x"]).run.preset, None);
        let cli = Cli::parse_from(["x", "--preset", "fast"]);
        assert_eq!(cli.run.preset, Some(eyelet_render::Preset::Fast));
        let Err(e) = Cli::try_parse_from(["x", "--preset", "ultra"]) else {
            panic!("--preset ultra should be refused");
        };
        assert!(e.to_string().contains("fast, balanced or exact"), "{e}");
    }

    #[test]
    fn an_apps_preset_sets_the_renderer_and_the_light_cap() {
        let mut app = crate::App::new();
        assert_eq!(
            *app.renderer_settings(),
            eyelet_render::RendererSettings::default(),
            "a new app is balanced"
        );
        app.preset(eyelet_render::Preset::Fast);
        assert_eq!(
            app.renderer_settings().lighting,
            eyelet_render::LightingRate::PerVertex
        );
        assert_eq!(
            *app.world().resource::<eyelet_scene::MaxLightsPerItem>(),
            eyelet_render::Preset::Fast.max_lights_per_item()
        );
    }
}
