//! `flexloop simulate`: integrates a mechanism from its (assembled) initial
//! state, streams the time history to CSV, shows progress, and prints a
//! summary of the run.

use crate::choice::{CacheArgs, Mechanism, SolverChoice};
use crate::history::{History, Views};
use crate::output::Pending;
use crate::schedule::{Interpolation, Schedule};
use crate::solvers::Solvers;
use crate::state_file::Point;
use flexloop_model::Plan;
use flexloop_reference::{FixedSize, Reference};
use flexloop_runtime::ErrorScope;
use flexloop_runtime::compiled::{Compiled, Visit};
use flexloop_runtime::driver::{self, Columns, Corrected, Integrator, Options, Projection, Summary};
use flexloop_runtime::{
    AdaptiveOptions, Inputs, NewtonOptions, Solver, State, Weighting, assemble, joint_mask,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct SimulateArgs {
    /// Mechanism file (TOML).
    file: PathBuf,
    /// Which solver integrates.
    #[arg(long, value_enum, default_value_t)]
    solver: SolverChoice,
    #[command(flatten)]
    pub cache: CacheArgs,
    /// End time (s); the run starts at 0.
    #[arg(long, default_value_t = 1.0)]
    end: f64,
    /// Time between CSV rows (s).
    #[arg(long, default_value_t = 0.01)]
    interval: f64,
    #[arg(long, value_enum, default_value_t = Method::DormandPrince)]
    integrator: Method,
    /// What the Rosenbrock integrator's error control watches: `all`
    /// components, or the `joints`' coordinates alone (the rigid-body
    /// motion; modal coordinates and speeds are integrated but not
    /// controlled), which suits a --relax'ed start.
    #[arg(long, value_enum, default_value_t = Scope::All)]
    error_on: Scope,
    /// Relative error tolerance of the adaptive integrators.
    #[arg(long, default_value_t = 1e-8)]
    rtol: f64,
    /// Absolute error tolerance of the adaptive integrators.
    #[arg(long, default_value_t = 1e-10)]
    atol: f64,
    /// Step of the fixed-step RK4 integrator (s).
    #[arg(long, default_value_t = 1e-3)]
    step: f64,
    /// Project onto the loop constraints after every N-th step (0: never).
    #[arg(long, default_value_t = 1)]
    project_every: u32,
    /// Which speeds and coordinates those projections correct: the joints
    /// (modal ones stay as integrated), or all of them.
    #[arg(long, value_enum, default_value_t = Through::Joints)]
    project_through: Through,
    /// Newton tolerance of those projections, max |p(q)| (m, rad).
    #[arg(long, default_value_t = 1e-12)]
    newton_tol: f64,
    /// Newton iterations allowed per projection (the assembly of the
    /// initial state onto the loops gets at least 50).
    #[arg(long, default_value_t = 10)]
    newton_iterations: u32,
    /// JSON initial state (as for `eval`; its inputs hold unless --inputs
    /// changes them); default: the file's initial state. Either is
    /// assembled onto the loops by the joint coordinates and speeds (modal
    /// ones stay as given).
    #[arg(long)]
    state: Option<PathBuf>,
    /// Start with the modes relaxed: each flexible body deflected
    /// quasi-statically under the initial motion and loads, its modes at
    /// rest relative to it (modal coordinates found by Newton, the loops
    /// closed again). Released undeformed, undamped modes ring for the whole
    /// run; relaxed, a stiff integrator can step over them.
    #[arg(long)]
    relax: bool,
    /// CSV profile of inputs over time (`t,<input>,…`), e.g. a bang-bang
    /// torque or a sampled spin-up.
    #[arg(long)]
    inputs: Option<PathBuf>,
    /// Between the rows of --inputs: `hold` each row until the next, or
    /// interpolate `linear`ly (a smooth profile sampled finely).
    #[arg(long, value_enum, default_value_t = Interpolation::Hold, requires = "inputs")]
    interpolate: Interpolation,
    /// CSV output (default: `<mechanism>.csv`).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// SVG plot of the time history (default: the CSV path with `.svg`).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write no plot.
    #[arg(long, conflicts_with = "plot")]
    no_plot: bool,
    /// Snapshots in the stroboscopic 3-D view written beside the plot
    /// (`<plot>.snapshots.svg`; 0: none).
    #[arg(long, default_value_t = 12)]
    snapshots: usize,
    /// Nodes (`body.node`, comma-separated, or `all`) whose position,
    /// orientation quaternion and velocity in ground axes go to the CSV
    /// and whose positions are plotted.
    #[arg(long, value_delimiter = ',', value_name = "NODES")]
    nodes: Vec<String>,
    /// Also write each loop's λ as its load on node b in ground axes
    /// (`<loop>.fx … .fz` in N, `.mx … .mz` in N·m; node a bears the
    /// opposite) after the node columns.
    #[arg(long)]
    loop_loads: bool,
    /// Also run the reference from the same start: its CSV goes beside the
    /// output (`<output>.reference.csv`), and `<output>.compare.svg` plots
    /// the prescribed-dof loads (else λ) of both together.
    #[arg(long)]
    compare: bool,
}

/// `--project-through`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Through {
    /// The joint speeds and coordinates: on the paper's flexible-body
    /// kinematics p(q) drifts under A_c U = 0, and corrections through the
    /// modal coordinates turn that drift into strain energy.
    Joints,
    /// Every speed and coordinate, by the smallest change.
    All,
}

