//! The modal beam against the slice chains, sample by sample.

use crate::run::{Point, Run};

/// Richardson extrapolation in N of two slice-chain runs, N and 2N, of a
/// second-order discretization: x_∞ = (4 x_2N − x_N)/3 per sample.
pub fn extrapolate(coarse: &Run, fine: &Run) -> Vec<Point> {
    let ex = |a: f64, b: f64| (4.0 * b - a) / 3.0;
    coarse
        .points
        .iter()
        .zip(&fine.points)
        .map(|(a, b)| Point {
            t: b.t,
            hub: ex(a.hub, b.hub),
            tip: [ex(a.tip[0], b.tip[0]), ex(a.tip[1], b.tip[1])],
            energy: b.energy,
        })
        .collect()
}

/// How far one run is from another.
#[derive(Clone, Copy, Debug)]
pub struct Difference {
    /// max |Δ tip deflection (hub-frame y)| / max |tip deflection of `truth`|.
    pub tip: f64,
    /// max |Δ hub angle| (rad).
    pub hub: f64,
    /// The peak tip deflection of `truth` (m).
    pub peak: f64,
}

pub fn difference(run: &[Point], truth: &[Point]) -> Difference {
    assert_eq!(run.len(), truth.len(), "runs sampled alike");
    let peak = truth.iter().map(|p| p.tip[1].abs()).fold(0.0, f64::max);
    let (mut tip, mut hub) = (0.0_f64, 0.0_f64);
    for (a, b) in run.iter().zip(truth) {
        tip = tip.max((a.tip[1] - b.tip[1]).abs());
        hub = hub.max((a.hub - b.hub).abs());
    }
    Difference {
        tip: tip / peak,
        hub,
        peak,
    }
}

/// max |E(t) − E(0)| over a run.
pub fn energy_drift(run: &Run) -> f64 {
    let e0 = run.points[0].energy;
    run.points
        .iter()
        .map(|p| (p.energy - e0).abs())
        .fold(0.0, f64::max)
}
