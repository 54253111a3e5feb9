//! The recursive algorithm in efficient variables (paper Secs. II–V and the
//! Appendix), written once against [`crate::ir::Mat`]: tracing it builds
//! the scalar graph of every output of one mechanism.
//!
//! Passes, in order: [`kinematics`] (positions, velocities, coordinate rates
//! and the velocity-product accelerations ζ), [`loops`] (closure residuals),
//! [`articulated`] (the backward pass: articulated inertias, biases and the
//! λ coefficients of the loops), [`loop_forces`] (the forward pass of the λ
//! coefficients and the acceleration constraints, Eq. 115, solved for λ),
//! [`accelerations`] (the final forward pass: U̇ and the loads of prescribed
//! dofs), and [`energy`]. The matrices W(q), A_c(q) and M⁻¹A_cᵀ are the
//! Jacobians of q̇, A_c U and U̇ in U and λ ([`crate::ir::diff`]).
//!
//! [`standard`] replaces the three passes from `articulated` on by the
//! standard dense formulation (Eq. 117), the benchmarks' baseline.

pub mod accelerations;
pub mod articulated;
pub mod customary;
pub mod energy;
pub mod floating;
pub mod joint;
pub mod kinematics;
pub mod loads;
pub mod loop_forces;
pub mod loops;
pub mod rotation;
pub mod schur;
pub mod standard;

use crate::ir::diff::{NotDifferentiable, Seed, directional, jacobian, lanes};
use crate::ir::graph::LANES;
use crate::ir::{Field, Formulation, Graph, Id, Mat, Pass, Settings, region, trace as trace_graph};
use flexloop_model::{Model, Plan};

/// Everything the algorithm reads, shared by the passes.
pub struct Ctx<'a> {
    pub model: &'a Model,
    pub plan: &'a Plan,
    pub formulation: Formulation,
    /// Whether the trace differentiates the derivatives lane-wise
    /// ([`Settings::jacobian`]).
    pub jacobian: bool,
}

impl Ctx<'_> {
    /// Whether the speeds are the customary ones
    /// ([`Formulation::RecursiveCustomary`]).
    pub fn customary(&self) -> bool {
        self.formulation == Formulation::RecursiveCustomary
    }

    /// Whether gravity is the ground's acceleration −g instead of a load on
    /// each body: every body's accelerations then hold −g, and the speeds'
    /// rates, relative to the parent's, do not change (Featherstone's
    /// device). So on trees in the recursive passes: the Jacobian's
    /// tangents then do not carry each body's gravity direction (8 % fewer
    /// operations on the spherical chains' Jacobians, 5 % in `derivatives`).
    /// With loops, the λ pass's affine accelerations of every body would
    /// all carry it (the four-bar's `derivatives` 10 % more operations);
    /// the standard formulation has no parent accelerations.
    pub fn ground_falls(&self) -> bool {
        self.formulation != Formulation::Standard && self.model.loops.is_empty()
    }

    /// The name of a body in generated identifiers.
    pub fn prefix(&self, body: usize) -> &str {
        &self.model.bodies[body].name
    }
}

/// Every output of the algorithm, as nodes of one graph.
pub struct Outputs {
    /// q̇ = W(q) U.
    pub qdot: Mat,
    pub udot: Mat,
    pub lambda: Mat,
    /// The numerical rank of the loop system 𝒜 (Eq. 115), 1×1.
    pub rank: Mat,
    pub prescribed_loads: Mat,
    pub energy: Mat,
    /// p(q) and A_c(q) U.
    pub residual: Mat,
    pub velocity_residual: Mat,
    /// W(q) = ∂q̇/∂U.
    pub rate_matrix: Mat,
    /// A_c(q) = ∂(A_c U)/∂U.
    pub constraint_jacobian: Mat,
    /// Every node of every body (origin first), 15 rows each: position,
    /// the frame's rows, velocity (ground axes; `NodeState::from_slice`).
    pub nodes: Mat,
    /// Each loop's load on its node b in ground axes, 6 rows per loop
    /// (force, moment), linear in the λ input.
    pub loop_loads: Mat,
    /// M⁻¹A_cᵀ = ∂U̇/∂λ, for mechanisms with loops and no prescribed dofs
    /// (with prescribed dofs ∂U̇/∂λ is the response of the constrained
    /// system, not M⁻¹A_cᵀ).
    pub constraint_response: Option<Mat>,
    /// ∂(q̇, U̇, λ)/∂(q, U, inputs) when [`Settings::jacobian`] asks for it.
    pub jacobian: Option<Jacobian>,
    /// (δq̇, δU̇, δλ) along the direction inputs (δq, δU, δinputs), stacked,
    /// when [`Settings::directional`] asks for it.
    pub directional: Option<Mat>,
}