/// `--error-on`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Scope {
    /// Every coordinate and speed.
    All,
    /// The joint coordinates.
    Joints,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Method {
    /// Dormand–Prince 5(4), adaptive.
    DormandPrince,
    /// Kutta–Merson 4(3), adaptive.
    KuttaMerson,
    /// Classical RK4, fixed step.
    Rk4,
    /// Rosenbrock–W ROS34PW2 3(2), linearly implicit and L-stable: for
    /// stiff mechanisms (high modal frequencies); on differences of the
    /// solver's derivatives, or its exact Jacobian when generated with one.
    Rosenbrock,
}

pub fn run<P: Solvers>(args: &SimulateArgs, solvers: &P) -> crate::Outcome {
    // Before anything is read or written.
    let options = options(args);
    if args.error_on != Scope::All && args.integrator != Method::Rosenbrock {
        return Err(
            "error: --error-on applies to --integrator rosenbrock alone\n  = help: drop --error-on, or add \
                    --integrator rosenbrock"
                .into(),
        );
    }
    options
        .check()
        .map_err(|why| format!("error: invalid options: {why}\n  = help: see `flexloop simulate --help`"))?;
    crate::interrupt::catch();
    let mechanism = Mechanism::load(&args.file)?;
    let reference = Reference::new(mechanism.model.clone());
    let point = Point::start(&reference, &mechanism.names, args.state.as_deref())?;
    let views = Views::new(&mechanism.model, &Plan::new(&mechanism.model));
    let schedule = args
        .inputs
        .as_deref()
        .map(|path| Schedule::read(path, &mechanism.names, args.interpolate))
        .transpose()?;
    let nodes = node_columns(&args.nodes, &mechanism.names.nodes)?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.csv", mechanism.model.name)));
    check_outputs(args, &output)?;
    let job = Job {
        origin: P::ORIGIN,
        args,
        options,
        point,
        schedule,
        views,
        nodes,
        output: &output,
        reference,
    };
    match solvers.find(&mechanism, job) {
        Ok(result) => result,
        Err(_) => solvers.run_elsewhere(&mechanism),
    }
}

