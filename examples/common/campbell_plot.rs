//! The rotor examples' two plots, drawn by plotters with the examples' embedded font: the
//! Campbell diagram (branch frequencies against spin speed, forward whirl in blue with ▲,
//! backward in red with ▼, the k × Ω lines dashed, the critical speeds circled and labelled)
//! and the stability map (damping ratio against spin speed, the threshold marked).
//!
//! Included next to `common/mod.rs` with `#[path = "common/campbell_plot.rs"] mod campbell_plot;`.
#![allow(dead_code)]

use super::common::{BoxResult, register_font};
use eom::{Campbell, Whirl};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const FAMILY: &str = "sans-serif";
const FORWARD: RGBColor = RGBColor(31, 90, 200);
const BACKWARD: RGBColor = RGBColor(210, 40, 40);
const OTHER: RGBColor = RGBColor(120, 120, 120);
const LINE: RGBColor = RGBColor(40, 40, 40);

fn color(whirl: Option<Whirl>) -> RGBColor {
    match whirl {
        Some(Whirl::Forward) => FORWARD,
        Some(Whirl::Backward) => BACKWARD,
        _ => OTHER,
    }
}

/// What to draw and how it is labelled.
#[derive(Debug, Clone)]
pub struct CampbellPlot<'a> {
    /// The diagram.
    pub campbell: &'a Campbell,
    /// The title.
    pub title: String,
    /// Multiplies speeds and frequencies for display (1 for rad/s, 60/2π for rpm, …).
    pub scale: f64,
    /// The unit's name, e.g. `"rad/s"`.
    pub unit: String,
    /// The highest frequency shown (in display units); automatic when `None`.
    pub max_frequency: Option<f64>,
    /// At most this many critical speeds are labelled (lowest first).
    pub labelled_criticals: usize,
}

