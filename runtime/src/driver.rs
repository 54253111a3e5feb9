//! Simulation driver (feature `std`): integrates to an end time, samples
//! outputs at fixed intervals, projects onto the loop constraints every k
//! steps, records constraint and energy drift, and streams every sample to a
//! CSV writer as it is computed, so that a failure keeps all rows before it.

use crate::State;
use crate::chord::Chord;
use crate::integrate::{Adaptive, AdaptiveOptions, Embedded, Stats, StepError, fixed_step};
use crate::projection::{NewtonOptions, Weighting, joint_mask, project_positions, project_velocities};
use crate::rosenbrock::{ErrorScope, Rosenbrock};
use crate::solver::{Derivatives, Inputs, LoopLoad, NodeState, Solver, SolverError};
use crate::tableau::RK4;
use core::ops::ControlFlow;
use nalgebra::{Rotation3, SVector, UnitQuaternion};
use std::boxed::Box;
use std::io::Write;
use std::string::{String, ToString};
use std::time::{Duration, Instant};
use std::vec::Vec;
use std::{format, vec};

/// Which integrator, with its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical RK4 with a fixed step (s).
    Rk4 {
        step: f64,
    },
    KuttaMerson(AdaptiveOptions),
    DormandPrince(AdaptiveOptions),
    /// The linearly implicit Rosenbrock–W method ROS34PW2
    /// ([`crate::rosenbrock`]), for stiff mechanisms: on the solver's
    /// Jacobian, or differences of `derivatives` without one; its error
    /// control watches the components of the [`ErrorScope`].
    Rosenbrock(AdaptiveOptions, ErrorScope),
}

/// Projection onto the loop-closure constraints during the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Check the constraints after every `every`-th accepted step, and
    /// project when max |p(q)| or max |A_c U| exceeds `newton.tolerance`;
    /// 0 never projects.
    pub every: u32,
    pub newton: NewtonOptions,
    pub weighting: Weighting,
    /// Which speeds the Euclidean projection corrects (the mass-weighted
    /// one corrects all, weighted by the inertia).
    pub corrected: Corrected,
}

/// The speeds (and the coordinates they drive) that a projection during a
/// run may change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corrected {
    /// The joint speeds and coordinates ([`Solver::joint_speeds`]): the
    /// modal coordinates and speeds stay as integrated. The default: on
    /// the paper's kinematics the velocity field of a flexible body is not
    /// the rate of its deflected positions (it drops the part of ω × φq
    /// outside the modes), so A_c U = 0 lets p(q) drift and corrections
    /// through the modal coordinates feed that drift into strain energy
    /// (whirling_chain_4: 1.7e-4 J in 60 s through every speed).
    Joints,
    /// Every speed, by the minimum-norm change.
    All,
}

impl Default for Integrator {
    /// Dormand–Prince at rtol 1e-8, atol 1e-10 (`flexloop simulate`'s default).
    fn default() -> Self {
        Integrator::DormandPrince(AdaptiveOptions::default())
    }
}

