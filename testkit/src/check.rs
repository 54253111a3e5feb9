//! Compiled solvers against the reference formulation (feature `check`):
//! random states laid out by a generated solver's name tables, and the
//! comparison every compiled-solver test makes.

use crate::{MODAL, Rng};
use flexloop_reference::{FixedSize, Reference};
use flexloop_runtime::{Inputs, LoopLoad, NodeState, Solver, State};
use nalgebra::SMatrix;
use std::path::Path;

/// Both solvers evaluate the same equations in double precision along
/// different routes (an O(n) recursion against dense assembly and Gaussian
/// elimination); they agree to ~1e-13 at well-conditioned states. 1e-9 is
/// the bound wherever the mass matrix's condition number κ(M) allows it
/// (κ ≲ 1e5: every test mechanism); see [`tolerance`] beyond.
pub const TOL: f64 = 1e-9;

/// Node kinematics are products of a few rotations and sums of a few terms
/// per body along the path from ground: their round-off is a few ulps times
/// the depth, independent of the mass matrix's condition (seen: below 1e-14
/// on every compiled mechanism; 1e-12 leaves room for deeper chains).
pub const NODE_TOL: f64 = 1e-12;

/// The agreement to expect at q: [`TOL`], or where the equations are worse
/// conditioned, 100 ε κ(M) / c², with κ(M) the mass matrix's condition
/// number and c = σ_min/σ_max of A_c (1 without loops). Accelerations are
/// M⁻¹ times forces, λ solves A_c M⁻¹ A_cᵀ λ = r: any backward-stable route
/// has a forward error up to about ε times their condition, κ(M) κ(A_c)², and
/// the two routes round differently; the factor 100 covers the growth over
/// ≤ 120 speeds. A normwise bar: thin flexible links reach κ(M) ≈ 1e6–1e7
/// by mere scaling (their spin inertia is tiny beside their modal masses),
/// where it is loose by orders of magnitude; the solution itself is judged
/// by [`solution_tolerance`], this bar serves other M⁻¹ products (M⁻¹A_cᵀ,
/// power, projections) and redundant loop rows.
pub fn tolerance(reference: &Reference, q: &nalgebra::DVector<f64>) -> Result<f64, String> {
    let m = reference.mass_matrix(q).map_err(|e| e.to_string())?;
    let kappa = if m.is_empty() {
        1.0
    } else {
        let eigen = m.symmetric_eigenvalues();
        eigen.max() / eigen.min()
    };
    let c = reference.constraint_conditioning(q).map_err(|e| e.to_string())?;
    Ok(TOL.max(100.0 * f64::EPSILON * kappa / (c * c)))
}

/// The agreement to expect of one state's solution: U̇, and the multipliers
/// μ (λ and the prescribed-dof loads).
#[derive(Clone, Copy, Debug)]
pub struct SolutionTolerance {
    pub udot: f64,
    pub multipliers: f64,
}

/// [`TOL`], or where the system is worse conditioned 100 ε times Skeel's
/// condition number of each block of the solution
/// ([`Reference::condition`]): the forward error of a componentwise
/// backward-stable solve is at most about ε times it. Measured on the
/// bundled mechanisms (20 random states each, 2026-12-18, errors of
/// [`compare`]'s kind divided by ε·cond), the generated solvers' error is
/// ≤ 3.4 ε times it (2-norm errors against ∞-norm conditions), so the
/// factor 100 leaves ~30×. It is far tighter than [`tolerance`]'s κ(M)/c² wherever M is
/// merely badly scaled (multiloop_8: 6.5e-9 against 4.5e-5); the smaller
/// of the two bars applies (with redundant constraint rows μ is not unique
/// and Skeel's is infinite or huge).
pub fn solution_tolerance<const NQ: usize, const NU: usize, const NI: usize, const NP: usize>(
    reference: &Reference,
    state: &State<NQ, NU>,
    inputs: &Inputs<NI, NP>,
) -> Result<SolutionTolerance, String> {
    let q = nalgebra::DVector::from_column_slice(state.q.as_slice());
    let dynamic = flexloop_reference::State {
        q: q.clone(),
        u: nalgebra::DVector::from_column_slice(state.u.as_slice()),
    };
    let condition = reference
        .condition(&dynamic, inputs.loads.as_slice(), inputs.prescribed.as_slice())
        .map_err(|e| e.to_string())?;
    // Each bar is an upper estimate; the tighter one applies. Skeel's is
    // the tighter wherever M is only badly scaled, κ(M)/c² where K is
    // (numerically) singular: redundant rows, whose μ is not unique.
    let normwise = tolerance(reference, &q)?;
    let skeel = |c: f64| TOL.max(100.0 * f64::EPSILON * c);
    Ok(match condition {
        Some(c) => SolutionTolerance {
            udot: skeel(c.udot).min(normwise),
            multipliers: skeel(c.multipliers).min(normwise),
        },
        None => SolutionTolerance {
            udot: normwise,
            multipliers: normwise,
        },
    })
}

