//! The standard, non-recursive formulation (paper Eq. 117, "extended
//! Kane"), traced through the same generator as the recursive algorithm so
//! that the paper's CPU-time comparison is made at equal code quality.
//!
//! Each body's equations in its own speeds w = (ω, v^O, σ) are those of the
//! recursive passes, 𝕄 ẇ + b = hinge and loop loads ([`super::floating`],
//! [`super::loads`]). Kane's equations sum them over the bodies:
//! - partial velocities J = ∂w/∂U (w is linear in U: the kinematics
//!   differentiated) and the velocity-product accelerations c = ẇ at U̇ = 0,
//!   from the hinge recursion ν̇ = S Γᵀ ẇ_parent + ζ + R u̇ (Eqs. 37, 42–48),
//!   so that ẇ = J U̇ + c;
//! - M = Σ Jᵀ𝕄J and F = −Σ Jᵀ(b + 𝕄c) + Σ ρᵀτ: joint springs and actuators
//!   do work τ·ρ on the joints' relative rates ρ; hinge reactions do none;
//! - constraint rows G = [A_c; E_p] (loops, then one selection row per
//!   prescribed speed) with right-hand sides [−Ȧ_cU; u̇_p], and multiplier
//!   directions H = [A_c; ∂ρ_p/∂U];
//! - M = LDLᵀ, (G M⁻¹Hᵀ) μ = r − G M⁻¹F by the rank-revealing solve
//!   (redundant rows dropped, minimum-norm μ), U̇ = M⁻¹(F + Hᵀμ); μ is λ,
//!   then the loads that hold the prescribed dofs. With Z = L⁻¹Hᵀ, G M⁻¹Hᵀ
//!   is (L⁻¹Gᵀ)ᵀ D⁻¹ Z: no inverse is formed.

use super::Ctx;
use super::articulated::{gamma, joint_loads};
use super::kinematics::Kinematics;
use super::loads::{bias, node_loads};
use super::loop_forces::{acceleration_constraints, project};
use super::loops::directions;
use crate::ir::diff::{NotDifferentiable, jacobian};
use crate::ir::{DenseLdl, Field, Id, Ldl, Mat, Pass, linalg, region, with};
use flexloop_runtime::SolverError;

/// Beyond this many speeds M's factorization and solves go to the
/// runtime's dense loop kernels (`linalg::dense`), as they do in any
/// compact build: unrolled, their O(N³) code stops compiling in reasonable
/// time (multiloop_12, N = 120: 1.4 M statements, 0.26 M with the kernels).
/// M's assembly stays unrolled, where the zero blocks of J pay.
pub const UNROLLED_SPEEDS: usize = 60;

/// M = L D Lᵀ, unrolled or by the dense kernels.
enum Factor {
    Unrolled(Ldl),
    Dense(DenseLdl),
}

impl Factor {
    fn new(m: &Mat, dense: bool) -> Factor {
        if dense {
            Factor::Dense(DenseLdl::new(m))
        } else {
            Factor::Unrolled(Ldl::new(m, SolverError::SingularMassMatrix))
        }
    }

    /// L⁻¹ B.
    fn forward(&self, b: &Mat) -> Mat {
        match self {
            Factor::Unrolled(f) => f.forward(b),
            Factor::Dense(f) => f.forward(b),
        }
    }

    /// Yᵀ D⁻¹ P: with Y = L⁻¹A and P = L⁻¹B, Aᵀ M⁻¹ B.
    fn product(&self, y: &Mat, p: &Mat) -> Mat {
        match self {
            Factor::Unrolled(f) => y.t() * f.scale(p),
            Factor::Dense(f) => f.product(y, p),
        }
    }

    /// L⁻ᵀ D⁻¹ P: with P = L⁻¹B, M⁻¹B.
    fn back(&self, p: &Mat) -> Mat {
        match self {
            Factor::Unrolled(f) => f.backward(&f.scale(p)),
            Factor::Dense(f) => f.back(p, &Mat::zeros(p.rows(), 1), &Mat::zeros(1, p.cols())),
        }
    }
}