impl Default for Projection {
    /// After every step, to 1e-12 by Newton (10 iterations), Euclidean,
    /// through the joints.
    fn default() -> Self {
        Projection {
            every: 1,
            newton: NewtonOptions::default(),
            weighting: Weighting::Euclidean,
            corrected: Corrected::Joints,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    pub t_start: f64,
    pub t_end: f64,
    /// Time between output samples (s).
    pub output_interval: f64,
    pub integrator: Integrator,
    pub projection: Projection,
}

impl Default for Options {
    /// 1 s from t = 0, a sample every 0.01 s, the default integrator and
    /// projection (`flexloop simulate`'s defaults).
    fn default() -> Self {
        Options {
            t_start: 0.0,
            t_end: 1.0,
            output_interval: 0.01,
            integrator: Integrator::default(),
            projection: Projection::default(),
        }
    }
}

impl Options {
    /// Why a run cannot go with these options, if it cannot: the times
    /// finite, the end not before the start, a positive output interval and
    /// RK4 step, valid adaptive options ([`AdaptiveOptions::check`]) and
    /// Newton tolerance ([`NewtonOptions::check`]).
    pub fn check(&self) -> Result<(), &'static str> {
        if !(self.t_end >= self.t_start && self.t_end.is_finite() && self.t_start.is_finite()) {
            return Err("the end time must be finite and not before the start time");
        }
        if !(self.output_interval > 0.0 && self.output_interval.is_finite()) {
            return Err("the output interval must be a positive number");
        }
        match self.integrator {
            Integrator::Rk4 { step } if !(step > 0.0 && step.is_finite()) => {
                return Err("the RK4 step must be a positive number");
            }
            Integrator::Rk4 { .. } => {}
            Integrator::KuttaMerson(a) | Integrator::DormandPrince(a) | Integrator::Rosenbrock(a, _) => {
                a.check()?
            }
        }
        self.projection.newton.check()
    }
}

/// Column names of the CSV file (a name per entry of each vector).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    pub coordinates: Vec<String>,
    pub speeds: Vec<String>,
    pub constraints: Vec<String>,
    pub prescribed: Vec<String>,
    /// Nodes (indices into the solver's [`Solver::node_name`]s) whose
    /// position, orientation quaternion and velocity are written after the
    /// drift columns, as `<node>.x … .z, .qw … .qz, .vx … .vz`.
    pub nodes: Vec<usize>,
    /// Whether each loop's λ is also written as its load on node b in
    /// ground axes ([`Solver::loop_loads`]), after the node columns, as
    /// `<loop>.fx … .fz, .mx … .mz`.
    pub loop_loads: bool,
}

impl Columns {
    /// The columns of a generated module's slots, as `flexloop simulate`
    /// writes them: `Columns::named(&m::COORDINATES, &m::SPEEDS,
    /// &m::CONSTRAINTS, &m::PRESCRIBED)`; λ columns are `lambda:<slot>`,
    /// prescribed-dof loads `load:<slot>`.
    pub fn named(coordinates: &[&str], speeds: &[&str], constraints: &[&str], prescribed: &[&str]) -> Self {
        let names = |p: &str, slots: &[&str]| slots.iter().map(|s| format!("{p}{s}")).collect();
        Columns {
            coordinates: names("", coordinates),
            speeds: names("", speeds),
            constraints: names("lambda:", constraints),
            prescribed: names("load:", prescribed),
            nodes: Vec::new(),
            loop_loads: false,
        }
    }

    /// `q0, q1, …`, `u0, …`, `lambda0, …`, `prescribed0, …`.
    pub fn numbered(nq: usize, nu: usize, nc: usize, np: usize) -> Self {
        let names = |p: &str, n: usize| (0..n).map(|i| format!("{p}{i}")).collect();
        Columns {
            coordinates: names("q", nq),
            speeds: names("u", nu),
            constraints: names("lambda", nc),
            prescribed: names("prescribed", np),
            nodes: Vec::new(),
            loop_loads: false,
        }
    }
}

/// One output sample, as written to the CSV file.
pub struct Sample<'a, const NQ: usize, const NU: usize, const NC: usize, const NP: usize> {
    pub t: f64,
    pub state: &'a State<NQ, NU>,
    pub derivatives: &'a Derivatives<NQ, NU, NC, NP>,
    pub energy: f64,
    /// max |p_i(q)|.
    pub position_drift: f64,
    /// max |(A_c U)_i|.
    pub velocity_drift: f64,
    /// The nodes of [`Columns::nodes`], in its order.
    pub nodes: &'a [NodeState],
    /// Every loop's load ([`Columns::loop_loads`]; else empty).
    pub loop_loads: &'a [LoopLoad],
}

