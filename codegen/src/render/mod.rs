//! Assembly of the generated module: a header, the sizes and name tables,
//! and the `Solver` type whose methods are the lowered graph, formatted by
//! prettyplease.

mod format;
mod solver;

use crate::algorithm::{Traced, trace};
use crate::analyse::{Analysis, analyse, methods};
use crate::eval::Point;
use crate::ir::Formulation;
use crate::ir::graph::{LANES, Op};
use crate::lower::{Names, literal, lower};
use flexloop_model::{Model, Plan, SlotNames};
use flexloop_runtime::SolverError;
use std::fmt::Write;

/// Code generation options.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Exploit structure known at generation time: fold constants, skip
    /// structural zeros and ±1 factors entry by entry (spherical and Hooke
    /// joints, modes, loops). Off only for the ablation build, which
    /// computes the same numbers with every constant opaque.
    pub specialize: bool,
    /// Eliminate the modes of bodies with several flexible children by
    /// dense loop kernels (`runtime::linalg::dense`) instead of unrolled
    /// scalar code: the source compiles faster (multiloop_12: 12 s instead
    /// of 17 s, release) and runs slower (30 µs instead of 17 µs per
    /// `derivatives` call). Off by default.
    pub compact: bool,
    /// Also emit `Solver::directional_derivatives`: the exact derivatives
    /// of q̇, U̇ and λ along four directions (δq, δU, δinputs) at once,
    /// forward mode over the traced graph with lane-valued tangents, from
    /// which the runtime's `Solver::jacobian` assembles the Jacobian four
    /// columns at a time (unrolled instead within [`UNROLLED_JACOBIAN`]).
    /// Off by default: it adds about twice the code of `derivatives`.
    /// Needs `compact` off.
    pub jacobian: bool,
    /// The formulation of the equations of motion: the recursive algorithm
    /// in efficient variables (default), or a baseline of the CPU-time
    /// comparison: the standard dense one of paper Eq. 117, or the
    /// recursive one in customary speeds (whose `U` are relative rates and
    /// modal q̇). All implement the same `Solver` trait.
    pub formulation: Formulation,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            specialize: true,
            compact: false,
            jacobian: false,
            formulation: Formulation::Recursive,
        }
    }
}

impl Options {
    fn settings(&self) -> crate::ir::Settings {
        crate::ir::Settings {
            specialize: self.specialize,
            compact: self.compact,
            jacobian: false,
            directional: self.jacobian,
            formulation: self.formulation,
        }
    }
}

/// Sizes and operation counts of a generated solver.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub name: String,
    pub coordinates: usize,
    pub speeds: usize,
    pub constraint_rows: usize,
    pub inputs: usize,
    pub prescribed: usize,
    /// Floating-point operations of one `derivatives` call, per pass.
    pub passes: Vec<(&'static str, u64)>,
    /// Operations of one `derivatives` evaluation.
    pub derivative_flops: u64,
    /// Operations of each method of the solver.
    pub methods: Vec<(&'static str, u64)>,
    /// Nodes of the traced graph, and statements emitted over all methods.
    pub nodes: usize,
    pub statements: usize,
    /// The run-time failure the solver meets at the model's initial state
    /// (before loop assembly), if any.
    pub initial_failure: Option<SolverError>,
}

impl Report {
    /// `name flops` of every method but `derivatives`, comma-separated.
    pub fn other_methods(&self) -> String {
        let methods: Vec<String> = self
            .methods
            .iter()
            .skip(1)
            .map(|(n, f)| format!("{n} {f}"))
            .collect();
        methods.join(", ")
    }
}

/// A generated solver: its source and report.
#[derive(Debug, Clone)]
pub struct Generated {
    pub source: String,
    pub report: Report,
    /// The module's `DIGEST`: a hash of its source, by which a program can
    /// tell whether a compiled solver is the one a mechanism file generates.
    pub digest: u64,
    /// Step functions, steps sharing another's function, and values passed
    /// between steps without a name from the algorithm.
    pub functions: usize,
    pub shared_steps: usize,
    pub unnamed_exports: usize,
}

/// Why a solver could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// A bug in flexloop.
    #[error("internal error: generating `{mechanism}`: {message}; please report it")]
    Internal { mechanism: String, message: String },
    /// Options that do not go together.
    #[error("error: `{mechanism}`: {message}")]
    Options {
        mechanism: String,
        message: &'static str,
    },
    /// A constant the solver needs is not a finite number.
    #[error(
        "error: `{mechanism}`: a constant of the solver overflows to {value} (from the mass, inertia, geometry or modal data)\n  = help: check the magnitudes in the mechanism file; values near 1e300 or 1e-300 overflow when multiplied"
    )]
    NonFinite { mechanism: String, value: f64 },
}

