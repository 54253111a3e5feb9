//! flexloop reference: the paper's "standard", non-recursive formulation
//! (Eq. 117), for any validated model. It is the oracle the generated O(n)
//! solvers must match to round-off, and the baseline of the benchmarks.
//!
//! It shares no dynamics with the recursive derivation:
//! - body velocities (ω, v^O, σ) are linear maps J(q) of the speeds built
//!   from the hinge definitions (Secs. II–III; [`kinematics`]);
//! - the velocity-product terms J̇U and Ȧ_cU are exact directional
//!   derivatives of those maps along q̇, by forward-mode dual numbers;
//! - Kane's equations are assembled densely: M = Σ Jᵀ M_b J, and
//!   F = Σ Jᵀ(F_b − M_b J̇U − g(w)) + elastic, damping, spring, actuator and
//!   load forces; loops add A_cᵀλ; the system is solved by Cholesky and an SVD
//!   of the small constraint system (which reveals redundant constraints).
//!
//! ```
//! let model = flexloop_model::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../mechanisms/pendulum.toml")).unwrap();
//! let solver = flexloop_reference::Reference::new(model);
//! let state = solver.initial_state();
//! let out = solver.evaluate(&state, &[], &[]).unwrap();
//! // A uniform rod released from rest: θ̈ = −(3g / 2L) cos θ.
//! let expect = -1.5 * 9.81 * (-1.0471975511965976_f64).cos();
//! assert!((out.udot[0] - expect).abs() < 1e-3);
//! ```

mod body;
mod condition;
mod constraints;
mod energy;
mod error;
mod fixed;
mod forces;
mod kinematics;
mod prepared;
mod scalar;
mod solve;

pub use condition::Condition;
pub use energy::Energy;
pub use error::Error;
pub use fixed::{FixedSize, SizeMismatch};
pub use kinematics::{BodyKin, Kinematics, NodeKin};
pub use scalar::{Dual64, Scalar};

use flexloop_model::{Model, Plan};
use nalgebra::{DMatrix, DVector};
use prepared::Prepared;

/// Coordinates q and speeds U, laid out by [`Plan::layout`].
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub q: DVector<f64>,
    pub u: DVector<f64>,
}

/// Everything one evaluation yields.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// U̇.
    pub udot: DVector<f64>,
    /// q̇ = W(q) U.
    pub qdot: DVector<f64>,
    /// Constraint forces, [`StateLayout::constraints`](flexloop_model::topology::StateLayout)
    /// rows per loop: components along the loop's constrained directions in
    /// node a's axes, acting on b (−λ on a); N and N·m.
    pub lambda: DVector<f64>,
    /// The load on each prescribed dof that produces the prescribed motion
    /// (the hinge torque or force along its relative rate), in
    /// `layout.prescribed` order.
    pub prescribed_loads: DVector<f64>,
    pub energy: Energy<f64>,
    /// Power of actuators, node loads and prescribed-dof loads (W).
    pub input_power: f64,
    /// Power dissipated by dampers (W, ≥ 0).
    pub dissipation: f64,
    /// p(q): loop-closure error at position level (m, rad).
    pub position_residual: DVector<f64>,
    /// A_c(q) U: loop-closure error at velocity level.
    pub velocity_residual: DVector<f64>,
    /// Numerical rank of the constraint rows (loops plus prescribed dofs);
    /// below their count when constraints are redundant.
    pub constraint_rank: usize,
}

/// The constrained system of one evaluation (Eq. 117) before it is solved,
/// with what `evaluate` reports besides.
struct System {
    m: DMatrix<f64>,
    f: DVector<f64>,
    /// Constraint rows (A_c, then a selection row per prescribed speed).
    g: DMatrix<f64>,
    /// The directions their multipliers act along.
    h: DMatrix<f64>,
    b: DVector<f64>,
    kin: Kinematics<f64>,
    qdot: DVector<f64>,
    /// Power of the applied loads and of the dampers (W).
    input_power: f64,
    dissipation: f64,
    a_c: DMatrix<f64>,
    position_residual: DVector<f64>,
}

/// The dense reference solver of one mechanism.
/// A state's speeds and accelerations in customary speeds
/// ([`Reference::customary_speeds`]).
pub struct CustomarySpeeds {
    pub u: DVector<f64>,
    pub udot: DVector<f64>,
    /// C(q) of U_c = C U.
    pub map: DMatrix<f64>,
}

