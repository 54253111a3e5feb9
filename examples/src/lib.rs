//! A downstream-style `no_std` crate: a forward-dynamics solver generated at
//! build time from `mechanisms/arm.toml` (see `build.rs`), embedded in a
//! fixed-step control loop as flight or controller code would run it.
//! Nothing allocates and nothing panics: a solver error stops the loop and
//! is returned.
#![no_std]
#![forbid(unsafe_code)]

flexloop_runtime::include_solver!("arm");

pub mod readme;

use flexloop_runtime::nalgebra::{SVector, Vector1};
use flexloop_runtime::{Inputs, RK4, SolverError, State, Stats, StepError, fixed_step};

/// The plant's state: the motor angle (rad from the horizontal) and rate.
pub type ArmState = State<{ arm::NQ }, { arm::NU }>;

/// A PD law τ = k_p (θ* − θ) − k_d θ̇ on the motor.
#[derive(Debug, Clone, Copy)]
pub struct Pd {
    pub kp: f64,
    pub kd: f64,
    pub target: f64,
}

impl Pd {
    pub fn torque(&self, s: &ArmState) -> f64 {
        self.kp * (self.target - s.q[0]) - self.kd * s.u[0]
    }
}

/// Runs `steps` control periods of length `h` from `start`: the controller
/// samples the state, holds its torque over the period, and RK4 advances
/// the generated solver.
pub fn run(pd: &Pd, start: ArmState, h: f64, steps: u32) -> Result<ArmState, SolverError> {
    let mut s = start;
    let mut stats = Stats::default();
    for k in 0..steps {
        let hold = Inputs {
            loads: Vector1::new(pd.torque(&s)),
            prescribed: SVector::zeros(),
        };
        fixed_step(
            &arm::Solver,
            &RK4,
            k as f64 * h,
            &mut s,
            h,
            &mut |_, _| hold,
            &mut stats,
        )
        .map_err(|e| match e {
            StepError::Solver(e) => e,
            _ => SolverError::NonFiniteResult,
        })?;
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loop_settles_where_the_pd_torque_balances_gravity() {
        let pd = Pd {
            kp: 80.0,
            kd: 12.0,
            target: 0.3,
        };
        let end = run(&pd, arm::INITIAL, 1e-3, 20_000).unwrap();
        // At rest k_p (θ* − θ) = m g c cos θ with the file's m = 2 kg,
        // c = 0.5 m, g = 9.81 m/s²: solve by bisection on θ ∈ [0, θ*].
        let gravity_torque = |theta: f64| 2.0 * 9.81 * 0.5 * libm::cos(theta);
        let (mut lo, mut hi) = (0.0_f64, 0.3_f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if pd.kp * (pd.target - mid) > gravity_torque(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        // The closed loop is well damped (ζ ≈ 0.85 with I = 0.6 kg m²):
        // after 20 s the transient is below 1e-12; RK4 at 1 ms adds ~1e-13.
        assert!((end.q[0] - lo).abs() < 1e-9, "{} vs {lo}", end.q[0]);
        assert!(end.u[0].abs() < 1e-9);
    }

    #[test]
    fn the_generated_plant_has_the_hand_derived_dynamics() {
        // I θ̈ = τ − m g c cos θ with I = 0.6 kg m² about the pin.
        use flexloop_runtime::Solver;
        let mut s = ArmState::zeros();
        s.q[0] = 0.4;
        s.u[0] = -1.3;
        let tau = 2.5;
        let d = arm::Solver
            .derivatives(
                &s,
                &Inputs {
                    loads: Vector1::new(tau),
                    prescribed: SVector::zeros(),
                },
            )
            .unwrap();
        let expect = (tau - 2.0 * 9.81 * 0.5 * libm::cos(0.4)) / 0.6;
        assert!((d.rate.u[0] - expect).abs() < 1e-12 * expect.abs());
        assert_eq!(d.rate.q[0], -1.3);
    }
}