/// States where the loop constraints are this close to losing rank
/// (σ_min/σ_max of A_c, see [`Reference::constraint_conditioning`]) are
/// redrawn: λ is ill-conditioned there in any formulation. Assembled loops
/// stay far from it; random unassembled states rarely come near.
pub const CONDITIONING: f64 = 1e-3;

/// The reference solver of a mechanism file.
pub fn reference<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &Path,
) -> FixedSize<NQ, NU, NC, NI, NP> {
    let model = flexloop_model::load(file).unwrap_or_else(|e| panic!("{e}"));
    FixedSize::new(Reference::new(model)).expect("generated sizes match the reference's")
}

/// A random state: angles and displacements in [−2, 2], unit quaternions of
/// random orientation, modal coordinates (named `body.modeK`) of a few
/// centimetres, speeds in [−1, 1]; random inputs and prescribed accelerations.
pub fn random_state<const NQ: usize, const NU: usize, const NI: usize, const NP: usize>(
    rng: &mut Rng,
    coordinates: &[&str],
    quaternions: &[usize],
) -> (State<NQ, NU>, Inputs<NI, NP>) {
    let mut s = State::<NQ, NU>::zeros();
    for (i, name) in coordinates.iter().enumerate() {
        s.q[i] = if name.contains(".mode") {
            rng.uniform(-MODAL, MODAL)
        } else {
            rng.uniform(-2.0, 2.0)
        };
    }
    for &at in quaternions {
        for k in 0..4 {
            s.q[at + k] = rng.uniform(-1.0, 1.0);
        }
    }
    s.normalize_quaternions(quaternions);
    for x in s.u.iter_mut() {
        *x = rng.uniform(-1.0, 1.0);
    }
    let mut inputs = Inputs::<NI, NP>::zeros();
    for x in inputs.loads.iter_mut().chain(inputs.prescribed.iter_mut()) {
        *x = rng.uniform(-3.0, 3.0);
    }
    (s, inputs)
}

/// ‖a − b‖ / ‖b‖ (0 for empty matrices).
pub fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    if R * C == 0 {
        return 0.0;
    }
    (a - b).norm() / b.norm().max(1e-12)
}

/// Compares a solver with the reference of `file` at `states` random
/// states: derivatives, λ, prescribed-dof loads, energy, W(q), p(q), A_c(q),
/// the accelerations to [`tolerance`], energy and maps to [`TOL`]. Returns
/// the worst relative error, or what failed first.
pub fn compare<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &Path,
    solver: &S,
    coordinates: &[&str],
    states: usize,
    seed: u64,
) -> Result<f64, String>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    compare_in(file, solver, coordinates, states, seed, Speeds::Efficient)
}

/// The speeds a compiled solver takes: the reference's own (efficient
/// variables), or the customary ones U_c = C(q) U of
/// `Formulation::RecursiveCustomary` ([`Reference::customary_speeds`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Speeds {
    Efficient,
    Customary,
}

