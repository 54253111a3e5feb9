//! Each cross-check mechanism run the same way: the tip in the hub frame
//! from its own coordinates.

use crate::beam::{LENGTH, SPIN_UP, segment_tip};
use crate::run::{Run, run};
use crate::solvers::*;
use flexloop_model::Model;
use nalgebra::DVector;

/// The tip's mode shapes φ_tip (3 × n) of a modal mechanism written by build.rs.
fn tip_shapes(file: &str) -> nalgebra::Matrix3xX<f64> {
    let path = std::path::Path::new(env!("OUT_DIR")).join(file);
    let model: Model = flexloop_model::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let body = &model.bodies[0];
    body.nodes
        .iter()
        .find(|n| n.name == "tip")
        .expect("a tip node")
        .phi
        .clone()
}

/// Sampling of every run: 1 ms.
pub const INTERVAL: f64 = 1e-3;

/// Runs a cross-check mechanism with the hub driven by `drive` (its
/// torque, or its prescribed acceleration).
macro_rules! modal_run {
    ($fn:ident, $m:ident, $length:expr) => {
        /// The modal beam: tip = (L, 0) + φ_tip q.
        pub fn $fn(t_end: f64, rtol: f64, drive: impl Fn(f64) -> f64) -> Run {
            let phi = tip_shapes(concat!(stringify!($m), ".toml"));
            let tip = move |s: &$m::State| {
                let q = DVector::from_column_slice(&s.q.as_slice()[1..]);
                let d = &phi * q;
                [$length + d[0], d[1]]
            };
            run(&$m::Solver, $m::INITIAL, t_end, INTERVAL, rtol, tip, &drive)
        }
    };
}

macro_rules! segment_run {
    ($fn:ident, $m:ident, $length:expr) => {
        /// The slice chain: tip from the hinge angles.
        pub fn $fn(t_end: f64, rtol: f64, drive: impl Fn(f64) -> f64) -> Run {
            let tip = |s: &$m::State| segment_tip($length, &s.q.as_slice()[1..]);
            run(&$m::Solver, $m::INITIAL, t_end, INTERVAL, rtol, tip, &drive)
        }
    };
}

#[cfg(feature = "tables")]
modal_run!(pendulum_paper_4, pendulum_paper_4, LENGTH);
modal_run!(pendulum_paper_8, pendulum_paper_8, LENGTH);
#[cfg(feature = "tables")]
modal_run!(pendulum_exact_4, pendulum_exact_4, LENGTH);
modal_run!(pendulum_exact_8, pendulum_exact_8, LENGTH);
#[cfg(feature = "tables")]
modal_run!(pendulum_stiffened_4, pendulum_stiffened_4, LENGTH);
modal_run!(pendulum_stiffened_8, pendulum_stiffened_8, LENGTH);
#[cfg(feature = "tables")]
modal_run!(pendulum_corrected_4, pendulum_corrected_4, LENGTH);
modal_run!(pendulum_corrected_8, pendulum_corrected_8, LENGTH);
#[cfg(feature = "tables")]
segment_run!(pendulum_segments_10, pendulum_segments_10, LENGTH);
#[cfg(feature = "tables")]
segment_run!(pendulum_segments_20, pendulum_segments_20, LENGTH);
segment_run!(pendulum_segments_40, pendulum_segments_40, LENGTH);
segment_run!(pendulum_segments_80, pendulum_segments_80, LENGTH);
#[cfg(feature = "tables")]
segment_run!(pendulum_segments_160, pendulum_segments_160, LENGTH);
#[cfg(feature = "tables")]
modal_run!(slew_paper_4, slew_paper_4, LENGTH);
#[cfg(feature = "tables")]
modal_run!(slew_paper_8, slew_paper_8, LENGTH);
#[cfg(feature = "tables")]
modal_run!(slew_exact_4, slew_exact_4, LENGTH);
#[cfg(feature = "tables")]
modal_run!(slew_exact_8, slew_exact_8, LENGTH);
#[cfg(feature = "tables")]
modal_run!(slew_stiffened_4, slew_stiffened_4, LENGTH);
#[cfg(feature = "tables")]
modal_run!(slew_stiffened_8, slew_stiffened_8, LENGTH);
#[cfg(feature = "tables")]
modal_run!(slew_corrected_4, slew_corrected_4, LENGTH);
#[cfg(feature = "tables")]
modal_run!(slew_corrected_8, slew_corrected_8, LENGTH);
#[cfg(feature = "tables")]
segment_run!(slew_segments_10, slew_segments_10, LENGTH);
#[cfg(feature = "tables")]
segment_run!(slew_segments_20, slew_segments_20, LENGTH);
#[cfg(feature = "tables")]
segment_run!(slew_segments_40, slew_segments_40, LENGTH);
#[cfg(feature = "tables")]
segment_run!(slew_segments_80, slew_segments_80, LENGTH);
#[cfg(feature = "tables")]
segment_run!(slew_segments_160, slew_segments_160, LENGTH);

modal_run!(spin_stiffened_8, spin_stiffened_8, SPIN_UP.length);
modal_run!(spin_exact_8, spin_exact_8, SPIN_UP.length);
#[cfg(feature = "tables")]
modal_run!(spin_paper_8, spin_paper_8, SPIN_UP.length);
segment_run!(spin_segments_10, spin_segments_10, SPIN_UP.length);
segment_run!(spin_segments_20, spin_segments_20, SPIN_UP.length);
#[cfg(feature = "tables")]
segment_run!(spin_segments_40, spin_segments_40, SPIN_UP.length);

/// The spin-up's hub acceleration (rad/s²), the rate of mechanisms/
/// spin_up_beam.toml's Ω(t): (Ω_s/T_s)(1 − cos 2πt/T_s) for t < T_s, then 0,
/// with Ω_s = [`SPIN_RATE`] and T_s = [`SPIN_TIME`].
pub fn spin_up(t: f64) -> f64 {
    if t < SPIN_TIME {
        SPIN_RATE / SPIN_TIME * (1.0 - (2.0 * std::f64::consts::PI * t / SPIN_TIME).cos())
    } else {
        0.0
    }
}

/// The spin-up's final rate Ω_s (rad/s) and duration T_s (s).
pub const SPIN_RATE: f64 = 6.0;
pub const SPIN_TIME: f64 = 15.0;

#[cfg(feature = "tables")]
/// The smooth slew's hub torque: sin(2πt) sin²(πt) N·m for 1 s, then none.
pub fn slew_torque(t: f64) -> f64 {
    let pi = std::f64::consts::PI;
    if t < 1.0 {
        (2.0 * pi * t).sin() * (pi * t).sin().powi(2)
    } else {
        0.0
    }
}
