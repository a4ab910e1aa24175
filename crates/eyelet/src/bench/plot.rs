//! The suites' PNG plots (plotters, bitmap backend): ratio bars on a log scale and log-log
//! curves. Labels need a TrueType font, found at run time as `examples/bench_report.rs`
//! finds one; without one the plot is drawn without text.

use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::BenchError;

/// Where Debian, Fedora and Arch keep a sans-serif TrueType font.
const FONTS: [&str; 5] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
];

/// Whether a font was registered for plotters' "sans-serif" (tried once per process).
fn has_font() -> bool {
    static FONT: OnceLock<bool> = OnceLock::new();
    *FONT.get_or_init(|| {
        FONTS.iter().any(|path| {
            std::fs::read(path).is_ok_and(|bytes| {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
            })
        })
    })
}

fn plot_error(path: &Path, e: impl std::fmt::Display) -> BenchError {
    BenchError::Plot {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// One bar: its label, its ratio, and a whisker (low, high).
pub struct Bar {
    /// Shown left of the bar.
    pub label: String,
    /// The ratio (1 = as fast as the baseline).
    pub ratio: f64,
    /// The whisker's ends.
    pub spread: (f64, f64),
    /// Colour index: 0 blue, 1 orange, 2 grey.
    pub color: usize,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(40, 100, 200),
    RGBColor(230, 120, 30),
    RGBColor(150, 150, 150),
    RGBColor(40, 160, 80),
    RGBColor(140, 60, 170),
    RGBColor(200, 40, 40),
    RGBColor(20, 170, 190),
    RGBColor(120, 80, 30),
];

/// Horizontal bars from 1 to each ratio on a log scale, the first at the top.
pub fn bars(path: &Path, title: &str, bars: &[Bar]) -> Result<(), BenchError> {
    let bars: Vec<&Bar> = bars.iter().filter(|b| b.ratio.is_finite()).collect();
    let n = bars.len().max(1);
    let text = has_font();
    let lo = bars
        .iter()
        .map(|b| b.spread.0.min(b.ratio))
        .fold(0.8f64, f64::min)
        * 0.8;
    let hi = bars
        .iter()
        .map(|b| b.spread.1.max(b.ratio))
        .fold(1.25f64, f64::max)
        * 1.4;
    let root = BitMapBackend::new(path, (1100, 80 + 24 * n as u32)).into_drawing_area();
    let e = |e| plot_error(path, e);
    root.fill(&WHITE).map_err(e)?;
    let mut builder = ChartBuilder::on(&root);
    builder.margin(10);
    if text {
        builder
            .caption(title, ("sans-serif", 16))
            .x_label_area_size(28)
            .y_label_area_size(380);
    }
    let mut chart = builder
        .build_cartesian_2d((lo..hi).log_scale(), (0..n).into_segmented())
        .map_err(e)?;
    let seg = |i: usize| n - 1 - i;
    if text {
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(n)
            .y_label_formatter(&|v| match v {
                SegmentValue::CenterOf(s) if *s < bars.len() => bars[n - 1 - *s].label.clone(),
                _ => String::new(),
            })
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
    }
    chart
        .draw_series(bars.iter().enumerate().map(|(i, b)| {
            let mut r = Rectangle::new(
                [
                    (1.0, SegmentValue::Exact(seg(i))),
                    (b.ratio, SegmentValue::Exact(seg(i) + 1)),
                ],
                COLORS[b.color % COLORS.len()].filled(),
            );
            r.set_margin(4, 4, 0, 0);
            r
        }))
        .map_err(e)?;
    chart
        .draw_series(bars.iter().enumerate().map(|(i, b)| {
            PathElement::new(
                [
                    (b.spread.0, SegmentValue::CenterOf(seg(i))),
                    (b.spread.1, SegmentValue::CenterOf(seg(i))),
                ],
                BLACK.stroke_width(2),
            )
        }))
        .map_err(e)?;
    chart
        .draw_series(std::iter::once(PathElement::new(
            [(1.0, SegmentValue::Exact(0)), (1.0, SegmentValue::Last)],
            BLACK.stroke_width(1),
        )))
        .map_err(e)?;
    if text {
        chart
            .draw_series(bars.iter().enumerate().map(|(i, b)| {
                Text::new(
                    format!("{:.2}", b.ratio),
                    (
                        b.spread.1.max(b.ratio) * 1.03,
                        SegmentValue::CenterOf(seg(i)),
                    ),
                    ("sans-serif", 12),
                )
            }))
            .map_err(e)?;
    }
    root.present().map_err(e)
}

/// A named curve of (x, y) points; `dashed` draws it thinner.
pub struct Curve {
    /// The legend's name.
    pub name: String,
    /// The points, x ascending.
    pub points: Vec<(f64, f64)>,
    /// Colour index.
    pub color: usize,
    /// Drawn thin with hollow markers.
    pub dashed: bool,
}

/// Curves on log-log axes, with a legend.
pub fn loglog(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    curves: &[Curve],
) -> Result<(), BenchError> {
    let e = |e| plot_error(path, e);
    let pts = || {
        curves
            .iter()
            .flat_map(|c| c.points.iter())
            .filter(|(x, y)| *x > 0.0 && *y > 0.0 && y.is_finite())
    };
    let (x0, x1) = pts().fold((f64::MAX, f64::MIN), |(a, b), (x, _)| {
        (a.min(*x), b.max(*x))
    });
    let (y0, y1) = pts().fold((f64::MAX, f64::MIN), |(a, b), (_, y)| {
        (a.min(*y), b.max(*y))
    });
    let (x0, x1) = if x0 < x1 {
        (x0 / 1.5, x1 * 1.5)
    } else {
        (1.0, 10.0)
    };
    let (y0, y1) = if y0 <= y1 {
        (y0 / 2.0, y1 * 2.0)
    } else {
        (1.0, 10.0)
    };
    let text = has_font();
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut builder = ChartBuilder::on(&root);
    builder.margin(14);
    if text {
        builder
            .caption(title, ("sans-serif", 16))
            .x_label_area_size(40)
            .y_label_area_size(70);
    }
    let mut chart = builder
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(e)?;
    if text {
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
    }
    for c in curves {
        let color = COLORS[c.color % COLORS.len()];
        let width = if c.dashed { 1 } else { 2 };
        let points: Vec<(f64, f64)> = c
            .points
            .iter()
            .copied()
            .filter(|(x, y)| *x > 0.0 && *y > 0.0 && y.is_finite())
            .collect();
        let series = chart
            .draw_series(std::iter::once(PathElement::new(
                points.clone(),
                color.stroke_width(width),
            )))
            .map_err(e)?;
        if text {
            series.label(c.name.clone()).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 18, y)], color.stroke_width(width))
            });
        }
        let filled = !c.dashed;
        chart
            .draw_series(points.into_iter().map(|p| {
                let style = if filled {
                    color.filled()
                } else {
                    color.stroke_width(1)
                };
                Circle::new(p, 4, style)
            }))
            .map_err(e)?;
    }
    if text {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(e)?;
    }
    root.present().map_err(e)
}