/// Refuses a run whose outputs would overwrite one of its inputs or each
/// other, or whose plot cannot be written, before anything runs.
fn check_outputs(args: &SimulateArgs, output: &Path) -> Result<(), String> {
    let mut outputs = vec![("the CSV (-o)", output.to_owned())];
    let plot = plot_path(args, output);
    if let Some(plot) = &plot {
        outputs.push(("the plot (--plot)", plot.clone()));
        if args.snapshots > 0 {
            outputs.push(("the snapshots", plot.with_extension("snapshots.svg")));
        }
    }
    if args.compare {
        outputs.push(("the reference's CSV", output.with_extension("reference.csv")));
        outputs.push(("the comparison plot", output.with_extension("compare.svg")));
    }
    let inputs = [
        Some(("the mechanism file", args.file.clone())),
        args.state.clone().map(|p| ("the state file (--state)", p)),
        args.inputs.clone().map(|p| ("the input profile (--inputs)", p)),
    ];
    for (i, (what, path)) in outputs.iter().enumerate() {
        let earlier = outputs[..i].iter().chain(inputs.iter().flatten());
        if let Some((other, _)) = earlier
            .into_iter()
            .find(|(_, p)| crate::output::same_file(p, path))
        {
            return Err(format!(
                "error: {what} would be written to {}, which is {other}\n  = help: choose another path \
                 with -o (and --plot)",
                path.display()
            ));
        }
    }
    for (_, path) in &outputs {
        crate::output::check_writable(path)?;
    }
    Ok(())
}

/// `--nodes`: the index of each named node among `all` (`all` selects
/// every node).
fn node_columns(wanted: &[String], all: &[String]) -> Result<Vec<usize>, String> {
    if wanted.iter().any(|w| w == "all") {
        return Ok((0..all.len()).collect());
    }
    wanted
        .iter()
        .map(|w| {
            all.iter().position(|n| n == w).ok_or_else(|| {
                format!(
                    "error: --nodes: `{w}` is not a node of this mechanism\n  = note: its nodes: {}\n  \
                     = help: name nodes as `body.node` (`body.origin` is the body frame's origin), or pass `all`",
                    all.join(", ")
                )
            })
        })
        .collect()
}

fn options(args: &SimulateArgs) -> Options {
    let adaptive = AdaptiveOptions {
        rtol: args.rtol,
        atol: args.atol,
        ..AdaptiveOptions::default()
    };
    Options {
        t_start: 0.0,
        t_end: args.end,
        output_interval: args.interval,
        integrator: match args.integrator {
            Method::DormandPrince => Integrator::DormandPrince(adaptive),
            Method::KuttaMerson => Integrator::KuttaMerson(adaptive),
            Method::Rk4 => Integrator::Rk4 { step: args.step },
            Method::Rosenbrock => Integrator::Rosenbrock(
                adaptive,
                match args.error_on {
                    Scope::All => ErrorScope::All,
                    Scope::Joints => ErrorScope::Joints,
                },
            ),
        },
        projection: Projection {
            every: args.project_every,
            newton: NewtonOptions {
                tolerance: args.newton_tol,
                max_iterations: args.newton_iterations,
            },
            weighting: Weighting::Euclidean,
            corrected: match args.project_through {
                Through::Joints => Corrected::Joints,
                Through::All => Corrected::All,
            },
        },
    }
}

/// One run, on whichever solver the choice and the bundle give.
struct Job<'a> {
    origin: &'static str,
    args: &'a SimulateArgs,
    options: Options,
    point: Point,
    schedule: Option<Schedule>,
    views: Views,
    /// `--nodes`, as indices of the solver's nodes.
    nodes: Vec<usize>,
    output: &'a Path,
    reference: Reference,
}