/// What an observer's return value says after a sample: `()` lets the run
/// go on, [`ControlFlow::Break`] ends it there (a controller's own stop
/// condition, a tip leaving its envelope).
pub trait Verdict {
    fn stops(&self) -> bool;
}

impl Verdict for () {
    fn stops(&self) -> bool {
        false
    }
}

impl Verdict for ControlFlow<()> {
    fn stops(&self) -> bool {
        self.is_break()
    }
}

/// How a run ended: its summary, the time it reached and the state there
/// (at `t_end`, or at the sample where the observer stopped it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Finished<const NQ: usize, const NU: usize> {
    pub summary: Summary,
    pub t: f64,
    pub state: State<NQ, NU>,
    /// Whether the observer ended the run before `t_end`.
    pub stopped_by_observer: bool,
}

/// The integrator of a run, with its state (one per run: its size is no
/// concern).
#[allow(clippy::large_enum_variant)]
enum Stepper<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize> {
    /// RK4 steps of at most this size.
    Fixed(f64),
    Explicit(Adaptive<NQ, NU, NI, NP>),
    /// Boxed: it holds the Jacobian.
    Implicit(Box<Rosenbrock<NQ, NU, NC, NI>>),
}

impl<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>
    Stepper<NQ, NU, NC, NI, NP>
{
    /// The cap on steps between two samples (adaptive steppers only).
    fn max_steps(&self) -> Option<u64> {
        match self {
            Stepper::Fixed(_) => None,
            Stepper::Explicit(a) => Some(a.options.max_steps),
            Stepper::Implicit(r) => Some(r.options.max_steps),
        }
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub stats: Stats,
    pub samples: u64,
    /// Checks that found the state off the constraints and projected it.
    pub projections: u64,
    /// Builds of A_c by those projections (reused in between).
    pub jacobians: u64,
    /// Jacobians of the dynamics the Rosenbrock integrator built (each
    /// NQ + NU evaluations or more; reused over several steps).
    pub dynamics_jacobians: u64,
    /// Steps that ended at a singular position of the loops (a dead point),
    /// where the state was left unprojected ([`Chord::singular`]).
    pub singular: u64,
    pub max_position_drift: f64,
    pub max_velocity_drift: f64,
    pub energy_start: f64,
    pub energy_end: f64,
    /// max |E(t) − E(t_start)| over the samples.
    pub max_energy_drift: f64,
    pub wall_time: Duration,
}

/// Why a run stopped early, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct SimError {
    /// Simulation time of the failure (s).
    pub time: f64,
    pub kind: SimErrorKind,
}

#[derive(Debug, Clone, PartialEq)]
pub enum SimErrorKind {
    Step(StepError),
    /// The position projection did not reach its tolerance.
    NewtonFailed {
        residual: f64,
        iterations: u32,
        /// The row of the largest residual: its name (`Solver::constraint_name`,
        /// which says the loop) or its index.
        row: String,
    },
    /// The state became NaN or infinite.
    NonFiniteState,
    Solver(SolverError),
    /// Writing the output failed.
    Io(String),
    /// The options cannot give a run (the reason says which).
    InvalidOptions(&'static str),
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "at t = {} s: ", self.time)?;
        match &self.kind {
            SimErrorKind::Step(StepError::StepSizeUnderflow { h }) => {
                write!(
                    f,
                    "step size underflow (h = {h:e} s): the motion is too fast or singular for the tolerances"
                )
            }
            SimErrorKind::Step(e) => write!(f, "{e}"),
            SimErrorKind::NewtonFailed {
                residual,
                iterations,
                row,
            } => write!(
                f,
                "loop-closure projection did not converge (residual {residual:e} in {row} after {iterations} \
                 iterations): the loops may be near a singular configuration or cannot close"
            ),
            SimErrorKind::NonFiniteState => write!(f, "the state became non-finite"),
            SimErrorKind::Solver(e) => write!(f, "{e}"),
            SimErrorKind::Io(e) => write!(f, "cannot write the output: {e}"),
            SimErrorKind::InvalidOptions(why) => write!(f, "invalid options: {why}"),
        }
    }
}

