//! Unit tests of the IR: every simplification rule (by structure, and by
//! value against plain f64 arithmetic), matrices, LDLᵀ, Jacobians.

use super::eval::{Point, evaluate};
use super::graph::{Bin, Field, Formulation, Graph, Id, Op, Pass, Settings, Test, Un};
use super::{Ldl, Mat, diff, trace, with};
use flexloop_runtime::SolverError;
use nalgebra::{DMatrix, DVector};

const SPECIALIZED: Settings = Settings {
    specialize: true,
    compact: false,
    jacobian: false,
    directional: false,
    formulation: Formulation::Recursive,
};
const ABLATION: Settings = Settings {
    specialize: false,
    compact: false,
    jacobian: false,
    directional: false,
    formulation: Formulation::Recursive,
};

/// Values of the inputs q[0..] used by the tests.
const Q: [f64; 6] = [0.7, -1.3, 2.25, 0.4, -0.9, 1.1];

fn point() -> Point<'static> {
    Point {
        q: &Q,
        u: &[],
        inputs: &[],
        prescribed: &[],
        lambda: &[],
        direction: [&[], &[], &[]],
        lane: 0,
    }
}

fn q(g: &mut Graph, i: usize) -> Id {
    g.input(Field::Q, i)
}

fn value(g: &Graph, id: Id) -> f64 {
    evaluate(g, &point()).get(id)
}

#[test]
fn additive_rules() {
    let (g, ()) = trace(SPECIALIZED, || {
        with(|g| {
            let (x, y) = (q(g, 0), q(g, 1));
            let nx = g.neg(x);
            let ny = g.neg(y);
            // x + 0 = x, 0 + x = x, x − 0 = x, 0 − x = −x, x − x = 0.
            assert_eq!(g.add(x, Id::ZERO), x);
            assert_eq!(g.add(Id::ZERO, x), x);
            assert_eq!(g.sub(x, Id::ZERO), x);
            assert_eq!(g.sub(Id::ZERO, x), nx);
            assert_eq!(g.sub(x, x), Id::ZERO);
            // Commutativity: one node.
            assert_eq!(g.add(x, y), g.add(y, x));
            // x + (−y) = x − y, (−x) + y = y − x, x − (−y) = x + y, (−x) − y = −(x + y).
            assert_eq!(g.add(x, ny), g.sub(x, y));
            assert_eq!(g.add(nx, y), g.sub(y, x));
            assert_eq!(g.sub(x, ny), g.add(x, y));
            let s = g.add(x, y);
            assert_eq!(g.sub(nx, y), g.neg(s));
            // Negative constants become subtractions: x + (−2) = x − 2.
            let m2 = g.number(-2.0);
            let p2 = g.number(2.0);
            assert_eq!(g.add(x, m2), g.sub(x, p2));
            assert_eq!(g.sub(x, m2), g.add(x, p2));
            // −(−x) = x, −(x − y) = y − x.
            assert_eq!(g.neg(nx), x);
            let d = g.sub(x, y);
            assert_eq!(g.neg(d), g.sub(y, x));
        })
    });
    assert!(g.len() < 16, "no stray nodes: {}", g.len());
}

#[test]
fn multiplicative_rules() {
    trace(SPECIALIZED, || {
        with(|g| {
            let (x, y) = (q(g, 0), q(g, 1));
            let (nx, ny) = (g.neg(x), g.neg(y));
            assert_eq!(g.mul(x, Id::ZERO), Id::ZERO);
            assert_eq!(g.mul(Id::ZERO, x), Id::ZERO);
            assert_eq!(g.mul(Id::ONE, x), x);
            assert_eq!(g.mul(x, Id::ONE), x);
            assert_eq!(g.mul(Id::MINUS_ONE, x), nx);
            assert_eq!(g.mul(x, Id::MINUS_ONE), nx);
            assert_eq!(g.mul(x, y), g.mul(y, x));
            let xy = g.mul(x, y);
            assert_eq!(g.mul(nx, ny), xy);
            assert_eq!(g.mul(nx, y), g.neg(xy));
            assert_eq!(g.mul(x, ny), g.neg(xy));
            // A negative constant factor is pulled out: (−3)·x = −(3·x).
            let (m3, p3) = (g.number(-3.0), g.number(3.0));
            let p3x = g.mul(p3, x);
            assert_eq!(g.mul(m3, x), g.neg(p3x));
            // Constants first: 3·x is Mul(3, x) either way.
            assert_eq!(g.mul(x, p3), p3x);
            assert!(matches!(g.op(p3x), Op::Bin(Bin::Mul, [a, _]) if *a == p3));
            // 0 / x = 0, x / 1 = x, x / −1 = −x, (−x)/y = −(x/y).
            assert_eq!(g.div(Id::ZERO, y), Id::ZERO);
            assert_eq!(g.div(x, Id::ONE), x);
            assert_eq!(g.div(x, Id::MINUS_ONE), nx);
            let q = g.div(x, y);
            assert_eq!(g.div(nx, y), g.neg(q));
            assert_eq!(g.div(x, ny), g.neg(q));
        })
    });
}

