//! `impl flexloop_runtime::Solver for Solver`: each method checks its inputs
//! are finite, destructures the ones it reads, calls its steps and builds
//! its result.

use crate::analyse::Method;
use crate::ir::Field;
use crate::lower::{Lowered, MethodBody, Sink};
use std::fmt::Write;

/// Where a method finds an input vector: its parameters are
/// `(state, inputs)` for `derivatives`, `state` for `energy`, else `q`, `u`.
pub fn sources(method: &Method, sizes: &[usize; 9]) -> Vec<(Field, &'static str, usize)> {
    Field::ALL
        .iter()
        .zip(sizes)
        .filter(|(f, _)| method.given.contains(f))
        .map(|(&f, &n)| {
            let source = match (method.name, f) {
                ("derivatives" | "energy" | "nodes" | "directional_derivatives" | "jacobian", Field::Q) => {
                    "state.q"
                }
                ("derivatives" | "energy" | "nodes" | "directional_derivatives" | "jacobian", Field::U) => {
                    "state.u"
                }
                (_, Field::Q) => "q",
                (_, Field::U) => "u",
                (_, Field::Inputs) => "inputs.loads",
                (_, Field::Prescribed) => "inputs.prescribed",
                (_, Field::Lambda) => "lambda",
                (_, Field::DirectionQ) => {
                    "::flexloop_runtime::lanes::gather(directions.each_ref().map(|d| &d.q))"
                }
                (_, Field::DirectionU) => {
                    "::flexloop_runtime::lanes::gather(directions.each_ref().map(|d| &d.u))"
                }
                (_, Field::DirectionInputs) => {
                    "::flexloop_runtime::lanes::gather(directions.each_ref().map(|d| &d.inputs))"
                }
                // Bound one by one (`lower`), not from a vector.
                (_, Field::Lane) => "",
            };
            (f, source, n)
        })
        .collect()
}

/// A method's statements and result expressions.
struct Parts<'a> {
    body: &'a MethodBody,
    method: &'a Method,
}

impl Parts<'_> {
    /// The output of this name.
    fn output(&self, name: &str) -> &crate::ir::Mat {
        &self
            .method
            .outputs
            .iter()
            .find(|(n, _)| *n == name)
            .expect("an output of the method")
            .1
    }

    /// An output as an `SVector`/`SMatrix` expression.
    fn value(&self, name: &str) -> String {
        self.body.matrix(self.output(name))
    }

    /// A lane-valued output as the `SVector`/`SMatrix` of lane `k` (a
    /// variable of the generated code).
    fn lane_value(&self, name: &str) -> String {
        self.body.lane_matrix(self.output(name), "k")
    }

    fn code(&self) -> &str {
        &self.body.statements
    }
}

/// Where `jacobian` stores its blocks: `out`, a `flexloop_runtime::Jacobian`.
pub fn sinks(method: &Method) -> Option<Sink> {
    (method.name == "jacobian").then_some(Sink {
        param: "out: &mut ::flexloop_runtime::Jacobian<NQ, NU, NC, NI>",
        place: "out",
    })
}

