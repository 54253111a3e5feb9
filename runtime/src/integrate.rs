//! Explicit Runge–Kutta integration of (q̇, U̇) = f(t, q, U): fixed steps,
//! and adaptive steps with error control and rejection.

use crate::State;
use crate::solver::{Inputs, Solver, SolverError};
use crate::tableau::{DORMAND_PRINCE, KUTTA_MERSON, MAX_STAGES, Tableau};

/// Why a step could not be taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepError {
    /// The solver failed at an accepted point (or at every step size tried).
    Solver(SolverError),
    /// The error control asked for a step below `h_min`.
    StepSizeUnderflow { h: f64 },
    /// `max_steps` accepted steps did not reach the end time (of the call,
    /// or the next sample of a run).
    TooManySteps { steps: u64 },
    /// The step-size control cannot work with these options
    /// ([`AdaptiveOptions::check`]).
    InvalidOptions(&'static str),
}

impl From<SolverError> for StepError {
    fn from(e: SolverError) -> Self {
        StepError::Solver(e)
    }
}

impl core::error::Error for StepError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            StepError::Solver(e) => Some(e),
            _ => None,
        }
    }
}

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::Solver(e) => write!(f, "{e}"),
            StepError::StepSizeUnderflow { h } => write!(f, "step size {h:e} s fell below the minimum"),
            StepError::TooManySteps { steps } => {
                write!(
                    f,
                    "the cap of {steps} steps was reached before the next output or end time"
                )
            }
            StepError::InvalidOptions(why) => write!(f, "invalid step-size options: {why}"),
        }
    }
}

/// Counts of the work done.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
    pub evaluations: u64,
}

/// The stages of one step from (t, y) with step h. `first`, when given,
/// is f(t, y) (first same as last). Returns the new state, the error
/// estimate (zero without an embedded formula), the last stage and the
/// inputs it was evaluated with.
#[allow(clippy::too_many_arguments)]
fn rk_stages<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    tab: &Tableau,
    t: f64,
    y: &State<NQ, NU>,
    h: f64,
    first: Option<State<NQ, NU>>,
    inputs: &mut impl FnMut(f64, &State<NQ, NU>) -> Inputs<NI, NP>,
    stats: &mut Stats,
) -> Result<Stages<NQ, NU, NI, NP>, SolverError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let mut k = [State::<NQ, NU>::zeros(); MAX_STAGES];
    let mut last_input = Inputs::zeros();
    for i in 0..tab.stages {
        if i == 0
            && let Some(f0) = first
        {
            k[0] = f0;
            continue;
        }
        let mut yi = *y;
        for (j, kj) in k.iter().enumerate().take(i) {
            let a = tab.a[i][j];
            if a != 0.0 {
                yi = yi.add_scaled(h * a, kj);
            }
        }
        let ti = t + tab.c[i] * h;
        let input = inputs(ti, &yi);
        k[i] = solver.derivatives(&yi, &input)?.rate;
        stats.evaluations += 1;
        last_input = input;
    }
    let (mut y_new, mut err) = (*y, State::zeros());
    for (i, ki) in k.iter().enumerate().take(tab.stages) {
        if tab.b[i] != 0.0 {
            y_new = y_new.add_scaled(h * tab.b[i], ki);
        }
        if let Some(e) = tab.e.filter(|e| e[i] != 0.0) {
            err = err.add_scaled(h * e[i], ki);
        }
    }
    Ok((y_new, err, k[tab.stages - 1], last_input))
}

/// What [`rk_stages`] returns.
type Stages<const NQ: usize, const NU: usize, const NI: usize, const NP: usize> =
    (State<NQ, NU>, State<NQ, NU>, State<NQ, NU>, Inputs<NI, NP>);

