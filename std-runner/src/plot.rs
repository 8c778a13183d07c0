//! Small PNG line plots, colour maps of fields and slice pictures of the silo (PNG and
//! animated GIF), built on `plotters`' bitmap backend.
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary
//! (`assets/DejaVuSans.ttf`, licence in `assets/DejaVuSans-LICENSE.txt`), so no system
//! font library is needed.

// Figures only: every float here sets where a pixel goes, never a number the runner
// writes (std-runner/clippy.toml).
#![allow(clippy::disallowed_methods)]

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

/// Width of every plot, in pixels.
const WIDTH: u32 = 900;
/// Height of every plot, in pixels.
const HEIGHT: u32 = 600;

/// DejaVu Sans, embedded so that text renders without any system font library.
static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Line colours, cycled through in order (Tableau 10).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of the shaded x-intervals (a light blue-grey band).
const SHADE: RGBColor = RGBColor(218, 228, 242);

/// One named set of `(x, y)` points.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Name shown in the legend (an empty label gets no legend entry).
    pub label: String,
    /// The points, in drawing order; points with a NaN or infinite coordinate are skipped.
    pub points: Vec<(f64, f64)>,
}

/// Everything [`line_plot`] draws.
#[derive(Debug, Clone, Copy)]
pub struct LinePlot<'a> {
    /// Caption above the plot.
    pub title: &'a str,
    /// Description of the x axis.
    pub x_label: &'a str,
    /// Description of the y axis.
    pub y_label: &'a str,
    /// Drawn as lines, each its own colour, with a legend entry.
    pub series: &'a [Series],
    /// Drawn as points, each set its own colour, with a legend entry (may be empty).
    pub markers: &'a [Series],
    /// x-intervals `(start, end)` drawn as light background bands (e.g. flowing intervals).
    pub shaded_x: &'a [(f64, f64)],
}

/// A figure that could not be drawn or written (shown as `plot PATH: cause`).
#[derive(Clone, Debug, PartialEq)]
pub struct PlotError {
    /// The image file.
    pub path: std::path::PathBuf,
    /// What the plotting library (or the data) said.
    pub message: String,
}

impl PlotError {
    fn new(path: &Path, cause: &dyn std::fmt::Display) -> PlotError {
        PlotError {
            path: path.to_path_buf(),
            message: cause.to_string(),
        }
    }
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plot {}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for PlotError {}

/// Write the image `path` through `draw`, which draws it into the file it is given: a
/// temporary beside `path`, renamed over it once complete ([`crate::io::write_through_temporary`]),
/// so a failed figure (a full disk, a folder in the way) leaves no partial image. The
/// drawing is dropped (and with it the backend, which may write on drop) before the
/// rename or the removal of the temporary. The image's folder is created first; a folder
/// that cannot be (a file where it must be) is this image's error too.
fn image_file(
    path: &Path,
    draw: impl FnOnce(&Path) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| PlotError::new(path, &e))?;
    }
    crate::io::write_through_temporary(path, draw, |e| PlotError::new(path, &e))
}

/// Registers the embedded font as "sans-serif" (once per process).
fn ensure_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS)
                .map_err(|_| "the embedded font DejaVuSans.ttf is invalid".to_string())
        })
        .clone()
}

/// The finite points of `series`.
fn finite_points(series: &Series) -> Vec<(f64, f64)> {
    series
        .points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect()
}

/// The finite shaded intervals, each ordered `(low, high)`.
fn finite_intervals(intervals: &[(f64, f64)]) -> Vec<(f64, f64)> {
    intervals
        .iter()
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|&(a, b)| (a.min(b), a.max(b)))
        .collect()
}

/// An axis range covering `values` with a 5 % margin on each side; `0..1` when there
/// are none, a window of at least +-0.5 when all are (nearly) equal.
fn axis_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo > hi {
        return 0.0..1.0;
    }
    // Clamp so that neither the span nor the margins can overflow.
    let (lo, hi) = (lo.max(-f64::MAX / 4.0), hi.min(f64::MAX / 4.0));
    let scale = lo.abs().max(hi.abs());
    let margin = if hi - lo > scale * 1e-12 {
        (hi - lo) * 0.05
    } else {
        (scale * 0.05).max(0.5)
    };
    (lo - margin)..(hi + margin)
}

/// A series' label with its finite points.
type Finite<'a> = (&'a str, Vec<(f64, f64)>);

/// The plot corner whose legend box (`size`, as fractions of the plotting area) would
/// hide the least data: lines are sampled along their segments, markers count as is.
/// Ties go to upper right, upper left, lower left, lower right, in that order.
fn legend_corner(
    lines: &[Finite],
    markers: &[Finite],
    x: &Range<f64>,
    y: &Range<f64>,
    size: (f64, f64),
) -> SeriesLabelPosition {
    // Plot coordinates as fractions of the plotting area, (0, 0) at the lower left.
    let unit = |(px, py): (f64, f64)| {
        (
            (px - x.start) / (x.end - x.start),
            (py - y.start) / (y.end - y.start),
        )
    };
    let mut samples: Vec<(f64, f64)> = markers
        .iter()
        .flat_map(|(_, p)| p.iter().map(|&q| unit(q)))
        .collect();
    for (_, p) in lines {
        samples.extend(p.first().map(|&q| unit(q)));
        for w in p.windows(2) {
            let (a, b) = (unit(w[0]), unit(w[1]));
            let len = (b.0 - a.0).hypot(b.1 - a.1);
            // Sample about every 1 % of the plot (NaN-safe: `clamp` keeps NaN, `as` maps it to 0).
            let steps = ((len * 100.0).ceil().clamp(1.0, 1000.0) as u32).max(1);
            for k in 1..=steps {
                let f = f64::from(k) / f64::from(steps);
                samples.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
            }
        }
    }
    // The box plus a small gap, anchored at each corner.
    let (w, h) = (size.0 + 0.03, size.1 + 0.03);
    let corners = [
        (
            SeriesLabelPosition::UpperRight,
            (1.0 - w, 1.0),
            (1.0 - h, 1.0),
        ),
        (SeriesLabelPosition::UpperLeft, (0.0, w), (1.0 - h, 1.0)),
        (SeriesLabelPosition::LowerLeft, (0.0, w), (0.0, h)),
        (SeriesLabelPosition::LowerRight, (1.0 - w, 1.0), (0.0, h)),
    ];
    let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
    for (pos, xs, ys) in corners {
        let hidden = samples
            .iter()
            .filter(|(u, v)| (xs.0..=xs.1).contains(u) && (ys.0..=ys.1).contains(v))
            .count();
        if hidden < best.1 {
            best = (pos, hidden);
        }
    }
    best.0
}

