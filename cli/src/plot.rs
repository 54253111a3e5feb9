//! Time-history plots of a simulation (SVG, with plotters): one panel per
//! group of quantities, over a shared time axis.

use nalgebra::Vector3;
use plotters::prelude::*;
use std::path::Path;

/// Curves sharing a y axis.
pub struct Panel {
    pub title: String,
    /// One (label, values at each time) per curve.
    pub curves: Vec<(String, Vec<f64>)>,
    /// The curves come in pairs of the same quantity from two runs, drawn
    /// in one colour: the first wide and pale, the second thin on top.
    pub paired: bool,
}

/// At most this many curves per panel (the rest are summarized in its
/// title), so that the legend stays readable.
const MAX_CURVES: usize = 8;

/// An SVG drawing area writing into a string.
type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// Draws into a string, then writes the file whole (through a temporary,
/// so an existing file is replaced only by a complete one).
fn write_drawing(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(Area<'_>) -> Result<(), String>,
) -> Result<(), String> {
    let mut svg = String::new();
    draw(SVGBackend::with_string(&mut svg, size).into_drawing_area())
        .map_err(|e| format!("error: cannot draw {}: {e}", path.display()))?;
    crate::output::write_atomic(path, svg.as_bytes())
}

/// Why plotters failed, as text.
fn fail(e: &dyn std::fmt::Display) -> String {
    e.to_string()
}

/// Writes the panels, stacked, as an SVG file.
pub fn write_svg(path: &Path, title: &str, t: &[f64], panels: &[Panel]) -> Result<(), String> {
    let height = 60 + 280 * panels.len().max(1) as u32;
    write_drawing(path, (1000, height), |root| draw_panels(&root, title, t, panels))
}

fn draw_panels(root: &Area<'_>, title: &str, t: &[f64], panels: &[Panel]) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(|e| fail(&e))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0),
    );
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    for (area, panel) in areas.iter().zip(panels) {
        let per = if panel.paired { 2 } else { 1 };
        let shown = &panel.curves[..panel.curves.len().min(per * MAX_CURVES)];
        let (lo, hi) = range(shown.iter().flat_map(|(_, v)| v.iter().copied()));
        let caption = if panel.curves.len() > per * MAX_CURVES {
            format!(
                "{} (first {MAX_CURVES} of {})",
                panel.title,
                panel.curves.len() / per
            )
        } else {
            panel.title.clone()
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(32)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_label_formatter(&|y| tick(*y, lo.abs().max(hi.abs())))
            .draw()
            .map_err(|e| fail(&e))?;
        for (i, (label, values)) in shown.iter().enumerate() {
            let color = Palette99::pick(i / per).to_rgba();
            let style = if panel.paired && i % 2 == 0 {
                color.mix(0.35).stroke_width(6)
            } else {
                color.stroke_width(1)
            };
            chart
                .draw_series(LineSeries::new(
                    t.iter().copied().zip(values.iter().copied()),
                    style,
                ))
                .map_err(|e| fail(&e))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))
}

/// A stroboscopic view (paper Fig. 9): each snapshot's segments in an
/// isometric projection of ground axes (x right-down, y left-down, z up),
/// coloured from blue (first) to red (last), to equal scale.
pub fn write_snapshots(
    path: &Path,
    title: &str,
    snapshots: &[(f64, Vec<[Vector3<f64>; 2]>)],
) -> Result<(), String> {
    write_drawing(path, (1000, 800), |root| draw_snapshots(&root, title, snapshots))
}

fn draw_snapshots(
    root: &Area<'_>,
    title: &str,
    snapshots: &[(f64, Vec<[Vector3<f64>; 2]>)],
) -> Result<(), String> {
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let project = |p: &Vector3<f64>| ((p.x - p.y) * c, p.z - (p.x + p.y) * s);
    let points: Vec<(f64, f64)> = snapshots
        .iter()
        .flat_map(|(_, lines)| lines.iter().flatten().map(project))
        .collect();
    let (x0, x1) = range(points.iter().map(|p| p.0));
    let (y0, y1) = range(points.iter().map(|p| p.1));
    // Equal scale: widen the shorter span to the drawing's aspect (1000 × 800
    // pixels less the margins).
    let (w, h) = (x1 - x0, y1 - y0);
    let aspect = 900.0 / 680.0;
    let (w, h) = if w / h > aspect {
        (w, w / aspect)
    } else {
        (h * aspect, h)
    };
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let (t0, t1) = (
        snapshots.first().map_or(0.0, |s| s.0),
        snapshots.last().map_or(0.0, |s| s.0),
    );
    let caption = format!(
        "{title}: {} snapshots, t = {t0} s (blue) to {t1} s (red)",
        snapshots.len()
    );
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 20))
        .margin(20)
        .build_cartesian_2d((cx - w / 2.0)..(cx + w / 2.0), (cy - h / 2.0)..(cy + h / 2.0))
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_axes()
        .draw()
        .map_err(|e| fail(&e))?;
    let last = snapshots.len().saturating_sub(1).max(1) as f64;
    for (i, (_, lines)) in snapshots.iter().enumerate() {
        let f = i as f64 / last;
        let color = RGBColor((40.0 + 200.0 * f) as u8, 60, (240.0 - 200.0 * f) as u8);
        for [a, b] in lines {
            chart
                .draw_series(LineSeries::new([project(a), project(b)], color.stroke_width(2)))
                .map_err(|e| fail(&e))?;
        }
    }
    // The ground axes at the origin, 10 % of the view each.
    let len = 0.1 * w.max(h);
    for (axis, name) in [(Vector3::x(), "x"), (Vector3::y(), "y"), (Vector3::z(), "z")] {
        let tip = project(&(axis * len));
        chart
            .draw_series(LineSeries::new([(0.0, 0.0), tip], BLACK.stroke_width(1)))
            .map_err(|e| fail(&e))?;
        chart
            .draw_series(std::iter::once(Text::new(name, tip, ("sans-serif", 16))))
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))
}

/// A tick label, in one style along an axis of the given magnitude:
/// plain for ordinary magnitudes, exponent form else; round-off zero as 0.
fn tick(y: f64, magnitude: f64) -> String {
    if y.abs() <= 1e-9 * magnitude {
        "0".into()
    } else if (1e-2..1e4).contains(&magnitude) {
        format!("{y:.3}")
    } else {
        format!("{y:.2e}")
    }
}

/// The finite values' range, widened so that a constant still has height.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        // No finite value at all (the fold left ±∞).
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-12 * lo.abs().max(hi.abs()).max(1.0));
    (lo - pad, hi + pad)
}