/// Operations (a lane operation counts once) up to which a solver built
/// with the Jacobian also gets it unrolled: one lane-valued tangent per
/// seed group, sparse (each body's kinematics depend on its ancestors'
/// coordinates only), its steps shared between bodies, which overrides the
/// runtime's assembly from `directional_derivatives`. Measured (release
/// builds of the generated code alone, before children's inertias passed
/// their tangents to the parents' biases): the 8-, 16- and 32-link
/// spherical chains' were 21 k, 84 k and 332 k operations (the 32-link one
/// built in 14 s), whirling_chain_4's 102 k, multiloop_4's 488 k and
/// whirling_chain_12's 565 k (built in 64 s); unrolled, the last two took
/// 0.65 and 0.62 of the time of the assembled Jacobian. With the redirect
/// ([`crate::ir::redirect`]) they are 16 k, 58 k, 214 k, 83 k, 354 k and
/// 386 k; multiloop_12's 1.6 M stay assembled.
pub const UNROLLED_JACOBIAN: u64 = 600_000;

/// The trace again with the unrolled Jacobian when it stays within
/// [`UNROLLED_JACOBIAN`] operations. It is first estimated from the
/// directional derivative's size (the unrolled one measured 0.4–0.6 of
/// NQ + NU + NI derivative evaluations), so that large mechanisms are not
/// traced for nothing.
fn with_unrolled_jacobian(
    model: &Model,
    plan: &Plan,
    options: &Options,
    traced: Traced,
) -> Result<Traced, String> {
    let l = &plan.layout;
    let derivatives = methods(&traced.outputs)
        .into_iter()
        .find(|m| m.name == "derivatives")
        .map(|m| analyse(&traced.graph, &m).map(|a| a.flops))
        .transpose()
        .map_err(|e| e.to_string())?
        .unwrap_or(0);
    let columns = (l.coordinates + l.speeds + l.inputs.len()) as u64;
    if columns * derivatives * 6 / 10 > 2 * UNROLLED_JACOBIAN * LANES as u64 {
        return Ok(traced);
    }
    let settings = crate::ir::Settings {
        jacobian: true,
        ..options.settings()
    };
    let full = trace(model, plan, settings).map_err(|e| e.to_string())?;
    let unrolled = methods(&full.outputs)
        .into_iter()
        .find(|m| m.name == "jacobian")
        .map(|m| analyse(&full.graph, &m).map(|a| a.operations()))
        .transpose()
        .map_err(|e| e.to_string())?;
    Ok(if unrolled.is_some_and(|f| f <= UNROLLED_JACOBIAN) {
        full
    } else {
        traced
    })
}

/// The traced and analysed mechanism: everything rendering needs.
struct Analysed {
    plan: Plan,
    traced: Traced,
    methods: Vec<(crate::analyse::Method, Analysis)>,
    formulation: Formulation,
}

