//! The README's embedding snippet ("Generate its solver at build time"),
//! compiled here; `tests/readme.rs` checks that the README shows this text.

use crate::arm;

// README snippet begin
use flexloop_runtime::{RK4, Solver, Stats, StepError, fixed_step};

/// One 1 ms RK4 step under a 2.5 N·m motor torque; the accelerations at its start.
pub fn step(state: &mut arm::State) -> Result<arm::Derivatives, StepError> {
    let mut inputs = arm::Inputs::zeros();
    inputs.loads[0] = 2.5; // arm::INPUTS[0] == "motor.r"
    let d = arm::Solver.derivatives(state, &inputs)?; // q̇, U̇, λ, prescribed-dof loads
    fixed_step(
        &arm::Solver,
        &RK4,
        0.0,
        state,
        1e-3,
        &mut |_, _| inputs,
        &mut Stats::default(),
    )?;
    Ok(d)
}
// README snippet end

#[cfg(test)]
mod tests {
    #[test]
    fn the_step_accelerates_the_arm_as_its_torque_balance_says() {
        let mut state = super::arm::INITIAL;
        let theta = state.q[0];
        let d = super::step(&mut state).unwrap();
        // θ̈ = (τ − m g c cos θ) / I_pin, with arm.toml's m = 2 kg, c = 0.5 m,
        // I_pin = 0.6 kg m²; round-off only (1e-12).
        let expected = (2.5 - 2.0 * 9.81 * 0.5 * libm::cos(theta)) / 0.6;
        assert!(
            (d.rate.u[0] - expected).abs() < 1e-12,
            "{} vs {expected}",
            d.rate.u[0]
        );
        // From rest, one 1 ms step moves the speed by θ̈ h to O(h²).
        assert!((state.u[0] - expected * 1e-3).abs() < 1e-4 * expected.abs());
    }
}
