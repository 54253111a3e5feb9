//! The linearized dynamics in minimal coordinates, and the Newton
//! iterations that put a state on the loops and at rest.
//!
//! A state perturbation is written δθ = W_θ N δα, δU = N δβ, in the tangent
//! coordinates θ of q ([`super::tangent`]): W_θ = Ξ W maps speeds to their
//! rates, and the columns of N span the speeds the loops allow (null(A_c)),
//! prescribed speeds excluded. With A_θθ = ∂θ̇/∂θ and J the Jacobian of U̇
//! in (θ, U, inputs):
//!
//! δα̇ = (W_θN)⁺ (A_θθ W_θN δα + W_θN δβ),
//! δβ̇ = Nᵀ (J_uθ W_θN δα + J_uu N δβ + J_ui δinputs).
//!
//! At a moving state the form is the instantaneous one.

use super::tangent;
use flexloop_codegen::eval::{Evaluation, Evaluator, Point};
use nalgebra::{DMatrix, DVector};

/// Relative threshold of the singular values of A_c below which a row is
/// taken as implied by the others (the loop solve's rank threshold).
const RANK: f64 = 1e-10;

/// Newton steps of closure and equilibrium, and their tolerances: the
/// closure's 1e-12 (m, rad) is what `simulate`'s assembly reaches; U̇ at rest
/// converges quadratically to rounding, ~1e-13 relative to its first value.
const ITERATIONS: usize = 50;
const CLOSURE: f64 = 1e-12;
const REST: f64 = 1e-11;

/// An evaluator traced without the Jacobian: a bug.
pub const UNTRACED: &str = "internal error: the evaluator has no Jacobian; please report it";

/// The linear model about one state.
pub struct Minimal {
    /// N: the speeds of each minimal coordinate (columns orthonormal).
    pub basis: DMatrix<f64>,
    /// (δα, δβ)˙ = A (δα, δβ) + B δinputs.
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
}

/// The linear dynamics in (θ, U): A = [[θθ, θu], [uθ, uu]], B = [0; ui].
pub struct Blocks {
    pub theta_theta: DMatrix<f64>,
    /// W_θ.
    pub theta_u: DMatrix<f64>,
    pub u_theta: DMatrix<f64>,
    pub uu: DMatrix<f64>,
    pub ui: DMatrix<f64>,
}

impl Blocks {
    /// From an evaluation with its Jacobian `j` at `point`.
    pub fn new(j: &DMatrix<f64>, e: &Evaluation, point: &Point, quaternions: &[usize]) -> Self {
        let (nq, nu) = (point.q.len(), point.u.len());
        let ni = j.ncols() - 2 * nu;
        Blocks {
            theta_theta: tangent::rates(&point.q, &e.qdot, quaternions, &j.view((0, 0), (nq, nu)).into()),
            theta_u: tangent::of(&point.q, quaternions, &e.rate_matrix, nu),
            u_theta: j.view((nq, 0), (nu, nu)).into(),
            uu: j.view((nq, nu), (nu, nu)).into(),
            ui: j.view((nq, 2 * nu), (nu, ni)).into(),
        }
    }

    /// A, rows and columns (θ, U).
    pub fn a(&self) -> DMatrix<f64> {
        let nu = self.uu.nrows();
        let mut a = DMatrix::zeros(2 * nu, 2 * nu);
        a.view_mut((0, 0), (nu, nu)).copy_from(&self.theta_theta);
        a.view_mut((0, nu), (nu, nu)).copy_from(&self.theta_u);
        a.view_mut((nu, 0), (nu, nu)).copy_from(&self.u_theta);
        a.view_mut((nu, nu), (nu, nu)).copy_from(&self.uu);
        a
    }

    /// B, rows (θ, U).
    pub fn b(&self) -> DMatrix<f64> {
        let (nu, ni) = self.ui.shape();
        let mut b = DMatrix::zeros(2 * nu, ni);
        b.view_mut((nu, 0), (nu, ni)).copy_from(&self.ui);
        b
    }
}