/// The constraint row of the largest |p(q)|, named when the solver names
/// its rows (`` `loop.force2` ``), else by index.
pub fn worst_row<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    q: &SVector<f64, NQ>,
) -> String
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    match solver.residual(q) {
        Ok(p) if NC > 0 => {
            let i = p.iamax();
            solver
                .constraint_name(i)
                .map_or_else(|| format!("constraint row {i}"), |n| format!("`{n}`"))
        }
        _ => "an unknown row".to_string(),
    }
}

impl std::error::Error for SimError {}

struct Run<'o, W: Write> {
    out: &'o mut W,
    summary: Summary,
}

impl<W: Write> Run<'_, W> {
    fn row<const NQ: usize, const NU: usize, const NC: usize, const NP: usize>(
        &mut self,
        s: &Sample<'_, NQ, NU, NC, NP>,
    ) -> std::io::Result<()> {
        // `{:?}`: the shortest text that reads back to the same f64, in
        // exponent form where that is shorter (1e-15, not 0.000…001).
        let mut line = format!("{:?}", s.t);
        let values = s.state.q.iter().chain(s.state.u.iter());
        let values = values
            .chain(s.derivatives.lambda.iter())
            .chain(s.derivatives.prescribed_loads.iter());
        for v in values.chain([s.energy, s.position_drift, s.velocity_drift].iter()) {
            line.push_str(&format!(",{v:?}"));
        }
        for n in s.nodes {
            let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(n.frame));
            let (p, v) = (n.position, n.velocity);
            for x in [p.x, p.y, p.z, q.w, q.i, q.j, q.k, v.x, v.y, v.z] {
                line.push_str(&format!(",{x:?}"));
            }
        }
        for l in s.loop_loads {
            for x in l.force.iter().chain(l.moment.iter()) {
                line.push_str(&format!(",{x:?}"));
            }
        }
        line.push('\n');
        self.out.write_all(line.as_bytes())
    }
}

/// Runs a simulation, streaming samples to `out` and handing each to
/// `observe` (for progress display or plotting; it returns `()`, or a
/// [`ControlFlow`] to end the run at that sample). On error, everything
/// sampled before the failure has been written and flushed.
pub fn simulate<
    S,
    W,
    F,
    O,
    V,
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NI: usize,
    const NP: usize,