/// The blocks of the Jacobian of the derivatives: ∂q̇/∂q, ∂U̇/∂q, ∂U̇/∂U,
/// ∂U̇/∂inputs and λ's (∂q̇/∂U is W, [`Outputs::rate_matrix`]; q̇ reads no
/// inputs). Derivatives in q are along its tangent coordinates θ, one per
/// speed: a quaternion's rotation in its own axes, δe = ½ e ⊗ (0, δθ)
/// (`flexloop_runtime::tangent`), so that every column moves along the
/// unit sphere (the part of δe along e changes no output but q̇).
///
/// Entries are lane values ([`crate::ir::diff::lanes`]): column j of a
/// block is lane `lanes[j]` of its nodes, one node serving the columns of
/// a group (`q_lanes`, `u_lanes` and `input_lanes` for the blocks' column
/// spaces).
pub struct Jacobian {
    pub qdot_q: Mat,
    pub udot_q: Mat,
    pub udot_u: Mat,
    pub udot_inputs: Mat,
    pub lambda_q: Mat,
    pub lambda_u: Mat,
    pub lambda_inputs: Mat,
    pub q_lanes: Vec<usize>,
    pub u_lanes: Vec<usize>,
    pub input_lanes: Vec<usize>,
}

impl Jacobian {
    /// The blocks by the names of the runtime's `Jacobian` fields, with
    /// the lane of each of their columns.
    pub fn blocks(&self) -> [(&'static str, &Mat, &[usize]); 7] {
        let (q, u, i) = (&self.q_lanes[..], &self.u_lanes[..], &self.input_lanes[..]);
        [
            ("qdot_q", &self.qdot_q, q),
            ("udot_q", &self.udot_q, q),
            ("udot_u", &self.udot_u, u),
            ("udot_inputs", &self.udot_inputs, i),
            ("lambda_q", &self.lambda_q, q),
            ("lambda_u", &self.lambda_u, u),
            ("lambda_inputs", &self.lambda_inputs, i),
        ]
    }
}

/// Groups of at most [`LANES`] seeds whose tangents have nearly the same
/// sparsity, as indices in the stacked (θ, U, inputs) (θ the tangent
/// coordinates, indexed as the speeds). A rigid body's variables reach its
/// descendants' kinematics and, through the articulated biases, its
/// ancestors: a child's reach within its parent's but for the parent
/// itself. So the joint coordinates of a run of rigid bodies, each the
/// child of the one before, share groups (a chain of 1-dof joints fills
/// every lane), and so do their speeds; a flexible body's joint and modal
/// blocks each have their own (measured on whirling_chain_4, a group mixing
/// modal variables with the next body's joint speeds cost more than it
/// saved). A spherical joint's three rotation tangents take its first
/// speed into their group (7.7 % fewer lane operations than the
/// quaternion's four entries on the 8-link chain, 10.3 % on 16); groups of
/// four tangents across joints instead saved nothing, each joint's own
/// terms (its rotation's and its articulated inertia's tangents) then
/// being made in two groups.
fn lane_groups(plan: &Plan) -> Vec<Vec<usize>> {
    let l = &plan.layout;
    let nu = l.speeds;
    let mut groups = Vec::new();
    let flush = |groups: &mut Vec<Vec<usize>>, stream: &mut Vec<usize>| {
        groups.extend(stream.chunks(LANES).map(<[usize]>::to_vec));
        stream.clear();
    };
    // The open run of rigid bodies: its tangent coordinates and speeds so far.
    let (mut q, mut u) = (Vec::new(), Vec::new());
    let mut previous = None;
    for &b in &plan.order {
        let s = &l.bodies[b];
        let rigid = s.modal_coordinates.is_empty() && s.modal_speeds.is_empty();
        if !(rigid && previous.is_some() && plan.parent[b] == previous) {
            flush(&mut groups, &mut q);
            flush(&mut groups, &mut u);
        }
        let joint: Vec<usize> = s.joint_speeds.clone().collect();
        // A spherical joint (a free one's rotation, in a group of its own
        // with a speed, cost more than it saved on satellite_boom).
        let rotation = l.quaternions.contains(&s.joint_coordinates.start) && joint.len() == 3;
        let (own, rest) = if rotation {
            groups.push(vec![joint[0], joint[1], joint[2], nu + joint[0]]);
            (&joint[3..], &joint[1..])
        } else {
            (&joint[..], &joint[..])
        };
        q.extend_from_slice(own);
        u.extend(rest.iter().map(|k| nu + k));
        if rigid {
            previous = Some(b);
            continue;
        }
        flush(&mut groups, &mut q);
        q.extend(s.modal_speeds.clone());
        flush(&mut groups, &mut q);
        flush(&mut groups, &mut u);
        u.extend(s.modal_speeds.clone().map(|k| nu + k));
        flush(&mut groups, &mut u);
        previous = None;
    }
    flush(&mut groups, &mut q);
    flush(&mut groups, &mut u);
    let mut inputs: Vec<usize> = (0..l.inputs.len()).map(|k| 2 * nu + k).collect();
    flush(&mut groups, &mut inputs);
    groups.sort_unstable();
    groups
}

/// The seed direction of each tangent coordinate, speed and input, stacked
/// (θ, U, inputs): a unit coordinate, or along a quaternion's rotation axis
/// a the direction δe = ½ e ⊗ (0, ê_a) ([`flexloop_runtime::tangent`]),
/// with its rotation R's tangent δR = R ê_a~ given too (exact: R is that
/// of e/|e|), so that the sweep skips R's formula in e.
fn tangent_seeds(ctx: &Ctx, kin: &kinematics::Kinematics) -> Vec<Seed> {
    let l = &ctx.plan.layout;
    let q = Mat::input(Field::Q, 0, l.coordinates);
    let unit = |id: Id| vec![(id, Id::ONE)];
    let mut seeds = Vec::new();
    let mut i = 0;
    while i < l.coordinates {
        if !l.quaternions.contains(&i) {
            seeds.push(unit(q.id(i, 0)));
            i += 1;
            continue;
        }
        // The body whose joint's coordinates begin with it (not a weld's
        // empty range there).
        let body = l
            .bodies
            .iter()
            .position(|s| s.joint_coordinates.start == i && !s.joint_coordinates.is_empty());
        if let Some(b) = body {
            region(
                Pass::Kinematics,
                ctx.prefix(b),
                "the quaternion's rotation directions δe = ½ e ⊗ (0, ê) and δR = R ê~ (the Jacobian's tangent columns)",
            );
        }
        let rel = body.map(|b| &kin.body(b).hinge.rel);
        let e = Mat::input(Field::Q, i, 4);
        let [w, x, y, z] = [0, 1, 2, 3].map(|k| e.el(k));
        let half = |m: &Mat| (m * 0.5).s();
        let directions = [
            [-&x, w.clone(), z.clone(), -&y],
            [-&y, -&z, w.clone(), x.clone()],
            [-&z, y.clone(), -&x, w.clone()],
        ];
        for (a, d) in directions.iter().enumerate() {
            let mut seed: Seed = (0..4).map(|k| (e.id(k, 0), half(&d[k]))).collect();
            // (R ê_a~)_rc = ε_mac R_rm, m the axis that is neither a nor c.
            if let Some(rel) = rel {
                for (r, c) in (0..3).flat_map(|r| (0..3).map(move |c| (r, c))) {
                    let entry = match c {
                        _ if c == a => Mat::zeros(1, 1),
                        _ if (3 - a - c + 1) % 3 == a => rel.entry(r, 3 - a - c),
                        _ => -rel.entry(r, 3 - a - c),
                    };
                    seed.push((rel.id(r, c), entry.s()));
                }
            }
            seeds.push(seed);
        }
        i += 4;
    }
    seeds.extend((0..l.speeds).map(|k| unit(Mat::input(Field::U, k, 1).s())));
    seeds.extend((0..l.inputs.len()).map(|k| unit(Mat::input(Field::Inputs, k, 1).s())));
    seeds
}

/// The state and inputs (q, U, inputs), stacked: the seeds of the derivatives.
fn seeds(plan: &Plan) -> Mat {
    let l = &plan.layout;
    Mat::vstack(&[
        &Mat::input(Field::Q, 0, l.coordinates),
        &Mat::input(Field::U, 0, l.speeds),
        &Mat::input(Field::Inputs, 0, l.inputs.len()),
    ])
}

/// (δq̇, δU̇, δλ) along the direction inputs, in one forward sweep with one
/// tangent per node.
fn directional_of(plan: &Plan, qdot: &Mat, udot: &Mat, lambda: &Mat) -> Result<Mat, NotDifferentiable> {
    let l = &plan.layout;
    let direction = Mat::vstack(&[
        &Mat::input(Field::DirectionQ, 0, l.coordinates),
        &Mat::input(Field::DirectionU, 0, l.speeds),
        &Mat::input(Field::DirectionInputs, 0, l.inputs.len()),
    ]);
    let outputs = Mat::vstack(&[qdot, udot, lambda]);
    Ok(directional(&outputs, &seeds(plan), &direction, Pass::Jacobian)?.name("mechanism", "tangent", "dx"))
}

/// Differentiates q̇, U̇ and λ along the tangent coordinates, the speeds
/// and the inputs in one forward sweep of lane values, a group of seeds per
/// lane value (the tangents of a body's kinematics are those of its
/// ancestors' coordinates alone).
fn jacobian_of(
    ctx: &Ctx,
    kin: &kinematics::Kinematics,
    udot: &Mat,
    lambda: &Mat,
) -> Result<Jacobian, NotDifferentiable> {
    let l = &ctx.plan.layout;
    let (nq, nu, ni, nc) = (l.coordinates, l.speeds, l.inputs.len(), lambda.rows());
    let qdot = &kin.qdot;
    let seeds = tangent_seeds(ctx, kin);
    let groups = lane_groups(ctx.plan);
    let seed_groups: Vec<Vec<Seed>> = groups
        .iter()
        .map(|group| group.iter().map(|&k| seeds[k].clone()).collect())
        .collect();
    let j = lanes(&Mat::vstack(&[qdot, udot, lambda]), &seed_groups, Pass::Jacobian)?;
    // Column c of (θ, U, inputs): its group's lane value, in lane lane_of[c].
    let mut group_of = vec![0; nu + nu + ni];
    let mut lane_of = vec![0; nu + nu + ni];
    for (g, group) in groups.iter().enumerate() {
        for (k, &c) in group.iter().enumerate() {
            group_of[c] = g;
            lane_of[c] = k;
        }
    }
    let block = |r0: usize, rows: usize, c0: usize, cols: usize, role: &str| {
        Mat::build(rows, cols, |_, i, c| j.id(r0 + i, group_of[c0 + c])).name("mechanism", role, "")
    };
    Ok(Jacobian {
        qdot_q: block(0, nq, 0, nu, "dqdot_dq"),
        udot_q: block(nq, nu, 0, nu, "dudot_dq"),
        udot_u: block(nq, nu, nu, nu, "dudot_du"),
        udot_inputs: block(nq, nu, 2 * nu, ni, "dudot_dinputs"),
        lambda_q: block(nq + nu, nc, 0, nu, "dlambda_dq"),
        lambda_u: block(nq + nu, nc, nu, nu, "dlambda_du"),
        lambda_inputs: block(nq + nu, nc, 2 * nu, ni, "dlambda_dinputs"),
        q_lanes: lane_of[..nu].to_vec(),
        u_lanes: lane_of[nu..2 * nu].to_vec(),
        input_lanes: lane_of[2 * nu..].to_vec(),
    })
}

/// The traced algorithm of one mechanism.
pub struct Traced {
    pub graph: Graph,
    pub outputs: Outputs,
}

/// Traces every pass of the algorithm (see [`Settings`]). Fails only on a
/// bug: a derivative rule missing on the way from U or λ to an output that
/// must be linear in them.
pub fn trace(model: &Model, plan: &Plan, settings: Settings) -> Result<Traced, NotDifferentiable> {
    let ctx = Ctx {
        model,
        plan,
        formulation: settings.formulation,
        jacobian: settings.jacobian,
    };
    let (graph, outputs) = trace_graph(settings, || -> Result<Outputs, NotDifferentiable> {
        let mut kin = kinematics::kinematics(&ctx);
        let closure = loops::closure(&ctx, &kin);
        let (acc, lambda, rank) = match settings.formulation {
            Formulation::Recursive | Formulation::RecursiveCustomary => {
                let art = articulated::articulated(&ctx, &kin);
                let lambda = (!model.loops.is_empty()).then(|| loop_forces::loop_forces(&ctx, &kin, &art));
                let (lambda, rank) = lambda.unzip();
                let acc = accelerations::accelerations(&ctx, &art, lambda.as_ref());
                art.redirect(&acc.wdot);
                (acc, lambda, rank)
            }
            Formulation::Standard => {
                let s = standard::standard(&ctx, &kin)?;
                let (lambda, rank) = s.lambda.unzip();
                let acc = accelerations::Accelerations {
                    udot: s.udot,
                    prescribed_loads: s.prescribed_loads,
                    wdot: Vec::new(),
                };
                (acc, lambda, rank)
            }
        };
        let energy = energy::energy(&ctx, &kin);
        let nodes = named_nodes(&ctx, &mut kin);
        let loop_loads = loops::loop_loads(&ctx, &kin);
        let u = Mat::input(Field::U, 0, plan.layout.speeds);
        let rate_matrix = jacobian(&kin.qdot, &u, Pass::RateMatrix)?.name("mechanism", "w", "Eq. 15");
        let constraint_jacobian =
            jacobian(&closure.velocity, &u, Pass::ConstraintJacobian)?.name("loops", "a_c", "Eq. 115");
        let constraint_response = match &lambda {
            Some(l) if plan.layout.prescribed.is_empty() => Some(
                jacobian(&acc.udot, l, Pass::ConstraintResponse)?.name("mechanism", "response", "M⁻¹A_cᵀ"),
            ),
            _ => None,
        };
        let lambda = lambda.unwrap_or_else(|| Mat::zeros(0, 1));
        let jacobian = settings
            .jacobian
            .then(|| jacobian_of(&ctx, &kin, &acc.udot, &lambda))
            .transpose()?;
        let directional = settings
            .directional
            .then(|| directional_of(plan, &kin.qdot, &acc.udot, &lambda))
            .transpose()?;
        Ok(Outputs {
            jacobian,
            directional,
            qdot: kin.qdot,
            udot: acc.udot,
            lambda,
            rank: rank.unwrap_or_else(|| Mat::zeros(1, 1)),
            prescribed_loads: acc.prescribed_loads,
            energy,
            nodes,
            loop_loads,
            residual: closure.residual,
            velocity_residual: closure.velocity,
            rate_matrix,
            constraint_jacobian,
            constraint_response,
        })
    });
    Ok(Traced {
        graph,
        outputs: outputs?,
    })
}

/// The node outputs: every node of every body in body order (the order
/// of `SlotNames::nodes`).
fn named_nodes(ctx: &Ctx, kin: &mut kinematics::Kinematics) -> Mat {
    crate::ir::region(Pass::Kinematics, "nodes", "named nodes");
    let mut ids = Vec::new();
    for (b, body) in ctx.model.bodies.iter().enumerate() {
        for node in 0..body.nodes.len() {
            let r = flexloop_model::NodeRef { body: Some(b), node };
            kinematics::node(ctx, kin, r);
            let k = kin.node(r);
            ids.extend_from_slice(k.position.ids());
            ids.extend(
                (0..3)
                    .flat_map(|i| (0..3).map(move |j| (i, j)))
                    .map(|(i, j)| k.frame.id(i, j)),
            );
            ids.extend_from_slice(k.velocity.ids());
        }
    }
    Mat::from_ids(ids.len(), 1, ids)
}

#[cfg(test)]
mod tests {
    use super::lane_groups;
    use flexloop_model::{Plan, load_str};