impl Visit for Job<'_> {
    type Output = crate::Outcome;
    fn visit<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        self,
        compiled: Compiled<'_, S, NQ, NU, NC, NI, NP>,
    ) -> Self::Output
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let columns = Columns {
            nodes: self.nodes,
            loop_loads: self.args.loop_loads,
            ..Columns::named(
                compiled.coordinates,
                compiled.speeds,
                compiled.constraints,
                compiled.prescribed,
            )
        };
        let run = Run {
            args: self.args,
            options: &self.options,
            point: &self.point,
            schedule: self.schedule.as_ref(),
            views: &self.views,
            columns,
            conservative: conservative(self.reference.model(), &self.point, self.schedule.is_some()),
        };
        let reference = || {
            FixedSize::<NQ, NU, NC, NI, NP>::new(self.reference)
                .map_err(|e| format!("internal error: {e:?}; please report it"))
        };
        match (self.args.solver, self.args.compare) {
            (SolverChoice::Reference, true) => Err(
                "error: --compare runs the generated solver beside the reference; drop --solver reference"
                    .into(),
            ),
            (SolverChoice::Reference, false) => {
                eprintln!("solver: reference (dense formulation) for `{}`", compiled.name);
                run.finish(
                    run.integrate(&reference()?, self.output),
                    "reference",
                    self.output,
                )
            }
            (_, compare) => {
                eprintln!("solver: generated ({}) for `{}`", self.origin, compiled.name);
                let generated = run.integrate(compiled.solver, self.output);
                if !compare || generated.result.is_err() {
                    return run.finish(generated, "generated", self.output);
                }
                let other = self.output.with_extension("reference.csv");
                eprintln!("and the reference (dense formulation), to compare");
                let against = run.integrate(&reference()?, &other);
                let against_summary = *against.result.as_ref().map_err(Failure::message)?;
                let path = self.output.with_extension("compare.svg");
                let name = self.args.file.file_name().unwrap_or_default().to_string_lossy();
                crate::plot::write_svg(
                    &path,
                    &format!("{name}: generated and reference solvers from one start"),
                    &generated.history.t,
                    &generated.history.comparison(&against.history, &run.columns),
                )?;
                let gen_summary = *generated.result.as_ref().map_err(Failure::message)?;
                run.finish(generated, "generated", self.output)?;
                crate::output::print(&comparison(&gen_summary, &against_summary, &other, &path))
            }
        }
    }
}

/// A run's settings, whichever solver does it.
struct Run<'a> {
    args: &'a SimulateArgs,
    options: &'a Options,
    point: &'a Point,
    schedule: Option<&'a Schedule>,
    views: &'a Views,
    columns: Columns,
    /// No input, prescribed dof or damper does work: energy is conserved.
    conservative: bool,
}

/// What one run leaves: its summary (or why it failed) and its samples.
struct Outcome {
    result: Result<Summary, Failure>,
    history: History,
}

/// Why a run failed: before its first sample, or during the integration
/// (when the CSV and plot hold what came before).
enum Failure {
    Setup(String),
    Stopped(String),
    /// Ctrl-C or SIGTERM ended the run at `t`; `summary` is up to there.
    Interrupted {
        /// Boxed: a `Summary` is large beside the other variants.
        summary: Box<Summary>,
        t: f64,
    },
}

impl Failure {
    fn message(&self) -> String {
        match self {
            Failure::Setup(m) | Failure::Stopped(m) => m.clone(),
            Failure::Interrupted { t, .. } => format!("error: interrupted at t = {t} s"),
        }
    }
}