/// One fixed step of any tableau (RK4 for fixed-step simulation); unit
/// quaternions are renormalized afterwards.
pub fn fixed_step<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    tab: &Tableau,
    t: f64,
    y: &mut State<NQ, NU>,
    h: f64,
    inputs: &mut impl FnMut(f64, &State<NQ, NU>) -> Inputs<NI, NP>,
    stats: &mut Stats,
) -> Result<(), StepError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let (y_new, _, _, _) = rk_stages(solver, tab, t, y, h, None, inputs, stats)?;
    if !y_new.is_finite() {
        return Err(StepError::Solver(SolverError::NonFiniteResult));
    }
    *y = y_new;
    y.normalize_quaternions(solver.quaternions());
    stats.accepted += 1;
    Ok(())
}

/// Settings of the adaptive step-size control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance on each component.
    pub rtol: f64,
    /// Absolute tolerance on each component.
    pub atol: f64,
    /// First step tried (s).
    pub h_initial: f64,
    pub h_min: f64,
    pub h_max: f64,
    /// Cap on accepted steps in one `integrate` call, and between two
    /// samples of a `driver::simulate` run (so a run of any length is
    /// bounded without being cut short).
    pub max_steps: u64,
    /// Safety factor on the optimal step.
    pub safety: f64,
    /// Bounds on the step-size ratio between steps.
    pub factor_min: f64,
    pub factor_max: f64,
}

impl AdaptiveOptions {
    /// Why the step-size control cannot work with these options, if it
    /// cannot: tolerances must be non-negative and finite and not both zero
    /// (the error norm would be 0/0), steps positive with h_min ≤ h_max,
    /// the safety factor in (0, 1], factor_min in (0, 1), factor_max > 1.
    pub fn check(&self) -> Result<(), &'static str> {
        let tolerance = |x: f64| x >= 0.0 && x.is_finite();
        if !(tolerance(self.rtol) && tolerance(self.atol)) {
            return Err("rtol and atol must be non-negative numbers");
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return Err("rtol and atol cannot both be zero");
        }
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if !(positive(self.h_initial) && positive(self.h_min) && self.h_max >= self.h_min) {
            return Err("h_initial and h_min must be positive numbers, h_max at least h_min");
        }
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return Err("the safety factor must be in (0, 1]");
        }
        if !(self.factor_min > 0.0
            && self.factor_min < 1.0
            && self.factor_max > 1.0
            && self.factor_max.is_finite())
        {
            return Err("factor_min must be in (0, 1) and factor_max a number above 1");
        }
        Ok(())
    }
}

impl AdaptiveOptions {
    /// The step to try from t toward `t_stop` given the `proposed` one, and
    /// whether it was cut to land on `t_stop`; an error below `h_min`.
    pub(crate) fn trial(&self, proposed: f64, t: f64, t_stop: f64) -> Result<(f64, bool), StepError> {
        let remaining = t_stop - t;
        let limited = proposed >= remaining;
        let h = if limited {
            remaining
        } else {
            proposed.min(self.h_max)
        };
        if h < self.h_min && !limited {
            return Err(StepError::StepSizeUnderflow { h });
        }
        Ok((h, limited))
    }

    /// The step-size factor for an error norm: safety · norm^(−exponent)
    /// (exponent 1 / (embedded order + 1)) within the bounds; the smallest
    /// for an estimate that overflowed.
    pub(crate) fn factor(&self, norm: f64, exponent: f64) -> f64 {
        if !norm.is_finite() {
            self.factor_min
        } else if norm == 0.0 {
            self.factor_max
        } else {
            (self.safety * libm::pow(norm, -exponent)).clamp(self.factor_min, self.factor_max)
        }
    }
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        AdaptiveOptions {
            rtol: 1e-8,
            atol: 1e-10,
            h_initial: 1e-3,
            h_min: 1e-12,
            h_max: f64::INFINITY,
            max_steps: 10_000_000,
            safety: 0.9,
            factor_min: 0.2,
            factor_max: 5.0,
        }
    }
}

/// The embedded pairs available for adaptive steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Embedded {
    /// Kutta–Merson 4(5), the paper's choice.
    KuttaMerson,
    /// Dormand–Prince 5(4).
    DormandPrince,
}

impl Embedded {
    pub fn tableau(self) -> Tableau {
        match self {
            Embedded::KuttaMerson => KUTTA_MERSON,
            Embedded::DormandPrince => DORMAND_PRINCE,
        }
    }
}

