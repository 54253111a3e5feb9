#![allow(dead_code)] // each test binary uses a part
//! The algorithm evaluated at generation time against the reference, at
//! random states.

use flexloop_codegen::eval::{Evaluator, Point};
use flexloop_codegen::ir::{Formulation, Settings};
use flexloop_model::{JointKind, Model, Plan};
use flexloop_reference::{Reference, State};
use nalgebra::{DMatrix, DVector, UnitQuaternion};

pub struct Rng(pub u64);
impl Rng {
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        a + (b - a) * (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

pub fn random_point(model: &Model, plan: &Plan, rng: &mut Rng) -> Point {
    let mut p = Point::initial(model, plan);
    for (b, s) in model.bodies.iter().zip(&plan.layout.bodies) {
        let jc = s.joint_coordinates.start;
        match &b.joint.kind {
            JointKind::Spherical | JointKind::Free => {
                let e = UnitQuaternion::from_euler_angles(
                    rng.uniform(-3.0, 3.0),
                    rng.uniform(-1.5, 1.5),
                    rng.uniform(-3.0, 3.0),
                );
                p.q.rows_mut(jc, 4)
                    .copy_from(&DVector::from_vec(vec![e.w, e.i, e.j, e.k]));
                for i in jc + 4..s.joint_coordinates.end {
                    p.q[i] = rng.uniform(-1.0, 1.0);
                }
            }
            _ => {
                for i in s.joint_coordinates.clone() {
                    p.q[i] = rng.uniform(-2.0, 2.0);
                }
            }
        }
        for i in s.modal_coordinates.clone() {
            p.q[i] = rng.uniform(-flexloop_testkit::MODAL, flexloop_testkit::MODAL);
        }
    }
    for x in p.u.iter_mut() {
        *x = rng.uniform(-1.0, 1.0);
    }
    for x in p.inputs.iter_mut() {
        *x = rng.uniform(-3.0, 3.0);
    }
    for x in p.prescribed.iter_mut() {
        *x = rng.uniform(-2.0, 2.0);
    }
    p
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a - b).norm() / b.norm().max(1e-12)
}

fn relv(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a - b).norm() / b.norm().max(1e-12)
}

/// Smallest σ_min/σ_max of A_c at the states compared: λ's condition number
/// is then at most ~1e6 times that of the mass matrix.
pub const CONDITIONING: f64 = 1e-3;

/// Compares the algorithm's evaluation with the reference's at `states`
/// random states; `name` labels failures.
pub fn compare(model: &Model, name: &str, states: usize, seed: u64) {
    compare_build(model, name, states, seed, Settings::default());
}

/// The point and the reference's U̇ in customary speeds: U_c = C U and
/// U̇_c = C U̇ + Ċ U, with the prescribed dofs' customary accelerations
/// those of the reference's motion. Returns (point, U̇_c, C).
fn in_customary_speeds(
    reference: &Reference,
    plan: &Plan,
    p: &Point,
    expect: &flexloop_reference::Evaluation,
) -> (Point, DVector<f64>, DMatrix<f64>) {
    let state = State {
        q: p.q.clone(),
        u: p.u.clone(),
    };
    let cs = reference.customary_speeds(&state, &expect.udot).unwrap();
    let (udot, c) = (cs.udot, cs.map);
    let mut pc = p.clone();
    pc.u = cs.u;
    for (i, pd) in plan.layout.prescribed.iter().enumerate() {
        pc.prescribed[i] = udot[pd.speed];
    }
    (pc, udot, c)
}