impl Run<'_> {
    /// Assembles the initial state onto the loops and integrates, writing
    /// the CSV to `output`.
    fn integrate<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        &self,
        solver: &S,
        output: &Path,
    ) -> Outcome
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let mut history = History::default();
        history.node_names = (self.columns.nodes.iter())
            .filter_map(|&i| solver.node_name(i).map(str::to_owned))
            .collect();
        let result = self.integrate_into(solver, output, &mut history);
        Outcome { result, history }
    }

    /// The assembled initial state, the inputs, and the CSV file opened
    /// (under its temporary name).
    #[allow(clippy::type_complexity)]
    fn setup<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        &self,
        solver: &S,
        output: &Path,
    ) -> Result<(State<NQ, NU>, Inputs<NI, NP>, Pending), String>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let (point, options) = (self.point, self.options);
        let (mut state, inputs) = point.fixed::<NQ, NU, NI, NP>()?;
        if NC > 0 {
            // Assembly starts from a rough state: more iterations than a
            // projection during the run needs (at least 50).
            let newton = NewtonOptions {
                max_iterations: options.projection.newton.max_iterations.max(50),
                ..options.projection.newton
            };
            // The joints close the loops; the modal speeds stay as given.
            let free = joint_mask(solver.joint_speeds());
            let (report, _) = assemble(solver, &mut state, &free, Weighting::Euclidean, &newton)
                .map_err(|e| format!("error: cannot assemble the initial state onto the loops: {e}"))?;
            if !report.converged {
                return Err(format!(
                    "error: the loops do not close from the initial state (residual {:e} in {} after {} \
                 Newton iterations)\n  = help: start nearer a closed configuration (--state), or \
                 check the loop geometry with `flexloop check`",
                    report.residual,
                    flexloop_runtime::driver::worst_row(solver, &state.q),
                    report.iterations
                ));
            }
            self.note_large_correction(&point.q, state.q.as_slice());
            if let Ok(d) = solver.derivatives(&state, &inputs) {
                if d.rank < NC {
                    eprintln!(
                        "note: {} of the {NC} loop constraint rows are implied by the others at the assembled \
                         state; the solver drops them (minimum-norm λ): `flexloop check` names them",
                        NC - d.rank
                    );
                }
                // Not an error: a locked linkage's loads (λ) still answer.
                if NU > NP && d.rank >= NU - NP {
                    let mut loops: Vec<&str> = (0..NC)
                        .filter_map(|i| solver.constraint_name(i))
                        .map(|row| row.split('.').next().unwrap_or(row))
                        .collect();
                    loops.dedup();
                    eprintln!(
                        "warning: the loops ({}) leave no motion at the assembled state (rank {} = {} free \
                         speeds): the linkage is locked, nothing will move\n  = help: check the joint axes \
                         and the loop geometry with `flexloop check`",
                        loops
                            .iter()
                            .map(|l| format!("`{l}`"))
                            .collect::<Vec<_>>()
                            .join(", "),
                        d.rank,
                        NU - NP
                    );
                }
            }
        }
        let modes = solver.joint_speeds().iter().any(|&j| !j);
        if self.args.relax {
            self.relax(solver, &mut state, &inputs)?;
        } else if modes && self.args.integrator == Method::Rosenbrock {
            eprintln!(
                "note: the modes start as the state gives them (a file's default: undeformed); away from their \
                 quasi-static deflection, undamped modes ring for the whole run and hold the stiff integrator \
                 to steps that resolve them\n  = help: --relax starts them deflected and at rest under the \
                 initial motion"
            );
        }
        if modes && self.args.integrator == Method::Rosenbrock && self.args.error_on == Scope::All {
            eprintln!(
                "note: the error is controlled on every coordinate and speed, the modes' included, so the steps \
                 resolve their vibration\n  = help: --error-on joints controls the joint coordinates (the \
                 rigid-body motion) alone: there the stiff integrator steps over the modes"
            );
        }
        Ok((state, inputs, Pending::create(output)?))
    }

    /// `--relax`: the modes deflected and at rest under the initial motion.
    fn relax<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        &self,
        solver: &S,
        state: &mut State<NQ, NU>,
        inputs: &Inputs<NI, NP>,
    ) -> Result<(), String>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        if solver.joint_speeds().iter().all(|&j| j) {
            eprintln!("note: --relax: this mechanism has no modes; the start is unchanged");
            return Ok(());
        }
        let newton = NewtonOptions {
            max_iterations: self.options.projection.newton.max_iterations.max(50),
            ..self.options.projection.newton
        };
        let done = flexloop_runtime::relax(solver, state, inputs, &newton).map_err(|e| {
            format!(
                "error: --relax: {e}\n  = help: run without --relax (the modes start as the state gives them), \
                 or check the bodies' stiffness with `flexloop check`"
            )
        })?;
        eprintln!(
            "relaxed the modes: {} Newton steps, {} loop closures, {} evaluations; max |modal acceleration| {:.1e}",
            done.iterations, done.closures, done.evaluations, done.residual
        );
        Ok(())
    }

    /// Says which coordinate assembly moved most, when it moved one by more
    /// than 0.01 (rad or m): a loop can close in more than one way, and
    /// Newton from a far start may land on another branch.
    fn note_large_correction(&self, given: &[f64], assembled: &[f64]) {
        let moved = given.iter().zip(assembled).map(|(a, b)| (b - a).abs());
        let Some((k, change)) = moved.enumerate().max_by(|a, b| a.1.total_cmp(&b.1)) else {
            return;
        };
        if change > 0.01 {
            let name = self.columns.coordinates.get(k).map_or("?", String::as_str);
            eprintln!(
                "note: closing the loops moved `{name}` by {change:.4} (from {:.6} to {:.6}), the \
                 largest change\n  = help: if this is not the configuration you meant (a loop may \
                 close in more than one way), start nearer it with --state",
                given[k], assembled[k]
            );
        }
    }

    fn integrate_into<
        S,
        const NQ: usize,
        const NU: usize,
        const NC: usize,
        const NI: usize,
        const NP: usize,
    >(
        &self,
        solver: &S,
        output: &Path,
        history: &mut History,
    ) -> Result<Summary, Failure>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let (options, columns) = (self.options, &self.columns);
        let setup = self.setup(solver, output).map_err(Failure::Setup)?;
        let (state, inputs, mut csv) = setup;
        let progress = ProgressBar::new(1000).with_style(
            ProgressStyle::with_template("{bar:40} t = {msg} s  [{elapsed_precise}, {eta} left]")
                .map_err(|e| Failure::Setup(format!("internal error: {e}")))?,
        );
        let span = (options.t_end - options.t_start).max(f64::MIN_POSITIVE);
        let result = driver::simulate(
            solver,
            state,
            |t, _| self.schedule.map_or(inputs, |s| s.at(t, inputs)),
            options,
            columns,
            &mut csv,
            |s| {
                progress.set_position(((s.t - options.t_start) / span * 1000.0) as u64);
                progress.set_message(format!("{:.3}", s.t));
                history.record(s);
                if crate::interrupt::interrupted() {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
        );
        progress.finish_and_clear();
        // Kept after a failure too: the rows before it.
        csv.keep().map_err(Failure::Setup)?;
        match result {
            Ok(f) if f.stopped_by_observer => Err(Failure::Interrupted {
                summary: Box::new(f.summary),
                t: f.t,
            }),
            Ok(f) => Ok(f.summary),
            Err(e) => Err(Failure::Stopped(format!("error: the simulation stopped {e}"))),
        }
    }

    /// Plots a run (whatever was sampled, up to a failure too) and prints
    /// its summary, or its error with what it kept.
    fn finish(&self, outcome: Outcome, solver: &str, output: &Path) -> crate::Outcome {
        let (args, options) = (self.args, self.options);
        let plot = plot_path(args, output);
        let plotted = plot.as_ref().map(|path| -> Result<(), String> {
            let status = match outcome.result {
                Ok(_) => "complete",
                Err(Failure::Interrupted { .. }) => "interrupted",
                Err(_) => "stopped early",
            };
            let name = args.file.file_name().unwrap_or_default().to_string_lossy();
            let title = format!("{name}: {solver} solver, {status}");
            crate::plot::write_svg(
                path,
                &title,
                &outcome.history.t,
                &outcome.history.panels(&self.columns, self.views),
            )?;
            if args.snapshots > 0 {
                let snapshots = outcome.history.snapshots(self.views, args.snapshots);
                crate::plot::write_snapshots(&path.with_extension("snapshots.svg"), &name, &snapshots)?;
            }
            Ok(())
        });
        match outcome.result {
            Ok(summary) => {
                plotted.transpose()?;
                let mut text = report(&summary, options, args, output, options.t_end, self.conservative);
                if let Some(path) = &plot {
                    text.push_str(&format!("plot written to {}\n", path.display()));
                }
                crate::output::print(&text)
            }
            Err(Failure::Stopped(e)) => Err(format!(
                "{e}\n  = note: {} holds every sample before the failure{}",
                output.display(),
                match (&plot, plotted) {
                    (Some(path), Some(Ok(()))) => format!(", and {} plots them", path.display()),
                    _ => String::new(),
                }
            )
            .into()),
            Err(Failure::Setup(e)) => Err(e.into()),
            Err(Failure::Interrupted { summary, t }) => {
                let mut text = report(&summary, options, args, output, t, self.conservative);
                if let (Some(path), Some(Ok(()))) = (&plot, plotted) {
                    text.push_str(&format!("plot written to {}\n", path.display()));
                }
                crate::output::print(&text)?;
                eprintln!(
                    "interrupted at t = {t} s: {} holds every sample to there",
                    output.display()
                );
                Err(crate::output::Failure::Status(crate::interrupt::STATUS))
            }
        }
    }
}