/// Draws `plot` as a 900x600 PNG at `path` (which should end in `.png`).
///
/// The axis ranges cover all finite points (and the shaded intervals) with a small
/// margin; empty series, a single point and all-equal values are fine.
///
/// # Errors
/// A message naming `path` when the image cannot be drawn or written.
pub fn line_plot(path: &Path, plot: &LinePlot) -> Result<(), PlotError> {
    line_plot_with_error_bars(path, plot, &[], false)
}

/// [`line_plot`] with vertical error bars on the markers: `errors[i][k]` is the
/// half-height of the bar of point k of marker set i (missing, NaN or ≤ 0: no bar). The
/// y range covers the bars. `paired`: marker set i takes the colour of line series i
/// (data and its fit in one colour; give a line series an empty label and no points to
/// keep the pairing where a set has no line), instead of the colours after the lines'.
///
/// # Errors
/// A message naming `path` when the image cannot be drawn or written.
pub fn line_plot_with_error_bars(
    path: &Path,
    plot: &LinePlot,
    errors: &[Vec<f64>],
    paired: bool,
) -> Result<(), PlotError> {
    image_file(path, |file| {
        draw_line_plot(path, file, plot, errors, paired)
    })
}

/// [`line_plot_with_error_bars`] drawn into `file` (errors name `path`).
fn draw_line_plot(
    path: &Path,
    file: &Path,
    plot: &LinePlot,
    errors: &[Vec<f64>],
    paired: bool,
) -> Result<(), PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError::new(path, e);
    ensure_font().map_err(|e| fail(&e))?;

    let lines: Vec<Finite> = plot
        .series
        .iter()
        .map(|s| (s.label.as_str(), finite_points(s)))
        .collect();
    let points: Vec<Finite> = plot
        .markers
        .iter()
        .map(|s| (s.label.as_str(), finite_points(s)))
        .collect();
    // (x, low, high) of every bar, per marker set.
    let bars: Vec<Vec<(f64, f64, f64)>> = plot
        .markers
        .iter()
        .enumerate()
        .map(|(i, s)| {
            s.points
                .iter()
                .enumerate()
                .filter_map(|(k, &(x, y))| {
                    let e = *errors.get(i)?.get(k)?;
                    (x.is_finite() && y.is_finite() && e.is_finite() && e > 0.0).then_some((
                        x,
                        y - e,
                        y + e,
                    ))
                })
                .collect()
        })
        .collect();
    let bands = finite_intervals(plot.shaded_x);

    let all = || lines.iter().chain(&points).flat_map(|(_, p)| p.iter());
    let x_range = axis_range(
        all()
            .map(|p| p.0)
            .chain(bands.iter().flat_map(|&(a, b)| [a, b])),
    );
    let y_range = axis_range(
        all()
            .map(|p| p.1)
            .chain(bars.iter().flatten().flat_map(|b| [b.1, b.2])),
    );

    let root = BitMapBackend::new(file, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(plot.title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(56)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.clone(), y_range.clone())
        .map_err(|e| fail(&e))?;

    // Bands first, so that the grid and the data lie on top of them.
    chart
        .draw_series(
            bands.iter().map(|&(a, b)| {
                Rectangle::new([(a, y_range.start), (b, y_range.end)], SHADE.filled())
            }),
        )
        .map_err(|e| fail(&e))?;

    chart
        .configure_mesh()
        .x_desc(plot.x_label)
        .y_desc(plot.y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()
        .map_err(|e| fail(&e))?;

    let mut labelled = false;
    for (i, (label, pts)) in lines.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let style = colour.stroke_width(2);
        let anno = chart
            .draw_series(LineSeries::new(pts.iter().copied(), style))
            .map_err(|e| fail(&e))?;
        if !label.is_empty() {
            labelled = true;
            anno.label(*label).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
        // A lone point makes no line: show it as a dot.
        if pts.len() == 1 {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(|e| fail(&e))?;
        }
    }
    for (i, (label, pts)) in points.iter().enumerate() {
        let colour = PALETTE[(if paired { i } else { lines.len() + i }) % PALETTE.len()];
        // Bars first, the points on top; caps 1 % of the x range wide.
        let cap = 0.01 * (x_range.end - x_range.start);
        for &(x, lo, hi) in &bars[i] {
            let style = colour.stroke_width(2);
            for seg in [
                [(x, lo), (x, hi)],
                [(x - cap, lo), (x + cap, lo)],
                [(x - cap, hi), (x + cap, hi)],
            ] {
                chart
                    .draw_series(LineSeries::new(seg, style))
                    .map_err(|e| fail(&e))?;
            }
        }
        let anno = chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(|e| fail(&e))?;
        if !label.is_empty() {
            labelled = true;
            anno.label(*label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        }
    }

    if labelled {
        let rows: Vec<&str> = lines
            .iter()
            .chain(&points)
            .map(|(label, _)| *label)
            .filter(|label| !label.is_empty())
            .collect();
        let (area_w, area_h) = chart.plotting_area().dim_in_pixel();
        // Rough size of the legend box (15 px DejaVu Sans: ~8.5 px a character,
        // 18 px a row; 30 px sample area and 10 px margins, as plotters lays it out).
        let chars = rows.iter().map(|l| l.chars().count()).max().unwrap_or(0);
        let box_w = (50.0 + 8.5 * chars as f64) / f64::from(area_w.max(1));
        let box_h = (20.0 + 18.0 * rows.len() as f64) / f64::from(area_h.max(1));
        let position = legend_corner(&lines, &points, &x_range, &y_range, (box_w, box_h));
        chart
            .configure_series_labels()
            .position(position)
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(|e| fail(&e))?;
    }

    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

/// Colour maps of [`field_map`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColourMap {
    /// Perceptually uniform, dark blue → green → yellow (matplotlib's viridis), for
    /// magnitudes.
    Viridis,
    /// Diverging blue → grey → red (Moreland's cool-warm), for signed fields; the
    /// colour range is made symmetric about 0.
    CoolWarm,
}

/// Anchors of viridis at t = 0, 0.1, ..., 1.
const VIRIDIS: [(u8, u8, u8); 11] = [
    (68, 1, 84),
    (72, 36, 117),
    (65, 68, 135),
    (53, 95, 141),
    (42, 120, 142),
    (33, 145, 140),
    (34, 168, 132),
    (68, 191, 112),
    (122, 209, 81),
    (189, 223, 38),
    (253, 231, 37),
];

/// Anchors of cool-warm at t = 0, 0.25, 0.5, 0.75, 1.
const COOL_WARM: [(u8, u8, u8); 5] = [
    (59, 76, 192),
    (141, 176, 254),
    (221, 221, 221),
    (244, 154, 123),
    (180, 4, 38),
];

/// Colour of points with no data in a map (the background).
const NO_DATA: RGBColor = RGBColor(255, 255, 255);

/// The colour of `t` ∈ [0, 1] (clamped; NaN gives the no-data grey) in `map`, by
/// linear interpolation between the map's anchors.
pub fn colour(map: ColourMap, t: f64) -> RGBColor {
    if t.is_nan() {
        return NO_DATA;
    }
    let anchors: &[(u8, u8, u8)] = match map {
        ColourMap::Viridis => &VIRIDIS,
        ColourMap::CoolWarm => &COOL_WARM,
    };
    let x = t.clamp(0.0, 1.0) * (anchors.len() - 1) as f64;
    let k = (x.floor() as usize).min(anchors.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (anchors[k], anchors[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Everything [`field_map`] draws.
pub struct FieldMap<'a> {
    /// Caption above the map.
    pub title: &'a str,
    /// Description of the x axis.
    pub x_label: &'a str,
    /// Description of the y axis.
    pub y_label: &'a str,
    /// Description of the colour bar (quantity and unit).
    pub bar_label: &'a str,
    /// Data range shown along x.
    pub x_range: (f64, f64),
    /// Data range shown along y.
    pub y_range: (f64, f64),
    /// The field at a data point (NaN: no data, drawn light grey).
    pub value: &'a dyn Fn(f64, f64) -> f64,
    /// Colour range; `None`: the range of the finite values drawn.
    pub value_range: Option<(f64, f64)>,
    /// Colour map.
    pub colour_map: ColourMap,
    /// Colour by log₁₀ of the value (values ≤ 0 show no data); the bar is labelled in
    /// the values themselves.
    pub log_scale: bool,
    /// Streamlines (data coordinates, in the flow's direction), drawn white with an
    /// arrow head halfway.
    pub streamlines: &'a [Vec<(f64, f64)>],
    /// Solid black polylines (walls).
    pub outlines: &'a [Vec<(f64, f64)>],
    /// Dashed black polylines (regions).
    pub dashed: &'a [Vec<(f64, f64)>],
}

/// Draws `map` as a PNG at `path`: the field as an image with equal scales on both
/// axes (about 720 px high), axes with ticks, and a colour bar with its label.
///
/// # Errors
/// A message naming `path` when the image cannot be drawn or written.
pub fn field_map(path: &Path, map: &FieldMap) -> Result<(), PlotError> {
    image_file(path, |file| draw_field_map(path, file, map))
}

/// [`field_map`] drawn into `file` (errors name `path`).
fn draw_field_map(path: &Path, file: &Path, map: &FieldMap) -> Result<(), PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError::new(path, e);
    ensure_font().map_err(|e| fail(&e))?;
    let (x0, x1) = map.x_range;
    let (y0, y1) = map.y_range;
    if !(x1 > x0 && y1 > y0) {
        return Err(fail(&"empty data range"));
    }
    let plot_h: u32 = 720;
    let plot_w = ((f64::from(plot_h) * (x1 - x0) / (y1 - y0)).round() as u32).clamp(240, 1400);
    // Room for the caption (DejaVu Sans at 20 px: about 10.5 px a character); what the
    // caption needs beyond the map goes to the side margins so the scales stay equal.
    let title_w = (10.5 * map.title.chars().count() as f64) as u32 + 40;
    let left_w = (plot_w + 70 + 30).max(title_w);
    let extra = left_w - (plot_w + 70 + 30);
    let bar_w = 150u32;
    let size = (left_w + bar_w, plot_h + 40 + 56 + 30);
    // The field at every pixel centre of the plotting area, then the colour range.
    let root = BitMapBackend::new(file, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let (left, right) = root.split_horizontally(left_w);
    let mut chart = ChartBuilder::on(&left)
        .caption(map.title, ("sans-serif", 20))
        .margin(15)
        .margin_left(15 + extra / 2)
        .margin_right(15 + extra - extra / 2)
        .x_label_area_size(56)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| fail(&e))?;
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (w, h) = ((px.end - px.start).max(1), (py.end - py.start).max(1));
    let values = sample_pixels(map, w, h);
    let (lo, hi) = colour_range(map, &values);
    let screen = root.use_screen_coord();
    for j in 0..h {
        for i in 0..w {
            let v = values[(j * w + i) as usize];
            let c = colour(map.colour_map, (v - lo) / (hi - lo));
            screen
                .draw_pixel((px.start + i, py.start + j), &c)
                .map_err(|e| fail(&e))?;
        }
    }
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(map.x_label)
        .y_desc(map.y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(|e| fail(&e))?;
    draw_lines(&mut chart, map).map_err(|e| fail(&e))?;
    draw_colour_bar(&right, py, (lo, hi), map).map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

/// The map's value (log₁₀ with `log_scale`; NaN where undefined) at the centre of every
/// pixel of a `w` × `h` plotting area, row by row from the top.
fn sample_pixels(map: &FieldMap, w: i32, h: i32) -> Vec<f64> {
    let (x0, x1) = map.x_range;
    let (y0, y1) = map.y_range;
    let mut values = Vec::with_capacity((w * h) as usize);
    for j in 0..h {
        let y = y1 - (f64::from(j) + 0.5) / f64::from(h) * (y1 - y0);
        for i in 0..w {
            let x = x0 + (f64::from(i) + 0.5) / f64::from(w) * (x1 - x0);
            let v = (map.value)(x, y);
            values.push(if map.log_scale {
                if v > 0.0 {
                    v.log10()
                } else {
                    f64::NAN
                }
            } else {
                v
            });
        }
    }
    values
}

/// The colour scale's (low, high): the map's `value_range` or the sampled values' range,
/// symmetric about 0 for the diverging map, widened when empty.
fn colour_range(map: &FieldMap, values: &[f64]) -> (f64, f64) {
    let range = map.value_range.map(|(a, b)| {
        if map.log_scale {
            (
                a.max(f64::MIN_POSITIVE).log10(),
                b.max(f64::MIN_POSITIVE).log10(),
            )
        } else {
            (a, b)
        }
    });
    let (lo, hi) = range.unwrap_or_else(|| {
        let r = values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if r.0 > r.1 {
            (0.0, 1.0)
        } else {
            r
        }
    });
    let (lo, hi) = match map.colour_map {
        ColourMap::CoolWarm => {
            let m = lo.abs().max(hi.abs());
            (-m, m)
        }
        ColourMap::Viridis => (lo, hi),
    };
    if hi > lo {
        (lo, hi)
    } else {
        (
            lo - 0.5 * lo.abs().max(1e-12),
            hi + 0.5 * hi.abs().max(1e-12),
        )
    }
}

type MapChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// Streamlines (white, an arrow head at the middle), outlines (black) and dashed lines.
fn draw_lines(chart: &mut MapChart, map: &FieldMap) -> Result<(), DrawError> {
    let (y0, y1) = map.y_range;
    for line in map.streamlines {
        chart.draw_series(LineSeries::new(line.iter().copied(), WHITE.stroke_width(1)))?;
        // Arrow head at the middle, 1.2 % of the height long.
        if line.len() >= 3 {
            let m = line.len() / 2;
            let (a, b) = (line[m - 1], line[m]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = (dx * dx + dy * dy).sqrt();
            if len > 0.0 {
                let s = 0.012 * (y1 - y0);
                let (ux, uy) = (dx / len * s, dy / len * s);
                let head = vec![
                    (b.0 - ux - 0.5 * uy, b.1 - uy + 0.5 * ux),
                    b,
                    (b.0 - ux + 0.5 * uy, b.1 - uy - 0.5 * ux),
                ];
                chart.draw_series(LineSeries::new(head, WHITE.stroke_width(2)))?;
            }
        }
    }
    for line in map.outlines {
        chart.draw_series(LineSeries::new(line.iter().copied(), BLACK.stroke_width(3)))?;
    }
    for line in map.dashed {
        chart.draw_series(DashedLineSeries::new(
            line.iter().copied(),
            6,
            4,
            BLACK.stroke_width(2),
        ))?;
    }
    Ok(())
}

/// The colour bar in `right`, as tall as the plotting area (pixel rows `py`), over
/// `(lo, hi)`.
fn draw_colour_bar(
    right: &DrawingArea<BitMapBackend, Shift>,
    py: std::ops::Range<i32>,
    (lo, hi): (f64, f64),
    map: &FieldMap,
) -> Result<(), DrawError> {
    let top = (py.start - right.get_base_pixel().1).max(0) as u32;
    let bottom =
        (right.dim_in_pixel().1 as i32 - (py.end - right.get_base_pixel().1)).max(0) as u32;
    let mut bar = ChartBuilder::on(right)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_left(8)
        .margin_right(8)
        .set_label_area_size(LabelAreaPosition::Right, 100)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    let strips = 256;
    bar.draw_series((0..strips).map(|k| {
        let a = lo + (hi - lo) * k as f64 / strips as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / strips as f64;
        let c = colour(map.colour_map, (k as f64 + 0.5) / strips as f64);
        Rectangle::new([(0.0, a), (1.0, b)], c.filled())
    }))?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(map.bar_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .y_label_formatter(&|v| {
            if map.log_scale {
                format_log_tick(*v)
            } else {
                format_tick(*v, hi - lo)
            }
        })
        .draw()?;
    Ok(())
}

/// The label of the log₁₀ tick `v`: 10^v with two significant digits.
fn format_log_tick(v: f64) -> String {
    let x = 10f64.powf(v);
    let mag = v.floor();
    if !(-4.0..5.0).contains(&mag) {
        format!("{x:.1e}")
    } else {
        let decimals = (1.0 - mag).clamp(0.0, 6.0) as usize;
        format!("{x:.decimals$}")
    }
}

/// A tick label with as many decimals as the span needs (scientific when tiny or huge).
fn format_tick(v: f64, span: f64) -> String {
    let mag = span.abs().max(1e-300).log10().floor();
    if !(-3.0..5.0).contains(&mag) {
        format!("{v:.1e}")
    } else {
        let decimals = (1.0 - mag).clamp(0.0, 6.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// A particle cut by the plane of a [`SlicePicture`]: the circle where the plane cuts
/// the sphere (centre in the plane, radius √(r² − y²) for a centre at distance y from
/// it) and the particle's speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    /// Horizontal coordinate in the plane, m.
    pub x: f64,
    /// Height, m.
    pub z: f64,
    /// Radius of the cut circle, m.
    pub radius: f64,
    /// Speed |v|, m/s.
    pub speed: f64,
}

/// A vertical slice through the silo's axis: the cut particles to scale, coloured by
/// speed, the walls and the orifice.
#[derive(Clone, Debug)]
pub struct SlicePicture<'a> {
    /// Caption above the picture.
    pub title: &'a str,
    /// The particles the plane cuts.
    pub discs: &'a [Disc],
    /// The silo's radius R_c, m: the side walls at x = ±R_c.
    pub silo_radius: f64,
    /// Where the plane crosses the orifice along the bottom, (x_left, x_right), m.
    pub orifice: Option<(f64, f64)>,
    /// Whether the plug closes the orifice (drawn grey across it).
    pub plugged: bool,
    /// Other walls where the plane cuts them, as segments ((x, z), (x, z)), m: a cone's
    /// two generatrices.
    pub segments: &'a [[(f64, f64); 2]],
    /// Heights shown, m (the bottom at z = 0).
    pub z_range: (f64, f64),
    /// Top of the colour scale, m/s (0 at the bottom).
    pub speed_max: f64,
}

/// Largest plotting-area height of a slice picture, pixels.
const SLICE_PLOT_H: u32 = 640;
/// Largest plotting-area width of a slice picture, pixels.
const SLICE_PLOT_W: u32 = 1400;
/// Height of a slice picture's caption band, pixels.
const SLICE_TITLE_H: u32 = 40;

/// The plotting area (w, h) of `pic`, pixels: the scales of both axes equal, at most
/// `SLICE_PLOT_W` × `SLICE_PLOT_H`.
fn slice_plot_area(pic: &SlicePicture) -> (u32, u32) {
    let (z0, z1) = pic.z_range;
    let aspect = 2.2 * pic.silo_radius / (z1 - z0).max(1e-12);
    let w = f64::from(SLICE_PLOT_H) * aspect;
    if w <= f64::from(SLICE_PLOT_W) {
        ((w.round() as u32).max(1), SLICE_PLOT_H)
    } else {
        let h = f64::from(SLICE_PLOT_W) / aspect;
        (SLICE_PLOT_W, (h.round() as u32).max(1))
    }
}

/// The image size of `pic`: the plotting area, the axes, the caption band and the colour bar.
pub fn slice_size(pic: &SlicePicture) -> (u32, u32) {
    let (w, h) = slice_plot_area(pic);
    let title_w = (10.5 * pic.title.chars().count() as f64) as u32 + 40;
    ((w + 100).max(title_w) + 150, h + SLICE_TITLE_H + 56 + 15)
}

/// Draws `pic` as a PNG at `path`.
///
/// # Errors
/// A message naming `path` when the image cannot be drawn or written.
pub fn slice_png(path: &Path, pic: &SlicePicture) -> Result<(), PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError::new(path, e);
    ensure_font().map_err(|e| fail(&e))?;
    check_slice(pic).map_err(|e| fail(&e))?;
    image_file(path, |file| {
        let root = BitMapBackend::new(file, slice_size(pic)).into_drawing_area();
        draw_slice(&root, pic).map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))
    })
}

/// Draws `frames` as an animated GIF at `path`, `delay_ms` per frame (the size of the
/// first frame for all).
///
/// # Errors
/// A message naming `path` when there is no frame or the image cannot be drawn or written.
pub fn slice_gif(path: &Path, frames: &[SlicePicture], delay_ms: u32) -> Result<(), PlotError> {
    let fail = |e: &dyn std::fmt::Display| PlotError::new(path, e);
    ensure_font().map_err(|e| fail(&e))?;
    let first = frames.first().ok_or_else(|| fail(&"no frames"))?;
    image_file(path, |file| {
        let root = BitMapBackend::gif(file, slice_size(first), delay_ms)
            .map_err(|e| fail(&e))?
            .into_drawing_area();
        for pic in frames {
            check_slice(pic).map_err(|e| fail(&e))?;
            draw_slice(&root, pic).map_err(|e| fail(&e))?;
            root.present().map_err(|e| fail(&e))?;
        }
        Ok(())
    })
}

fn check_slice(pic: &SlicePicture) -> Result<(), &'static str> {
    let (z0, z1) = pic.z_range;
    if pic.silo_radius.is_finite() && pic.silo_radius > 0.0 && z1 > z0 && z0.is_finite() {
        Ok(())
    } else {
        Err("empty slice range")
    }
}

/// The picture on `root`: the discs (filled by speed, thin dark rims), the walls (black),
/// the orifice edges (red ticks) or the plug (grey), and the speed bar on the right.
fn draw_slice<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pic: &SlicePicture,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let (plot_w, _) = slice_plot_area(pic);
    let (top_band, body) = root.split_vertically(SLICE_TITLE_H);
    let centred = plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Center,
    );
    top_band.draw_text(
        pic.title,
        &("sans-serif", 20).into_font().color(&BLACK).pos(centred),
        ((w / 2) as i32, (SLICE_TITLE_H / 2) as i32),
    )?;
    // What the caption needs beyond the picture and its bar goes to the sides: equal
    // scales, the bar beside the picture.
    let extra = (w - 150).saturating_sub(plot_w + 100);
    let body = body.margin(0, 0, extra / 2, extra - extra / 2);
    let (left, right) = body.split_horizontally(plot_w + 100);
    let r = pic.silo_radius;
    let (z0, z1) = pic.z_range;
    let mut chart = ChartBuilder::on(&left)
        .margin(15)
        .margin_top(0)
        .x_label_area_size(56)
        .y_label_area_size(70)
        .build_cartesian_2d(-1.1 * r..1.1 * r, z0..z1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("z (m)")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .draw()?;
    let (px, py) = chart.plotting_area().get_pixel_range();
    let per_m = f64::from(px.end - px.start) / (2.2 * r);
    let per_m_z = f64::from(py.end - py.start) / (z1 - z0);
    debug_assert!(
        (per_m / per_m_z - 1.0).abs() < 0.02,
        "slice scales differ: {per_m} px/m across, {per_m_z} px/m up"
    );
    let top = pic.speed_max.max(1e-12);
    for d in pic.discs {
        if !(d.x.is_finite() && d.z.is_finite() && d.radius > 0.0) {
            continue;
        }
        let size = ((d.radius * per_m).round() as i32).max(1);
        let c = colour(ColourMap::Viridis, d.speed / top);
        chart.draw_series(std::iter::once(Circle::new((d.x, d.z), size, c.filled())))?;
        if size >= 3 {
            chart.draw_series(std::iter::once(Circle::new(
                (d.x, d.z),
                size,
                BLACK.mix(0.35).stroke_width(1),
            )))?;
        }
    }
    let wall = BLACK.stroke_width(3);
    for x in [-r, r] {
        chart.draw_series(LineSeries::new([(x, 0.0), (x, z1)], wall))?;
    }
    for seg in pic.segments {
        chart.draw_series(LineSeries::new(seg.iter().copied(), wall))?;
    }
    match pic.orifice {
        Some((a, b)) => {
            chart.draw_series(LineSeries::new([(-r, 0.0), (a, 0.0)], wall))?;
            chart.draw_series(LineSeries::new([(b, 0.0), (r, 0.0)], wall))?;
            let tick = 0.04 * (z1 - z0);
            let edge = RGBColor(214, 39, 40).stroke_width(3);
            for x in [a, b] {
                chart.draw_series(LineSeries::new([(x, -tick), (x, tick)], edge))?;
            }
            if pic.plugged {
                chart.draw_series(LineSeries::new(
                    [(a, 0.0), (b, 0.0)],
                    RGBColor(150, 150, 150).stroke_width(3),
                ))?;
            }
        }
        None => {
            chart.draw_series(LineSeries::new([(-r, 0.0), (r, 0.0)], wall))?;
        }
    }
    let (_, py) = chart.plotting_area().get_pixel_range();
    let base = right.get_base_pixel().1;
    let top_margin = (py.start - base).max(0) as u32;
    let bottom_margin = (right.dim_in_pixel().1 as i32 - (py.end - base)).max(0) as u32;
    let mut bar = ChartBuilder::on(&right)
        .margin_top(top_margin)
        .margin_bottom(bottom_margin)
        .margin_left(8)
        .margin_right(8)
        .set_label_area_size(LabelAreaPosition::Right, 100)
        .build_cartesian_2d(0.0..1.0, 0.0..top)?;
    let strips = 128;
    bar.draw_series((0..strips).map(|k| {
        let a = top * k as f64 / strips as f64;
        let b = top * (k + 1) as f64 / strips as f64;
        let c = colour(ColourMap::Viridis, (k as f64 + 0.5) / strips as f64);
        Rectangle::new([(0.0, a), (1.0, b)], c.filled())
    }))?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("speed |v| (m/s)")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .y_label_formatter(&|v| format_tick(*v, top))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh directory under the system temp dir, removed on drop.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new() -> Self {
            static COUNTER: AtomicUsize = AtomicUsize::new(0);
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos());
            let dir = std::env::temp_dir().join(format!(
                "silodem-plot-{}-{}-{}",
                std::process::id(),
                nanos,
                COUNTER.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

    /// Draws `plot` into a temp file and checks it is a non-trivial PNG.
    fn check_png(plot: &LinePlot) {
        let dir = TempDir::new();
        let path = dir.0.join("plot.png");
        line_plot(&path, plot).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(&PNG_SIGNATURE), "not a PNG");
        assert!(
            bytes.len() > 4096,
            "suspiciously small PNG: {} bytes",
            bytes.len()
        );
    }

    fn series(label: &str, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.to_string(),
            points,
        }
    }

    #[test]
    fn plot_lines_markers_and_bands() {
        let m: Vec<(f64, f64)> = (0..200)
            .map(|i| {
                let t = f64::from(i) * 0.05;
                (t, 100.0 - 8.0 * t + (t * 3.0).sin())
            })
            .collect();
        let fit = vec![(0.0, 100.0), (10.0, 20.0)];
        check_png(&LinePlot {
            title: "Mass in silo",
            x_label: "t [s]",
            y_label: "M [kg]",
            series: &[series("M(t)", m), series("fit", fit)],
            markers: &[series("clogs", vec![(3.0, 76.0), (7.0, 44.0)])],
            shaded_x: &[(1.0, 2.5), (6.0, 4.0)],
        });
    }

    #[test]
    fn error_bars_widen_the_y_range_and_skip_bad_values() {
        let dir = TempDir::new();
        let path = dir.0.join("bars.png");
        let markers = [series("Q", vec![(1.0, 1.0), (2.0, 2.0), (3.0, 3.0)])];
        let plot = LinePlot {
            title: "bars",
            x_label: "x",
            y_label: "y",
            series: &[],
            markers: &markers,
            shaded_x: &[],
        };
        line_plot_with_error_bars(&path, &plot, &[vec![0.5, f64::NAN, -1.0]], false).unwrap();
        let with = std::fs::read(&path).unwrap();
        assert!(with.starts_with(&PNG_SIGNATURE));
        line_plot_with_error_bars(&path, &plot, &[], false).unwrap();
        let without = std::fs::read(&path).unwrap();
        // The bar at x = 1 changes the picture (it widens the y range to 0.5).
        assert_ne!(with, without);
        line_plot(&path, &plot).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), without);
    }

    #[test]
    fn plot_empty_series() {
        check_png(&LinePlot {
            title: "Nothing",
            x_label: "x",
            y_label: "y",
            series: &[series("empty", vec![])],
            markers: &[],
            shaded_x: &[],
        });
        check_png(&LinePlot {
            title: "Nothing at all",
            x_label: "x",
            y_label: "y",
            series: &[],
            markers: &[],
            shaded_x: &[],
        });
    }

    #[test]
    fn plot_degenerate_data() {
        check_png(&LinePlot {
            title: "Single point",
            x_label: "x",
            y_label: "y",
            series: &[series("one", vec![(2.0, 3.0)])],
            markers: &[],
            shaded_x: &[],
        });
        check_png(&LinePlot {
            title: "All equal, with NaN and inf",
            x_label: "x",
            y_label: "y",
            series: &[series(
                "flat",
                vec![
                    (1.0, 5.0),
                    (f64::NAN, 1.0),
                    (1.0, 5.0),
                    (f64::INFINITY, 0.0),
                    (1.0, f64::NEG_INFINITY),
                ],
            )],
            markers: &[series("", vec![(1.0, 5.0), (f64::NAN, f64::NAN)])],
            shaded_x: &[(f64::NAN, 1.0), (0.0, f64::INFINITY)],
        });
        check_png(&LinePlot {
            title: "Extremes",
            x_label: "x",
            y_label: "y",
            series: &[series("wide", vec![(-f64::MAX, 0.0), (f64::MAX, 1e300)])],
            markers: &[],
            shaded_x: &[],
        });
    }

    #[test]
    fn plot_axis_range_margins() {
        assert_eq!(axis_range(std::iter::empty()), 0.0..1.0);
        let r = axis_range([0.0, 10.0].into_iter());
        assert!(r.start < 0.0 && r.end > 10.0 && r.end < 11.0);
        let r = axis_range([3.0, 3.0].into_iter());
        assert!(r.start < 3.0 && r.end > 3.0);
        let r = axis_range([-f64::MAX, f64::MAX].into_iter());
        assert!(r.start.is_finite() && r.end.is_finite() && r.start < r.end);
    }

    #[test]
    fn colour_maps_hit_their_anchors() {
        assert_eq!(colour(ColourMap::Viridis, 0.0), RGBColor(68, 1, 84));
        assert_eq!(colour(ColourMap::Viridis, 1.0), RGBColor(253, 231, 37));
        assert_eq!(colour(ColourMap::Viridis, 2.0), RGBColor(253, 231, 37));
        assert_eq!(colour(ColourMap::CoolWarm, 0.5), RGBColor(221, 221, 221));
        assert_eq!(colour(ColourMap::CoolWarm, f64::NAN), NO_DATA);
    }

    #[test]
    fn field_map_draws_a_png_with_streamlines_and_bar() {
        let dir = TempDir::new();
        let path = dir.0.join("map.png");
        let value = |x: f64, y: f64| if y > 3.0 { f64::NAN } else { x * x + y };
        let line: Vec<(f64, f64)> = (0..20).map(|k| (0.5, 3.0 - 0.1 * k as f64)).collect();
        field_map(
            &path,
            &FieldMap {
                title: "test",
                x_label: "r / R_c",
                y_label: "z / R_c",
                bar_label: "φ",
                x_range: (-1.0, 1.0),
                y_range: (0.0, 4.0),
                value: &value,
                value_range: None,
                colour_map: ColourMap::Viridis,
                log_scale: false,
                streamlines: &[line],
                outlines: &[vec![(-1.0, 0.0), (-1.0, 4.0)]],
                dashed: &[vec![(-0.2, 0.0), (-0.2, 0.2), (0.2, 0.2), (0.2, 0.0)]],
            },
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(&PNG_SIGNATURE));
        assert!(bytes.len() > 4096);
        assert_eq!(format_tick(0.123456, 0.5), "0.12");
        assert_eq!(format_tick(12.4, 40.0), "12");
        assert_eq!(format_log_tick(-2.0), "0.010");
        assert_eq!(format_log_tick(0.0), "1.0");
    }

    fn slice(discs: &[Disc], plugged: bool) -> SlicePicture<'_> {
        SlicePicture {
            title: "slice",
            discs,
            silo_radius: 0.03,
            orifice: Some((-0.0174, 0.0174)),
            plugged,
            segments: &[[(-0.01, 0.02), (0.0, 0.03)], [(0.01, 0.02), (0.0, 0.03)]],
            z_range: (-0.01, 0.06),
            speed_max: 0.5,
        }
    }

    #[test]
    fn slice_pictures_draw_discs_to_scale_as_png_and_gif() {
        let dir = TempDir::new();
        let discs: Vec<Disc> = (0..40)
            .map(|k| Disc {
                x: -0.027 + 0.0014 * k as f64,
                z: 0.003 + 0.001 * (k % 7) as f64,
                radius: 0.0029 * (0.3 + 0.7 * (k % 3) as f64 / 2.0),
                speed: 0.0125 * k as f64,
            })
            .collect();
        let path = dir.0.join("slice.png");
        slice_png(&path, &slice(&discs, false)).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(&PNG_SIGNATURE) && bytes.len() > 4096);
        // Equal scales: 2.2 R_c wide over 0.07 m high, however long the caption.
        let (w, h) = slice_plot_area(&slice(&discs, false));
        assert!((f64::from(w) / f64::from(h) - 2.2 * 0.03 / 0.07).abs() < 0.01);
        assert_eq!(h, SLICE_PLOT_H);
        let mut tall = slice(&discs, false);
        tall.z_range = (0.0, 0.7);
        tall.title = "a caption much wider than the narrow picture of a tall silo below it";
        let (w, h) = slice_plot_area(&tall);
        assert!((f64::from(w) / f64::from(h) - 2.2 * 0.03 / 0.7).abs() < 0.01);
        assert!(slice_size(&tall).0 > w + 250);
        slice_png(&path, &tall).unwrap();
        let mut wide = slice(&discs, false);
        wide.z_range = (0.0, 0.01);
        assert_eq!(slice_plot_area(&wide).0, SLICE_PLOT_W);
        slice_png(&path, &wide).unwrap();
        let gif = dir.0.join("slice.gif");
        let frames = [
            slice(&discs, true),
            slice(&discs[..10], false),
            slice(&[], false),
        ];
        slice_gif(&gif, &frames, 80).unwrap();
        let bytes = std::fs::read(&gif).unwrap();
        assert!(bytes.starts_with(b"GIF89a"), "not a GIF");
        // Three frames: three image descriptors after the global header.
        let frames_in = bytes.windows(2).filter(|w| w == &[0x21, 0xF9]).count();
        assert!(frames_in >= 3, "{frames_in} graphic control blocks");
        assert!(slice_gif(&gif, &[], 80).is_err());
        let mut bad = slice(&discs, false);
        bad.z_range = (1.0, 0.0);
        assert!(slice_png(&path, &bad).is_err());
    }

    #[test]
    fn plot_reports_path_on_error() {
        // A file where the image's folder must be (a missing folder is created).
        let dir = TempDir::new();
        std::fs::write(dir.0.join("a-file"), "").unwrap();
        let path = dir.0.join("a-file").join("plot.png");
        let err = line_plot(
            &path,
            &LinePlot {
                title: "t",
                x_label: "x",
                y_label: "y",
                series: &[],
                markers: &[],
                shaded_x: &[],
            },
        )
        .unwrap_err();
        assert!(err.to_string().contains("plot.png"), "{err}");
    }

    #[test]
    fn a_figure_that_cannot_be_written_leaves_no_partial_file() {
        let dir = TempDir::new();
        let plot = LinePlot {
            title: "t",
            x_label: "x",
            y_label: "y",
            series: &[series("a", vec![(0.0, 0.0), (1.0, 1.0)])],
            markers: &[],
            shaded_x: &[],
        };
        // A folder (not empty) where the image goes: drawing works, the rename fails
        // (for root too), and the error names the image.
        let path = dir.0.join("discharge.png");
        std::fs::create_dir_all(path.join("in-the-way")).unwrap();
        let err = line_plot(&path, &plot).unwrap_err();
        assert_eq!(err.path, path);
        assert!(err.to_string().starts_with("plot "), "{err}");
        let picture = slice(&[], true);
        let err = slice_png(&path, &picture).unwrap_err();
        assert_eq!(err.path, path);
        let listing = |d: &Path| {
            let mut names: Vec<String> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        };
        assert_eq!(listing(&dir.0), ["discharge.png"], "a temporary was left");
        assert!(path.is_dir());
        // Written where it can be: the image, and no temporary beside it.
        let ok = dir.0.join("ok.png");
        line_plot(&ok, &plot).unwrap();
        assert!(std::fs::read(&ok).unwrap().starts_with(&PNG_SIGNATURE));
        assert_eq!(listing(&dir.0), ["discharge.png", "ok.png"]);
    }
}
