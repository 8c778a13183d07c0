//! Small PNG line plots (built on `plotters`' bitmap backend).
//!
//! Text is rendered with the DejaVu Sans font embedded in the binary
//! (`assets/DejaVuSans.ttf`, licence in `assets/DejaVuSans-LICENSE.txt`), so no system
//! font library is needed.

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
pub fn line_plot(path: &Path, plot: &LinePlot) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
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
    let bands = finite_intervals(plot.shaded_x);

    let all = || lines.iter().chain(&points).flat_map(|(_, p)| p.iter());
    let x_range = axis_range(
        all()
            .map(|p| p.0)
            .chain(bands.iter().flat_map(|&(a, b)| [a, b])),
    );
    let y_range = axis_range(all().map(|p| p.1));

    let root = BitMapBackend::new(path, (WIDTH, HEIGHT)).into_drawing_area();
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
        let colour = PALETTE[(lines.len() + i) % PALETTE.len()];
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
    fn plot_reports_path_on_error() {
        let dir = TempDir::new();
        let path = dir.0.join("no-such-dir").join("plot.png");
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
        assert!(err.contains("plot.png"), "{err}");
    }
}
