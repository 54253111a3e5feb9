//! `flexloop simulate`: integrates a mechanism from its (assembled) initial
//! state, streams the time history to CSV, shows progress, and prints a
//! summary of the run.

use crate::choice::{Mechanism, SolverChoice};
use crate::history::History;
use crate::state_file::Point;
use flexloop_generated::{Bundled, Visit};
use flexloop_reference::{FixedSize, Reference};
use flexloop_runtime::driver::{self, Columns, Integrator, Options, Projection, Summary};
use flexloop_runtime::{AdaptiveOptions, NewtonOptions, Solver, Weighting, assemble};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::SVector;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct SimulateArgs {
    /// Mechanism file (TOML).
    file: PathBuf,
    /// Which solver integrates (the reference only for bundled mechanisms).
    #[arg(long, value_enum, default_value_t)]
    solver: SolverChoice,
    /// End time (s); the run starts at 0.
    #[arg(long, default_value_t = 1.0)]
    end: f64,
    /// Time between CSV rows (s).
    #[arg(long, default_value_t = 0.01)]
    interval: f64,
    #[arg(long, value_enum, default_value_t = Method::DormandPrince)]
    integrator: Method,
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
    /// Newton tolerance of those projections, max |p(q)| (m, rad).
    #[arg(long, default_value_t = 1e-12)]
    newton_tol: f64,
    /// Newton iterations allowed per projection.
    #[arg(long, default_value_t = 10)]
    newton_iterations: u32,
    /// JSON initial state (as for `eval`; its inputs are held constant);
    /// default: the file's initial state. Either is assembled onto the loops.
    #[arg(long)]
    state: Option<PathBuf>,
    /// CSV output (default: `<mechanism>.csv`).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// SVG plot of the time history (default: the CSV path with `.svg`).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Write no plot.
    #[arg(long, conflicts_with = "plot")]
    no_plot: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Method {
    /// Dormand–Prince 5(4), adaptive.
    DormandPrince,
    /// Kutta–Merson 4(3), adaptive.
    KuttaMerson,
    /// Classical RK4, fixed step.
    Rk4,
}

pub fn run(args: &SimulateArgs) -> Result<(), String> {
    let mechanism = Mechanism::load(&args.file)?;
    let reference = Reference::new(mechanism.model.clone());
    let point = Point::start(&reference, &mechanism.names, args.state.as_deref())?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.csv", mechanism.model.name)));
    let job = Job {
        args,
        options: options(args),
        point,
        output: &output,
        reference,
    };
    match flexloop_generated::find(mechanism.digest, job) {
        Ok(result) => result,
        Err(_) => Err(format!(
            "error: `{}` is not a bundled mechanism of this flexloop (an edited copy of one is not \
             either), and `simulate` runs compiled solvers only\n  \
             = note: bundled: {}\n  \
             = help: `flexloop eval` evaluates any file with the reference; to simulate it, \
             generate its solver into your crate (flexloop_codegen::mechanism(..).build()) and \
             run flexloop_runtime::driver::simulate",
            mechanism.model.name,
            flexloop_generated::names().join(", ")
        )),
    }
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
        },
        projection: Projection {
            every: args.project_every,
            newton: NewtonOptions {
                tolerance: args.newton_tol,
                max_iterations: args.newton_iterations,
            },
            weighting: Weighting::Euclidean,
        },
    }
}

/// One run, on whichever solver the choice and the bundle give.
struct Job<'a> {
    args: &'a SimulateArgs,
    options: Options,
    point: Point,
    output: &'a Path,
    reference: Reference,
}

impl Visit for Job<'_> {
    type Output = Result<(), String>;
    fn visit<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        self,
        bundled: Bundled<'_, S, NQ, NU, NC, NI, NP>,
    ) -> Self::Output
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let columns = Columns {
            coordinates: bundled.coordinates.iter().map(|s| s.to_string()).collect(),
            speeds: bundled.speeds.iter().map(|s| s.to_string()).collect(),
            constraints: bundled
                .constraints
                .iter()
                .map(|s| format!("lambda:{s}"))
                .collect(),
            prescribed: bundled.prescribed.iter().map(|s| format!("load:{s}")).collect(),
        };
        let mut run = Run {
            args: self.args,
            options: &self.options,
            point: &self.point,
            output: self.output,
            columns,
            solver: "generated",
        };
        if self.args.solver == SolverChoice::Reference {
            let reference = FixedSize::<NQ, NU, NC, NI, NP>::new(self.reference)
                .map_err(|e| format!("internal error: {e:?}; please report it"))?;
            eprintln!("solver: reference (dense formulation) for `{}`", bundled.name);
            run.solver = "reference";
            run.integrate(&reference)
        } else {
            eprintln!("solver: generated (compiled in) for `{}`", bundled.name);
            run.integrate(bundled.solver)
        }
    }
}