/// Appends `fn finite` and the `Solver` impl.
pub fn solver_impl(out: &mut String, lowered: &Lowered, methods: &[&Method]) {
    let get = |name: &str| {
        methods.iter().find(|m| m.name == name).map(|m| Parts {
            body: &lowered.methods[m.name],
            method: m,
        })
    };
    let d = get("derivatives").expect("every solver has derivatives");
    let w = get("rate_matrix").expect("every solver has rate_matrix");
    let rates = get("coordinate_rates").expect("every solver has coordinate_rates");
    let res = get("residual").expect("every solver has residual");
    let vel = get("velocity_residual").expect("every solver has velocity_residual");
    let con = get("constraints").expect("every solver has constraints");
    let en = get("energy").expect("every solver has energy");
    let nodes = get("nodes").expect("every solver has nodes");
    let response = get("constraint_response").map(|r| {
        format!(
            "fn constraint_response(&self, q: &SVector<f64, NQ>) -> Result<Option<SMatrix<f64, NU, NC>>, SolverError> {{\n\
             if !finite(q) {{ return Err(SolverError::NonFiniteState); }}\n{}checked({}).map(Some)\n}}\n",
            r.code(),
            r.value("response")
        )
    });
    let tangent = get("directional_derivatives").map(|t| {
        format!(
            "fn directional_derivatives(&self, state: &State, inputs: &Inputs, directions: &[::flexloop_runtime::Direction<NQ, NU, NI>; ::flexloop_runtime::lanes::LANES]) -> Result<Option<[::flexloop_runtime::Tangent<NQ, NU, NC>; ::flexloop_runtime::lanes::LANES]>, SolverError> {{\n\
             if !(state.is_finite() && finite(&inputs.loads) && finite(&inputs.prescribed) && directions.iter().all(|d| finite(&d.q) && finite(&d.u) && finite(&d.inputs))) {{ return Err(SolverError::NonFiniteState); }}\n\
             {}let t: [::flexloop_runtime::Tangent<NQ, NU, NC>; ::flexloop_runtime::lanes::LANES] = ::core::array::from_fn(|k| ::flexloop_runtime::Tangent {{ rate: State {{ q: {}, u: {} }}, lambda: {} }});\n\
             if t.iter().all(|t| t.rate.is_finite() && finite(&t.lambda)) {{ Ok(Some(t)) }} else {{ Err(SolverError::NonFiniteResult) }}\n}}\n",
            t.code(),
            t.lane_value("dqdot"),
            t.lane_value("dudot"),
            t.lane_value("dlambda")
        )
    });
    let unrolled = get("jacobian").map(|j| {
        let mut code = format!(
            "fn jacobian(&self, state: &State, inputs: &Inputs, out: &mut ::flexloop_runtime::Jacobian<NQ, NU, NC, NI>) -> Result<bool, SolverError> {{\n\
             if !(state.is_finite() && finite(&inputs.loads) && finite(&inputs.prescribed)) {{ return Err(SolverError::NonFiniteState); }}\n{}",
            j.code()
        );
        for (name, value) in &j.method.outputs {
            // Lane blocks are stored in place by the statements, seed group
            // by group, each group checking the values it stores; the
            // others here.
            if !j.method.column_lanes.iter().any(|(n, _)| n == name) {
                code.push_str(&j.body.store(value, &format!("out.{name}")));
                let _ = writeln!(
                    code,
                    "if !finite(&out.{name}) {{ return Err(SolverError::NonFiniteResult); }}"
                );
            }
        }
        code.push_str("Ok(true)\n}\n");
        code
    });
    let loop_loads = get("loop_loads").map(|l| {
        format!(
            "fn loop_count(&self) -> usize {{ LOOPS.len() }}\n\
             fn loop_name(&self, i: usize) -> Option<&str> {{ LOOPS.get(i).copied() }}\n\
             fn loop_loads(&self, q: &SVector<f64, NQ>, lambda: &SVector<f64, NC>, out: &mut [::flexloop_runtime::LoopLoad]) -> Result<(), SolverError> {{\n\
             if !finite(q) || !finite(lambda) {{ return Err(SolverError::NonFiniteState); }}\n{}let all = checked({})?;\n\
             for (slot, load) in out.iter_mut().zip(all.as_slice().chunks_exact(6)) {{\n\
             if let Some(l) = ::flexloop_runtime::LoopLoad::from_slice(load) {{ *slot = l; }}\n}}\nOk(())\n}}\n",
            l.code(),
            l.value("loads")
        )
    });
    let energy = en.body.root(en.method.outputs[0].1.s()).to_string();
    let _ = write!(
        out,
        "fn finite<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> bool {{ ::flexloop_runtime::all_finite(m.as_slice()) }}\n\
         /// The result, unless an entry overflowed.\n\
         fn checked<const R: usize, const C: usize>(m: SMatrix<f64, R, C>) -> Result<SMatrix<f64, R, C>, SolverError> {{\n\
         if finite(&m) {{ Ok(m) }} else {{ Err(SolverError::NonFiniteResult) }}\n}}\n\
         impl ::flexloop_runtime::Solver<NQ, NU, NC, NI, NP> for Solver {{\n\
         fn quaternions(&self) -> &[usize] {{ &QUATERNIONS }}\n\
         fn joint_speeds(&self) -> &[bool] {{ &JOINT_SPEEDS }}\n\
         fn joint_coordinates(&self) -> &[bool] {{ &JOINT_COORDINATES }}\n\
         fn constraint_name(&self, i: usize) -> Option<&str> {{ CONSTRAINTS.get(i).copied() }}\n\
         fn derivatives(&self, state: &State, inputs: &Inputs) -> Result<Derivatives, SolverError> {{\n\
         if !(state.is_finite() && finite(&inputs.loads) && finite(&inputs.prescribed)) {{ return Err(SolverError::NonFiniteState); }}\n\
         {}\
         let d = Derivatives {{ rate: State {{ q: {}, u: {} }}, lambda: {}, prescribed_loads: {}, rank: ({}) as usize }};\n\
         if d.rate.is_finite() && finite(&d.lambda) && finite(&d.prescribed_loads) {{ Ok(d) }} else {{ Err(SolverError::NonFiniteResult) }}\n\
         }}\n\
         fn rate_matrix(&self, q: &SVector<f64, NQ>) -> Result<SMatrix<f64, NQ, NU>, SolverError> {{\n\
         if !finite(q) {{ return Err(SolverError::NonFiniteState); }}\n{}checked({})\n}}\n\
         fn coordinate_rates(&self, q: &SVector<f64, NQ>, u: &SVector<f64, NU>) -> Result<SVector<f64, NQ>, SolverError> {{\n\
         if !finite(q) || !finite(u) {{ return Err(SolverError::NonFiniteState); }}\n{}checked({})\n}}\n\
         fn constraints(&self, q: &SVector<f64, NQ>) -> Result<Constraints<NC, NU>, SolverError> {{\n\
         if !finite(q) {{ return Err(SolverError::NonFiniteState); }}\n{}let c = Constraints {{ residual: {}, jacobian: {} }};\n\
         if finite(&c.residual) && finite(&c.jacobian) {{ Ok(c) }} else {{ Err(SolverError::NonFiniteResult) }}\n}}\n\
         fn residual(&self, q: &SVector<f64, NQ>) -> Result<SVector<f64, NC>, SolverError> {{\n\
         if !finite(q) {{ return Err(SolverError::NonFiniteState); }}\n{}checked({})\n}}\n\
         fn velocity_residual(&self, q: &SVector<f64, NQ>, u: &SVector<f64, NU>) -> Result<SVector<f64, NC>, SolverError> {{\n\
         if !finite(q) || !finite(u) {{ return Err(SolverError::NonFiniteState); }}\n{}checked({})\n}}\n\
         {}\
         fn energy(&self, state: &State) -> Result<f64, SolverError> {{\n\
         if !state.is_finite() {{ return Err(SolverError::NonFiniteState); }}\n{}let e: f64 = {energy};\n\
         if e.is_finite() {{ Ok(e) }} else {{ Err(SolverError::NonFiniteResult) }}\n}}\n\
         fn node_count(&self) -> usize {{ NODES.len() }}\n\
         fn node_name(&self, i: usize) -> Option<&str> {{ NODES.get(i).copied() }}\n\
         fn nodes(&self, state: &State, out: &mut [::flexloop_runtime::NodeState]) -> Result<(), SolverError> {{\n\
         if !state.is_finite() {{ return Err(SolverError::NonFiniteState); }}\n{}let all = checked({})?;\n\
         for (slot, node) in out.iter_mut().zip(all.as_slice().chunks_exact(15)) {{\n\
         if let Some(n) = ::flexloop_runtime::NodeState::from_slice(node) {{ *slot = n; }}\n}}\nOk(())\n}}\n\
         {}\
         {}\
         {}\
         }}\n",
        d.code(),
        d.value("qdot"),
        d.value("udot"),
        d.value("lambda"),
        d.value("prescribed_loads"),
        d.body.root(
            d.method
                .outputs
                .iter()
                .find(|(n, _)| *n == "rank")
                .expect("derivatives has rank")
                .1
                .s()
        ),
        w.code(),
        w.value("w"),
        rates.code(),
        rates.value("qdot"),
        con.code(),
        con.value("residual"),
        con.value("jacobian"),
        res.code(),
        res.value("residual"),
        vel.code(),
        vel.value("velocity"),
        response.unwrap_or_default(),
        en.code(),
        nodes.code(),
        nodes.value("nodes"),
        loop_loads.unwrap_or_default(),
        tangent.unwrap_or_default(),
        unrolled.unwrap_or_default(),
    );
}