impl CampbellPlot<'_> {
    /// Draws the Campbell diagram into `dir/name` (PNG).
    pub fn save_diagram(&self, dir: &Path, name: &str) -> BoxResult<PathBuf> {
        register_font()?;
        std::fs::create_dir_all(dir)?;
        let path = dir.join(name);
        let c = self.campbell;
        let s = self.scale;
        let speeds: Vec<f64> = c.speeds().iter().map(|v| v * s).collect();
        let (x0, x1) = (speeds[0], *speeds.last().unwrap_or(&1.0));
        let top = self.max_frequency.unwrap_or_else(|| {
            c.branches()
                .iter()
                .flat_map(|b| b.frequencies())
                .filter(|f| f.is_finite())
                .fold(0.0_f64, f64::max)
                * s
                * 1.08
        });
        {
            let root = BitMapBackend::new(&path, (900, 620)).into_drawing_area();
            root.fill(&WHITE)?;
            let area = root.titled(&self.title, (FAMILY, 22).into_font().color(&BLACK))?;
            let mut chart = ChartBuilder::on(&area)
                .margin(12)
                .margin_right(30)
                .x_label_area_size(44)
                .y_label_area_size(78)
                .build_cartesian_2d(x0..x1, 0.0..top)?;
            chart
                .configure_mesh()
                .x_desc(format!("spin speed Ω ({})", self.unit))
                .y_desc(format!("whirl frequency Im λ ({})", self.unit))
                .label_style((FAMILY, 14))
                .x_label_formatter(&|v| tick(*v, 6))
                .y_label_formatter(&|v| tick(*v, 6))
                .axis_desc_style((FAMILY, 16))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()?;
            // k × Ω lines.
            for &k in c.harmonics() {
                let end = (x1).min(top / k);
                let line = vec![(x0, k * x0), (end, k * end)];
                chart.draw_series(DashedLineSeries::new(line, 9, 6, LINE.stroke_width(2)))?;
                let label = if (k - 1.0).abs() < 1e-12 {
                    "1×Ω".to_string()
                } else {
                    format!("{k}×Ω")
                };
                chart.draw_series(std::iter::once(Text::new(
                    label,
                    (
                        end - 0.06 * (x1 - x0),
                        k * (end - 0.06 * (x1 - x0)) + 0.02 * top,
                    ),
                    (FAMILY, 16).into_font().color(&LINE),
                )))?;
            }
            // Branches: segments coloured by whirl, markers on every few grid speeds.
            let every = (speeds.len() / 24).max(2);
            for branch in c.branches() {
                let f = branch.frequencies();
                let whirls = branch.whirls();
                for i in 1..speeds.len() {
                    let (a, b) = (f[i - 1] * s, f[i] * s);
                    if a.is_finite() && b.is_finite() && (a <= top || b <= top) {
                        let w = whirls[i].or(whirls[i - 1]);
                        chart.draw_series(std::iter::once(PathElement::new(
                            vec![(speeds[i - 1], a.min(top)), (speeds[i], b.min(top))],
                            color(w).stroke_width(2),
                        )))?;
                    }
                }
                for i in 0..speeds.len() {
                    let y = f[i] * s;
                    if !(y.is_finite() && y <= top) {
                        continue;
                    }
                    // Forward and backward markers on alternate grid speeds, so branches that
                    // coincide show both.
                    let phase = match whirls[i] {
                        Some(Whirl::Backward) => every / 2,
                        _ => 0,
                    };
                    if i % every != phase {
                        continue;
                    }
                    let p = (speeds[i], y);
                    match whirls[i] {
                        Some(Whirl::Forward) => {
                            chart.draw_series(std::iter::once(TriangleMarker::new(
                                p,
                                6,
                                FORWARD.filled(),
                            )))?;
                        }
                        Some(Whirl::Backward) => {
                            chart.draw_series(std::iter::once(
                                EmptyElement::at(p)
                                    + Polygon::new(
                                        vec![(-5, -5), (5, -5), (0, 5)],
                                        BACKWARD.filled(),
                                    ),
                            ))?;
                        }
                        _ => {}
                    }
                }
            }
            // Legend entries (drawn once each, off the data).
            let far = (f64::NAN, f64::NAN);
            chart
                .draw_series(std::iter::once(PathElement::new(vec![far], FORWARD)))?
                .label("forward whirl")
                .legend(|(x, y)| {
                    EmptyElement::at((x + 10, y))
                        + PathElement::new(vec![(-10, 0), (10, 0)], FORWARD.stroke_width(2))
                        + TriangleMarker::new((0, 0), 6, FORWARD.filled())
                });
            chart
                .draw_series(std::iter::once(PathElement::new(vec![far], BACKWARD)))?
                .label("backward whirl")
                .legend(|(x, y)| {
                    EmptyElement::at((x + 10, y))
                        + PathElement::new(vec![(-10, 0), (10, 0)], BACKWARD.stroke_width(2))
                        + Polygon::new(vec![(-5, -5), (5, -5), (0, 5)], BACKWARD.filled())
                });
            chart
                .draw_series(std::iter::once(PathElement::new(vec![far], LINE)))?
                .label("k × Ω excitation")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], LINE.stroke_width(2)));
            // Critical speeds.
            // Critical speeds at the same point (coinciding branches) get one label.
            let mut criticals: Vec<(f64, f64, String)> = Vec::new();
            for cs in c
                .critical_speeds()
                .iter()
                .filter(|cs| cs.frequency * s <= top)
            {
                let whirl = cs.whirl.map_or("?", Whirl::name);
                match criticals.last_mut() {
                    Some(last) if (last.0 - cs.speed).abs() <= 1e-9 * cs.speed.abs() => {
                        if !last.2.contains(whirl) {
                            last.2 = format!("{}, {whirl}", last.2);
                        }
                    }
                    _ => criticals.push((cs.speed, cs.frequency, whirl.to_string())),
                }
            }
            criticals.truncate(self.labelled_criticals);
            if !criticals.is_empty() {
                chart
                    .draw_series(
                        criticals
                            .iter()
                            .map(|cs| Circle::new((cs.0 * s, cs.1 * s), 7, BLACK.stroke_width(2))),
                    )?
                    .label("critical speed (refined)")
                    .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
                for (n, cs) in criticals.iter().enumerate() {
                    let text = format!("Ω{} = {} ({})", subscript(n + 1), tick(cs.0 * s, 5), cs.2);
                    // To the right of the point, alternately above and below, inside the chart.
                    let dy = if n % 2 == 0 { 0.06 } else { -0.03 };
                    let x = (cs.0 * s + 0.012 * (x1 - x0)).min(x1 - 0.3 * (x1 - x0));
                    let y = (cs.1 * s + dy * top).clamp(0.06 * top, 0.97 * top);
                    chart.draw_series(std::iter::once(Text::new(
                        text,
                        (x, y),
                        (FAMILY, 15).into_font().color(&BLACK),
                    )))?;
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font((FAMILY, 14))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(160, 160, 160))
                .draw()?;
            root.present()?;
        }
        Ok(path)
    }

    /// Draws the stability map (damping ratio of every branch against spin speed, the stability
    /// threshold marked) into `dir/name` (PNG).
    pub fn save_stability_map(&self, dir: &Path, name: &str) -> BoxResult<PathBuf> {
        register_font()?;
        std::fs::create_dir_all(dir)?;
        let path = dir.join(name);
        let c = self.campbell;
        let s = self.scale;
        let speeds: Vec<f64> = c.speeds().iter().map(|v| v * s).collect();
        let (x0, x1) = (speeds[0], *speeds.last().unwrap_or(&1.0));
        let shown: Vec<usize> = (0..c.branches().len())
            .filter(|&b| {
                c.branches()[b]
                    .frequencies()
                    .iter()
                    .any(|f| f.is_finite() && f * s <= self.max_frequency.unwrap_or(f64::INFINITY))
            })
            .collect();
        let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
        for &b in &shown {
            for z in c.branches()[b].damping_ratios() {
                if z.is_finite() {
                    lo = lo.min(z);
                    hi = hi.max(z);
                }
            }
        }
        let pad = 0.08 * (hi - lo).max(1e-6);
        let (lo, hi) = (lo - pad, hi + pad);
        {
            let root = BitMapBackend::new(&path, (900, 560)).into_drawing_area();
            root.fill(&WHITE)?;
            let area = root.titled(&self.title, (FAMILY, 22).into_font().color(&BLACK))?;
            let mut chart = ChartBuilder::on(&area)
                .margin(12)
                .margin_right(30)
                .x_label_area_size(44)
                .y_label_area_size(78)
                .build_cartesian_2d(x0..x1, lo..hi)?;
            chart
                .configure_mesh()
                .x_desc(format!("spin speed Ω ({})", self.unit))
                .y_desc("damping ratio ζ = −Re λ / |λ|")
                .label_style((FAMILY, 14))
                .x_label_formatter(&|v| tick(*v, 6))
                .y_label_formatter(&|v| tick(*v, 6))
                .axis_desc_style((FAMILY, 16))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()?;
            if lo < 0.0 {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, lo), (x1, 0.0)],
                        RGBColor(255, 215, 120).mix(0.35).filled(),
                    )))?
                    .label("unstable (ζ < 0)")
                    .legend(|(x, y)| {
                        Rectangle::new(
                            [(x, y - 6), (x + 20, y + 6)],
                            RGBColor(255, 215, 120).filled(),
                        )
                    });
            }
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x0, 0.0), (x1, 0.0)],
                LINE.stroke_width(1),
            )))?;
            for &b in &shown {
                let branch = &c.branches()[b];
                let z = branch.damping_ratios();
                let whirls = branch.whirls();
                for i in 1..speeds.len() {
                    if z[i - 1].is_finite() && z[i].is_finite() {
                        let w = whirls[i].or(whirls[i - 1]);
                        chart.draw_series(std::iter::once(PathElement::new(
                            vec![(speeds[i - 1], z[i - 1]), (speeds[i], z[i])],
                            color(w).stroke_width(2),
                        )))?;
                    }
                }
            }
            let far = (f64::NAN, f64::NAN);
            chart
                .draw_series(std::iter::once(PathElement::new(vec![far], FORWARD)))?
                .label("forward whirl")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], FORWARD.stroke_width(2))
                });
            chart
                .draw_series(std::iter::once(PathElement::new(vec![far], BACKWARD)))?
                .label("backward whirl")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BACKWARD.stroke_width(2))
                });
            if let Some(t) = c.stability_threshold() {
                let x = t.speed * s;
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(x, lo), (x, hi)],
                        8,
                        5,
                        BLACK.stroke_width(2),
                    ))?
                    .label(format!("threshold Ω_th = {:.6} {}", x, self.unit))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font((FAMILY, 14))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(160, 160, 160))
                .draw()?;
            root.present()?;
        }
        Ok(path)
    }
}

/// A number with at most `digits` significant digits, without trailing zeros.
fn tick(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

fn subscript(n: usize) -> String {
    const DIGITS: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    n.to_string()
        .chars()
        .map(|c| DIGITS[c.to_digit(10).unwrap_or(0) as usize])
        .collect()
}
