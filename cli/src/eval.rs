//! `flexloop eval`: one derivative evaluation at a given state, printed as
//! JSON (q̇, U̇, λ, prescribed-dof loads, energy, nodes, loop loads in
//! ground axes, with the slot names), by
//! the generated solver or the reference, for checking against other tools.

use crate::choice::{CacheArgs, Mechanism, SolverChoice};
use crate::solvers::Solvers;
use crate::state_file::Point;
use flexloop_runtime::compiled::{Compiled, Visit};
use flexloop_runtime::{LoopLoad, NodeState, Solver};
use nalgebra::DVector;
use serde::Serialize;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct EvalArgs {
    /// Mechanism file (TOML).
    file: PathBuf,
    /// JSON state: {"q": [...], "u": [...], "inputs": [...],
    /// "prescribed_accelerations": [...]}, each optional (default: the
    /// file's initial state, zero inputs).
    #[arg(long)]
    state: Option<PathBuf>,
    /// Which solver evaluates.
    #[arg(long, value_enum, default_value_t)]
    solver: SolverChoice,
    #[command(flatten)]
    pub cache: CacheArgs,
}

/// The printed result: the point evaluated (itself a valid state file),
/// the results, and the name of every entry.
#[derive(Debug, Serialize)]
pub struct Evaluation<'a> {
    pub mechanism: &'a str,
    pub solver: &'static str,
    pub names: Names<'a>,
    pub q: &'a [f64],
    pub u: &'a [f64],
    pub inputs: &'a [f64],
    pub prescribed_accelerations: &'a [f64],
    pub qdot: Vec<f64>,
    pub udot: Vec<f64>,
    pub lambda: Vec<f64>,
    /// The numerical rank of the loop system (Eq. 115): the constraint
    /// rows less those implied by the others (whose λ is minimum-norm).
    pub constraint_rank: usize,
    pub prescribed_loads: Vec<f64>,
    /// Total energy (J).
    pub energy: f64,
    /// Every node of every body, in the order of `names.nodes`.
    pub nodes: Vec<Node>,
    /// λ of each loop as the load on its node b in ground axes (node a
    /// bears the opposite), in the order of `names.loops`.
    pub loop_loads: Vec<Load>,
}

/// A loop's load on its node b, ground axes.
#[derive(Debug, Serialize)]
pub struct Load {
    /// N.
    pub force: [f64; 3],
    /// N·m.
    pub moment: [f64; 3],
}

impl From<LoopLoad> for Load {
    fn from(l: LoopLoad) -> Self {
        Load {
            force: l.force.into(),
            moment: l.moment.into(),
        }
    }
}

/// A node's kinematics, ground axes (elastic deflection included).
#[derive(Debug, Serialize)]
pub struct Node {
    pub position: [f64; 3],
    /// Node axes → ground axes, by rows.
    pub frame: [[f64; 3]; 3],
    pub velocity: [f64; 3],
}

impl From<NodeState> for Node {
    fn from(n: NodeState) -> Self {
        Node {
            position: n.position.into(),
            frame: n.frame.transpose().into(),
            velocity: n.velocity.into(),
        }
    }
}

/// The slot names of q, U, λ, the inputs and the prescribed speeds.
#[derive(Debug, Serialize)]
pub struct Names<'a> {
    pub coordinates: &'a [String],
    pub speeds: &'a [String],
    pub constraints: &'a [String],
    pub inputs: &'a [String],
    pub prescribed: &'a [String],
    pub nodes: &'a [String],
    pub loops: Vec<&'a str>,
}

/// The four result vectors, the energy, the nodes and the loop loads.
struct Values {
    qdot: Vec<f64>,
    udot: Vec<f64>,
    lambda: Vec<f64>,
    constraint_rank: usize,
    prescribed_loads: Vec<f64>,
    energy: f64,
    nodes: Vec<NodeState>,
    loop_loads: Vec<LoopLoad>,
}

