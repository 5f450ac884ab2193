//! What the examples share: the output folder, CSV and JSON files, compact printing of
//! matrices, and PNG line plots drawn by plotters with an embedded font (DejaVu Sans, see
//! `assets/DejaVuSans-LICENSE.txt`), so that rendering needs no fontconfig and no system
//! library.
//!
//! Each example includes this file with `#[path = "common/mod.rs"] mod common;`; not every
//! example uses every helper.
#![allow(dead_code)]

use eom::nalgebra::{DMatrix, DVector};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;
use std::error::Error;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The examples' result type.
pub type BoxResult<T> = Result<T, Box<dyn Error>>;

/// DejaVu Sans (Bitstream Vera licence), embedded so that no system font is needed.
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The family name every plot uses.
const FAMILY: &str = "sans-serif";

/// Registers the embedded font with plotters (idempotent).
pub fn register_font() -> BoxResult<()> {
    plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
        .map_err(|_| "the embedded font assets/DejaVuSans.ttf did not parse")?;
    Ok(())
}

/// The output folder: the first command-line argument, or `target/eom-examples/<name>/` in the
/// repository. Created if missing.
pub fn output_dir(name: &str) -> BoxResult<PathBuf> {
    let dir = match std::env::args_os().nth(1) {
        Some(arg) => PathBuf::from(arg),
        None => Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("target")
            .join("eom-examples")
            .join(name),
    };
    Ok(dir)
}

/// Creates `dir/name` and hands a buffered writer to `write`; returns the path.
pub fn write_file(
    dir: &Path,
    name: &str,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> BoxResult<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(name);
    let mut w = BufWriter::new(File::create(&path)?);
    write(&mut w)?;
    w.flush()?;
    Ok(path)
}

/// Says where the files went: the folder, then each file's name.
pub fn print_written<'a>(dir: &Path, files: impl IntoIterator<Item = &'a PathBuf>) {
    println!("Wrote to {}:", dir.display());
    for p in files {
        if let Some(name) = p.file_name() {
            println!("  {}", name.to_string_lossy());
        }
    }
}

/// Writes `value` as pretty JSON into `dir/name`.
pub fn write_json<T: Serialize>(dir: &Path, name: &str, value: &T) -> BoxResult<PathBuf> {
    let text = serde_json::to_string_pretty(value)?;
    write_file(dir, name, |w| writeln!(w, "{text}"))
}

/// Writes a CSV with a header and one row per entry of `rows`.
pub fn write_table(
    dir: &Path,
    name: &str,
    header: &[&str],
    rows: &[Vec<f64>],
) -> BoxResult<PathBuf> {
    write_file(dir, name, |w| {
        writeln!(w, "{}", header.join(","))?;
        for row in rows {
            let fields: Vec<String> = row.iter().map(|v| v.to_string()).collect();
            writeln!(w, "{}", fields.join(","))?;
        }
        Ok(())
    })
}

/// A matrix as aligned rows, `prec` decimals, each line indented by `indent`.
pub fn fmt_matrix(m: &DMatrix<f64>, prec: usize, indent: &str) -> String {
    let cells: Vec<Vec<String>> = (0..m.nrows())
        .map(|i| {
            (0..m.ncols())
                .map(|j| format!("{:.*}", prec, clean(m[(i, j)])))
                .collect()
        })
        .collect();
    let width = cells.iter().flatten().map(String::len).max().unwrap_or(1);
    cells
        .iter()
        .map(|row| {
            let row: Vec<String> = row.iter().map(|c| format!("{c:>width$}")).collect();
            format!("{indent}[ {} ]", row.join("  "))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A vector as `[a, b, c]` with `prec` decimals.
pub fn fmt_vec(v: &[f64], prec: usize) -> String {
    let cells: Vec<String> = v
        .iter()
        .map(|x| format!("{:.*}", prec, clean(*x)))
        .collect();
    format!("[{}]", cells.join(", "))
}

/// A column vector as `[a, b, c]`.
pub fn fmt_dvec(v: &DVector<f64>, prec: usize) -> String {
    fmt_vec(v.as_slice(), prec)
}

/// Rows of a matrix as vectors (for JSON).
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// Turns −0.0 and rounding dust below 1e-13 into 0 for printing.
fn clean(x: f64) -> f64 {
    if x.abs() < 1e-13 { 0.0 } else { x }
}

/// A tick label on an axis spanning `span`: 0 for values below 1e-9 of the span, scientific
/// notation for tiny or huge spans, else the value rounded to 6 decimals without trailing zeros.
fn tick(x: f64, span: f64) -> String {
    if x.abs() <= 1e-9 * span {
        "0".into()
    } else if !(1e-3..1e6).contains(&span) {
        format!("{x:.1e}")
    } else {
        format!("{}", (x * 1e6).round() / 1e6)
    }
}

/// Splits a polyline into the runs that lie inside `[lo, hi]` in y, each run extended by the
/// neighbouring outside points clamped to the edge; a NaN y is a gap.
fn runs(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    // A NaN y breaks the line without an edge point.
    let inside = |p: &(f64, f64)| (lo..=hi).contains(&p.1);
    let clamp = |p: (f64, f64)| (!p.1.is_nan()).then(|| (p.0, p.1.clamp(lo, hi)));
    let mut out = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    for (k, p) in points.iter().enumerate() {
        if inside(p) {
            if run.is_empty() && k > 0 {
                run.extend(clamp(points[k - 1]));
            }
            run.push(*p);
        } else if !run.is_empty() {
            run.extend(clamp(*p));
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Circles at the points.
    Markers,
}

/// One labelled curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Line, dashes or markers.
    pub style: Style,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.into(),
            points,
            color,
            style: Style::Line,
        }
    }
    /// The same series drawn with another style.
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }
}

/// Pairs x and y samples.
pub fn xy(x: &[f64], y: impl IntoIterator<Item = f64>) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y).collect()
}

