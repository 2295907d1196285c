//! Line and scatter charts written as both PNG and SVG, one chart or several panels per image.
//!
//! Text is drawn with the bundled DejaVu Sans (`assets/DejaVuSans.ttf`, licence beside it),
//! compiled into the binary and registered with plotters as `"sans-serif"`, so rendering needs no
//! system font and gives the same picture on every machine.
//!
//! Non-finite points are skipped (a line is broken there rather than drawn through a gap); an
//! empty chart, a single point or a constant series get a padded axis range. With an explicit
//! axis range, lines are clipped to it and points outside it are left out.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::{write_atomic, OutputError};

/// Image size of [`line_chart`], pixels (width, height).
pub const LINE_CHART_SIZE: (u32, u32) = (900, 500);
/// Size of one panel of [`multi_panel`], pixels (width, height).
pub const PANEL_SIZE: (u32, u32) = (600, 450);

/// The font family name under which the bundled font is registered.
const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SeriesStyle {
    /// A polyline through the points in the given order.
    #[default]
    Line,
    /// A dot per point.
    Points,
}

/// One named data series of a [`Chart`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Series {
    /// Legend entry; an empty name gives no legend entry.
    pub name: String,
    /// (x, y) data; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Line or points.
    pub style: SeriesStyle,
}

impl Series {
    /// A series drawn as a line.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self { name: name.into(), points, style: SeriesStyle::Line }
    }

    /// A series drawn as points.
    pub fn points(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self { name: name.into(), points, style: SeriesStyle::Points }
    }
}

/// A dashed horizontal line across the chart (a target value, a paper's measurement).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReferenceLine {
    /// Legend entry; an empty name gives no legend entry.
    pub name: String,
    /// Height, in y units; a non-finite one is skipped.
    pub y: f64,
}

/// A 2D chart: title, axis labels, series, reference lines and optional fixed axis ranges.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Chart {
    /// Caption above the plot; empty for none.
    pub title: String,
    /// Label of the x axis (with unit).
    pub x_label: String,
    /// Label of the y axis (with unit).
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Horizontal reference lines.
    pub reference_lines: Vec<ReferenceLine>,
    /// Fixed x range `(min, max)`, finite with `min <= max`; `None`: fitted to the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range `(min, max)`, finite with `min <= max`; `None`: fitted to the data and the
    /// reference lines, with 5 % padding.
    pub y_range: Option<(f64, f64)>,
}

impl Chart {
    /// An empty chart with a title and axis labels.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Self::default() }
    }

    /// Adds a series.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a horizontal reference line.
    pub fn with_reference_line(mut self, name: impl Into<String>, y: f64) -> Self {
        self.reference_lines.push(ReferenceLine { name: name.into(), y });
        self
    }

    /// Fixes the x range.
    pub fn with_x_range(mut self, min: f64, max: f64) -> Self {
        self.x_range = Some((min, max));
        self
    }

    /// Fixes the y range.
    pub fn with_y_range(mut self, min: f64, max: f64) -> Self {
        self.y_range = Some((min, max));
        self
    }
}

/// Draws `chart` into `<stem>.png` and `<stem>.svg` ([`LINE_CHART_SIZE`]), each written to a
/// temporary sibling and renamed; returns the two paths (PNG first).
///
/// The extensions are appended, so `fig.v1` gives `fig.v1.png`. Errors if an explicit axis range
/// is not finite or reversed, or on I/O or drawing failure.
pub fn line_chart(stem: impl AsRef<Path>, chart: &Chart) -> Result<Vec<PathBuf>, OutputError> {
    render(stem.as_ref(), std::slice::from_ref(chart), 1, LINE_CHART_SIZE)
}

/// Draws `charts` as panels of one figure, `columns` per row, left to right then top to bottom
/// (a paper's "Fig. 2b–d" is three charts with `columns = 3`), into `<stem>.png` and
/// `<stem>.svg`; each panel is [`PANEL_SIZE`]. Returns the two paths (PNG first).
///
/// Errors if `charts` is empty, `columns` is 0, an explicit axis range is bad, or on I/O or
/// drawing failure.
pub fn multi_panel(stem: impl AsRef<Path>, charts: &[Chart], columns: usize) -> Result<Vec<PathBuf>, OutputError> {
    let stem = stem.as_ref();
    if charts.is_empty() {
        return Err(OutputError::invalid(stem, "a multi-panel figure needs at least one chart"));
    }
    if columns == 0 {
        return Err(OutputError::invalid(stem, "a multi-panel figure needs columns >= 1"));
    }
    let columns = columns.min(charts.len());
    let rows = charts.len().div_ceil(columns);
    let size = (PANEL_SIZE.0.saturating_mul(columns as u32), PANEL_SIZE.1.saturating_mul(rows as u32));
    if u64::from(size.0) * u64::from(size.1) > 20_000 * 20_000 {
        return Err(OutputError::invalid(stem, format!("{rows} x {columns} panels make an image too large to draw")));
    }
    render(stem, charts, columns, size)
}