pub fn run(args: &EvalArgs, solvers: &impl Solvers) -> crate::Outcome {
    let mechanism = Mechanism::load(&args.file)?;
    let reference = flexloop_reference::Reference::new(mechanism.model.clone());
    let point = Point::start(&reference, &mechanism.names, args.state.as_deref())?;
    let (solver, values) = if args.solver == SolverChoice::Reference {
        ("reference", evaluate_reference(&reference, &point)?)
    } else {
        match solvers.find(&mechanism, Generated { point: &point }) {
            Ok(values) => ("generated", values?),
            Err(_) => return solvers.run_elsewhere(&mechanism),
        }
    };
    let n = &mechanism.names;
    let out = Evaluation {
        mechanism: &mechanism.model.name,
        solver,
        names: Names {
            coordinates: &n.coordinates,
            speeds: &n.speeds,
            constraints: &n.constraints,
            inputs: &n.inputs,
            prescribed: &n.prescribed,
            nodes: &n.nodes,
            loops: mechanism.model.loops.iter().map(|l| l.name.as_str()).collect(),
        },
        q: &point.q,
        u: &point.u,
        inputs: &point.inputs,
        prescribed_accelerations: &point.prescribed_accelerations,
        qdot: values.qdot,
        udot: values.udot,
        lambda: values.lambda,
        constraint_rank: values.constraint_rank,
        prescribed_loads: values.prescribed_loads,
        energy: values.energy,
        nodes: values.nodes.into_iter().map(Node::from).collect(),
        loop_loads: values.loop_loads.into_iter().map(Load::from).collect(),
    };
    warn_if_open(&reference, &point, &n.constraints);
    let json = serde_json::to_string_pretty(&out).map_err(|e| format!("error: {e}"))?;
    crate::output::print(&format!("{json}\n"))
}

/// A warning on stderr when the state does not satisfy the loops' position
/// or velocity constraints: U̇ and λ are then those of an open linkage.
/// Tolerance 1e-9 (m, rad, or their rates): the closure Newton and the
/// velocity projection reach ~1e-12 on the bundled mechanisms.
fn warn_if_open(reference: &flexloop_reference::Reference, p: &Point, rows: &[String]) {
    let Ok((a, residual)) = reference.constraints(&DVector::from_column_slice(&p.q)) else {
        return;
    };
    let velocity = &a * DVector::from_column_slice(&p.u);
    for (what, v) in [("position", &residual), ("velocity", &velocity)] {
        if v.amax() > 1e-9 {
            eprintln!(
                "warning: the loops are not closed at this state ({what} residual {:.2e} in row {}): U̇ and λ \
                 are those of the open linkage\n  = help: pass a closed --state (`simulate` assembles the \
                 file's state onto the loops first)",
                v.amax(),
                rows.get(v.iamax()).map_or("?", String::as_str)
            );
        }
    }
}

fn failed(e: impl std::fmt::Display) -> String {
    format!("error: the evaluation failed at this state: {e}")
}

fn evaluate_reference(reference: &flexloop_reference::Reference, p: &Point) -> Result<Values, String> {
    let state = flexloop_reference::State {
        q: DVector::from_column_slice(&p.q),
        u: DVector::from_column_slice(&p.u),
    };
    let e = reference
        .evaluate(&state, &p.inputs, &p.prescribed_accelerations)
        .map_err(failed)?;
    Ok(Values {
        qdot: e.qdot.as_slice().to_vec(),
        udot: e.udot.as_slice().to_vec(),
        lambda: e.lambda.as_slice().to_vec(),
        // Less the prescribed dofs' rows (independent of the loops' free
        // columns), as `FixedSize` reports it.
        constraint_rank: e.constraint_rank.saturating_sub(p.prescribed_accelerations.len()),
        prescribed_loads: e.prescribed_loads.as_slice().to_vec(),
        energy: e.energy.total(),
        nodes: reference.nodes(&state).map_err(failed)?,
        loop_loads: reference.loop_loads(&state.q, &e.lambda).map_err(failed)?,
    })
}

/// Evaluates with the compiled solver.
struct Generated<'a> {
    point: &'a Point,
}

impl Visit for Generated<'_> {
    type Output = Result<Values, String>;
    fn visit<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
        self,
        compiled: Compiled<'_, S, NQ, NU, NC, NI, NP>,
    ) -> Self::Output
    where
        S: Solver<NQ, NU, NC, NI, NP>,
    {
        let (state, inputs) = self.point.fixed::<NQ, NU, NI, NP>()?;
        let d = compiled.solver.derivatives(&state, &inputs).map_err(failed)?;
        Ok(Values {
            qdot: d.rate.q.as_slice().to_vec(),
            udot: d.rate.u.as_slice().to_vec(),
            lambda: d.lambda.as_slice().to_vec(),
            constraint_rank: d.rank,
            prescribed_loads: d.prescribed_loads.as_slice().to_vec(),
            energy: compiled.solver.energy(&state).map_err(failed)?,
            nodes: {
                let mut nodes = vec![NodeState::ZERO; compiled.solver.node_count()];
                compiled.solver.nodes(&state, &mut nodes).map_err(failed)?;
                nodes
            },
            loop_loads: {
                let mut loads = vec![LoopLoad::ZERO; compiled.solver.loop_count()];
                (compiled.solver)
                    .loop_loads(&state.q, &d.lambda, &mut loads)
                    .map_err(failed)?;
                loads
            },
        })
    }
}