/// A run's settings, whichever solver does it.
struct Run<'a> {
    args: &'a SimulateArgs,
    options: &'a Options,
    point: &'a Point,
    output: &'a Path,
    columns: Columns,
    /// "generated" or "reference", for the plot's title.
    solver: &'static str,
}

impl Run<'_> {
    /// Assembles the initial state onto the loops, runs, prints the summary.
    fn integrate<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        &self,
        solver: &S,
    ) -> Result<(), String>
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let (point, options, columns, output, args) =
            (self.point, self.options, &self.columns, self.output, self.args);
        let (mut state, inputs) = point.fixed::<NQ, NU, NI, NP>()?;
        if NC > 0 {
            // Assembly starts from a rough state: more iterations than a
            // projection during the run needs.
            let newton = NewtonOptions {
                max_iterations: 50,
                ..options.projection.newton
            };
            let free = SVector::<bool, NU>::repeat(true);
            let (report, _) = assemble(solver, &mut state, &free, Weighting::Euclidean, &newton)
                .map_err(|e| format!("error: cannot assemble the initial state onto the loops: {e}"))?;
            if !report.converged {
                return Err(format!(
                    "error: the loops do not close from the initial state (residual {:e} after {} \
                 Newton iterations)\n  = help: start nearer a closed configuration (--state), or \
                 check the loop geometry with `flexloop check`",
                    report.residual, report.iterations
                ));
            }
        }
        let file =
            File::create(output).map_err(|e| format!("error: cannot create {}: {e}", output.display()))?;
        let mut out = BufWriter::new(file);
        let progress = ProgressBar::new(1000).with_style(
            ProgressStyle::with_template("{bar:40} t = {msg} s  [{elapsed_precise}, {eta} left]")
                .map_err(|e| format!("internal error: {e}"))?,
        );
        let span = (options.t_end - options.t_start).max(f64::MIN_POSITIVE);
        let mut history = History::default();
        let result = driver::simulate(
            solver,
            state,
            |_, _| inputs,
            options,
            columns,
            &mut out,
            |s| {
                progress.set_position(((s.t - options.t_start) / span * 1000.0) as u64);
                progress.set_message(format!("{:.3}", s.t));
                history.record(s);
            },
        );
        progress.finish_and_clear();
        // The plot shows whatever was sampled, up to a failure too.
        let plot = plot_path(args, output);
        let plotted = plot.as_ref().map(|path| {
            let status = if result.is_ok() {
                "complete"
            } else {
                "stopped early"
            };
            let name = args.file.file_name().unwrap_or_default().to_string_lossy();
            let title = format!("{name}: {} solver, {status}", self.solver);
            crate::plot::write_svg(path, &title, &history.t, &history.panels(columns))
        });
        match result {
            Ok(summary) => {
                plotted.transpose()?;
                print!("{}", report(&summary, options, args, output));
                if let Some(path) = &plot {
                    println!("plot written to {}", path.display());
                }
                Ok(())
            }
            Err(e) => Err(format!(
                "error: the simulation stopped {e}\n  = note: {} holds every sample before the failure{}",
                output.display(),
                match (&plot, plotted) {
                    (Some(path), Some(Ok(()))) => format!(", and {} plots them", path.display()),
                    _ => String::new(),
                }
            )),
        }
    }
}

/// Where the plot goes, if anywhere.
fn plot_path(args: &SimulateArgs, output: &Path) -> Option<PathBuf> {
    if args.no_plot {
        return None;
    }
    Some(args.plot.clone().unwrap_or_else(|| output.with_extension("svg")))
}

/// The end-of-run summary.
fn report(s: &Summary, o: &Options, args: &SimulateArgs, output: &Path) -> String {
    let wall = s.wall_time.as_secs_f64();
    let simulated = o.t_end - o.t_start;
    let mut r = format!(
        "simulated {simulated} s with {:?} in {wall:.3} s wall time (real-time factor {:.1})\n",
        args.integrator,
        simulated / wall.max(f64::MIN_POSITIVE)
    );
    r += &format!(
        "steps {} accepted, {} rejected; {} evaluations; {} projections\n",
        s.stats.accepted, s.stats.rejected, s.stats.evaluations, s.projections
    );
    r += &format!(
        "max constraint drift {:.3e} (position), {:.3e} (velocity)\n",
        s.max_position_drift, s.max_velocity_drift
    );
    r += &format!(
        "energy {:.9e} J -> {:.9e} J, max drift {:.3e} J\n",
        s.energy_start, s.energy_end, s.max_energy_drift
    );
    r += &format!("{} samples written to {}\n", s.samples, output.display());
    r
}