/// `<stem>.<ext>`, the extension appended rather than replaced.
fn with_appended_extension(stem: &Path, ext: &str) -> PathBuf {
    let mut s = OsString::from(stem.as_os_str());
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Registers the bundled font once per process.
fn ensure_font(path: &Path) -> Result<(), OutputError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        Err(OutputError::Plot { path: path.to_path_buf(), reason: "the bundled font DejaVuSans.ttf could not be parsed".into() })
    }
}

fn render(stem: &Path, charts: &[Chart], columns: usize, size: (u32, u32)) -> Result<Vec<PathBuf>, OutputError> {
    let png = with_appended_extension(stem, "png");
    let svg = with_appended_extension(stem, "svg");
    let prepared = charts
        .iter()
        .enumerate()
        .map(|(i, c)| prepare(c).map_err(|r| OutputError::invalid(stem, format!("chart {i}: {r}"))))
        .collect::<Result<Vec<_>, _>>()?;
    ensure_font(&png)?;

    // The PNG encoder writes the file itself and picks the format from the extension, so it
    // draws into a temporary sibling ending in `.png`, which is then synced and renamed.
    let mut failed = None;
    let written = peristalsis_core::io::write_atomic_with(&png, ".png", |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        draw_panels(&root, &prepared, columns).and_then(|()| root.present().map_err(|e| e.to_string())).map_err(|reason| {
            failed = Some(reason);
            std::io::Error::other("drawing failed")
        })
    });
    if let Some(reason) = failed {
        return Err(OutputError::Plot { path: png, reason });
    }
    written.map_err(|e| OutputError::io(&png, "write", e))?;

    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        draw_panels(&root, &prepared, columns)
            .and_then(|()| root.present().map_err(|e| e.to_string()))
            .map_err(|reason| OutputError::Plot { path: svg.clone(), reason })?;
    }
    write_atomic(&svg, text.as_bytes())?;
    Ok(vec![png, svg])
}

/// A chart with its axis ranges fixed and its data filtered and clipped, ready to draw.
struct Prepared<'a> {
    chart: &'a Chart,
    x: (f64, f64),
    y: (f64, f64),
    /// Per series: runs of points (polylines for a line, one run for points).
    runs: Vec<Vec<Vec<(f64, f64)>>>,
}

fn prepare(chart: &Chart) -> Result<Prepared<'_>, String> {
    let finite = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite();
    let all_points = || chart.series.iter().flat_map(|s| s.points.iter().copied().filter(finite));
    let x = axis_range("x", chart.x_range, all_points().map(|p| p.0), 0.0)?;
    let refs = chart.reference_lines.iter().map(|r| r.y).filter(|y| y.is_finite());
    let y = axis_range("y", chart.y_range, all_points().map(|p| p.1).chain(refs), 0.05)?;
    let inside = |&(px, py): &(f64, f64)| px >= x.0 && px <= x.1 && py >= y.0 && py <= y.1;
    let runs = chart
        .series
        .iter()
        .map(|s| match s.style {
            SeriesStyle::Points => vec![s.points.iter().copied().filter(finite).filter(inside).collect()],
            SeriesStyle::Line => polylines(&s.points, x, y),
        })
        .collect();
    Ok(Prepared { chart, x, y, runs })
}

/// The range of an axis: the given one (checked, padded if empty) or the data's, padded by
/// `pad` of its span on each side; `(0, 1)` without data.
fn axis_range(axis: &str, given: Option<(f64, f64)>, values: impl Iterator<Item = f64>, pad: f64) -> Result<(f64, f64), String> {
    let (lo, hi) = match given {
        Some((lo, hi)) => {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!("{axis}_range ({lo}, {hi}) must be finite with min <= max"));
            }
            return Ok(pad_degenerate(lo, hi));
        }
        None => values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v))),
    };
    if lo > hi {
        return Ok((0.0, 1.0));
    }
    let span = hi - lo;
    if !span.is_finite() {
        return Err(format!("the {axis} data span [{lo}, {hi}] overflows"));
    }
    let (lo, hi) = (lo - pad * span, hi + pad * span);
    Ok(pad_degenerate(lo, hi))
}

/// Widens an empty or numerically empty range around its centre.
fn pad_degenerate(lo: f64, hi: f64) -> (f64, f64) {
    let c = 0.5 * (lo + hi);
    if hi - lo > 1e-9 * c.abs() && hi > lo {
        (lo, hi)
    } else {
        let d = if c == 0.0 { 1.0 } else { 0.1 * c.abs() };
        (c - d, c + d)
    }
}