/// Colours that stay apart on white, in order.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(90, 90, 90),
];

/// One chart of a figure: its y axis, curves, shaded x intervals and legend place.
#[derive(Debug, Clone)]
pub struct Panel {
    /// The y-axis label, with units.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Shaded x intervals and the legend text of the shading.
    pub bands: Vec<(f64, f64)>,
    /// Legend text for the shading.
    pub band_label: String,
    /// A fixed y range (points outside are clipped to it); automatic when `None`.
    pub y_range: Option<(f64, f64)>,
    /// Where the legend goes.
    pub legend: SeriesLabelPosition,
}

impl Panel {
    /// A panel with automatic range and the legend at the upper right.
    pub fn new(y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Panel {
            y_label: y_label.into(),
            series,
            bands: Vec::new(),
            band_label: String::new(),
            y_range: None,
            legend: SeriesLabelPosition::UpperRight,
        }
    }
    /// Places the legend.
    pub fn legend(mut self, position: SeriesLabelPosition) -> Self {
        self.legend = position;
        self
    }
    /// Fixes the y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }
    /// Shades x intervals, with one legend entry.
    pub fn bands(mut self, label: impl Into<String>, bands: Vec<(f64, f64)>) -> Self {
        self.band_label = label.into();
        self.bands = bands;
        self
    }
}

/// A figure: a title, a shared x-axis label and panels stacked vertically.
#[derive(Debug, Clone)]
pub struct Figure {
    /// The title.
    pub title: String,
    /// The x-axis label, with units.
    pub x_label: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width and height in pixels.
    pub size: (u32, u32),
}

impl Figure {
    /// A figure of the given panels; 800 px wide, 500 px for one panel, 240 more for each
    /// further panel.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, panels: Vec<Panel>) -> Self {
        let h = 500 + 240 * (panels.len().max(1) as u32 - 1);
        Figure {
            title: title.into(),
            x_label: x_label.into(),
            panels,
            size: (800, h.min(980)),
        }
    }

    /// Renders the figure as a PNG into `dir/name`; returns the path.
    pub fn save(&self, dir: &Path, name: &str) -> BoxResult<PathBuf> {
        register_font()?;
        std::fs::create_dir_all(dir)?;
        let path = dir.join(name);
        {
            let root = BitMapBackend::new(&path, self.size).into_drawing_area();
            root.fill(&WHITE)?;
            let body = root.titled(&self.title, (FAMILY, 22).into_font().color(&BLACK))?;
            let areas = body.split_evenly((self.panels.len().max(1), 1));
            for (panel, area) in self.panels.iter().zip(&areas) {
                self.draw_panel(panel, area)?;
            }
            root.present()?;
        }
        Ok(path)
    }

    fn draw_panel(&self, panel: &Panel, area: &DrawingArea<BitMapBackend, Shift>) -> BoxResult<()> {
        let points = panel.series.iter().flat_map(|s| s.points.iter());
        let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for &(x, y) in points {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if !(x0.is_finite() && y0.is_finite()) {
            return Err(format!("panel `{}` has no finite point", panel.y_label).into());
        }
        if x1 - x0 <= 0.0 {
            x1 = x0 + 1.0;
        }
        let (y0, y1) = match panel.y_range {
            Some(r) => r,
            None => {
                let pad = if y1 - y0 > 0.0 {
                    0.06 * (y1 - y0)
                } else {
                    0.5 * y0.abs().max(1.0)
                };
                (y0 - pad, y1 + pad)
            }
        };
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .margin_right(28)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style((FAMILY, 14))
            .x_label_formatter(&|x| tick(*x, x1 - x0))
            .y_label_formatter(&|y| tick(*y, y1 - y0))
            .axis_desc_style((FAMILY, 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        if !panel.bands.is_empty() {
            let fill = RGBColor(255, 215, 120).mix(0.45).filled();
            let drawn = chart.draw_series(
                panel
                    .bands
                    .iter()
                    .map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], fill)),
            )?;
            drawn
                .label(panel.band_label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], fill));
        }
        for s in &panel.series {
            let color = s.color;
            let stroke = color.stroke_width(2);
            let drawn = match s.style {
                Style::Markers => {
                    let inside = s
                        .points
                        .iter()
                        .copied()
                        .filter(|p| (y0..=y1).contains(&p.1));
                    chart.draw_series(
                        inside.map(move |p| Circle::new(p, 3, color.stroke_width(1))),
                    )?
                }
                style => {
                    // Runs of points inside the y range, each extended by its out-of-range
                    // neighbours clamped to the edge, so a curve leaving the chart ends there.
                    let runs = runs(&s.points, y0, y1);
                    if style == Style::Dashed {
                        chart.draw_series(
                            runs.into_iter()
                                .flat_map(move |run| DashedLineSeries::new(run, 8, 5, stroke)),
                        )?
                    } else {
                        chart.draw_series(
                            runs.into_iter()
                                .map(move |run| PathElement::new(run, stroke)),
                        )?
                    }
                }
            };
            let label = drawn.label(s.label.as_str());
            match s.style {
                Style::Markers => {
                    label.legend(move |(x, y)| Circle::new((x + 10, y), 3, color.stroke_width(1)))
                }
                _ => label.legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                }),
            };
        }
        chart
            .configure_series_labels()
            .position(panel.legend.clone())
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
        Ok(())
    }
}