/// What the standard formulation yields (the recursive passes' outputs).
pub struct Standard {
    pub udot: Mat,
    /// λ and the numerical rank of the loop rows, for mechanisms with loops.
    pub lambda: Option<(Mat, Mat)>,
    pub prescribed_loads: Mat,
}

/// One body's share of Kane's equations.
struct BodyTerms {
    /// J = ∂w/∂U, (6 + modes) × speeds.
    partial: Mat,
    /// c = ẇ at U̇ = 0.
    bias_accel: Mat,
    /// ∂ρ/∂U of the body's joint (dofs × speeds).
    rates: Option<Mat>,
}

fn body_terms(
    ctx: &Ctx,
    kin: &Kinematics,
    j: usize,
    parent: Option<&BodyTerms>,
) -> Result<BodyTerms, NotDifferentiable> {
    let k = kin.body(j);
    let p = ctx.prefix(j);
    let u = Mat::input(Field::U, 0, ctx.plan.layout.speeds);
    let mut w = vec![&k.omega, &k.velocity];
    if let Some(m) = &k.modal {
        w.push(&m.sigma);
    }
    let partial = jacobian(&Mat::vstack(&w), &u, Pass::Standard)?.name(p, "partial", "Eq. 117");
    let mut nu = k.hinge.zeta.clone();
    if let (Some(pt), Some(g)) = (parent, gamma(kin, ctx, j)) {
        nu += project(&g.apply_t(&pt.bias_accel), &k.hinge.s_rot);
    }
    let modes = partial.rows() - 6;
    let bias_accel = Mat::vstack(&[&nu, &Mat::zeros(modes, 1)]).name(p, "accel_bias", "Eqs. 37, 42–48");
    let rates = k
        .hinge
        .relative_rates
        .as_ref()
        .map(|r| jacobian(r, &u, Pass::Standard))
        .transpose()?
        .map(|r| r.name(p, "relative_rates", "Eq. 117"));
    Ok(BodyTerms {
        partial,
        bias_accel,
        rates,
    })
}

/// The joint loads τ on every dof of body j (springs; actuators on the free
/// dofs), or `None` when it has none.
fn joint_torques(ctx: &Ctx, kin: &Kinematics, j: usize) -> Option<Mat> {
    let joint = &ctx.model.bodies[j].joint;
    let dofs = joint.kind.dofs();
    let presc = &joint.prescribed;
    let free: Vec<usize> = (0..dofs).filter(|d| !presc.contains(d)).collect();
    let (tau_free, tau_presc) = joint_loads(ctx, kin, j, &free, presc);
    let mut tau = vec![Id::ZERO; dofs];
    for (i, &d) in free.iter().enumerate() {
        tau[d] = tau_free.at(i);
    }
    if let Some(s) = tau_presc {
        for (i, &d) in presc.iter().enumerate() {
            tau[d] = s.at(i);
        }
    }
    let tau = Mat::from_ids(dofs, 1, tau);
    (!tau.is_zero()).then_some(tau)
}