/// [`compare`] for a build of other settings. For the customary
/// formulation the reference's state and results are mapped into customary
/// speeds first ([`in_customary_speeds`]), and its W, A_c, M⁻¹A_cᵀ compared
/// as W_c C = W, A_c,c C = A_c, M_c⁻¹A_c,cᵀ = C M⁻¹A_cᵀ.
pub fn compare_build(model: &Model, name: &str, states: usize, seed: u64, settings: Settings) {
    let customary = settings.formulation == Formulation::RecursiveCustomary;
    let model = model.clone();
    let plan = Plan::new(&model);
    let reference = Reference::new(model.clone());
    let evaluator =
        Evaluator::with_settings(&model, &plan, settings).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut rng = Rng(seed);
    let mut worst = [0.0f64; 4];
    let (mut i, mut skipped) = (0, 0);
    while i < states {
        let p = random_point(&model, &plan, &mut rng);
        // Away from rank loss of the loop constraints (which an assembled
        // loop does not reach, but a random state can: a Hooke loop's
        // cross-piece axes aligned, say), where λ is ill-conditioned in any
        // formulation and the 1e-9 comparison would measure that instead.
        let c = reference.constraint_conditioning(&p.q).unwrap();
        if c < CONDITIONING {
            skipped += 1;
            assert!(
                skipped < 10 * states,
                "{name}: the loop constraints are near-singular at every state ({c:e})"
            );
            continue;
        }
        i += 1;
        let expect = reference
            .evaluate(
                &State {
                    q: p.q.clone(),
                    u: p.u.clone(),
                },
                p.inputs.as_slice(),
                p.prescribed.as_slice(),
            )
            .unwrap();
        let (point, want_udot, c) = if customary {
            in_customary_speeds(&reference, &plan, &p, &expect)
        } else {
            (
                p.clone(),
                expect.udot.clone(),
                DMatrix::identity(plan.layout.speeds, plan.layout.speeds),
            )
        };
        let got = evaluator
            .evaluate(&point)
            .unwrap_or_else(|e| panic!("{name} state {i}: {e:?}"));
        let errs = [
            relv(&got.qdot, &expect.qdot),
            relv(&got.udot, &want_udot),
            relv(&got.lambda, &expect.lambda),
            relv(&got.prescribed_loads, &expect.prescribed_loads),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
        assert!(
            errs.iter().all(|e| *e < 1e-9),
            "{} state {i}: qdot {:e}, udot {:e}, lambda {:e}, loads {:e}\n got {}\nwant {}",
            name,
            errs[0],
            errs[1],
            errs[2],
            errs[3],
            got.udot,
            want_udot
        );
        let e = reference
            .energy(&State {
                q: p.q.clone(),
                u: p.u.clone(),
            })
            .unwrap()
            .total();
        assert!(
            (got.energy - e).abs() <= 1e-9 * e.abs().max(1.0),
            "{}: energy {} vs {e}",
            name,
            got.energy
        );
        let (a, pr) = reference.constraints(&p.q).unwrap();
        assert!(
            relv(&got.residual, &pr) < 1e-9 && relv(&got.velocity_residual, &(&a * &p.u)) < 1e-9,
            "{}: closure",
            name
        );
        // The matrices the generator gets by differentiating its graph:
        // W, A_c and M⁻¹A_cᵀ (linear maps, so exact up to rounding).
        let w = reference.rate_matrix(&p.q).unwrap();
        let (got_w, got_a) = (&got.rate_matrix * &c, &got.constraint_jacobian * &c);
        assert!(rel(&got_w, &w) < 1e-9, "{name}: W {:e}", rel(&got_w, &w));
        assert!(rel(&got_a, &a) < 1e-9, "{name}: A_c {:e}", rel(&got_a, &a));
        if let Some(r) = &got.constraint_response {
            let m = reference.mass_matrix(&p.q).unwrap();
            let want = &c * m.lu().solve(&a.transpose()).unwrap();
            assert!(rel(r, &want) < 1e-9, "{name}: M⁻¹A_cᵀ {:e}", rel(r, &want));
        }
    }
    eprintln!(
        "{}: worst qdot {:e} udot {:e} lambda {:e} loads {:e} ({skipped} near-singular states skipped)",
        name, worst[0], worst[1], worst[2], worst[3]
    );
}
