//! Time-history plots of a simulation (SVG, with plotters): one panel per
//! group of quantities, over a shared time axis.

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

/// Writes the panels, stacked, as an SVG file.
pub fn write_svg(path: &Path, title: &str, t: &[f64], panels: &[Panel]) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("error: cannot draw {}: {e}", path.display());
    let height = 60 + 280 * panels.len().max(1) as u32;
    let root = SVGBackend::new(path, (1000, height)).into_drawing_area();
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