/// The lines `--compare` adds to the summary.
fn comparison(generated: &Summary, reference: &Summary, csv: &Path, plot: &Path) -> String {
    format!(
        "reference: {} steps accepted, {} rejected, {:.3} s wall time ({:.1}x the generated \
         solver's)\nreference run written to {}\ncomparison plot written to {}\n",
        reference.stats.accepted,
        reference.stats.rejected,
        reference.wall_time.as_secs_f64(),
        reference.wall_time.as_secs_f64() / generated.wall_time.as_secs_f64().max(f64::MIN_POSITIVE),
        csv.display(),
        plot.display()
    )
}

/// Where the plot goes, if anywhere.
fn plot_path(args: &SimulateArgs, output: &Path) -> Option<PathBuf> {
    if args.no_plot {
        return None;
    }
    Some(args.plot.clone().unwrap_or_else(|| output.with_extension("svg")))
}

/// Whether nothing in a run does work on the mechanism: every input zero
/// and none scheduled, no prescribed dof, no damping in joint springs,
/// point springs or modal data.
fn conservative(model: &flexloop_model::Model, point: &Point, scheduled: bool) -> bool {
    let joints = model.bodies.iter().map(|b| &b.joint);
    let joint_damping = joints.clone().any(|j| {
        j.spring
            .as_ref()
            .is_some_and(|s| s.damping.iter().any(|c| *c != 0.0))
    });
    let prescribed = joints.clone().any(|j| !j.prescribed.is_empty());
    let modal_damping = model
        .bodies
        .iter()
        .any(|b| b.modal.damping.iter().any(|c| *c != 0.0));
    let spring_damping = model.springs.iter().any(|s| s.damping != 0.0);
    let driven = scheduled || point.inputs.iter().any(|x| *x != 0.0);
    !(joint_damping || prescribed || modal_damping || spring_damping || driven)
}