>(
    solver: &S,
    initial: State<NQ, NU>,
    mut inputs: F,
    options: &Options,
    columns: &Columns,
    out: &mut W,
    mut observe: O,
) -> Result<Finished<NQ, NU>, SimError>
where
    S: Solver<NQ, NU, NC, NI, NP>,
    W: Write,
    F: FnMut(f64, &State<NQ, NU>) -> Inputs<NI, NP>,
    O: FnMut(&Sample<'_, NQ, NU, NC, NP>) -> V,
    V: Verdict,
{
    let started = Instant::now();
    let o = options;
    let fail = |time: f64, kind: SimErrorKind| SimError { time, kind };
    let invalid = |why| Err(fail(o.t_start, SimErrorKind::InvalidOptions(why)));
    if let Err(why) = o.check() {
        return invalid(why);
    }
    let io = |t: f64| {
        move |e: std::io::Error| SimError {
            time: t,
            kind: SimErrorKind::Io(e.to_string()),
        }
    };
    let mut header: Vec<String> = vec!["t".into()];
    header.extend(
        columns
            .coordinates
            .iter()
            .chain(&columns.speeds)
            .chain(&columns.constraints)
            .cloned(),
    );
    header.extend(columns.prescribed.iter().cloned());
    header.extend(["energy", "position_drift", "velocity_drift"].map(String::from));
    let node_count = solver.node_count();
    for &i in &columns.nodes {
        let Some(name) = solver.node_name(i).filter(|_| i < node_count) else {
            return invalid("a node column is not a node of the solver");
        };
        let parts = ["x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz"];
        header.extend(parts.map(|p| format!("{name}.{p}")));
    }
    let loop_count = if columns.loop_loads {
        solver.loop_count()
    } else {
        0
    };
    for i in 0..loop_count {
        let Some(name) = solver.loop_name(i) else {
            return invalid("a loop of the solver has no name");
        };
        header.extend(["fx", "fy", "fz", "mx", "my", "mz"].map(|p| format!("{name}.{p}")));
    }
    let mut loop_loads = vec![LoopLoad::ZERO; loop_count];
    let mut all_nodes = vec![NodeState::ZERO; if columns.nodes.is_empty() { 0 } else { node_count }];
    let mut nodes = vec![NodeState::ZERO; columns.nodes.len()];
    out.write_all(format!("{}\n", header.join(",")).as_bytes())
        .map_err(io(o.t_start))?;
    let mut run = Run {
        out,
        summary: Summary {
            stats: Stats::default(),
            samples: 0,
            projections: 0,
            jacobians: 0,
            dynamics_jacobians: 0,
            singular: 0,
            max_position_drift: 0.0,
            max_velocity_drift: 0.0,
            energy_start: 0.0,
            energy_end: 0.0,
            max_energy_drift: 0.0,
            wall_time: Duration::ZERO,
        },
    };
    let mut stepper = match o.integrator {
        Integrator::Rk4 { step } => Stepper::Fixed(step),
        Integrator::KuttaMerson(a) => Stepper::Explicit(Adaptive::new(Embedded::KuttaMerson, a)),
        Integrator::DormandPrince(a) => Stepper::Explicit(Adaptive::new(Embedded::DormandPrince, a)),
        Integrator::Rosenbrock(a, scope) => {
            let mut r = Box::new(Rosenbrock::new(a));
            r.scope = scope;
            Stepper::Implicit(r)
        }
    };
    let all_free = SVector::<bool, NU>::repeat(true);
    let mut chord = Chord::<NC, NU>::holding(match o.projection.corrected {
        Corrected::Joints => joint_mask(solver.joint_speeds()),
        Corrected::All => all_free,
    });
    let mut y = initial;
    let mut t = o.t_start;
    let mut steps: u64 = 0;
    let mut stopped_by_observer = false;
    let result = (|| -> Result<(), SimError> {
        let mut k: u64 = 0;
        loop {
            // Sample at t.
            let input = inputs(t, &y);
            let d = solver
                .derivatives(&y, &input)
                .map_err(|e| fail(t, SimErrorKind::Solver(e)))?;
            let energy = solver.energy(&y).map_err(|e| fail(t, SimErrorKind::Solver(e)))?;
            let c = solver
                .constraints(&y.q)
                .map_err(|e| fail(t, SimErrorKind::Solver(e)))?;
            if !nodes.is_empty() {
                solver
                    .nodes(&y, &mut all_nodes)
                    .map_err(|e| fail(t, SimErrorKind::Solver(e)))?;
                for (slot, &i) in nodes.iter_mut().zip(&columns.nodes) {
                    *slot = all_nodes[i];
                }
            }
            if !loop_loads.is_empty() {
                solver
                    .loop_loads(&y.q, &d.lambda, &mut loop_loads)
                    .map_err(|e| fail(t, SimErrorKind::Solver(e)))?;
            }
            let sample = Sample {
                t,
                state: &y,
                derivatives: &d,
                energy,
                position_drift: c.residual.amax(),
                velocity_drift: (c.jacobian * y.u).amax(),
                nodes: &nodes,
                loop_loads: &loop_loads,
            };
            let s = &mut run.summary;
            if s.samples == 0 {
                s.energy_start = energy;
            }
            s.samples += 1;
            s.energy_end = energy;
            s.max_energy_drift = s.max_energy_drift.max((energy - s.energy_start).abs());
            s.max_position_drift = s.max_position_drift.max(sample.position_drift);
            s.max_velocity_drift = s.max_velocity_drift.max(sample.velocity_drift);
            run.row(&sample).map_err(io(t))?;
            stopped_by_observer = observe(&sample).stops() && t < o.t_end;
            if t >= o.t_end || stopped_by_observer {
                return Ok(());
            }
            // Advance to the next output time.
            k += 1;
            let t_next = (o.t_start + k as f64 * o.output_interval).min(o.t_end);
            let first_step = steps;
            while t < t_next {
                if let Some(max) = stepper.max_steps()
                    && steps - first_step >= max
                {
                    let steps = steps - first_step;
                    return Err(fail(t, SimErrorKind::Step(StepError::TooManySteps { steps })));
                }
                t = match &mut stepper {
                    Stepper::Explicit(a) => a.step(solver, t, &mut y, t_next, &mut inputs),
                    Stepper::Implicit(r) => r.step(solver, t, &mut y, t_next, &mut inputs),
                    Stepper::Fixed(fixed_h) => {
                        // Equal steps of at most `fixed_h` that land on t_next
                        // (a relative slack absorbs round-off in t).
                        let n = libm::ceil((t_next - t) / *fixed_h * (1.0 - 1e-9)).max(1.0);
                        let h = (t_next - t) / n;
                        fixed_step(solver, &RK4, t, &mut y, h, &mut inputs, &mut run.summary.stats)
                            .map(|()| if n <= 1.0 { t_next } else { t + h })
                    }
                }
                .map_err(|e| fail(t, SimErrorKind::Step(e)))?;
                if !y.is_finite() {
                    return Err(fail(t, SimErrorKind::NonFiniteState));
                }
                steps += 1;
                if o.projection.every > 0 && steps.is_multiple_of(o.projection.every as u64) && NC > 0 {
                    // (converged, max |p|, iterations, whether the state moved)
                    let (converged, residual, iterations, changed) = match o.projection.weighting {
                        // A_c reused between steps (see `chord`).
                        Weighting::Euclidean => {
                            let r = chord
                                .project(solver, &mut y, &o.projection.newton)
                                .map_err(|e| fail(t, SimErrorKind::Solver(e)))?;
                            (r.converged, r.residual, r.iterations, r.changed)
                        }
                        Weighting::Mass => {
                            let r = project_positions(
                                solver,
                                &mut y.q,
                                &all_free,
                                o.projection.weighting,
                                &o.projection.newton,
                            )
                            .map_err(|e| fail(t, SimErrorKind::Solver(e)))?;
                            if r.converged {
                                project_velocities(solver, &mut y, &all_free, o.projection.weighting)
                                    .map_err(|e| fail(t, SimErrorKind::Solver(e)))?;
                            }
                            (r.converged, r.residual, r.iterations, true)
                        }
                    };
                    if !converged {
                        let row = worst_row(solver, &y.q);
                        return Err(fail(
                            t,
                            SimErrorKind::NewtonFailed {
                                residual,
                                iterations,
                                row,
                            },
                        ));
                    }
                    if changed {
                        run.summary.projections += 1;
                        if let Stepper::Explicit(a) = &mut stepper {
                            a.state_changed();
                        }
                    }
                }
            }
        }
    })();
    run.summary.jacobians = chord.builds;
    run.summary.singular = chord.singular;
    match &stepper {
        Stepper::Explicit(a) => run.summary.stats = a.stats,
        Stepper::Implicit(r) => {
            run.summary.stats = r.stats;
            run.summary.dynamics_jacobians = r.jacobians;
        }
        Stepper::Fixed(_) => {}
    }
    run.summary.wall_time = started.elapsed();
    let flushed = run.out.flush().map_err(io(t));
    result?;
    flushed?;
    Ok(Finished {
        summary: run.summary,
        t,
        state: y,
        stopped_by_observer,
    })
}
