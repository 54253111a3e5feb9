//! Assembly of the generated module: a header, the constants, the passes as
//! functions, the `Solver` type and its name tables, formatted by
//! prettyplease.

mod format;
mod pass;
mod solver;

use crate::algorithm::{Point, Run, run};
use crate::emit::{Failure, matrix_literal, matrix_type, number};
use flexloop_model::{Model, Plan, SlotNames};
use pass::ident;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// Code generation options.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Exploit structure known at generation time: skip zero blocks
    /// (spherical and Hooke joints, modes, loops), fold constants and expand
    /// sparse constant products. Off only for the ablation build, which
    /// computes the same numbers with every block dense.
    pub specialize: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options { specialize: true }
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
    /// Floating-point operations of each pass (function name, count).
    pub passes: Vec<(&'static str, u64)>,
    /// Operations of one `derivatives` evaluation.
    pub derivative_flops: u64,
    /// Statements and constant items emitted.
    pub statements: usize,
    pub constants: usize,
    /// The run-time failure the generator met at the model's initial state,
    /// if any (the solver would return it there).
    pub initial_failure: Option<Failure>,
}

/// A generated solver: its source and report.
#[derive(Debug, Clone)]
pub struct Generated {
    pub source: String,
    pub report: Report,
    /// The module's `DIGEST`: a hash of its source, by which a program can
    /// tell whether a compiled solver is the one a mechanism file generates.
    pub digest: u64,
}

/// The generator produced tokens that do not parse: a bug in flexloop.
#[derive(Debug, thiserror::Error)]
#[error("internal error: generated code for `{mechanism}` does not parse ({message}); please report it")]
pub struct GenerateError {
    pub mechanism: String,
    pub message: String,
}

/// Generates the solver module of a validated model.
pub fn generate(model: &Model, options: &Options) -> Result<Generated, GenerateError> {
    let (tokens, report) = assemble(model, options);
    let body = format::pretty(tokens).map_err(|message| GenerateError {
        mechanism: model.name.clone(),
        message,
    })?;
    let (source, digest) = format::stamp(format!("{}{body}", format::header(model, &report, options)));
    Ok(Generated {
        source,
        report,
        digest,
    })
}

/// The solver source of a model with default options. Never fails: should
/// the tokens not parse (a bug), they are returned unformatted, and the
/// compiler will point at the problem.
pub fn generate_source(model: &Model) -> String {
    let options = Options::default();
    let (tokens, report) = assemble(model, &options);
    let text = tokens.to_string();
    let body = format::pretty(tokens).unwrap_or(text);
    format::stamp(format!("{}{body}", format::header(model, &report, &options))).0
}

/// Sizes and operation counts of the solver `generate` would emit, without
/// formatting its source.
pub fn report_only(model: &Model, options: &Options) -> Report {
    let plan = Plan::new(model);
    let r = run(model, &plan, &Point::initial(model, &plan), options.specialize);
    report(model, &plan, &r)
}

/// Runs the algorithm at the model's initial state and assembles the module.
fn assemble(model: &Model, options: &Options) -> (TokenStream, Report) {
    let plan = Plan::new(model);
    let point = Point::initial(model, &plan);
    let r = run(model, &plan, &point, options.specialize);
    let report = report(model, &plan, &r);
    (module(model, &plan, &r, &report), report)
}

