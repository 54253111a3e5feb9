//! Linearly implicit integration for stiff runs: the Rosenbrock–W method
//! ROS34PW2 (Rang & Angermann 2005: 4 stages, order 3 with an embedded
//! order 2, L-stable and stiffly accurate), with error control.
//!
//! Each stage solves (I − hγA) kᵢ = h f(y + Σ αᵢⱼkⱼ) + hA Σ γᵢⱼkⱼ. As a
//! W-method it keeps its order for any matrix A, which is what makes it
//! cheap here:
//! - A is the Jacobian of (q̇, U̇) with ∂q̇/∂q dropped: A = [[0, W], [J_uq,
//!   J_uu]], with J_uq = J_uθ Ξ(q) from the tangent columns J_uθ
//!   ([`crate::tangent`]; Ξ maps δq to its tangent components). The
//!   stiffness is in J_uq (modal stiffness) and J_uu (damping); ∂(W U)/∂q
//!   is of the order of the angular speeds.
//! - Then (I − hγA) k = r reduces to one NU × NU system: with
//!   S = I − hγJ_uu − (hγ)² J_uq W, k_U = S⁻¹(r_U + hγ J_uq r_q) and
//!   k_q = r_q + hγ W k_U. J_uq W is formed once per Jacobian, S factored
//!   once per step size, and every matrix has the solver's compile-time
//!   sizes.
//! - A Jacobian serves up to [`REUSE`] accepted steps, until it fails the
//!   secant test ([`SECANT`]) or a step is rejected twice, and the step size is held while the controller
//!   would grow it by less than [`HOLD`], so that S is refactored only
//!   when h changes.
//!
//! J is the solver's own ([`Solver::jacobian`], exact) or, for a solver
//! built without it, forward differences of `derivatives`.
//!
//! The error control watches every component, or the joint coordinates
//! alone ([`ErrorScope`]): the rigid-body motion, for runs whose modes
//! follow it quasi-statically (from a [`crate::relax`]ed start).

use crate::State;
use crate::integrate::{AdaptiveOptions, Stats, StepError};
use crate::jacobian::Jacobian;
use crate::linalg::Lu;
use crate::solver::{Inputs, Solver, SolverError};
use crate::tangent;
use nalgebra::{SMatrix, SVector};

/// γ, the diagonal of Γ.
const GAMMA: f64 = 0.435_866_521_508_459;
/// αᵢⱼ (strictly lower), row-major by stage.
const ALPHA: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [0.871_733_043_016_918, 0.0, 0.0],
    [0.844_570_600_153_694_2, -0.112_990_642_364_841_85, 0.0],
    [0.0, 0.0, 1.0],
];
/// γᵢⱼ below the diagonal.
const GAMMAS: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [-0.871_733_043_016_918, 0.0, 0.0],
    [-0.903_380_570_130_440_8, 0.054_180_672_388_095_326, 0.0],
    [
        0.242_123_807_060_953_46,
        -1.223_250_583_904_514_7,
        0.545_260_255_335_102_1,
    ],
];
/// Weights of the order-3 solution and of the embedded order-2 one.
const B: [f64; 4] = [
    0.242_123_807_060_953_46,
    -1.223_250_583_904_514_7,
    1.545_260_255_335_102,
    0.435_866_521_508_459,
];
const B_EMBEDDED: [f64; 4] = [
    0.378_109_031_458_193_7,
    -0.096_042_292_212_423_18,
    0.5,
    0.217_933_260_754_229_5,
];

/// Accepted steps a Jacobian serves at most before it is rebuilt: a
/// Jacobian costs NQ + NU evaluations or more, a step four. Sooner, a step
/// rejected twice rebuilds it, and so does the secant test ([`SECANT`]).
pub const REUSE: u32 = 100;

/// The secant test of a Jacobian in use: the step's first two stages
/// evaluate f at y and at y + Δx (Δx = α₂₁k₁), and when A mispredicts the
/// change of U̇ between them, ‖Δf_U − (AΔx)_U‖ > SECANT · ‖(AΔx)_U‖, the
/// next step rebuilds it. Along k₁ the stiff directions dominate Δf, so
/// this watches what the method's stability rests on, at no extra
/// evaluation. Measured on the relaxed paper mechanisms (1 s, watching the
/// joints): a fixed reuse of 30 steps let whirling_chain_12's joint error
/// grow 8× past its tolerance unseen; with this test (0.3) its errors stay
/// at their tolerance while multiloop_12 runs on 4–8 Jacobians instead of
/// 15–29.
pub const SECANT: f64 = 0.3;

/// Growth of the step the controller may propose without it being taken:
/// below it h is held and S reused.
pub const HOLD: f64 = 1.2;

/// The step-size exponent: 1 / (embedded order + 1).
const EXPONENT: f64 = 1.0 / 3.0;