/// [`compare`] of a solver in `speeds`: the reference's random state and
/// results are mapped into them (U_c = C U, U̇_c = C U̇ + Ċ U, the
/// prescribed accelerations those of the reference's motion), its W and
/// A_c compared as W_c C and A_c,c C.
pub fn compare_in<S, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &Path,
    solver: &S,
    coordinates: &[&str],
    states: usize,
    seed: u64,
    speeds: Speeds,
) -> Result<f64, String>
where
    S: Solver<NQ, NU, NC, NI, NP>,
{
    let fixed = reference::<NQ, NU, NC, NI, NP>(file);
    let name = file.display();
    let mut rng = Rng::new(seed);
    let (mut worst, mut i, mut skipped) = (0.0f64, 0, 0);
    while i < states {
        let (state, inputs) = random_state::<NQ, NU, NI, NP>(&mut rng, coordinates, solver.quaternions());
        let q = nalgebra::DVector::from_column_slice(state.q.as_slice());
        let c = fixed
            .reference()
            .constraint_conditioning(&q)
            .map_err(|e| format!("{name}: {e}"))?;
        if c < CONDITIONING {
            skipped += 1;
            if skipped > 10 * states {
                return Err(format!(
                    "{name}: the loop constraints are near-singular at every state"
                ));
            }
            continue;
        }
        i += 1;
        let tol =
            solution_tolerance(fixed.reference(), &state, &inputs).map_err(|e| format!("{name}: {e}"))?;
        let fail = |what: String| format!("{name} state {i} (seed {seed}, tolerance {tol:?}): {what}");
        let want = fixed
            .derivatives(&state, &inputs)
            .map_err(|e| fail(format!("reference: {e}")))?;
        let (mut at, mut at_inputs, mut want_udot) = (state, inputs, want.rate.u);
        let mut c = SMatrix::<f64, NU, NU>::identity();
        if speeds == Speeds::Customary {
            let r = fixed.reference();
            let dynamic = flexloop_reference::State {
                q: q.clone(),
                u: nalgebra::DVector::from_column_slice(state.u.as_slice()),
            };
            let udot = nalgebra::DVector::from_column_slice(want.rate.u.as_slice());
            let cs = r
                .customary_speeds(&dynamic, &udot)
                .map_err(|e| fail(format!("reference: {e}")))?;
            at.u = SMatrix::from_column_slice(cs.u.as_slice());
            want_udot = SMatrix::from_column_slice(cs.udot.as_slice());
            c = SMatrix::from_column_slice(cs.map.as_slice());
            for (i, pd) in r.plan().layout.prescribed.iter().enumerate() {
                at_inputs.prescribed[i] = cs.udot[pd.speed];
            }
        }
        let got = solver
            .derivatives(&at, &at_inputs)
            .map_err(|e| fail(e.to_string()))?;
        let errs = [
            rel(&got.rate.q, &want.rate.q),
            rel(&got.rate.u, &want_udot),
            rel(&got.lambda, &want.lambda),
            rel(&got.prescribed_loads, &want.prescribed_loads),
        ];
        let bars = [tol.udot, tol.udot, tol.multipliers, tol.multipliers];
        if !errs.iter().zip(bars).all(|(e, bar)| *e < bar) {
            return Err(fail(format!(
                "relative errors of q̇, U̇, λ, prescribed loads {errs:?}\n  got U̇ {}\n want U̇ {}",
                got.rate.u, want_udot
            )));
        }
        let (e, ew) = (
            solver.energy(&at).map_err(|e| fail(e.to_string()))?,
            fixed.energy(&state).map_err(|e| fail(e.to_string()))?,
        );
        let energy_agrees = (e - ew).abs() <= TOL * ew.abs().max(1.0);
        if !energy_agrees {
            return Err(fail(format!("energy {e} against {ew}")));
        }
        let cw = fixed.constraints(&state.q).map_err(|e| fail(e.to_string()))?;
        let w = solver.rate_matrix(&state.q).map_err(|e| fail(e.to_string()))? * c;
        let ww = fixed.rate_matrix(&state.q).map_err(|e| fail(e.to_string()))?;
        // The one-pass forms: p(q) alone, and q̇ = W u for the state's u.
        let p = solver.residual(&state.q).map_err(|e| fail(e.to_string()))?;
        let qdot = solver
            .coordinate_rates(&state.q, &at.u)
            .map_err(|e| fail(e.to_string()))?;
        let velocity = solver
            .velocity_residual(&state.q, &at.u)
            .map_err(|e| fail(e.to_string()))?;
        let constraints = solver.constraints(&state.q).map_err(|e| fail(e.to_string()))?;
        let maps = [
            rel(&velocity, &(cw.jacobian * state.u)),
            rel(&constraints.residual, &cw.residual),
            rel(&(constraints.jacobian * c), &cw.jacobian),
            rel(&w, &ww),
            rel(&p, &cw.residual),
            rel(&qdot, &(ww * state.u)),
        ];
        if !maps.iter().all(|e| *e < TOL) {
            return Err(fail(format!(
                "relative errors of A_c U, p, A_c, W, p alone, W u {maps:?}"
            )));
        }
        let nodes = node_error(solver, &fixed, &at, &state).map_err(fail)?;
        let loads = loop_load_error(solver, &fixed, &state.q, &want.lambda).map_err(fail)?;
        worst = errs
            .into_iter()
            .chain(maps)
            .chain([nodes, loads])
            .fold(worst, f64::max);
    }
    Ok(worst)
}