    /// Ground → a (spherical) → b (revolute) → c (spherical), and a second
    /// branch d (revolute, a beam of 2 modes) off `a`, then e (revolute)
    /// under d. By hand from the rule, in the stacked (θ, U) (NU = 11 each):
    /// a's and c's rotations each take their joint's first speed; the rest
    /// of the rigid run a–b–c (b's angle; a's and c's other speeds and b's)
    /// is chunked four at a time; d is flexible, so its joint and modal
    /// blocks are groups of their own, and e, though d's child, starts a
    /// run again.
    #[test]
    fn groups_follow_chains_of_rigid_bodies() {
        let body = |name: &str| {
            format!(
                "[[body]]\nname = \"{name}\"\nmass = 1.0\nprincipal_inertia = [0.1, 0.1, 0.1]\nnodes = {{ tip = [1.0, 0.0, 0.0] }}\n"
            )
        };
        let joint = |name: &str, kind: &str, parent: &str, child: &str| {
            let axis = if kind == "revolute" {
                "axis = [0.0, 0.0, 1.0]\n"
            } else {
                ""
            };
            format!(
                "[[joint]]\nname = \"{name}\"\nkind = \"{kind}\"\nparent = \"{parent}\"\nchild = \"{child}\"\n{axis}"
            )
        };
        let beam = "[body.beam]\nlength = 1.0\nelements = 4\nmodes = 2\ndensity = 2700.0\n\
                    youngs_modulus = 70.0e9\nshear_modulus = 26.0e9\n\
                    section = { shape = \"tube\", outer_diameter = 0.03, wall_thickness = 0.002 }\n";
        let text = [
            "name = \"groups\"\n".to_string(),
            body("a"),
            body("b"),
            body("c"),
            body("d") + beam,
            body("e"),
            joint("ja", "spherical", "ground", "a"),
            joint("jb", "revolute", "a.tip", "b"),
            joint("jc", "spherical", "b.tip", "c"),
            joint("jd", "revolute", "a.tip", "d"),
            joint("je", "revolute", "d.tip", "e"),
        ]
        .join("\n");
        let model = load_str(&text, "groups.toml").unwrap_or_else(|d| panic!("{d}"));
        let plan = Plan::new(&model);
        let l = &plan.layout;
        assert_eq!((l.coordinates, l.speeds), (13, 11));
        let u = l.speeds;
        let expected: Vec<Vec<usize>> = vec![
            vec![0, 1, 2, u],
            vec![3],
            vec![4, 5, 6, u + 4],
            vec![7],
            vec![8, 9],
            vec![10],
            vec![u + 1, u + 2, u + 3, u + 5],
            vec![u + 6],
            vec![u + 7],
            vec![u + 8, u + 9],
            vec![u + 10],
        ];
        assert_eq!(lane_groups(&plan), expected);
    }
}