/// Which components the error control of a step watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorScope {
    /// Every coordinate and speed.
    #[default]
    All,
    /// The joint coordinates ([`Solver::joint_coordinates`]), the speeds
    /// and the modal coordinates integrated but not controlled. Their errors
    /// reach the joints through the dynamics, where they are watched; a
    /// mechanism without modes watches its coordinates.
    Joints,
}

/// A Rosenbrock–W integrator and its state: the step proposed, the
/// Jacobian in use and its age, the factored S. Large (the Jacobian's
/// blocks and S are inline): keep it in a static or a box. A step holds
/// no matrix of its own on the stack (`cargo run --release -p
/// flexloop-benches --features stiff --bin stack`).
#[derive(Debug, Clone)]
pub struct Rosenbrock<const NQ: usize, const NU: usize, const NC: usize, const NI: usize> {
    pub options: AdaptiveOptions,
    pub scope: ErrorScope,
    h: f64,
    jacobian: Jacobian<NQ, NU, NC, NI>,
    /// J_uq = J_uθ Ξ(q), of the Jacobian in use.
    uq: SMatrix<f64, NU, NQ>,
    /// J_uq W.
    coupling: SMatrix<f64, NU, NU>,
    /// Accepted steps since the Jacobian was built; `None` without one.
    age: Option<u32>,
    /// S factored, valid for the h of `factored`.
    lu: Lu<NU>,
    factored: Option<f64>,
    pub stats: Stats,
    /// Jacobians built, how many of them by differences, and factorizations of S.
    pub jacobians: u64,
    pub differenced: u64,
    pub factorizations: u64,
    /// The secant test failed: the next step rebuilds the Jacobian.
    stale: bool,
}

impl<const NQ: usize, const NU: usize, const NC: usize, const NI: usize> Rosenbrock<NQ, NU, NC, NI> {
    /// Watching every component ([`Self::scope`] changes it).
    pub fn new(options: AdaptiveOptions) -> Self {
        Rosenbrock {
            options,
            scope: ErrorScope::All,
            h: options.h_initial,
            jacobian: Jacobian::zeros(),
            uq: SMatrix::zeros(),
            coupling: SMatrix::zeros(),
            age: None,
            lu: Lu::storage(),
            factored: None,
            stats: Stats::default(),
            jacobians: 0,
            differenced: 0,
            factorizations: 0,
            stale: false,
        }
    }