fn report(model: &Model, plan: &Plan, r: &Run) -> Report {
    let l = &plan.layout;
    let passes: Vec<(&'static str, u64)> = r.em.passes.iter().map(|p| (p.fn_name, p.flops)).collect();
    let derivative_flops = passes
        .iter()
        .filter(|(n, _)| matches!(*n, "kinematics" | "articulated" | "loop_forces" | "accelerations"))
        .map(|(_, f)| f)
        .sum();
    Report {
        name: model.name.clone(),
        coordinates: l.coordinates,
        speeds: l.speeds,
        constraint_rows: l.constraint_rows,
        inputs: l.inputs.len(),
        prescribed: l.prescribed.len(),
        passes,
        derivative_flops,
        statements: r.em.passes.iter().map(|p| p.stmts.len()).sum(),
        constants: r.em.live_consts.len(),
        initial_failure: r.em.failure,
    }
}

fn usize_lit(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

fn names_const(name: &str, size: &str, names: &[String], doc: &str) -> TokenStream {
    let (n, s, doc) = (ident(name), ident(size), format!(" {doc}"));
    quote! {
        #[doc = #doc]
        pub const #n: [&str; #s] = [#(#names),*];
    }
}

fn vector_literal(v: &nalgebra::DVector<f64>) -> TokenStream {
    let cells: Vec<TokenStream> = v.iter().map(|x| number(*x)).collect();
    matrix_literal(v.len(), 1, &cells)
}

fn module(model: &Model, plan: &Plan, r: &Run, report: &Report) -> TokenStream {
    let l = &plan.layout;
    let (nq, nu, nc, ni, np) = (
        usize_lit(l.coordinates),
        usize_lit(l.speeds),
        usize_lit(l.constraint_rows),
        usize_lit(l.inputs.len()),
        usize_lit(l.prescribed.len()),
    );
    let quats = &l.quaternions;
    let nquat = usize_lit(quats.len());
    let quats = quats.iter().map(|q| usize_lit(*q));
    let names = SlotNames::new(model, plan);
    let tables = [
        names_const(
            "COORDINATES",
            "NQ",
            &names.coordinates,
            "Names of the coordinates q.",
        ),
        names_const("SPEEDS", "NU", &names.speeds, "Names of the speeds U."),
        names_const(
            "CONSTRAINTS",
            "NC",
            &names.constraints,
            "Names of the loop constraint rows (and of λ).",
        ),
        names_const(
            "INPUTS",
            "NI",
            &names.inputs,
            "Names of the inputs (actuators, then load components).",
        ),
        names_const(
            "PRESCRIBED",
            "NP",
            &names.prescribed,
            "Names of the prescribed speeds.",
        ),
    ];
    let initial = Point::initial(model, plan);
    let (q0, u0) = (vector_literal(&initial.q), vector_literal(&initial.u));
    let consts = r.em.live_consts.iter().map(|&i| {
        let c = &r.em.consts[i];
        let (n, t) = (ident(&c.name), matrix_type(c.value.nrows(), c.value.ncols()));
        let cells: Vec<TokenStream> = c.value.transpose().iter().map(|x| number(*x)).collect();
        let v = matrix_literal(c.value.nrows(), c.value.ncols(), &cells);
        quote!(const #n: #t = #v;)
    });
    let calls = solver::Plan::new(r);
    let input = calls.input_struct();
    let passes = calls
        .used()
        .into_iter()
        .map(|i| pass::pass(&r.em.passes[i], &r.em.passes));
    let imp = solver::solver_impl(r, &calls);
    let body = quote!(#(#passes)* #imp);
    // Mechanisms without rotations call no trigonometry.
    let spatial = body.to_string().contains("spatial ::").then(|| {
        quote!(
            use ::flexloop_runtime::spatial;
        )
    });
    let module = ident(&model.name);
    let flops = Literal::u64_unsuffixed(report.derivative_flops);
    let doc = format!(
        " Forward dynamics of mechanism `{}`, generated by flexloop: the recursive O(n) algorithm \
         in efficient variables, unrolled for this tree and its loops.",
        model.name
    );
    let solver_doc = format!(
        " The solver of `{}`: implements [`flexloop_runtime::Solver`] with no heap allocation; \
         one `derivatives` call costs {flops} floating-point operations.",
        model.name
    );
    quote! {
        #[doc = #doc]
        #[allow(clippy::approx_constant)]
        pub mod #module {
            use ::flexloop_runtime::nalgebra::{ArrayStorage, SMatrix, SVector};
            use ::flexloop_runtime::{Constraints, Derivatives, Inputs, SolverError, State};
            #spatial

            /// Number of coordinates q.
            pub const NQ: usize = #nq;
            /// Number of speeds U.
            pub const NU: usize = #nu;
            /// Number of loop constraint rows.
            pub const NC: usize = #nc;
            /// Number of inputs.
            pub const NI: usize = #ni;
            /// Number of prescribed speeds.
            pub const NP: usize = #np;
            /// Offsets in q of the unit quaternions `[w, x, y, z]`.
            pub const QUATERNIONS: [usize; #nquat] = [#(#quats),*];
            /// Floating-point operations of one `derivatives` evaluation.
            pub const FLOPS: u64 = #flops;
            /// Hash of this source (FNV-1a of the text with this value zero):
            /// equal to `flexloop_codegen::Generated::digest` of the mechanism
            /// file exactly when the file generates this solver.
            pub const DIGEST: u64 = 0;
            #(#tables)*
            /// The initial state of the mechanism file (before loop assembly).
            pub const INITIAL: State<NQ, NU> = State { q: #q0, u: #u0 };

            #[doc = #solver_doc]
            #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
            pub struct Solver;

            #(#consts)*
            #input
            #body
        }
    }
}
