//! `flexloop linearize`: the dynamics linearized about a state, from the
//! exact Jacobian of the generated solver's graph (forward mode, evaluated
//! without compiling): A and B in the solver's coordinates and in minimal
//! coordinates (quaternions by rotation vectors, loops by the motions they
//! allow), and the modes of the minimal A (frequency, damping ratio, the
//! coordinates that dominate).

mod minimal;
mod modes;
mod tangent;

use crate::choice::Mechanism;
use crate::state_file::Point;
use flexloop_codegen::eval::{Evaluator, Point as EvalPoint};
use flexloop_codegen::ir::Settings;
use minimal::{Blocks, allowed_speeds, close, reduce, rest};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::fmt::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct LinearizeArgs {
    /// Mechanism file (TOML, or URDF by its `.urdf` extension).
    file: PathBuf,
    /// JSON state to linearize about (as for `eval`; default: the file's
    /// initial state, zero inputs). The loops are closed first.
    #[arg(long)]
    state: Option<PathBuf>,
    /// Linearize about the rest state nearest the given one (U = 0, U̇ = 0:
    /// Newton from it, flexible bodies in their static deflection).
    #[arg(long)]
    equilibrium: bool,
    /// Also write A, B, the minimal basis and the modes as JSON to this file.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

/// The JSON file.
#[derive(Serialize)]
struct Linearization<'a> {
    mechanism: &'a str,
    /// The state linearized about: itself a valid state file.
    state: State<'a>,
    /// x = (θ, U), ẋ = A x + B inputs: θ the tangent coordinates of q
    /// (each coordinate, but a quaternion's rotation in its own axes, e ⊗
    /// exp(θ/2)), one per speed.
    coordinates: Coordinates<'a>,
    /// (δα, δβ): δθ = W_θ N δα, δU = N δβ, with N's columns (`basis`, one row
    /// per speed) spanning the speeds the loops allow.
    minimal: Minimal,
    modes: Vec<Mode>,
}

#[derive(Serialize)]
struct State<'a> {
    q: &'a [f64],
    u: &'a [f64],
    inputs: &'a [f64],
    prescribed_accelerations: &'a [f64],
}