/// An orthonormal basis of the speeds in `free` that A_c allows.
pub fn allowed_speeds(a_c: &DMatrix<f64>, free: &[bool]) -> DMatrix<f64> {
    let nu = free.len();
    let columns: Vec<usize> = (0..nu).filter(|&i| free[i]).collect();
    let select = DMatrix::from_fn(nu, columns.len(), |i, k| f64::from(u8::from(columns[k] == i)));
    if a_c.nrows() == 0 || columns.is_empty() {
        return select;
    }
    // Square (zero rows added) so that the SVD returns every right
    // singular vector, the null space's included.
    let m = a_c * &select;
    let n = m.ncols().max(m.nrows());
    let mut square = DMatrix::zeros(n, m.ncols());
    square.view_mut((0, 0), m.shape()).copy_from(&m);
    let svd = square.svd(false, true);
    let v_t = svd.v_t.expect("asked for");
    let top = svd.singular_values.max();
    let null: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&k| svd.singular_values[k] <= RANK * top.max(f64::MIN_POSITIVE))
        .collect();
    let basis = DMatrix::from_fn(m.ncols(), null.len(), |i, k| v_t[(null[k], i)]);
    select * basis
}

/// The minimal-coordinate A and B at an evaluation with its Jacobian.
pub fn reduce(blocks: &Blocks, basis: &DMatrix<f64>) -> Minimal {
    let m = basis.ncols();
    let wn = &blocks.theta_u * basis;
    let wn_plus = wn
        .clone()
        .pseudo_inverse(f64::EPSILON)
        .unwrap_or_else(|_| DMatrix::zeros(m, wn.nrows()));
    let mut a = DMatrix::zeros(2 * m, 2 * m);
    a.view_mut((0, 0), (m, m))
        .copy_from(&(&wn_plus * &blocks.theta_theta * &wn));
    a.view_mut((0, m), (m, m)).copy_from(&(&wn_plus * &wn));
    a.view_mut((m, 0), (m, m))
        .copy_from(&(basis.transpose() * &blocks.u_theta * &wn));
    a.view_mut((m, m), (m, m))
        .copy_from(&(basis.transpose() * &blocks.uu * basis));
    let ni = blocks.ui.ncols();
    let mut b = DMatrix::zeros(2 * m, ni);
    b.view_mut((m, 0), (m, ni))
        .copy_from(&(basis.transpose() * &blocks.ui));
    Minimal {
        basis: basis.clone(),
        a,
        b,
    }
}

/// Moves q by W δv, keeping quaternions unit.
fn step(point: &mut Point, w: &DMatrix<f64>, dv: &DVector<f64>, quaternions: &[usize]) {
    point.q += w * dv;
    for &k in quaternions {
        let mut e = point.q.rows_mut(k, 4);
        let n = e.norm();
        e /= n;
    }
}

/// An evaluation whose every number is finite (the linear algebra that
/// follows needs it).
pub fn evaluate(ev: &Evaluator, p: &Point) -> Result<Evaluation, String> {
    let given = [&p.q, &p.u, &p.inputs, &p.prescribed];
    if let Some(v) = given.iter().find(|v| v.iter().any(|x| !x.is_finite())) {
        return Err(format!(
            "error: the state has an entry that is not a finite number ({v:?})\n  = help: give finite q, u and inputs (--state)"
        ));
    }
    let e = ev
        .evaluate(p)
        .map_err(|e| format!("error: the evaluation failed at this state: {e}"))?;
    let finite = |m: &[f64]| m.iter().all(|x| x.is_finite());
    let jacobian = e.jacobian.as_ref().is_none_or(|j| finite(j.as_slice()));
    if !(finite(e.udot.as_slice())
        && finite(e.residual.as_slice())
        && finite(e.constraint_jacobian.as_slice())
        && jacobian)
    {
        return Err("error: the dynamics are not finite at this state (an overflow)\n  = help: check the state's magnitudes (--state)".to_string());
    }
    Ok(e)
}