#[test]
fn constants_fold_with_the_arithmetic_of_the_generated_code() {
    trace(SPECIALIZED, || {
        with(|g| {
            let (a, b) = (g.number(0.1), g.number(0.2));
            let s = g.add(a, b);
            assert_eq!(g.constant(s), Some(0.1 + 0.2));
            let p = g.mul(a, b);
            assert_eq!(g.constant(p), Some(0.1 * 0.2));
            let r = g.sqrt(b);
            assert_eq!(g.constant(r), Some(flexloop_runtime::spatial::sqrt(0.2)));
            // −0 is +0: one constant.
            assert_eq!(g.number(-0.0), Id::ZERO);
            let sc = g.call(super::graph::Func::SinCos, &[a]);
            assert_eq!(g.constant(sc[0]), Some(flexloop_runtime::spatial::sin(0.1)));
        })
    });
}

#[test]
fn opaque_constants_block_every_rule() {
    trace(ABLATION, || {
        with(|g| {
            let x = q(g, 0);
            let (zero, one) = (g.konst(0.0), g.konst(1.0));
            assert_ne!(zero, Id::ZERO);
            let (a, b, c) = (g.mul(zero, x), g.mul(one, x), g.add(zero, one));
            assert!(matches!(g.op(a), Op::Bin(Bin::Mul, _)));
            assert!(matches!(g.op(b), Op::Bin(Bin::Mul, _)));
            assert!(matches!(g.op(c), Op::Bin(Bin::Add, _)));
        })
    });
}

#[test]
fn simplified_expressions_evaluate_to_the_bits_of_plain_arithmetic() {
    // Each rewritten form against the expression as written, in f64.
    let [x, y, z, ..] = Q;
    type Case = Box<dyn Fn(&mut Graph, Id, Id, Id) -> Id>;
    let cases: Vec<(Case, f64)> = vec![
        (
            Box::new(|g, x, y, _| {
                let n = g.neg(y);
                g.add(x, n)
            }),
            x + -y,
        ),
        (
            Box::new(|g, x, y, _| {
                let n = g.neg(x);
                g.sub(n, y)
            }),
            -x - y,
        ),
        (
            Box::new(|g, x, y, z| {
                let (nx, ny) = (g.neg(x), g.neg(y));
                let p = g.mul(nx, ny);
                g.mul(p, z)
            }),
            (-x * -y) * z,
        ),
        (
            Box::new(|g, x, _, _| {
                let m = g.number(-2.5);
                g.mul(m, x)
            }),
            -2.5 * x,
        ),
        (
            Box::new(|g, x, y, _| {
                let d = g.sub(x, y);
                g.neg(d)
            }),
            -(x - y),
        ),
        (
            Box::new(|g, x, y, z| {
                let ny = g.neg(y);
                let q = g.div(ny, z);
                g.add(x, q)
            }),
            x + (-y / z),
        ),
    ];
    for (k, (f, want)) in cases.iter().enumerate() {
        let (g, id) = trace(SPECIALIZED, || {
            with(|g| {
                let (a, b, c) = (q(g, 0), q(g, 1), q(g, 2));
                f(g, a, b, c)
            })
        });
        assert_eq!(value(&g, id).to_bits(), want.to_bits(), "case {k}");
    }
    let _ = z;
}

#[test]
fn guards_report_failures_and_constant_passes_need_none() {
    let (g, (d, c)) = trace(SPECIALIZED, || {
        with(|g| {
            let x = q(g, 1); // −1.3
            let d = g.guard(x, Test::Above(0.0), SolverError::SingularMassMatrix);
            let two = g.number(2.0);
            let c = g.guard(two, Test::Above(0.0), SolverError::SingularMassMatrix);
            (d, c)
        })
    });
    assert_eq!(c, g.ids().find(|&i| g.constant(i) == Some(2.0)).unwrap());
    assert!(!g.guards.contains_key(&c));
    let v = evaluate(&g, &point());
    assert_eq!(v.failures, vec![(d, SolverError::SingularMassMatrix)]);
}

/// q[0..rows·cols] as a rows × cols matrix, row-major.
fn q_mat(rows: usize, cols: usize) -> Mat {
    Mat::from_ids(rows, cols, Mat::input(Field::Q, 0, rows * cols).ids().to_vec())
}