/// Splits a polyline at non-finite points and clips it to the box `x` × `y`.
fn polylines(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let finite = |p: (f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut prev: Option<(f64, f64)> = None;
    for &p in points {
        if !finite(p) {
            prev = None;
            continue;
        }
        match prev {
            None => {
                if !current.is_empty() {
                    runs.push(std::mem::take(&mut current));
                }
                // A lone point inside the box still shows as a dot-length line.
                if p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1 {
                    current.push(p);
                }
            }
            Some(q) => match clip_segment(q, p, x, y) {
                Some((a, b)) => {
                    if current.last() != Some(&a) {
                        if current.len() > 1 {
                            runs.push(std::mem::take(&mut current));
                        } else {
                            current.clear();
                        }
                        current.push(a);
                    }
                    current.push(b);
                }
                None => {
                    if !current.is_empty() {
                        runs.push(std::mem::take(&mut current));
                    }
                }
            },
        }
        prev = Some(p);
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// Liang–Barsky clipping of the segment a–b to the box; `None` if it misses the box.
fn clip_segment(a: (f64, f64), b: (f64, f64), x: (f64, f64), y: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - x.0), (dx, x.1 - a.0), (-dy, a.1 - y.0), (dy, y.1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    let at = |t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// Tableau 10, distinguishable and colour-blind tolerant.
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

fn draw_panels<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, charts: &[Prepared<'_>], columns: usize) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let rows = charts.len().div_ceil(columns);
    let panels = root.split_evenly((rows, columns));
    for (panel, chart) in panels.iter().zip(charts) {
        draw_chart(panel, chart).map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn draw_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Prepared<'_>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let chart = p.chart;
    let mut builder = ChartBuilder::on(area);
    builder.margin(12).x_label_area_size(45).y_label_area_size(75);
    if !chart.title.is_empty() {
        builder.caption(&chart.title, (FONT, 20));
    }
    let mut ctx = builder.build_cartesian_2d(p.x.0..p.x.1, p.y.0..p.y.1)?;
    let fx = tick_formatter(p.x);
    let fy = tick_formatter(p.y);
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;

    let mut legend = false;
    for (i, (s, runs)) in chart.series.iter().zip(&p.runs).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        match s.style {
            SeriesStyle::Line => {
                let style = color.stroke_width(2);
                for run in runs {
                    if run.len() == 1 {
                        ctx.draw_series(std::iter::once(Circle::new(run[0], 2, color.filled())))?;
                    } else {
                        ctx.draw_series(LineSeries::new(run.iter().copied(), style))?;
                    }
                }
                if !s.name.is_empty() {
                    legend = true;
                    ctx.draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), style))?
                        .label(s.name.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                }
            }
            SeriesStyle::Points => {
                for run in runs {
                    ctx.draw_series(run.iter().map(|&q| Circle::new(q, 3, color.filled())))?;
                }
                if !s.name.is_empty() {
                    legend = true;
                    ctx.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                        .label(s.name.as_str())
                        .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
                }
            }
        }
    }
    for (j, r) in chart.reference_lines.iter().enumerate() {
        if !(r.y.is_finite() && r.y >= p.y.0 && r.y <= p.y.1) {
            continue;
        }
        let color = PALETTE[(chart.series.len() + j) % PALETTE.len()];
        let style = color.stroke_width(2);
        let anno = ctx.draw_series(DashedLineSeries::new(vec![(p.x.0, r.y), (p.x.1, r.y)], 8, 5, style))?;
        if !r.name.is_empty() {
            legend = true;
            anno.label(r.name.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
    }
    if legend {
        ctx.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
    }
    Ok(())
}

/// Tick labels with as many digits as the axis span needs; exponent notation for very large or
/// small magnitudes (SI units make 1e-4 m/s velocities common).
fn tick_formatter(range: (f64, f64)) -> impl Fn(&f64) -> String {
    let span = (range.1 - range.0).abs();
    let magnitude = range.0.abs().max(range.1.abs());
    let step = span / 10.0;
    move |&v| {
        if v.abs() <= step * 1e-6 || v == 0.0 {
            return "0".to_string();
        }
        if !(1e-2..1e5).contains(&magnitude) {
            let digits = ((magnitude / step).log10().ceil().max(0.0) as usize).min(8);
            let s = format!("{v:.digits$e}");
            match s.split_once('e') {
                Some((m, e)) if m.contains('.') => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
                _ => s,
            }
        } else {
            let decimals = ((-step.log10()).ceil().max(0.0) as usize).min(8);
            let s = format!("{v:.decimals$}");
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s
            }
        }
    }
}