fn analysed(model: &Model, options: &Options) -> Result<Analysed, GenerateError> {
    let internal = |message: String| GenerateError::Internal {
        mechanism: model.name.clone(),
        message,
    };
    if options.jacobian && options.compact {
        return Err(GenerateError::Options {
            mechanism: model.name.clone(),
            message: "the Jacobian is generated for unrolled eliminations only: turn `compact` off (no `--compact`) or the Jacobian off",
        });
    }
    if options.jacobian && options.formulation != Formulation::Recursive {
        return Err(GenerateError::Options {
            mechanism: model.name.clone(),
            message: "the Jacobian is generated for the recursive formulation in efficient variables only: drop `--formulation` or the Jacobian",
        });
    }
    let plan = Plan::new(model);
    let mut traced = trace(model, &plan, options.settings()).map_err(|e| internal(e.to_string()))?;
    if options.jacobian {
        traced = with_unrolled_jacobian(model, &plan, options, traced).map_err(internal)?;
    }
    let methods = methods(&traced.outputs)
        .into_iter()
        .map(|m| analyse(&traced.graph, &m).map(|a| (m, a)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| internal(e.to_string()))?;
    for (_, a) in &methods {
        if let Some(value) = traced
            .graph
            .ids()
            .filter(|id| a.live[id.index()])
            .filter_map(|id| traced.graph.any_constant(id))
            .find(|x| !x.is_finite())
        {
            return Err(GenerateError::NonFinite {
                mechanism: model.name.clone(),
                value,
            });
        }
    }
    Ok(Analysed {
        plan,
        traced,
        methods,
        formulation: options.formulation,
    })
}

fn report(model: &Model, an: &Analysed) -> Report {
    let l = &an.plan.layout;
    let (_, d) = an
        .methods
        .iter()
        .find(|(m, _)| m.name == "derivatives")
        .expect("every solver has derivatives");
    let g = &an.traced.graph;
    let point = Point::initial_in(model, &an.plan, an.formulation);
    let values = crate::ir::eval::evaluate(g, &point.view());
    let initial_failure = values
        .failures
        .iter()
        .find(|(id, _)| d.live[id.index()])
        .map(|(_, e)| *e);
    let statements = an
        .methods
        .iter()
        .map(|(_, a)| {
            g.ids()
                .filter(|id| a.live[id.index()] && !matches!(g.op(*id), Op::Const(_) | Op::Input(..)))
                .count()
        })
        .sum();
    Report {
        name: model.name.clone(),
        coordinates: l.coordinates,
        speeds: l.speeds,
        constraint_rows: l.constraint_rows,
        inputs: l.inputs.len(),
        prescribed: l.prescribed.len(),
        passes: d.by_pass.iter().map(|(p, f)| (p.name(), *f)).collect(),
        derivative_flops: d.flops,
        methods: an.methods.iter().map(|(m, a)| (m.name, a.flops)).collect(),
        nodes: g.len(),
        statements,
        initial_failure,
    }
}

/// Generates the solver module of a validated model.
pub fn generate(model: &Model, options: &Options) -> Result<Generated, GenerateError> {
    let an = analysed(model, options)?;
    let report = report(model, &an);
    let (text, lowered) = module(model, &an, &report);
    let body = format::pretty(&text).map_err(|message| GenerateError::Internal {
        mechanism: model.name.clone(),
        message: format!("the generated code does not parse ({message})"),
    })?;
    let (source, digest) = format::stamp(format!("{}{body}", format::header(model, &report, options)));
    Ok(Generated {
        source,
        report,
        digest,
        functions: lowered.function_count,
        shared_steps: lowered.shared_steps,
        unnamed_exports: lowered.unnamed_exports,
    })
}

/// The solver source of a model with default options, or the error's
/// message as a comment (the compiler then points at it).
pub fn generate_source(model: &Model) -> String {
    match generate(model, &Options::default()) {
        Ok(g) => g.source,
        Err(e) => format!("compile_error!({:?});\n", e.to_string()),
    }
}

/// Sizes and operation counts of the solver `generate` would emit, without
/// rendering its source.
pub fn report_only(model: &Model, options: &Options) -> Result<Report, GenerateError> {
    let an = analysed(model, options)?;
    Ok(report(model, &an))
}

fn names_const(out: &mut String, name: &str, size: &str, names: &[String], doc: &str) {
    let list: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
    let _ = writeln!(
        out,
        "/// {doc}\npub const {name}: [&str; {size}] = [{}];",
        list.join(", ")
    );
}

fn vector_literal(v: &nalgebra::DVector<f64>) -> String {
    let cells: Vec<String> = v.iter().map(|x| literal(*x)).collect();
    format!(
        "SMatrix::from_array_storage(ArrayStorage([[{}]]))",
        cells.join(", ")
    )
}

fn module(model: &Model, an: &Analysed, report: &Report) -> (String, crate::lower::Lowered) {
    let l = &an.plan.layout;
    let g = &an.traced.graph;
    let slots = SlotNames::new(model, &an.plan);
    let names = Names::new(g, &slots);
    let mut out = String::new();
    let algorithm = match an.formulation {
        Formulation::Recursive => "the recursive O(n) algorithm in efficient variables",
        Formulation::Standard => "the standard formulation (dense mass matrix, Lagrange multipliers)",
        Formulation::RecursiveCustomary => {
            "the recursive O(n) algorithm in customary variables (relative rates, modal q̇)"
        }
    };
    let _ = writeln!(
        out,
        "/// Forward dynamics of mechanism `{}`, generated by flexloop: {algorithm}, unrolled for \
         this tree and its loops.",
        model.name
    );
    let _ = writeln!(
        out,
        "#[allow(clippy::approx_constant, clippy::excessive_precision, clippy::neg_multiply, clippy::eq_op)]"
    );
    let _ = writeln!(out, "pub mod {} {{", model.name);
    out.push_str("use ::flexloop_runtime::nalgebra::{ArrayStorage, SMatrix, SVector};\n");
    out.push_str("use ::flexloop_runtime::{Constraints, SolverError};\n");
    let used = |f: &dyn Fn(&Op) -> bool| {
        an.methods
            .iter()
            .any(|(_, a)| g.ids().any(|id| a.live[id.index()] && f(g.op(id))))
    };
    let helpers: Vec<&str> = [
        (
            "linalg",
            used(&|op| {
                matches!(
                    op,
                    Op::Call(
                        crate::ir::graph::Func::Solve { .. }
                            | crate::ir::graph::Func::Inverse { .. }
                            | crate::ir::graph::Func::DenseFactor { .. }
                            | crate::ir::graph::Func::DenseSolveLower { .. }
                            | crate::ir::graph::Func::DenseProduct { .. }
                            | crate::ir::graph::Func::DenseBack { .. },
                        _
                    )
                )
            }),
        ),
        (
            "spatial",
            used(&|op| {
                matches!(op, Op::Un(crate::ir::graph::Un::Sqrt, _))
                    || matches!(
                        op,
                        Op::Call(
                            crate::ir::graph::Func::SinCos
                                | crate::ir::graph::Func::Rodrigues
                                | crate::ir::graph::Func::RodriguesRates,
                            _
                        )
                    )
            }),
        ),
    ]
    .iter()
    .filter(|(_, u)| *u)
    .map(|(n, _)| *n)
    .collect();
    if !helpers.is_empty() {
        let _ = writeln!(out, "use ::flexloop_runtime::{{{}}};", helpers.join(", "));
    }
    out.push_str(
        "/// A state (q, U) of this mechanism.\npub type State = ::flexloop_runtime::State<NQ, NU>;\n\
         /// Inputs (loads, prescribed accelerations) of this mechanism.\npub type Inputs = ::flexloop_runtime::Inputs<NI, NP>;\n\
         /// What `derivatives` returns for this mechanism.\npub type Derivatives = ::flexloop_runtime::Derivatives<NQ, NU, NC, NP>;\n",
    );
    for (name, value, doc) in [
        ("NQ", l.coordinates, "Number of coordinates q."),
        ("NU", l.speeds, "Number of speeds U."),
        ("NC", l.constraint_rows, "Number of loop constraint rows."),
        ("NI", l.inputs.len(), "Number of inputs."),
        ("NP", l.prescribed.len(), "Number of prescribed speeds."),
    ] {
        let _ = writeln!(out, "/// {doc}\npub const {name}: usize = {value};");
    }
    let quats: Vec<String> = l.quaternions.iter().map(|q| q.to_string()).collect();
    let _ = writeln!(
        out,
        "/// Offsets in q of the unit quaternions `[w, x, y, z]`.\npub const QUATERNIONS: [usize; {}] = [{}];",
        quats.len(),
        quats.join(", ")
    );
    let joint: Vec<String> = l.joint_speed_mask().iter().map(bool::to_string).collect();
    let _ = writeln!(
        out,
        "/// `true` for the joint speeds, `false` for the modal ones: the mask of\n\
         /// `flexloop_runtime::assemble` (`&JOINT_SPEEDS.into()`) that makes the\n\
         /// joint rates consistent with the loops and keeps the modal speeds given,\n\
         /// and of the driver's projections during a run (`Solver::joint_speeds`).\n\
         pub const JOINT_SPEEDS: [bool; NU] = [{}];",
        joint.join(", ")
    );
    let joint: Vec<String> = l.joint_coordinate_mask().iter().map(bool::to_string).collect();
    let _ = writeln!(
        out,
        "/// `true` for the joint coordinates, `false` for the modal ones (in the\n\
         /// order of the modal speeds): `Solver::joint_coordinates`.\n\
         pub const JOINT_COORDINATES: [bool; NQ] = [{}];",
        joint.join(", ")
    );
    let _ = writeln!(
        out,
        "/// Floating-point operations of one `derivatives` evaluation.\npub const FLOPS: u64 = {};",
        report.derivative_flops
    );
    out.push_str(
        "/// Hash of this source after its first line (FNV-1a of the text\n\
         /// with this value zero; the first line names the file): equal to\n\
         /// `flexloop_codegen::Generated::digest` of a mechanism file exactly\n\
         /// when the file generates this solver.\n\
         pub const DIGEST: u64 = 0;\n",
    );
    names_const(
        &mut out,
        "COORDINATES",
        "NQ",
        &slots.coordinates,
        "Names of the coordinates q.",
    );
    names_const(&mut out, "SPEEDS", "NU", &slots.speeds, "Names of the speeds U.");
    names_const(
        &mut out,
        "CONSTRAINTS",
        "NC",
        &slots.constraints,
        "Names of the loop constraint rows (and of λ).",
    );
    names_const(
        &mut out,
        "INPUTS",
        "NI",
        &slots.inputs,
        "Names of the inputs (actuators, then load components).",
    );
    names_const(
        &mut out,
        "PRESCRIBED",
        "NP",
        &slots.prescribed,
        "Names of the prescribed speeds.",
    );
    names_const(
        &mut out,
        "NODES",
        &slots.nodes.len().to_string(),
        &slots.nodes,
        "Names of the nodes `Solver::nodes` reports (`body.node`, each body's origin first).",
    );
    let loops: Vec<String> = model.loops.iter().map(|l| l.name.clone()).collect();
    names_const(
        &mut out,
        "LOOPS",
        &loops.len().to_string(),
        &loops,
        "Names of the loops `Solver::loop_loads` reports.",
    );
    let initial = Point::initial_in(model, &an.plan, an.formulation);
    let _ = writeln!(
        out,
        "/// The initial state of the mechanism file (before loop assembly), in this solver's speeds.\npub const INITIAL: State = State {{ q: {}, u: {} }};",
        vector_literal(&initial.q),
        vector_literal(&initial.u)
    );
    let _ = writeln!(
        out,
        "/// The solver of `{}`: implements [`flexloop_runtime::Solver`] with no heap allocation; \
         one `derivatives` call costs {} floating-point operations.\n\
         #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]\npub struct Solver;",
        model.name, report.derivative_flops
    );
    let sizes = [
        l.coordinates,
        l.speeds,
        l.inputs.len(),
        l.prescribed.len(),
        l.constraint_rows,
        l.coordinates,
        l.speeds,
        l.inputs.len(),
        crate::ir::graph::LANES,
    ];
    let lowered = lower(
        g,
        &names,
        &an.methods,
        &|m| solver::sources(m, &sizes),
        &solver::sinks,
    );
    let methods: Vec<&crate::analyse::Method> = an.methods.iter().map(|(m, _)| m).collect();
    solver::solver_impl(&mut out, &lowered, &methods);
    out.push_str(&lowered.functions);
    out.push_str("}\n");
    (out, lowered)
}