pub struct Reference {
    model: Model,
    plan: Plan,
    real: Prepared<f64>,
    dual: Prepared<Dual64>,
}

impl Reference {
    pub fn new(model: Model) -> Self {
        let plan = Plan::new(&model);
        let real = Prepared::new(&model);
        let dual = Prepared::new(&model);
        Reference {
            model,
            plan,
            real,
            dual,
        }
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The initial state written in the mechanism file (loops not yet closed).
    pub fn initial_state(&self) -> State {
        let (q, u) = self.plan.initial_state(&self.model);
        State { q, u }
    }

    fn check(&self, state: &State) -> Result<(), Error> {
        let l = &self.plan.layout;
        check_vector("q", state.q.as_slice(), l.coordinates)?;
        check_vector("u", state.u.as_slice(), l.speeds)
    }

    /// Kinematics at q, on `f64`.
    pub fn kinematics(&self, q: &DVector<f64>) -> Result<Kinematics<f64>, Error> {
        check_vector("q", q.as_slice(), self.plan.layout.coordinates)?;
        Kinematics::new(&self.model, &self.plan, &self.real, q)
    }

    /// Kinematics at q + ε q̇ on dual numbers: the ε parts are the time
    /// derivatives of every position, orientation and velocity map.
    pub fn kinematics_along(
        &self,
        q: &DVector<f64>,
        qdot: &DVector<f64>,
    ) -> Result<Kinematics<Dual64>, Error> {
        check_vector("q", q.as_slice(), self.plan.layout.coordinates)?;
        check_vector("qdot", qdot.as_slice(), self.plan.layout.coordinates)?;
        Kinematics::new(
            &self.model,
            &self.plan,
            &self.dual,
            &q.zip_map(qdot, scalar::dual),
        )
    }

    /// C(q) of the customary speeds U_c = C U (the generator's
    /// `RecursiveCustomary`): in each body's slots of U, the joint's
    /// relative rates ρ and the modal rates q̇ (Eq. 7).
    pub fn customary_map(&self, q: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        Ok(self.kinematics(q)?.customary_map(&self.plan))
    }

    /// U_c = C U and U̇_c = C U̇ + Ċ U of a state and its accelerations U̇,
    /// with Ċ exact along q̇ (dual numbers).
    pub fn customary_speeds(&self, state: &State, udot: &DVector<f64>) -> Result<CustomarySpeeds, Error> {
        let map = self.customary_map(&state.q)?;
        let qdot = self.rate_matrix(&state.q)? * &state.u;
        let cdot = self
            .kinematics_along(&state.q, &qdot)?
            .customary_map(&self.plan)
            .map(|x| x.eps);
        Ok(CustomarySpeeds {
            u: &map * &state.u,
            udot: &map * udot + cdot * &state.u,
            map,
        })
    }

    /// W(q) of q̇ = W U.
    pub fn rate_matrix(&self, q: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        Ok(self.kinematics(q)?.rate_matrix(&self.plan))
    }

    /// A_c(q) and p(q).
    pub fn constraints(&self, q: &DVector<f64>) -> Result<(DMatrix<f64>, DVector<f64>), Error> {
        let kin = self.kinematics(q)?;
        Ok(constraints::loop_constraints(
            &self.model,
            &self.plan,
            &self.real,
            &kin,
            q,
        ))
    }

    /// σ_min / σ_max of A_c(q) restricted to the speeds that are not
    /// prescribed: how far q is from a configuration where the loop
    /// constraints lose rank (1 for orthonormal rows, 0 at a singular one,
    /// 1 without loops). Every formulation's λ loses about log10(1/ratio²)
    /// digits there. Singular values below 1e-8 σ_max are redundant rows,
    /// not a nearby singularity (the SVD puts an exactly implied row at
    /// ~1e-16 σ_max; the solvers drop rows below ~1e-5), and are left out:
    /// Bricard's linkage is as well conditioned as its 4 independent rows.
    pub fn constraint_conditioning(&self, q: &DVector<f64>) -> Result<f64, Error> {
        let (a, _) = self.constraints(q)?;
        let prescribed: Vec<usize> = self.plan.layout.prescribed.iter().map(|p| p.speed).collect();
        let free: Vec<usize> = (0..a.ncols()).filter(|c| !prescribed.contains(c)).collect();
        if a.nrows() == 0 {
            return Ok(1.0);
        }
        let af = a.select_columns(&free);
        let sigma = af.singular_values();
        let hi = sigma.max();
        let lo = sigma
            .iter()
            .copied()
            .filter(|s| *s > 1e-8 * hi)
            .fold(hi, f64::min);
        Ok(if hi > 0.0 { lo / hi } else { 1.0 })
    }

    pub fn energy(&self, state: &State) -> Result<Energy<f64>, Error> {
        self.check(state)?;
        let kin = Kinematics::new(&self.model, &self.plan, &self.real, &state.q)?;
        Ok(energy::energy(
            &self.model,
            &self.plan,
            &self.real,
            &kin,
            &state.q,
            &state.u,
        ))
    }

    /// The rate of each part of the energy along (q̇, U̇): exact directional
    /// derivatives, by dual numbers.
    pub fn energy_rate(
        &self,
        state: &State,
        qdot: &DVector<f64>,
        udot: &DVector<f64>,
    ) -> Result<Energy<f64>, Error> {
        self.check(state)?;
        let lift = |x: &DVector<f64>, dx: &DVector<f64>| x.zip_map(dx, scalar::dual);
        let (q, u) = (lift(&state.q, qdot), lift(&state.u, udot));
        let kin = Kinematics::new(&self.model, &self.plan, &self.dual, &q)?;
        let e = energy::energy(&self.model, &self.plan, &self.dual, &kin, &q, &u);
        Ok(Energy {
            kinetic: e.kinetic.eps,
            elastic: e.elastic.eps,
            joint_springs: e.joint_springs.eps,
            gravity: e.gravity.eps,
            point_springs: e.point_springs.eps,
        })
    }

    /// Frame, position and velocity maps of a node at q (ground axes).
    pub fn node_kinematics(
        &self,
        q: &DVector<f64>,
        node: flexloop_model::NodeRef,
    ) -> Result<NodeKin<f64>, Error> {
        let kin = self.kinematics(q)?;
        Ok(kin.node(&self.model, &self.plan, &self.real, q, node))
    }

    /// Position, frame and velocity (ground axes) of every node of every
    /// body, in the order of `SlotNames::nodes`.
    pub fn nodes(&self, state: &State) -> Result<Vec<flexloop_runtime::NodeState>, Error> {
        self.check(state)?;
        let kin = self.kinematics(&state.q)?;
        let refs = self.model.bodies.iter().enumerate().flat_map(|(b, body)| {
            (0..body.nodes.len()).map(move |node| flexloop_model::NodeRef { body: Some(b), node })
        });
        Ok(refs
            .map(|r| {
                let n = kin.node(&self.model, &self.plan, &self.real, &state.q, r);
                flexloop_runtime::NodeState {
                    position: n.position,
                    frame: n.rotation,
                    velocity: n.velocity * &state.u,
                }
            })
            .collect())
    }

    /// The load of the constraint forces λ on each loop's node b at q, in
    /// ground axes (node a bears the opposite): Σ g_i λ_i over its
    /// translation rows (force) and its rotation rows (moment), g_i the rows'
    /// directions, as λ enters M U̇ = F + A_cᵀλ.
    pub fn loop_loads(
        &self,
        q: &DVector<f64>,
        lambda: &DVector<f64>,
    ) -> Result<Vec<flexloop_runtime::LoopLoad>, Error> {
        let kin = self.kinematics(q)?;
        check_vector("lambda", lambda.as_slice(), self.plan.layout.constraint_rows)?;
        let (model, plan, prep) = (&self.model, &self.plan, &self.real);
        Ok(
            (model.loops.iter().zip(&prep.loops).zip(&plan.layout.constraints))
                .map(|((lp, pl), range)| {
                    let (a, b) = (
                        kin.node(model, plan, prep, q, lp.a),
                        kin.node(model, plan, prep, q, lp.b),
                    );
                    let mut load = flexloop_runtime::LoopLoad::ZERO;
                    for (i, row) in range.clone().zip(constraints::loop_rows(lp, pl, &a, &b)) {
                        match row.residual {
                            constraints::Residual::Translation => load.force += row.direction * lambda[i],
                            constraints::Residual::Rotation(_) => load.moment += row.direction * lambda[i],
                        }
                    }
                    load
                })
                .collect(),
        )
    }

    /// M(q) = Σ Jᵀ M_b J, the dense mass matrix of Eq. 117.
    pub fn mass_matrix(&self, q: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        Ok(self.assemble_mass_matrix(&self.kinematics(q)?, q))
    }

    fn assemble_mass_matrix(&self, kin: &Kinematics<f64>, q: &DVector<f64>) -> DMatrix<f64> {
        let l = &self.plan.layout;
        let mut m = DMatrix::zeros(l.speeds, l.speeds);
        for ((body, k), slots) in self.model.bodies.iter().zip(&kin.bodies).zip(&l.bodies) {
            let j = k.jacobian(slots.modal_speeds.clone());
            let qm = q.rows(slots.modal_coordinates.start, slots.modal_coordinates.len());
            let mb = body::Moments::new(body, qm.as_slice()).mass_matrix(body);
            m += j.transpose() * (mb * &j);
        }
        m
    }

    /// The constrained system of Eq. 117 at a state, before it is solved:
    /// M U̇ = f + Hᵀμ and G U̇ = b, μ = (λ, prescribed-dof loads).
    fn system(&self, state: &State, inputs: &[f64], prescribed_accel: &[f64]) -> Result<System, Error> {
        let (model, plan, l) = (&self.model, &self.plan, &self.plan.layout);
        self.check(state)?;
        check_vector("inputs", inputs, l.inputs.len())?;
        check_vector("prescribed accelerations", prescribed_accel, l.prescribed.len())?;
        let (q, u) = (&state.q, &state.u);
        let kin = Kinematics::new(model, plan, &self.real, q)?;
        let qdot = kin.rate_matrix(plan) * u;
        // The same maps on q + ε q̇: their ε parts are J̇ and Ȧ_c.
        let qd = q.zip_map(&qdot, scalar::dual);
        let kin_d = Kinematics::new(model, plan, &self.dual, &qd)?;

        let m = self.assemble_mass_matrix(&kin, q);
        let applied = forces::applied(model, plan, &self.real, &kin, q, u, &qdot, inputs)?;
        let mut f = applied.force;
        for (((body, k), kd), slots) in model
            .bodies
            .iter()
            .zip(&kin.bodies)
            .zip(&kin_d.bodies)
            .zip(&l.bodies)
        {
            let j = k.jacobian(slots.modal_speeds.clone());
            let jdot_u = kd.jacobian(slots.modal_speeds.clone()).map(|x| x.eps) * u;
            let w = &j * u;
            let g = k.rotation.transpose() * self.real.gravity;
            let qm = q.rows(slots.modal_coordinates.start, slots.modal_coordinates.len());
            let m = body::Moments::new(body, qm.as_slice());
            f +=
                j.transpose() * (m.gravity(body, &g) - m.mass_matrix(body) * jdot_u - m.gyroscopic(body, &w));
        }

        let (a_d, p_d) = constraints::loop_constraints(model, plan, &self.dual, &kin_d, &qd);
        let a_c = a_d.map(|x| x.re);
        let gamma = -(a_d.map(|x| x.eps) * u);
        let (rows, np) = (l.constraint_rows, l.prescribed.len());
        let mut g_rows = DMatrix::zeros(rows + np, l.speeds);
        let mut h_rows = DMatrix::zeros(rows + np, l.speeds);
        let mut b = DVector::zeros(rows + np);
        g_rows.rows_mut(0, rows).copy_from(&a_c);
        h_rows.rows_mut(0, rows).copy_from(&a_c);
        b.rows_mut(0, rows).copy_from(&gamma);
        for (i, p) in l.prescribed.iter().enumerate() {
            g_rows[(rows + i, p.speed)] = 1.0;
            h_rows
                .row_mut(rows + i)
                .copy_from(&kin.bodies[p.body].relative_rate.row(p.dof));
            b[rows + i] = prescribed_accel[i];
        }
        Ok(System {
            m,
            f,
            g: g_rows,
            h: h_rows,
            b,
            kin,
            qdot,
            input_power: applied.input_power,
            dissipation: applied.dissipation,
            a_c,
            position_residual: p_d.map(|x| x.re),
        })
    }

    /// One evaluation of the equations of motion.
    ///
    /// `inputs` follows `layout.inputs`; `prescribed_accel` gives u̇ of each
    /// prescribed speed (their values u are part of the state).
    pub fn evaluate(
        &self,
        state: &State,
        inputs: &[f64],
        prescribed_accel: &[f64],
    ) -> Result<Evaluation, Error> {
        let (model, plan, l) = (&self.model, &self.plan, &self.plan.layout);
        let System {
            m,
            f,
            g: g_rows,
            h: h_rows,
            b,
            kin,
            qdot,
            input_power,
            dissipation,
            a_c,
            position_residual,
        } = self.system(state, inputs, prescribed_accel)?;
        let (q, u) = (&state.q, &state.u);
        let (rows, np) = (l.constraint_rows, l.prescribed.len());
        let sol = solve::solve(&m, &f, &g_rows, &h_rows, &b)?;
        let prescribed_loads = sol.multipliers.rows(rows, np).into_owned();
        let prescribed_power: f64 = l
            .prescribed
            .iter()
            .zip(prescribed_loads.iter())
            .map(|(p, tau)| tau * (kin.bodies[p.body].relative_rate.row(p.dof) * u)[0])
            .sum();
        Ok(Evaluation {
            lambda: sol.multipliers.rows(0, rows).into_owned(),
            prescribed_loads,
            energy: energy::energy(model, plan, &self.real, &kin, q, u),
            input_power: input_power + prescribed_power,
            dissipation,
            position_residual,
            velocity_residual: &a_c * u,
            constraint_rank: sol.rank,
            udot: sol.udot,
            qdot,
        })
    }

    /// Skeel's condition numbers of this state's system at its solution
    /// ([`Condition`]): the forward error a componentwise backward-stable
    /// solver may reach is about ε times them. `None` where the constraint
    /// rows are redundant (μ is not unique there).
    pub fn condition(
        &self,
        state: &State,
        inputs: &[f64],
        prescribed_accel: &[f64],
    ) -> Result<Option<Condition>, Error> {
        let sys = self.system(state, inputs, prescribed_accel)?;
        let sol = solve::solve(&sys.m, &sys.f, &sys.g, &sys.h, &sys.b)?;
        Ok(condition::skeel(
            &sys.m,
            &sys.f,
            &sys.g,
            &sys.h,
            &sys.b,
            &sol.udot,
            &sol.multipliers,
        ))
    }

    /// The normwise backward error of a solution (U̇, λ, prescribed-dof
    /// loads) of this state's equations, found by any solver: the residuals
    /// of the reference's M U̇ = f + Hᵀμ and G U̇ = b (Eq. 117), each
    /// relative to the size of its terms, ‖M‖‖U̇‖ + ‖H‖‖μ‖ + ‖f‖ and
    /// ‖G‖‖U̇‖ + ‖b‖ (∞-norms), the larger of the two. A backward-stable
    /// solver gives a small multiple of ε whatever the conditioning; the
    /// reference's own data (M, f, A_c, Ȧ_c U) carry their rounding too.
    pub fn backward_error(
        &self,
        state: &State,
        inputs: &[f64],
        prescribed_accel: &[f64],
        solution: (&DVector<f64>, &DVector<f64>, &DVector<f64>),
    ) -> Result<f64, Error> {
        let (udot, lambda, loads) = solution;
        let l = &self.plan.layout;
        check_vector("udot", udot.as_slice(), l.speeds)?;
        check_vector("lambda", lambda.as_slice(), l.constraint_rows)?;
        check_vector("prescribed loads", loads.as_slice(), l.prescribed.len())?;
        let sys = self.system(state, inputs, prescribed_accel)?;
        let mu = DVector::from_iterator(
            lambda.len() + loads.len(),
            lambda.iter().chain(loads.iter()).copied(),
        );
        let norm = |a: &DMatrix<f64>| (0..a.nrows()).map(|i| a.row(i).abs().sum()).fold(0.0, f64::max);
        let ht = sys.h.transpose();
        let motion = (&sys.m * udot - &sys.f - &ht * &mu).amax()
            / (norm(&sys.m) * udot.amax() + norm(&ht) * mu.amax() + sys.f.amax()).max(f64::MIN_POSITIVE);
        let constraints = if sys.g.nrows() == 0 {
            0.0
        } else {
            (&sys.g * udot - &sys.b).amax()
                / (norm(&sys.g) * udot.amax() + sys.b.amax()).max(f64::MIN_POSITIVE)
        };
        Ok(motion.max(constraints))
    }
}

fn check_vector(what: &'static str, v: &[f64], expected: usize) -> Result<(), Error> {
    if v.len() != expected {
        return Err(Error::Length {
            what,
            expected,
            found: v.len(),
        });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite {
            what,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}