/// Traces the standard formulation on the kinematics; fails only on a bug
/// (a velocity that is not linear in U).
pub fn standard(ctx: &Ctx, kin: &Kinematics) -> Result<Standard, NotDifferentiable> {
    let (model, plan) = (ctx.model, ctx.plan);
    let l = &plan.layout;
    let n = l.speeds;
    let loads = node_loads(ctx, kin);
    let mut terms: Vec<Option<BodyTerms>> = (0..model.bodies.len()).map(|_| None).collect();
    let (mut mass, mut force) = (Mat::zeros(n, n), Mat::zeros(n, 1));
    let dense = n > UNROLLED_SPEEDS || with(|g| g.compact);
    for &j in &plan.order {
        region(
            Pass::Standard,
            ctx.prefix(j),
            "partial velocities, mass matrix and forces (Eq. 117)",
        );
        let t = body_terms(ctx, kin, j, plan.parent[j].and_then(|c| terms[c].as_ref()))?;
        let mb = super::floating::mass_matrix(ctx, kin, j);
        let b = bias(ctx, kin, j, &loads);
        let jt = t.partial.t();
        mass += jt.congruence(&mb);
        force -= &jt * &(b + &mb * &t.bias_accel);
        if let (Some(rho), Some(tau)) = (&t.rates, joint_torques(ctx, kin, j)) {
            force += rho.t() * tau;
        }
        terms[j] = Some(t);
    }
    region(
        Pass::Standard,
        "mechanism",
        "M = L D Lᵀ and the constrained solve (Eq. 117)",
    );
    let mass = mass.name("mechanism", "mass_matrix", "Eq. 117");
    let force = force.name("mechanism", "force", "Eq. 117");
    let factor = Factor::new(&mass, dense);
    let f = factor.forward(&force).name("mechanism", "force_l", "L⁻¹F");
    let (nc, np) = (l.constraint_rows, l.prescribed.len());
    if nc + np == 0 {
        return Ok(Standard {
            udot: factor.back(&f),
            lambda: None,
            prescribed_loads: Mat::zeros(0, 1),
        });
    }
    let (mut g_rows, mut h_rows, mut r_rows) = (Vec::new(), Vec::new(), Vec::new());
    if nc > 0 {
        let dirs: Vec<_> = (0..model.loops.len()).map(|i| directions(ctx, kin, i)).collect();
        let affine: Vec<Option<(Mat, Mat)>> = terms
            .iter()
            .map(|t| t.as_ref().map(|t| (t.bias_accel.clone(), t.partial.clone())))
            .collect();
        let (a_c, r) = acceleration_constraints(ctx, kin, &dirs, &affine, n, Pass::Standard);
        h_rows.push(a_c.clone());
        g_rows.push(a_c);
        r_rows.push(r);
    }
    for (i, pd) in l.prescribed.iter().enumerate() {
        let mut row = Mat::zeros(1, n);
        row.set_block(0, pd.speed, &Mat::identity(1));
        g_rows.push(row);
        let rho = terms[pd.body]
            .as_ref()
            .and_then(|t| t.rates.as_ref())
            .expect("a prescribed dof has a relative rate");
        h_rows.push(rho.select_rows(&[pd.dof]));
        r_rows.push(Mat::input(Field::Prescribed, i, 1));
    }
    let stack = |rows: &[Mat]| Mat::vstack(&rows.iter().collect::<Vec<_>>());
    let (g, r) = (stack(&g_rows), stack(&r_rows));
    let zg = factor.forward(&g.t()).name("mechanism", "rows_l", "L⁻¹Gᵀ");
    let zh = if np == 0 {
        zg.clone()
    } else {
        factor
            .forward(&stack(&h_rows).t())
            .name("mechanism", "directions_l", "L⁻¹Hᵀ")
    };
    let s = factor
        .product(&zg, &zh)
        .name("mechanism", "constraint_matrix", "G M⁻¹Hᵀ");
    let rhs = (r - factor.product(&zg, &f)).name("mechanism", "constraint_rhs", "Eq. 117");
    let (mu, rank) = linalg::solve_rank_revealing(&s, &rhs);
    // Held: U̇ is differentiated with respect to λ (M⁻¹A_cᵀ = ∂U̇/∂λ).
    let mu = mu.held().name("mechanism", "multipliers", "Eq. 117");
    let udot = factor.back(&(f + &zh * &mu));
    // The prescribed rows are independent selections: the rest of the rank
    // is the loops'.
    let lambda = (nc > 0).then(|| (mu.rows_at(0, nc), rank - Mat::scalar(np as f64)));
    Ok(Standard {
        udot,
        lambda,
        prescribed_loads: mu.rows_at(nc, np),
    })
}
