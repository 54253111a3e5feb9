//! A downstream-style `no_std` crate: a forward-dynamics solver embedded in
//! a fixed-step control loop, as flight or controller code would run it.
//!
//! The plant here is a rigid pendulum written by hand against the runtime's
//! [`Solver`] trait; the code generator (issue #5) replaces it with a solver
//! generated at build time from a mechanism file. Nothing allocates and
//! nothing panics: a solver error stops the loop and is returned.
#![no_std]
#![forbid(unsafe_code)]

use flexloop_runtime::{
    Constraints, Derivatives, Inputs, RK4, Solver, SolverError, State, Stats, fixed_step,
};
use nalgebra::{SMatrix, SVector, Vector1};

/// A rigid body on a horizontal pin: mass m, center of mass at distance c,
/// inertia I about the pin, gravity g; θ from the horizontal; one torque input.
pub struct Pendulum {
    pub mass: f64,
    pub center: f64,
    pub inertia: f64,
    pub gravity: f64,
}

impl Solver<1, 1, 0, 1, 0> for Pendulum {
    fn quaternions(&self) -> &[usize] {
        &[]
    }

    /// I θ̈ = τ − m g c cos θ.
    fn derivatives(
        &self,
        s: &State<1, 1>,
        inputs: &Inputs<1, 0>,
    ) -> Result<Derivatives<1, 1, 0, 0>, SolverError> {
        if !s.is_finite() || !inputs.loads[0].is_finite() {
            return Err(SolverError::NonFiniteState);
        }
        let torque = inputs.loads[0] - self.mass * self.gravity * self.center * libm::cos(s.q[0]);
        Ok(Derivatives {
            rate: State {
                q: s.u,
                u: Vector1::new(torque / self.inertia),
            },
            lambda: SVector::zeros(),
            prescribed_loads: SVector::zeros(),
        })
    }

    fn rate_matrix(&self, _: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, SolverError> {
        Ok(SMatrix::identity())
    }

    fn constraints(&self, _: &SVector<f64, 1>) -> Result<Constraints<0, 1>, SolverError> {
        Ok(Constraints {
            residual: SVector::zeros(),
            jacobian: SMatrix::zeros(),
        })
    }

    fn energy(&self, s: &State<1, 1>) -> Result<f64, SolverError> {
        Ok(0.5 * self.inertia * s.u[0] * s.u[0] + self.mass * self.gravity * self.center * libm::sin(s.q[0]))
    }
}

/// A PD law τ = k_p (θ* − θ) − k_d θ̇.
#[derive(Debug, Clone, Copy)]
pub struct Pd {
    pub kp: f64,
    pub kd: f64,
    pub target: f64,
}

impl Pd {
    pub fn torque(&self, s: &State<1, 1>) -> f64 {
        self.kp * (self.target - s.q[0]) - self.kd * s.u[0]
    }
}

/// Runs `steps` control periods of length `h`: the controller samples the
/// state, holds its torque over the period, and RK4 advances the plant.
pub fn run(
    plant: &Pendulum,
    pd: &Pd,
    start: State<1, 1>,
    h: f64,
    steps: u32,
) -> Result<State<1, 1>, SolverError> {
    let mut s = start;
    let mut stats = Stats::default();
    for k in 0..steps {
        let hold = Inputs {
            loads: Vector1::new(pd.torque(&s)),
            prescribed: SVector::zeros(),
        };
        fixed_step(plant, &RK4, k as f64 * h, &mut s, h, &mut |_, _| hold, &mut stats).map_err(
            |e| match e {
                flexloop_runtime::StepError::Solver(e) => e,
                _ => SolverError::NonFiniteResult,
            },
        )?;
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loop_settles_where_the_pd_torque_balances_gravity() {
        let plant = Pendulum {
            mass: 2.0,
            center: 0.5,
            inertia: 0.6,
            gravity: 9.81,
        };
        let pd = Pd {
            kp: 80.0,
            kd: 12.0,
            target: 0.3,
        };
        let end = run(&plant, &pd, State::zeros(), 1e-3, 20_000).unwrap();
        // At rest: k_p (θ* − θ) = m g c cos θ; solve by bisection on θ ∈ [0, θ*].
        let (mut lo, mut hi) = (0.0_f64, 0.3_f64);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if pd.kp * (pd.target - mid) > plant.mass * plant.gravity * plant.center * mid.cos() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        assert!((end.q[0] - lo).abs() < 1e-9, "{} vs {lo}", end.q[0]);
        assert!(end.u[0].abs() < 1e-9);
    }
}