/// An adaptive integrator: an embedded tableau and its step-size state.
#[derive(Debug, Clone, Copy)]
pub struct Adaptive<const NQ: usize, const NU: usize, const NI: usize, const NP: usize> {
    tab: Tableau,
    pub options: AdaptiveOptions,
    /// Step proposed for the next step.
    h: f64,
    /// f at the current point, when the tableau is FSAL and it is known:
    /// (t, the inputs it was evaluated with, f). It is reused only when the
    /// inputs at (t, y) are still those (a controller may change a held
    /// input between steps).
    first: Option<(f64, Inputs<NI, NP>, State<NQ, NU>)>,
    pub stats: Stats,
}

impl<const NQ: usize, const NU: usize, const NI: usize, const NP: usize> Adaptive<NQ, NU, NI, NP> {
    pub fn new(method: Embedded, options: AdaptiveOptions) -> Self {
        Adaptive {
            tab: method.tableau(),
            options,
            h: options.h_initial,
            first: None,
            stats: Stats::default(),
        }
    }

    /// Forget f at the current point (after the state was changed outside,
    /// e.g. by a projection).
    pub fn state_changed(&mut self) {
        self.first = None;
    }

    /// The step the controller proposes next.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Takes one accepted step from (t, y), not past `t_stop`; returns the
    /// new time. Rejected trials shrink the step; a solver failure at a
    /// trial point counts as a rejection (the trial may have overshot into
    /// a bad region).
    pub fn step<S, const NC: usize>(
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
        let exponent = 1.0 / (self.tab.order_low as f64 + 1.0);
        loop {
            let (h, limited) = o.trial(self.h, t, t_stop)?;
            let first = self
                .first
                .filter(|(tf, used, _)| *tf == t && *used == inputs(t, y))
                .map(|(_, _, f)| f);
            let trial = rk_stages(solver, &self.tab, t, y, h, first, inputs, &mut self.stats);
            let (y_new, err, last, last_input) = match trial {
                Ok(r) if r.0.is_finite() => r,
                Ok(_) | Err(SolverError::NonFiniteResult | SolverError::SingularMassMatrix) => {
                    self.stats.rejected += 1;
                    self.h = h * o.factor_min;
                    if self.h < o.h_min {
                        return Err(StepError::StepSizeUnderflow { h: self.h });
                    }
                    continue;
                }
                Err(e) => return Err(StepError::Solver(e)),
            };
            let norm = y.error_norm(&y_new, &err, o.rtol, o.atol);
            let factor = o.factor(norm, exponent);
            if norm <= 1.0 {
                *y = y_new;
                y.normalize_quaternions(solver.quaternions());
                self.stats.accepted += 1;
                let t_new = if limited { t_stop } else { t + h };
                self.first = (self.tab.fsal && y.q == y_new.q).then_some((t_new, last_input, last));
                // A step cut short to hit t_stop says nothing about the step
                // the error allows: keep the larger proposal.
                self.h = if limited {
                    self.h.max(h * factor)
                } else {
                    h * factor
                };
                return Ok(t_new);
            }
            self.stats.rejected += 1;
            self.h = h * factor.min(1.0);
            if self.h < o.h_min {
                return Err(StepError::StepSizeUnderflow { h: self.h });
            }
        }
    }

    /// Integrates from (t, y) to exactly `t_end`.
    pub fn integrate<S, const NC: usize>(
        &mut self,
        solver: &S,
        t: f64,
        y: &mut State<NQ, NU>,
        t_end: f64,
        inputs: &mut impl FnMut(f64, &State<NQ, NU>) -> Inputs<NI, NP>,
    ) -> Result<(), StepError>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let mut t = t;
        let mut steps = 0;
        while t < t_end {
            if steps >= self.options.max_steps {
                return Err(StepError::TooManySteps { steps });
            }
            t = self.step(solver, t, y, t_end, inputs)?;
            steps += 1;
        }
        Ok(())
    }
}