/// A count and the name of each entry (nodes, loops) of one solver.
type Named<'a> = (usize, &'a dyn Fn(usize) -> Option<&'a str>);

/// The names of `want`, when `got` has the same ones; else an `Err`.
fn same_names(what: &str, got: Named<'_>, want: Named<'_>) -> Result<Vec<String>, String> {
    let list = |(n, name): Named<'_>| (0..n).map(|i| name(i).map(str::to_owned)).collect::<Vec<_>>();
    let (g, w) = (list(got), list(want));
    if g != w {
        return Err(format!("{what} lists {g:?} and {w:?} differ"));
    }
    Ok(w.into_iter().map(Option::unwrap_or_default).collect())
}

/// The largest difference between the loop loads `solver` and `fixed`
/// report at q for the same λ, relative to max(1, ‖λ‖∞): they are sums of
/// node-frame columns times λ, so their round-off is that of the node
/// frames ([`NODE_TOL`]) times |λ|. An error above it, or differing loop
/// lists, is an `Err`.
fn loop_load_error<
    S,
    R,
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NI: usize,
    const NP: usize,
>(
    solver: &S,
    fixed: &R,
    q: &nalgebra::SVector<f64, NQ>,
    lambda: &nalgebra::SVector<f64, NC>,
) -> Result<f64, String>
where
    S: Solver<NQ, NU, NC, NI, NP>,
    R: Solver<NQ, NU, NC, NI, NP>,
{
    let want_names = same_names(
        "loop",
        (solver.loop_count(), &|i| solver.loop_name(i)),
        (fixed.loop_count(), &|i| fixed.loop_name(i)),
    )?;
    let n = want_names.len();
    let (mut got, mut want) = (vec![LoopLoad::ZERO; n], vec![LoopLoad::ZERO; n]);
    solver
        .loop_loads(q, lambda, &mut got)
        .map_err(|e| e.to_string())?;
    fixed
        .loop_loads(q, lambda, &mut want)
        .map_err(|e| format!("reference: {e}"))?;
    let scale = lambda.amax().max(1.0);
    let mut worst = 0.0_f64;
    for ((g, w), name) in got.iter().zip(&want).zip(&want_names) {
        let e = [
            (g.force - w.force).amax() / scale,
            (g.moment - w.moment).amax() / scale,
        ];
        if !e.iter().all(|x| *x < NODE_TOL) {
            return Err(format!("loop {name:?}: force, moment errors {e:?}"));
        }
        worst = e.into_iter().fold(worst, f64::max);
    }
    Ok(worst)
}

/// The largest difference between the nodes `solver` and `fixed` report at
/// `state` (position and velocity relative to max(1, |·|), frame entries),
/// an error above [`NODE_TOL`] or when their node lists differ.
fn node_error<S, R, const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    solver: &S,
    fixed: &R,
    state: &State<NQ, NU>,
    fixed_state: &State<NQ, NU>,
) -> Result<f64, String>
where
    S: Solver<NQ, NU, NC, NI, NP>,
    R: Solver<NQ, NU, NC, NI, NP>,
{
    let want_names = same_names(
        "node",
        (solver.node_count(), &|i| solver.node_name(i)),
        (fixed.node_count(), &|i| fixed.node_name(i)),
    )?;
    let n = want_names.len();
    let (mut got, mut want) = (vec![NodeState::ZERO; n], vec![NodeState::ZERO; n]);
    solver.nodes(state, &mut got).map_err(|e| e.to_string())?;
    fixed
        .nodes(fixed_state, &mut want)
        .map_err(|e| format!("reference: {e}"))?;
    let mut worst = 0.0_f64;
    for ((g, w), name) in got.iter().zip(&want).zip(&want_names) {
        let e = [
            (g.position - w.position).norm() / w.position.norm().max(1.0),
            (g.frame - w.frame).amax(),
            (g.velocity - w.velocity).norm() / w.velocity.norm().max(1.0),
        ];
        if !e.iter().all(|x| *x < NODE_TOL) {
            return Err(format!("node {name:?}: position, frame, velocity errors {e:?}"));
        }
        worst = e.into_iter().fold(worst, f64::max);
    }
    Ok(worst)
}