    /// The step the controller proposes next.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Builds J at (y, inputs): the solver's, else forward differences of
    /// `derivatives` with steps √ε·max(1, |x|) (√ε along a quaternion's
    /// rotations; the W-method needs no more); then J_uq and J_uq W.
    fn build<S, const NP: usize>(
        &mut self,
        solver: &S,
        y: &State<NQ, NU>,
        inputs: &Inputs<NI, NP>,
    ) -> Result<(), SolverError>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        self.jacobians += 1;
        self.factored = None;
        if solver.jacobian(y, inputs, &mut self.jacobian)? {
            self.stats.evaluations += (NU + NU + NI) as u64;
        } else {
            self.difference(solver, y, inputs)?;
        }
        self.ambient(&y.q, solver.quaternions());
        self.uq.mul_to(&self.jacobian.qdot_u, &mut self.coupling);
        Ok(())
    }

    /// J by forward differences of `derivatives`.
    fn difference<S, const NP: usize>(
        &mut self,
        solver: &S,
        y: &State<NQ, NU>,
        inputs: &Inputs<NI, NP>,
    ) -> Result<(), SolverError>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        self.differenced += 1;
        let f0 = solver.derivatives(y, inputs)?.rate;
        let j = &mut self.jacobian;
        let mut direction = SVector::<f64, NQ>::zeros();
        for k in 0..NU + NU {
            let mut x = *y;
            let h = if k < NU {
                tangent::direction(y.q.as_slice(), solver.quaternions(), k, direction.as_mut_slice());
                let scale = match tangent::slot(solver.quaternions(), k) {
                    tangent::Slot::Coordinate(i) => {
                        y.q.get(i).map_or(1.0, |v| libm::fmax(1.0, libm::fabs(*v)))
                    }
                    tangent::Slot::Rotation { .. } => 1.0,
                };
                let h = libm::sqrt(f64::EPSILON) * scale;
                x.q += direction * h;
                h
            } else {
                let value = &mut x.u[k - NU];
                let h = libm::sqrt(f64::EPSILON) * libm::fmax(1.0, libm::fabs(*value));
                *value += h;
                h
            };
            let f = solver.derivatives(&x, inputs)?.rate;
            let dq = (f.q - f0.q) / h;
            let du = (f.u - f0.u) / h;
            if k < NU {
                j.qdot_q.set_column(k, &dq);
                j.udot_q.set_column(k, &du);
            } else {
                j.qdot_u.set_column(k - NU, &dq);
                j.udot_u.set_column(k - NU, &du);
            }
        }
        self.stats.evaluations += (NU + NU + 1) as u64;
        Ok(())
    }

    /// J_uq = J_uθ Ξ(q), column by column: Ξ's column of coordinate m has
    /// one entry, or a quaternion entry's three.
    fn ambient(&mut self, q: &SVector<f64, NQ>, quaternions: &[usize]) {
        let mut unit = SVector::<f64, NQ>::zeros();
        let mut c = SVector::<f64, NU>::zeros();
        for m in 0..NQ {
            unit[m] = 1.0;
            tangent::components(q.as_slice(), quaternions, unit.as_slice(), c.as_mut_slice());
            unit[m] = 0.0;
            let mut column = self.uq.column_mut(m);
            column.fill(0.0);
            for (k, &ck) in c.iter().enumerate() {
                if ck != 0.0 {
                    column.axpy(ck, &self.jacobian.udot_q.column(k), 1.0);
                }
            }
        }
    }

    /// S = I − hγJ_uu − (hγ)² J_uq W factored for `h` (reused while h is);
    /// false when S is singular.
    fn factor(&mut self, h: f64) -> bool {
        if self.factored == Some(h) {
            return true;
        }
        let hg = h * GAMMA;
        let (juu, coupling) = (&self.jacobian.udot_u, &self.coupling);
        self.factorizations += 1;
        let regular = self.lu.refactor(|i, j| {
            let identity = if i == j { 1.0 } else { 0.0 };
            identity - juu[(i, j)] * hg - coupling[(i, j)] * (hg * hg)
        });
        self.factored = regular.then_some(h);
        regular
    }

    /// k with (I − hγA) k = r, S factored.
    fn solve(&self, h: f64, r: &State<NQ, NU>) -> State<NQ, NU> {
        let hg = h * GAMMA;
        let j = &self.jacobian;
        let u = match self.factored {
            Some(_) => self.lu.solve(&(r.u + self.uq * r.q * hg)),
            None => SVector::repeat(f64::NAN),
        };
        State {
            q: r.q + j.qdot_u * u * hg,
            u,
        }
    }

    /// Takes one accepted step from (t, y), not past `t_stop`, with the
    /// inputs at (t, y) held over the step; returns the new time.
    pub fn step<S, const NP: usize>(
        &mut self,
        solver: &S,
        t: f64,
        y: &mut State<NQ, NU>,
        t_stop: f64,
        inputs: &mut impl FnMut(f64, &State<NQ, NU>) -> Inputs<NI, NP>,
    ) -> Result<f64, StepError>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let o = self.options;
        o.check().map_err(StepError::InvalidOptions)?;
        let input = inputs(t, y);
        let marks = solver.joint_coordinates();
        let watched = (self.scope == ErrorScope::Joints)
            .then(|| SVector::<bool, NQ>::from_fn(|i, _| marks.get(i).copied().unwrap_or(true)));
        let mut rejected = false;
        loop {
            let (h, limited) = o.trial(self.h, t, t_stop)?;
            if core::mem::take(&mut self.stale) {
                self.age = None;
            }
            if self.age.is_none_or(|a| a >= REUSE) {
                self.build(solver, y, &input)?;
                self.age = Some(0);
            }
            let trial = self.factor(h).then(|| self.stages(solver, y, h, &input));
            let (y_new, err) = match trial {
                Some(Ok(r)) if r.0.is_finite() => r,
                Some(Err(e))
                    if !matches!(e, SolverError::NonFiniteResult | SolverError::SingularMassMatrix) =>
                {
                    return Err(StepError::Solver(e));
                }
                _ => {
                    self.reject(h * o.factor_min, rejected)?;
                    rejected = true;
                    continue;
                }
            };
            let norm = y.error_norm_over(&y_new, &err, o.rtol, o.atol, watched.as_ref());
            let factor = o.factor(norm, EXPONENT);
            if norm <= 1.0 {
                *y = y_new;
                y.normalize_quaternions(solver.quaternions());
                self.stats.accepted += 1;
                self.age = self.age.map(|a| a + 1);
                // Growth below HOLD keeps h (and S); a step cut short to hit
                // t_stop says nothing about the step the error allows.
                let grown = if (1.0..HOLD).contains(&factor) {
                    h
                } else {
                    h * factor
                };
                self.h = if limited { self.h.max(grown) } else { grown };
                return Ok(if limited { t_stop } else { t + h });
            }
            self.reject(h * factor.min(1.0), rejected)?;
            rejected = true;
        }
    }

    /// A rejected trial: the next is `h`; after a second rejection of the
    /// same step, with a fresh Jacobian (a stale one may be why: a first
    /// rejection is most often the step-size control's overshoot).
    fn reject(&mut self, h: f64, again: bool) -> Result<(), StepError> {
        self.stats.rejected += 1;
        self.h = h;
        if again && self.age.is_some_and(|a| a > 0) {
            self.age = None;
        }
        if self.h < self.options.h_min {
            return Err(StepError::StepSizeUnderflow { h: self.h });
        }
        Ok(())
    }

    /// The secant test ([`SECANT`]) of the Jacobian in use, from the first
    /// stage k₁ and f at its start and at its second stage's point.
    fn secant(&mut self, k1: &State<NQ, NU>, f1: &State<NQ, NU>, f2: &State<NQ, NU>) {
        let j = &self.jacobian;
        let dx = k1.scaled(ALPHA[1][0]);
        let predicted = self.uq * dx.q + j.udot_u * dx.u;
        let change = f2.u - f1.u;
        if (change - predicted).norm() > SECANT * predicted.norm() {
            self.stale = true;
        }
    }

    /// The four stages: the order-3 solution and its error estimate.
    fn stages<S, const NP: usize>(
        &mut self,
        solver: &S,
        y: &State<NQ, NU>,
        h: f64,
        input: &Inputs<NI, NP>,
    ) -> Result<(State<NQ, NU>, State<NQ, NU>), SolverError>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        // A kⱼ comes from stage j's own equation, (I − hγA) kⱼ = rⱼ, as
        // A kⱼ = (kⱼ − rⱼ) / (hγ): no product with A (Hairer & Wanner's
        // transformed form, IV.7.25, in the original variables).
        let mut first = State::<NQ, NU>::zeros();
        let mut k = [State::<NQ, NU>::zeros(); 4];
        let mut ak = [State::<NQ, NU>::zeros(); 4];
        for i in 0..4 {
            let (mut x, mut ag) = (*y, State::zeros());
            for j in 0..i {
                x = x.add_scaled(ALPHA[i][j], &k[j]);
                ag = ag.add_scaled(GAMMAS[i][j], &ak[j]);
            }
            self.stats.evaluations += 1;
            let f = solver.derivatives(&x, input)?.rate;
            match i {
                0 => first = f,
                1 if self.age.is_some_and(|a| a > 0) => self.secant(&k[0], &first, &f),
                _ => {}
            }
            let r = State::zeros().add_scaled(h, &f).add_scaled(h, &ag);
            k[i] = self.solve(h, &r);
            ak[i] = k[i].add_scaled(-1.0, &r).scaled(1.0 / (h * GAMMA));
        }
        let (mut next, mut err) = (*y, State::zeros());
        for i in 0..4 {
            next = next.add_scaled(B[i], &k[i]);
            err = err.add_scaled(B[i] - B_EMBEDDED[i], &k[i]);
        }
        Ok((next, err))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions the coefficients must meet (Hairer & Wanner,
    /// Table IV.7.1, with βᵢⱼ = αᵢⱼ + γᵢⱼ), and L-stability R(∞) = 0.
    #[test]
    fn the_tableau_has_order_three_and_is_l_stable() {
        let beta = |i: usize, j: usize| ALPHA[i][j] + GAMMAS[i][j];
        let alpha_sum = |i: usize| (0..i).map(|j| ALPHA[i][j]).sum::<f64>();
        let beta_sum = |i: usize| (0..i).map(|j| beta(i, j)).sum::<f64>();
        for (w, order) in [(B, 3), (B_EMBEDDED, 2)] {
            let sum = |f: &dyn Fn(usize) -> f64| (0..4).map(|i| w[i] * f(i)).sum::<f64>();
            assert!((sum(&|_| 1.0) - 1.0).abs() < 1e-15);
            assert!((sum(&beta_sum) - (0.5 - GAMMA)).abs() < 1e-15);
            // The W-method's own order-2 condition (J arbitrary): Σ bᵢαᵢ = ½.
            assert!((sum(&alpha_sum) - 0.5).abs() < 1e-15);
            if order == 3 {
                assert!((sum(&|i| alpha_sum(i).powi(2)) - 1.0 / 3.0).abs() < 1e-15);
                let nested = sum(&|i| (0..i).map(|j| beta(i, j) * beta_sum(j)).sum());
                assert!((nested - (1.0 / 6.0 - GAMMA + GAMMA * GAMMA)).abs() < 1e-15);
            }
        }
        // R(∞) = 1 − bᵀ(B + γI)⁻¹𝟙 with B = (βᵢⱼ) lower triangular.
        let mut x = [0.0; 4];
        for i in 0..4 {
            let s: f64 = (0..i).map(|j| beta(i, j) * x[j]).sum();
            x[i] = (1.0 - s) / GAMMA;
        }
        let r_inf = 1.0 - (0..4).map(|i| B[i] * x[i]).sum::<f64>();
        assert!(r_inf.abs() < 1e-14, "R(∞) = {r_inf}");
    }
}