/// The end-of-run summary of a run that reached `t`; `conservative`: no
/// input or damper does work in it ([`conservative`]).
fn report(
    s: &Summary,
    o: &Options,
    args: &SimulateArgs,
    output: &Path,
    t: f64,
    conservative: bool,
) -> String {
    let wall = s.wall_time.as_secs_f64();
    let simulated = t - o.t_start;
    let mut r = format!(
        "simulated {simulated} s with {:?} in {wall:.3} s wall time (real-time factor {:.1})\n",
        args.integrator,
        simulated / wall.max(f64::MIN_POSITIVE)
    );
    r += &format!(
        "steps {} accepted, {} rejected; {} evaluations; {} projections ({} builds of A_c)\n",
        s.stats.accepted, s.stats.rejected, s.stats.evaluations, s.projections, s.jacobians
    );
    if s.dynamics_jacobians > 0 {
        r += &format!(
            "{} Jacobians of the dynamics (reused over steps)\n",
            s.dynamics_jacobians
        );
    }
    if s.singular > 0 {
        r += &format!(
            "{} steps ended at a singular position of the loops (a dead point) and were left unprojected: \
             see mechanisms/README.md, Singular positions\n",
            s.singular
        );
    }
    r += &format!(
        "max constraint drift {:.3e} (position), {:.3e} (velocity)\n",
        s.max_position_drift, s.max_velocity_drift
    );
    // Where inputs or dampers do work the change is theirs, not a drift.
    let change = if conservative {
        "max drift"
    } else {
        "max change (inputs and damping do work)"
    };
    r += &format!(
        "energy {:.9e} J -> {:.9e} J, {change} {:.3e} J\n",
        s.energy_start, s.energy_end, s.max_energy_drift
    );
    r += &format!("{} samples written to {}\n", s.samples, output.display());
    r
}