/// Newton on the stacked rows `A δv = −r`, least squares over the speeds
/// in `free`: the minimum-norm step.
fn least_squares(a: &DMatrix<f64>, r: &DVector<f64>, free: &[bool]) -> DVector<f64> {
    let masked = DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| if free[j] { a[(i, j)] } else { 0.0 });
    masked
        .svd(true, true)
        .solve(&-r, RANK * 1e-3)
        .unwrap_or_else(|_| DVector::zeros(a.ncols()))
}

/// What [`close`] and [`rest`] did: Newton steps taken and the residual left.
pub struct Converged {
    pub iterations: usize,
    pub residual: f64,
}

/// Closes the loops at the state's position (moving the joints, `joints`)
/// and removes the speeds the loops forbid (A_c U = 0, least squares).
pub fn close(
    ev: &Evaluator,
    point: &mut Point,
    joints: &[bool],
    quaternions: &[usize],
) -> Result<Converged, String> {
    let mut done = Converged {
        iterations: 0,
        residual: 0.0,
    };
    for k in 0..=ITERATIONS {
        let e = evaluate(ev, point)?;
        if e.residual.is_empty() {
            return Ok(done);
        }
        done.residual = e.residual.amax();
        if done.residual <= CLOSURE {
            let velocity = &e.constraint_jacobian * &point.u;
            point.u += least_squares(&e.constraint_jacobian, &velocity, joints);
            done.iterations = k;
            return Ok(done);
        }
        let dv = least_squares(&e.constraint_jacobian, &e.residual, joints);
        step(point, &e.rate_matrix, &dv, quaternions);
    }
    Err(format!(
        "error: the loops do not close from this state: the residual is {:.2e} after {ITERATIONS} Newton steps\n  \
         = help: start from a state nearer an assembled one (--state)",
        done.residual
    ))
}

/// A state at rest (U = 0) near the given one where U̇ = 0 on the loops,
/// by Newton on [A_c; ∂U̇/∂θ W_θ] δv = −[p; U̇] over the free speeds (joint
/// and modal: a flexible body settles in its static deflection).
pub fn rest(
    ev: &Evaluator,
    point: &mut Point,
    free: &[bool],
    quaternions: &[usize],
) -> Result<Converged, String> {
    point.u.fill(0.0);
    let (nq, nu) = (point.q.len(), point.u.len());
    let mut scale = None;
    let mut done = Converged {
        iterations: 0,
        residual: 0.0,
    };
    for k in 0..=ITERATIONS {
        let e = evaluate(ev, point)?;
        let j = e.jacobian.as_ref().ok_or(UNTRACED)?;
        let udot = DVector::from_fn(nu, |i, _| if free[i] { e.udot[i] } else { 0.0 });
        let first = *scale.get_or_insert(udot.amax().max(1.0));
        done.residual = udot.amax();
        if done.residual <= REST * first && e.residual.amax() <= CLOSURE {
            done.iterations = k;
            return Ok(done);
        }
        let nc = e.residual.len();
        let mut rows = DMatrix::zeros(nc + nu, nu);
        if nc > 0 {
            rows.view_mut((0, 0), (nc, nu)).copy_from(&e.constraint_jacobian);
        }
        let mut uq = j.view((nq, 0), (nu, nu)) * tangent::of(&point.q, quaternions, &e.rate_matrix, nu);
        for i in (0..nu).filter(|&i| !free[i]) {
            uq.row_mut(i).fill(0.0);
        }
        rows.view_mut((nc, 0), (nu, nu)).copy_from(&uq);
        let mut r = DVector::zeros(nc + nu);
        r.rows_mut(0, nc).copy_from(&e.residual);
        r.rows_mut(nc, nu).copy_from(&udot);
        let dv = least_squares(&rows, &r, free);
        step(point, &e.rate_matrix, &dv, quaternions);
    }
    Err(format!(
        "error: no rest state found near this one: |U̇| is still {:.2e} after {ITERATIONS} Newton steps\n  \
         = help: start nearer the equilibrium you mean (--state), or linearize without --equilibrium",
        done.residual
    ))
}