#[test]
fn matrix_products_skip_zeros_and_match_nalgebra() {
    let a = DMatrix::from_row_slice(2, 3, &[0.7, -1.3, 2.25, 0.4, -0.9, 1.1]);
    let k = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, -2.0, 0.5, 0.0]);
    let (g, (prod, sym)) = trace(SPECIALIZED, || {
        let m = q_mat(2, 3);
        let prod = &m * &Mat::konst(&k);
        let p = Mat::konst(&DMatrix::from_row_slice(
            3,
            3,
            &[2.0, 0.5, 0.0, 0.5, 3.0, 0.0, 0.0, 0.0, 1.0],
        ));
        let sym = m.congruence(&p);
        (prod, sym)
    });
    let v = evaluate(&g, &point());
    let want = &a * &k;
    for i in 0..2 {
        for j in 0..2 {
            assert!((v.get(prod.id(i, j)) - want[(i, j)]).abs() < 1e-15);
        }
    }
    // Entry (0, 0) is a·1 + c·0.5: two products and a sum, nothing for the zeros.
    assert!(matches!(g.op(prod.id(0, 0)), Op::Bin(Bin::Add, _)));
    assert!(matches!(g.op(prod.id(1, 1)), Op::Un(Un::Neg, _)));
    assert!(sym.is_symmetric());
    let p = DMatrix::from_row_slice(3, 3, &[2.0, 0.5, 0.0, 0.5, 3.0, 0.0, 0.0, 0.0, 1.0]);
    let want = &a * p * a.transpose();
    for i in 0..2 {
        for j in 0..2 {
            assert!((v.get(sym.id(i, j)) - want[(i, j)]).abs() < 1e-14);
        }
    }
}

#[test]
fn ldl_solves_and_inverse_congruences_match_dense_linear_algebra() {
    // A = B Bᵀ + I, SPD, from the inputs.
    let b = DMatrix::from_row_slice(3, 2, &Q);
    let a = &b * b.transpose() + DMatrix::identity(3, 3);
    let rhs = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, -1.0, 0.5, 3.0, 0.0]);
    let (g, (x, c)) = trace(SPECIALIZED, || {
        let bm = q_mat(3, 2);
        let am = bm.congruence(&Mat::identity(2)) + Mat::identity(3);
        let f = Ldl::new(&am, SolverError::SingularMassMatrix);
        let r = Mat::konst(&rhs);
        (f.solve(&r), f.inverse_congruence(&f.forward(&r)))
    });
    let v = evaluate(&g, &point());
    assert!(v.failures.is_empty());
    let want = a.clone().lu().solve(&rhs).unwrap();
    let cwant = rhs.transpose() * &want;
    for i in 0..3 {
        for j in 0..2 {
            assert!((v.get(x.id(i, j)) - want[(i, j)]).abs() < 1e-14, "x");
        }
    }
    assert!(c.is_symmetric());
    for i in 0..2 {
        for j in 0..2 {
            assert!((v.get(c.id(i, j)) - cwant[(i, j)]).abs() < 1e-13, "Bᵀ A⁻¹ B");
        }
    }
}

#[test]
fn ldl_of_an_indefinite_matrix_fails_at_run_time() {
    let (g, _) = trace(SPECIALIZED, || {
        let x = Mat::input(Field::Q, 1, 1); // −1.3
        let a = Mat::grid(&[vec![&Mat::number(1.0), &x], vec![&x, &Mat::number(1.0)]]);
        Ldl::new(&a, SolverError::SingularMassMatrix)
    });
    // 1 − 1.3² < 0: the second pivot fails.
    let v = evaluate(&g, &point());
    assert_eq!(v.failures.len(), 1);
    assert_eq!(v.failures[0].1, SolverError::SingularMassMatrix);
}