/// One point of a scatter plot.
pub struct Dot {
    /// x (drawn on a log scale).
    pub x: f64,
    /// y (linear).
    pub y: f64,
    /// A label drawn beside it (empty for none).
    pub label: String,
    /// Drawn large, in orange, with its label in bold: a named point (a preset).
    pub marked: bool,
    /// On the front: joined by the front's line.
    pub front: bool,
}

/// Points on a log-x, linear-y plane, the front's points joined by a line (in x order),
/// marked points large and labelled.
pub fn front(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    dots: &[Dot],
) -> Result<(), BenchError> {
    let e = |e| plot_error(path, e);
    let finite: Vec<&Dot> = dots
        .iter()
        .filter(|d| d.x > 0.0 && d.x.is_finite() && d.y.is_finite())
        .collect();
    let (x0, x1) = finite
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), d| (a.min(d.x), b.max(d.x)));
    let (y0, y1) = finite
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), d| (a.min(d.y), b.max(d.y)));
    let (x0, x1) = if x0 < x1 {
        (x0 / 1.2, x1 * 1.2)
    } else {
        (0.5, 2.0)
    };
    let (y0, y1) = if y0 < y1 {
        (y0 - 2.0, y1 + 2.0)
    } else {
        (0.0, 60.0)
    };
    let text = has_font();
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut builder = ChartBuilder::on(&root);
    builder.margin(14);
    if text {
        builder
            .caption(title, ("sans-serif", 16))
            .x_label_area_size(40)
            .y_label_area_size(60);
    }
    let mut chart = builder
        .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
        .map_err(e)?;
    if text {
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
    }
    let mut line: Vec<(f64, f64)> = finite
        .iter()
        .filter(|d| d.front)
        .map(|d| (d.x, d.y))
        .collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(std::iter::once(PathElement::new(
            line,
            COLORS[3].stroke_width(2),
        )))
        .map_err(e)?;
    for d in &finite {
        let (color, size) = if d.marked {
            (COLORS[1], 7)
        } else if d.front {
            (COLORS[3], 4)
        } else {
            (COLORS[0], 4)
        };
        chart
            .draw_series(std::iter::once(Circle::new(
                (d.x, d.y),
                size,
                color.filled(),
            )))
            .map_err(e)?;
        if text && !d.label.is_empty() {
            let font = if d.marked {
                ("sans-serif", 13).into_font().style(FontStyle::Bold)
            } else {
                ("sans-serif", 11).into_font()
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    d.label.clone(),
                    (d.x * 1.015, d.y + 0.3),
                    font,
                )))
                .map_err(e)?;
        }
    }
    root.present().map_err(e)
}