#[derive(Serialize)]
struct Coordinates<'a> {
    /// Names of x: the tangent coordinates (`joint.rx`… for a quaternion's
    /// rotation), then the speeds.
    state: Vec<String>,
    inputs: &'a [String],
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    /// ∂λ/∂(θ, U) and ∂λ/∂inputs (loops only), rows named by `constraints`.
    constraints: &'a [String],
    lambda_x: Vec<Vec<f64>>,
    lambda_inputs: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct Minimal {
    basis: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct Mode {
    eigenvalue: [f64; 2],
    frequency_hz: f64,
    damped_frequency_hz: f64,
    damping_ratio: Option<f64>,
    dominant: Vec<(String, f64)>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

pub fn run(args: &LinearizeArgs) -> crate::Outcome {
    // Before anything is read or computed: the JSON must not replace an input.
    if let Some(path) = &args.json {
        let inputs = std::iter::once(args.file.as_path()).chain(args.state.as_deref());
        if let Some(input) = inputs.into_iter().find(|i| crate::output::same_file(path, i)) {
            return Err(format!(
                "error: --json {} is an input of the command ({})\n  = help: write the linearization to a new `.json` file",
                path.display(),
                input.display()
            )
            .into());
        }
        crate::output::check_writable(path)?;
    }
    let mechanism = Mechanism::load(&args.file)?;
    let model = &mechanism.model;
    let names = &mechanism.names;
    let reference = flexloop_reference::Reference::new(model.clone());
    let plan = reference.plan().clone();
    let layout = &plan.layout;
    let start = Point::start(&reference, names, args.state.as_deref())?;
    let settings = Settings {
        jacobian: true,
        ..Settings::default()
    };
    let evaluator = Evaluator::with_settings(model, &plan, settings)
        .map_err(|e| format!("internal error: {e}; please report it"))?;
    let mut point = EvalPoint {
        q: DVector::from_column_slice(&start.q),
        u: DVector::from_column_slice(&start.u),
        inputs: DVector::from_column_slice(&start.inputs),
        prescribed: DVector::from_column_slice(&start.prescribed_accelerations),
    };
    let (nq, nu, ni) = (layout.coordinates, layout.speeds, layout.inputs.len());
    let prescribed: Vec<usize> = layout.prescribed.iter().map(|p| p.speed).collect();
    let free: Vec<bool> = (0..nu).map(|i| !prescribed.contains(&i)).collect();
    let joints: Vec<bool> = layout
        .joint_speed_mask()
        .iter()
        .zip(&free)
        .map(|(j, f)| *j && *f)
        .collect();
    let mut notes = String::new();
    let closed = close(&evaluator, &mut point, &joints, &layout.quaternions)?;
    if closed.iterations > 0 {
        let _ = writeln!(
            notes,
            "note: the loops were closed first ({} Newton steps, residual {:.1e})",
            closed.iterations, closed.residual
        );
    }
    if args.equilibrium {
        let at_rest = rest(&evaluator, &mut point, &free, &layout.quaternions)?;
        let _ = writeln!(
            notes,
            "note: rest state found in {} Newton steps (|U̇| {:.1e})",
            at_rest.iterations, at_rest.residual
        );
    }
    let e = minimal::evaluate(&evaluator, &point)?;
    let j = e.jacobian.as_ref().ok_or(minimal::UNTRACED)?;
    let blocks = Blocks::new(j, &e, &point, &layout.quaternions);
    let basis = allowed_speeds(&e.constraint_jacobian, &free);
    let linear = reduce(&blocks, &basis);
    let modes = modes::modes(&linear.a, &basis, &names.speeds);
    let moving = e.qdot.amax().max(e.udot.amax());
    if !args.equilibrium && moving > 1e-9 {
        let _ = writeln!(
            notes,
            "note: the state is not at rest (|q̇|, |U̇| up to {moving:.2e}): A is the instantaneous linearization; \
             --equilibrium finds the rest state nearest it"
        );
    }
    let text = table(&model.name, &basis, &modes, &notes);
    if let Some(path) = &args.json {
        let (a, b) = (blocks.a(), blocks.b());
        let nc = e.residual.len();
        let out = Linearization {
            mechanism: &model.name,
            state: State {
                q: point.q.as_slice(),
                u: point.u.as_slice(),
                inputs: point.inputs.as_slice(),
                prescribed_accelerations: point.prescribed.as_slice(),
            },
            coordinates: Coordinates {
                state: tangent::names(&names.coordinates, &layout.quaternions, nu)
                    .into_iter()
                    .chain(names.speeds.iter().cloned())
                    .collect(),
                inputs: &names.inputs,
                a: rows(&a),
                b: rows(&b),
                constraints: &names.constraints,
                lambda_x: rows(&j.view((nq + nu, 0), (nc, 2 * nu)).into()),
                lambda_inputs: rows(&j.view((nq + nu, 2 * nu), (nc, ni)).into()),
            },
            minimal: Minimal {
                basis: rows(&linear.basis),
                a: rows(&linear.a),
                b: rows(&linear.b),
            },
            modes: modes
                .iter()
                .map(|m| Mode {
                    eigenvalue: [m.eigenvalue.re, m.eigenvalue.im],
                    frequency_hz: m.frequency_hz,
                    damped_frequency_hz: m.damped_frequency_hz,
                    damping_ratio: m.damping_ratio,
                    dominant: m.dominant.clone(),
                })
                .collect(),
        };
        let json = serde_json::to_string_pretty(&out).map_err(|e| format!("error: {e}"))?;
        crate::output::write_atomic(path, format!("{json}\n").as_bytes())?;
    }
    crate::output::print(&text)
}

/// The modes as a table, after the notes; the zero eigenvalues (rigid-body
/// motions, undriven joints) on one line.
fn table(name: &str, basis: &DMatrix<f64>, modes: &[modes::Mode], notes: &str) -> String {
    let mut s = notes.to_string();
    let (dof, speeds) = (basis.ncols(), basis.nrows());
    let _ = writeln!(
        s,
        "{name}: {dof} degree{} of freedom ({speeds} speed{}, {} taken by the loops or prescribed)",
        if dof == 1 { "" } else { "s" },
        if speeds == 1 { "" } else { "s" },
        speeds - dof.min(speeds),
    );
    let zeros = modes.iter().filter(|m| m.damping_ratio.is_none()).count();
    if zeros > 0 {
        let _ = writeln!(
            s,
            "{zeros} zero eigenvalue{} (rigid-body motion or an unrestrained joint; each free dof has two)",
            if zeros == 1 { "" } else { "s" }
        );
    }
    let _ = writeln!(
        s,
        "{:>4}  {:>14}  {:>9}  {:>26}  dominant",
        "mode", "frequency (Hz)", "damping", "eigenvalue (1/s)"
    );
    for (k, m) in modes.iter().filter(|m| m.damping_ratio.is_some()).enumerate() {
        // Ratios below 5e-5 print as 0 (a conservative mode's is ~ε).
        let damping = m
            .damping_ratio
            .map_or(0.0, |z| if z.abs() < 5e-5 { 0.0 } else { z });
        let eigen = if m.eigenvalue.im == 0.0 {
            format!("{:.6e}", m.eigenvalue.re)
        } else {
            format!("{:.4e} ± {:.6e}i", m.eigenvalue.re, m.eigenvalue.im)
        };
        let dominant: Vec<String> = m
            .dominant
            .iter()
            .map(|(n, a)| {
                if *a > 0.999 {
                    n.clone()
                } else {
                    format!("{n} ({a:.2})")
                }
            })
            .collect();
        let _ = writeln!(
            s,
            "{:>4}  {:>14.6}  {damping:>9.4}  {eigen:>26}  {}",
            k + 1,
            m.frequency_hz,
            dominant.join(", ")
        );
    }
    if modes
        .iter()
        .any(|m| m.damping_ratio.is_some_and(|z| z < -modes::UNSTABLE))
    {
        s.push_str("note: modes with negative damping: the state is unstable\n");
    }
    s
}