#[test]
fn jacobians_of_nonlinear_and_linear_maps() {
    // f = (x·y + sin-free terms) with a division and a square root.
    let (g, (f, jac, lin, wmat)) = trace(SPECIALIZED, || {
        let x = Mat::input(Field::Q, 0, 3);
        let u = Mat::input(Field::U, 0, 2);
        let (a, b, c) = (x.el(0), x.el(1), x.el(2));
        let f0 = &a * &b + &c.map(|g, v| g.sqrt(v));
        let f1 = a.map(|g, v| {
            let w = g.input(Field::Q, 2);
            g.div(v, w)
        });
        let f = Mat::vstack(&[&f0, &f1]);
        let jac = diff::jacobian(&f, &x, Pass::RateMatrix).unwrap();
        // A map linear in u: its Jacobian must not read u.
        let w = Mat::konst(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, -1.0])) * &a;
        let lin = &w * &u;
        let wmat = diff::jacobian(&lin, &u, Pass::RateMatrix).unwrap();
        (f, jac, lin, wmat)
    });
    let u = [0.3, -0.8];
    let p = Point {
        q: &Q,
        u: &u,
        inputs: &[],
        prescribed: &[],
        lambda: &[],
        direction: [&[], &[], &[]],
        lane: 0,
    };
    let v = evaluate(&g, &p);
    let [x, y, z, ..] = Q;
    let want = DMatrix::from_row_slice(2, 3, &[y, x, 0.5 / z.sqrt(), 1.0 / z, 0.0, -x / (z * z)]);
    for i in 0..2 {
        for j in 0..3 {
            assert!((v.get(jac.id(i, j)) - want[(i, j)]).abs() < 1e-15, "({i}, {j})");
        }
    }
    let _ = f;
    let _ = lin;
    // W = [[x, 2x], [0, −x]], independent of u.
    let w = DVector::from_vec(wmat.ids().iter().map(|i| v.get(*i)).collect());
    assert_eq!(w.as_slice(), &[x, 2.0 * x, 0.0, -x]);
    let reads_u = |id: Id| -> bool {
        let mut stack = vec![id];
        let mut seen = std::collections::HashSet::new();
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            if matches!(g.op(n), Op::Input(Field::U, _)) {
                return true;
            }
            stack.extend(g.op(n).operands());
        }
        false
    };
    assert!(wmat.ids().iter().all(|&i| !reads_u(i)));
}

#[test]
fn dense_kernels_match_dense_linear_algebra_and_differentiate_linearly() {
    // A = B Bᵀ + I (4×4, SPD) from the inputs; P, V linear in u.
    let b = DMatrix::from_fn(4, 3, |i, j| Q[(i * 3 + j) % 6] * (1.0 + 0.1 * i as f64));
    let a = &b * b.transpose() + DMatrix::identity(4, 4);
    let y0 = DMatrix::from_fn(4, 2, |i, j| 0.3 * i as f64 - 0.2 * j as f64 + 0.1);
    let (g, (x, jac, prod)) = trace(SPECIALIZED, || {
        let bm = Mat::build(4, 3, |g, i, j| {
            let q = g.input(Field::Q, (i * 3 + j) % 6);
            let s = g.number(1.0 + 0.1 * i as f64);
            g.mul(q, s)
        });
        let am = bm.congruence(&Mat::identity(3)) + Mat::identity(4);
        let f = super::DenseLdl::new(&am);
        let u = Mat::input(Field::U, 0, 2);
        let p = Mat::build(4, 1, |g, i, _| {
            let k = g.number(i as f64 + 1.0);
            g.mul(k, u.at(0))
        });
        let v = Mat::from_ids(2, 1, vec![u.at(1), u.at(0)]);
        let ym = Mat::konst(&y0);
        // back(L⁻¹P, L⁻¹Y, V) = A⁻¹(P − Y V), the Schur elimination's use.
        let x = f.back(&f.forward(&p), &f.forward(&ym), &v);
        let jac = diff::jacobian(&x, &u, Pass::ConstraintResponse).unwrap();
        let prod = f.product(&f.forward(&ym), &f.forward(&ym));
        (x, jac, prod)
    });
    let u = [0.7, -0.4];
    let v = evaluate(
        &g,
        &Point {
            q: &Q,
            u: &u,
            inputs: &[],
            prescribed: &[],
            lambda: &[],
            direction: [&[], &[], &[]],
            lane: 0,
        },
    );
    assert!(v.failures.is_empty());
    // x = A⁻¹ (p − Y v), and its Jacobian in u (x is linear in u).
    let pv = DVector::from_fn(4, |i, _| (i as f64 + 1.0) * u[0]);
    let vv = DVector::from_vec(vec![u[1], u[0]]);
    let want = a.clone().lu().solve(&(pv - &y0 * vv)).unwrap();
    for i in 0..4 {
        assert!((v.get(x.at(i)) - want[i]).abs() < 1e-13, "x[{i}]");
    }
    let d0 = a
        .clone()
        .lu()
        .solve(&(DVector::from_fn(4, |i, _| i as f64 + 1.0) - y0.column(1)))
        .unwrap();
    let d1 = a.clone().lu().solve(&(-y0.column(0))).unwrap();
    for i in 0..4 {
        assert!((v.get(jac.id(i, 0)) - d0[i]).abs() < 1e-13 && (v.get(jac.id(i, 1)) - d1[i]).abs() < 1e-13);
    }
    // (L⁻¹Y)ᵀ D⁻¹ (L⁻¹Y) = Yᵀ A⁻¹ Y.
    let want = y0.transpose() * a.lu().solve(&y0).unwrap();
    for i in 0..2 {
        for j in 0..2 {
            assert!((v.get(prod.id(i, j)) - want[(i, j)]).abs() < 1e-13);
        }
    }
}
