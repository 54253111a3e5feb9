//! The reference against closed-form equations of motion.

mod common;

use common::{Rng, rel};
use flexloop_model::load_str;
use flexloop_reference::Reference;
use nalgebra::{DVector, Matrix2, Matrix3, Matrix6, Vector2, Vector3, Vector6};

/// Relative agreement expected from an exact formulation evaluated in
/// floating point: a few hundred operations of O(1) terms.
const TOL: f64 = 1e-12;

fn reference(text: &str) -> Reference {
    Reference::new(load_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}\n{text}")))
}

/// A uniform-ish rigid rod along body x: mass m, center at c, inertia about
/// the center diag(ia, it, it).
fn rod(name: &str, m: f64, c: f64, ia: f64, it: f64, tip: f64) -> String {
    format!(
        "[[body]]\nname = \"{name}\"\nmass = {m:?}\ncenter_of_mass = [{c:?}, 0.0, 0.0]\n\
         principal_inertia = [{ia:?}, {it:?}, {it:?}]\nnodes = {{ tip = [{tip:?}, 0.0, 0.0] }}\n"
    )
}

fn revolute(name: &str, parent: &str, child: &str) -> String {
    format!(
        "[[joint]]\nname = \"{name}\"\nkind = \"revolute\"\nparent = \"{parent}\"\nchild = \"{child}\"\naxis = [0.0, -1.0, 0.0]\n"
    )
}

#[test]
fn simple_pendulum() {
    let mut rng = Rng(11);
    for _ in 0..20 {
        let (m, c, g) = (
            rng.uniform(0.1, 5.0),
            rng.uniform(0.1, 2.0),
            rng.uniform(1.0, 20.0),
        );
        let it = rng.uniform(0.01, 1.0);
        let text = format!(
            "gravity = [0.0, 0.0, {:?}]\n{}{}",
            -g,
            rod("bob", m, c, it / 10.0, it, 2.0 * c),
            revolute("pin", "ground", "bob")
        );
        let r = reference(&text);
        for _ in 0..5 {
            let mut s = r.initial_state();
            s.q[0] = rng.uniform(-3.1, 3.1);
            s.u[0] = rng.uniform(-5.0, 5.0);
            let out = r.evaluate(&s, &[], &[]).unwrap();
            // The rod turns about −y: x → (cos θ, 0, sin θ), so gravity's
            // moment about the axis is −m g c cos θ.
            let expect = -m * g * c * s.q[0].cos() / (it + m * c * c);
            assert!(
                (out.udot[0] - expect).abs() <= TOL * expect.abs().max(1.0),
                "{} vs {expect}",
                out.udot[0]
            );
            // Parent is ground, so the efficient speed is the angle rate.
            assert!((out.qdot[0] - s.u[0]).abs() <= TOL * s.u[0].abs());
        }
    }
}

#[test]
fn double_pendulum_of_two_rods() {
    let mut rng = Rng(12);
    for _ in 0..20 {
        let (m1, m2) = (rng.uniform(0.2, 3.0), rng.uniform(0.2, 3.0));
        let (l1, l2) = (rng.uniform(0.3, 2.0), rng.uniform(0.3, 2.0));
        let (c1, c2) = (l1 / 2.0, l2 / 2.0);
        let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
        let g = 9.81;
        let text = format!(
            "gravity = [0.0, 0.0, -9.81]\n{}{}{}{}",
            rod("upper", m1, c1, i1 / 50.0, i1, l1),
            rod("lower", m2, c2, i2 / 50.0, i2, l2),
            revolute("shoulder", "ground", "upper"),
            revolute("elbow", "upper.tip", "lower")
        );
        let r = reference(&text);
        for _ in 0..5 {
            let mut s = r.initial_state();
            s.q = DVector::from_vec(vec![rng.uniform(-3.1, 3.1), rng.uniform(-3.1, 3.1)]);
            s.u = DVector::from_vec(vec![rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0)]);
            let out = r.evaluate(&s, &[], &[]).unwrap();
            // Lagrange's equations in the absolute angles φ₁ = θ₁, φ₂ = θ₁ + θ₂
            // (measured from +x towards +z), whose rates are the efficient
            // speeds u₁, u₂ (components of each link's absolute ω on the axis):
            //   (I₁ + m₁c₁² + m₂L₁²) φ̈₁ + m₂L₁c₂ cos Δ φ̈₂ + m₂L₁c₂ sin Δ φ̇₂² + g(m₁c₁ + m₂L₁) cos φ₁ = 0
            //   m₂L₁c₂ cos Δ φ̈₁ + (I₂ + m₂c₂²) φ̈₂ − m₂L₁c₂ sin Δ φ̇₁² + g m₂c₂ cos φ₂ = 0,  Δ = φ₁ − φ₂
            let (p1, p2) = (s.q[0], s.q[0] + s.q[1]);
            let (w1, w2) = (s.u[0], s.u[1]);
            let d = p1 - p2;
            let k = m2 * l1 * c2;
            let mass = Matrix2::new(
                i1 + m1 * c1 * c1 + m2 * l1 * l1,
                k * d.cos(),
                k * d.cos(),
                i2 + m2 * c2 * c2,
            );
            let rhs = Vector2::new(
                -k * d.sin() * w2 * w2 - g * (m1 * c1 + m2 * l1) * p1.cos(),
                k * d.sin() * w1 * w1 - g * m2 * c2 * p2.cos(),
            );
            let expect = mass.lu().solve(&rhs).unwrap();
            let got = Vector2::new(out.udot[0], out.udot[1]);
            assert!(
                (got - expect).norm() <= TOL * expect.norm().max(1.0),
                "{got} vs {expect}"
            );
            // θ̇₂ = u₂ − u₁ (the relative angle rate).
            assert!((out.qdot[1] - (w2 - w1)).abs() <= TOL * (w1.abs() + w2.abs()));
        }
    }
}

fn free_body(m: f64, com: Vector3<f64>, inertia: Matrix3<f64>, g: Vector3<f64>) -> Reference {
    let i = inertia;
    reference(&format!(
        "gravity = [{:?}, {:?}, {:?}]\n[[body]]\nname = \"b\"\nmass = {m:?}\ncenter_of_mass = [{:?}, {:?}, {:?}]\n\
         inertia = [[{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}], [{:?}, {:?}, {:?}]]\n\
         [[joint]]\nname = \"float\"\nkind = \"free\"\nparent = \"ground\"\nchild = \"b\"\n",
        g.x,
        g.y,
        g.z,
        com.x,
        com.y,
        com.z,
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 0)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 0)],
        i[(2, 1)],
        i[(2, 2)]
    ))
}

#[test]
fn free_rigid_body_follows_euler_equations() {
    let mut rng = Rng(13);
    for _ in 0..20 {
        // Principal axes along the body axes, center of mass at O, no gravity:
        // Euler: I₁ω̇₁ = (I₂ − I₃)ω₂ω₃ (and cyclic); v̇ = −ω × v (body axes).
        let (a, b) = (rng.uniform(1.0, 3.0), rng.uniform(1.0, 3.0));
        let p = [a, b, rng.uniform((a - b).abs() + 0.1, a + b - 0.1)];
        let r = free_body(
            rng.uniform(0.5, 10.0),
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::from(p)),
            Vector3::zeros(),
        );
        for _ in 0..5 {
            let mut s = r.initial_state();
            let e = rng.quaternion();
            s.q.rows_mut(0, 4)
                .copy_from(&DVector::from_vec(vec![e.w, e.i, e.j, e.k]));
            s.u = rng.vector(6, 3.0);
            let out = r.evaluate(&s, &[], &[]).unwrap();
            let (w, v) = (
                Vector3::new(s.u[0], s.u[1], s.u[2]),
                Vector3::new(s.u[3], s.u[4], s.u[5]),
            );
            let euler = Vector3::new(
                (p[1] - p[2]) * w[1] * w[2] / p[0],
                (p[2] - p[0]) * w[2] * w[0] / p[1],
                (p[0] - p[1]) * w[0] * w[1] / p[2],
            );
            let expect = Vector6::from_iterator(euler.iter().chain((-w.cross(&v)).iter()).copied());
            let got = Vector6::from_iterator(out.udot.iter().copied());
            assert!(
                (got - expect).norm() <= TOL * expect.norm().max(1.0),
                "{got} vs {expect}"
            );
            // ė = ½ e ⊗ (0, ω), ṗ = C v.
            let edot = e.into_inner() * nalgebra::Quaternion::from_imag(w) * 0.5;
            let pdot = e * v;
            let expect_q = DVector::from_vec(vec![edot.w, edot.i, edot.j, edot.k, pdot.x, pdot.y, pdot.z]);
            assert!(rel(&out.qdot, &expect_q) <= TOL);
        }
    }
}

#[test]
fn free_rigid_body_with_offset_center_and_gravity_follows_newton_euler() {
    let mut rng = Rng(14);
    for _ in 0..20 {
        let rot = rng.quaternion().to_rotation_matrix();
        let (a, b) = (rng.uniform(1.0, 3.0), rng.uniform(1.0, 3.0));
        let ic = rot
            * Matrix3::from_diagonal(&Vector3::new(a, b, rng.uniform((a - b).abs() + 0.1, a + b - 0.1)))
            * rot.transpose();
        let (m, c) = (
            rng.uniform(0.5, 10.0),
            Vector3::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
        );
        let g = Vector3::new(0.3, -1.2, -9.81);
        let r = free_body(m, c, ic, g);
        for _ in 0..5 {
            let mut s = r.initial_state();
            let e = rng.quaternion();
            s.q.rows_mut(0, 4)
                .copy_from(&DVector::from_vec(vec![e.w, e.i, e.j, e.k]));
            s.u = rng.vector(6, 3.0);
            let out = r.evaluate(&s, &[], &[]).unwrap();
            let (w, v) = (
                Vector3::new(s.u[0], s.u[1], s.u[2]),
                Vector3::new(s.u[3], s.u[4], s.u[5]),
            );
            // Newton–Euler about the body-fixed point O, body axes (gb = Cᵀg):
            //   I_O ω̇ + m c × v̇ = m c × g_b − ω × I_O ω − m c × (ω × v)
            //   m v̇ − m c × ω̇ = m g_b − m ω × v − m ω × (ω × c)
            let gb = e.inverse() * g;
            let io = ic + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
            let mut a6 = Matrix6::zeros();
            a6.fixed_view_mut::<3, 3>(0, 0).copy_from(&io);
            a6.fixed_view_mut::<3, 3>(0, 3).copy_from(&(c.cross_matrix() * m));
            a6.fixed_view_mut::<3, 3>(3, 0)
                .copy_from(&(-c.cross_matrix() * m));
            a6.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(Matrix3::identity() * m));
            let top = c.cross(&gb) * m - w.cross(&(io * w)) - c.cross(&w.cross(&v)) * m;
            let bottom = gb * m - w.cross(&v) * m - w.cross(&w.cross(&c)) * m;
            let expect = a6
                .lu()
                .solve(&Vector6::from_iterator(top.iter().chain(bottom.iter()).copied()))
                .unwrap();
            let got = Vector6::from_iterator(out.udot.iter().copied());
            assert!(
                (got - expect).norm() <= TOL * expect.norm().max(1.0),
                "{got} vs {expect}"
            );
        }
    }
}

#[test]
fn slider_spring_mass() {
    let mut rng = Rng(15);
    for _ in 0..20 {
        let axis = rng.quaternion() * Vector3::x();
        let (m, k, c, x0) = (
            rng.uniform(0.1, 5.0),
            rng.uniform(1.0, 500.0),
            rng.uniform(0.0, 5.0),
            rng.uniform(-0.5, 0.5),
        );
        let text = format!(
            "gravity = [0.0, 0.0, -9.81]\n[[body]]\nname = \"block\"\nmass = {m:?}\nprincipal_inertia = [0.01, 0.01, 0.01]\n\
             [[joint]]\nname = \"guide\"\nkind = \"slider\"\nparent = \"ground\"\nchild = \"block\"\naxis = [{:?}, {:?}, {:?}]\n\
             spring = {{ stiffness = {k:?}, damping = {c:?}, rest = {x0:?} }}\n",
            axis.x, axis.y, axis.z
        );
        let r = reference(&text);
        for _ in 0..5 {
            let mut s = r.initial_state();
            s.q[0] = rng.uniform(-1.0, 1.0);
            s.u[0] = rng.uniform(-3.0, 3.0);
            let out = r.evaluate(&s, &[], &[]).unwrap();
            // m ẍ = −k(x − x₀) − c ẋ + m g·a.
            let expect = (-k * (s.q[0] - x0) - c * s.u[0] + m * Vector3::new(0.0, 0.0, -9.81).dot(&axis)) / m;
            assert!(
                (out.udot[0] - expect).abs() <= TOL * expect.abs().max(1.0),
                "{} vs {expect}",
                out.udot[0]
            );
        }
    }
}

#[test]
fn pinned_bar_reaction_equals_statics() {
    let mut rng = Rng(16);
    for _ in 0..20 {
        let (m, l, alpha) = (
            rng.uniform(0.5, 5.0),
            rng.uniform(0.5, 3.0),
            rng.uniform(-1.4, 1.4),
        );
        // A bar pinned to ground at O and, at its tip, held by a second pin
        // that constrains only the translation normal to the bar (the axial
        // reaction of two pins is statically indeterminate, so it is left
        // out). Bar-frame z is the in-plane normal.
        let text = format!(
            "gravity = [0.0, 0.0, -9.81]\n[ground]\nnodes = {{ far = [{:?}, 0.0, {:?}] }}\n{}{}\
             initial = {{ coordinates = [{alpha:?}] }}\n\
             [[loop]]\nname = \"far_pin\"\nkind = \"components\"\na = \"bar.tip\"\nb = \"ground.far\"\ntranslations = [[0.0, 0.0, 1.0]]\n",
            l * alpha.cos(),
            l * alpha.sin(),
            rod("bar", m, l / 2.0, 1e-4, m * l * l / 12.0, l),
            revolute("pin", "ground", "bar"),
        );
        let r = reference(&text);
        let out = r.evaluate(&r.initial_state(), &[], &[]).unwrap();
        assert_eq!(out.constraint_rank, 1);
        assert!(out.position_residual.amax() < 1e-14 * l);
        // Locked (one dof, one constraint): U̇ = 0. Moments about the pin:
        // the −λ on the bar's tip balances gravity at L/2: λ = −m g cos α / 2.
        assert!(out.udot[0].abs() < 1e-12);
        let expect = -m * 9.81 * alpha.cos() / 2.0;
        assert!(
            (out.lambda[0] - expect).abs() <= TOL * expect.abs(),
            "{} vs {expect}",
            out.lambda[0]
        );
    }
}

#[test]
fn redundant_loop_constraints_report_their_rank() {
    // The same pinned bar with the axial direction constrained as well: that
    // row is identically zero (the bar is rigid), so the rank is 1 of 2, the
    // motion is still determined and the minimum-norm axial force is zero.
    let text = format!(
        "gravity = [0.0, 0.0, -9.81]\n[ground]\nnodes = {{ far = [1.0, 0.0, 0.0] }}\n{}{}\
         [[loop]]\nname = \"far_pin\"\nkind = \"components\"\na = \"bar.tip\"\nb = \"ground.far\"\ntranslations = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]\n",
        rod("bar", 2.0, 0.5, 1e-4, 2.0 / 12.0, 1.0),
        revolute("pin", "ground", "bar"),
    );
    let r = reference(&text);
    let out = r.evaluate(&r.initial_state(), &[], &[]).unwrap();
    assert_eq!(out.constraint_rank, 1);
    assert!(out.udot[0].abs() < 1e-12);
    assert!(
        out.lambda[0].abs() < 1e-12 && (out.lambda[1] + 9.81).abs() < 1e-12,
        "{}",
        out.lambda
    );
}

#[test]
fn welded_beam_vibrates_at_its_modal_frequencies() {
    use flexloop_model::modal::{BeamSpec, Direction, MassModelKind, Section};
    let spec = BeamSpec {
        length: 1.5,
        direction: Direction::PlusZ,
        elements: 16,
        modes: 6,
        mass_model: MassModelKind::Consistent,
        density: 7850.0,
        youngs_modulus: 210e9,
        shear_modulus: 80.8e9,
        section: Section::rectangle(0.03, 0.01),
        damping_ratio: 0.0,
        static_correction: false,
    };
    let fe = spec.solve().unwrap();
    let text = "[[body]]\nname = \"beam\"\n[body.beam]\nlength = 1.5\ndirection = \"+z\"\nelements = 16\nmodes = 6\n\
        density = 7850.0\nyoungs_modulus = 210.0e9\nshear_modulus = 80.8e9\n\
        section = { shape = \"rectangle\", width = 0.03, height = 0.01 }\n\
        [[joint]]\nname = \"clamp\"\nkind = \"weld\"\nparent = \"ground\"\nchild = \"beam\"\nrotation = { axis = [1.0, 0.0, 0.0], angle_deg = 30.0 }\n";
    let r = reference(text);
    // Linearize U̇(q) at rest by central differences; the welded body's
    // equations are linear in q at U = 0, so h only sets round-off (≈ ε/h).
    let s0 = r.initial_state();
    let h = 1e-6;
    let mut jac = nalgebra::DMatrix::zeros(6, 6);
    for k in 0..6 {
        let (mut sp, mut sm) = (s0.clone(), s0.clone());
        sp.q[k] += h;
        sm.q[k] -= h;
        let d =
            (r.evaluate(&sp, &[], &[]).unwrap().udot - r.evaluate(&sm, &[], &[]).unwrap().udot) / (2.0 * h);
        jac.set_column(k, &d);
    }
    // q̇ = σ at rest, so the small motions obey q̈ = J q: ω² = eig(−J).
    let mut w2: Vec<f64> = (-jac)
        .eigenvalues()
        .expect("real spectrum")
        .iter()
        .copied()
        .collect();
    w2.sort_by(f64::total_cmp);
    for (w2, f) in w2.iter().zip(&fe.frequencies) {
        assert!((w2.sqrt() / f - 1.0).abs() < 1e-8, "{} vs {f}", w2.sqrt());
    }
}

#[test]
fn prescribed_pendulum_returns_the_holding_torque() {
    let mut rng = Rng(17);
    for _ in 0..20 {
        let (m, c, it) = (
            rng.uniform(0.1, 5.0),
            rng.uniform(0.1, 2.0),
            rng.uniform(0.01, 1.0),
        );
        let text = format!(
            "gravity = [0.0, 0.0, -9.81]\n{}{}prescribed = [\"r\"]\n",
            rod("bob", m, c, it / 10.0, it, 2.0 * c),
            revolute("pin", "ground", "bob")
        );
        let r = reference(&text);
        let mut s = r.initial_state();
        s.q[0] = rng.uniform(-3.1, 3.1);
        s.u[0] = rng.uniform(-5.0, 5.0);
        let accel = rng.uniform(-10.0, 10.0);
        let out = r.evaluate(&s, &[], &[accel]).unwrap();
        // τ = I_O θ̈ + m g c cos θ (it cancels gravity's moment −m g c cos θ).
        let expect = (it + m * c * c) * accel + m * 9.81 * c * s.q[0].cos();
        assert!((out.udot[0] - accel).abs() <= TOL * accel.abs());
        assert!(
            (out.prescribed_loads[0] - expect).abs() <= TOL * expect.abs().max(1.0),
            "{} vs {expect}",
            out.prescribed_loads[0]
        );
    }
}

#[test]
fn prescribed_elbow_of_a_double_pendulum_returns_the_hinge_torque() {
    let mut rng = Rng(18);
    for _ in 0..20 {
        let (m1, m2, l1, l2) = (
            rng.uniform(0.2, 3.0),
            rng.uniform(0.2, 3.0),
            rng.uniform(0.3, 2.0),
            rng.uniform(0.3, 2.0),
        );
        let (c1, c2, i1, i2) = (l1 / 2.0, l2 / 2.0, m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
        let text = format!(
            "gravity = [0.0, 0.0, -9.81]\n{}{}{}{}prescribed = [\"r\"]\n",
            rod("upper", m1, c1, i1 / 50.0, i1, l1),
            rod("lower", m2, c2, i2 / 50.0, i2, l2),
            revolute("shoulder", "ground", "upper"),
            revolute("elbow", "upper.tip", "lower")
        );
        let r = reference(&text);
        let mut s = r.initial_state();
        s.q = DVector::from_vec(vec![rng.uniform(-3.1, 3.1), rng.uniform(-3.1, 3.1)]);
        s.u = DVector::from_vec(vec![rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0)]);
        let a2 = rng.uniform(-5.0, 5.0);
        let out = r.evaluate(&s, &[], &[a2]).unwrap();
        // The elbow torque τ acts +τ on the lower link and −τ on the upper:
        // generalized forces (−τ, +τ) on the absolute angles. The prescribed
        // speed u₂ = φ̇₂ is the lower link's absolute rate, so with φ̈₂ = a₂
        // Lagrange's equations (see the double-pendulum test) leave φ̈₁ and τ:
        //   M₁₁ φ̈₁ + τ = f₁ − M₁₂ a₂,   M₂₁ φ̈₁ − τ = f₂ − M₂₂ a₂.
        let (p1, p2, w1, w2) = (s.q[0], s.q[0] + s.q[1], s.u[0], s.u[1]);
        let (d, k, g) = (p1 - p2, m2 * l1 * c2, 9.81);
        let mm = Matrix2::new(
            i1 + m1 * c1 * c1 + m2 * l1 * l1,
            k * d.cos(),
            k * d.cos(),
            i2 + m2 * c2 * c2,
        );
        let f = Vector2::new(
            -k * d.sin() * w2 * w2 - g * (m1 * c1 + m2 * l1) * p1.cos(),
            k * d.sin() * w1 * w1 - g * m2 * c2 * p2.cos(),
        );
        let sys = Matrix2::new(mm[(0, 0)], 1.0, mm[(1, 0)], -1.0);
        let x = sys
            .lu()
            .solve(&Vector2::new(f[0] - mm[(0, 1)] * a2, f[1] - mm[(1, 1)] * a2))
            .unwrap();
        assert!(
            (out.udot[0] - x[0]).abs() <= TOL * x.norm().max(1.0),
            "{} vs {}",
            out.udot[0],
            x[0]
        );
        assert!((out.udot[1] - a2).abs() <= TOL * a2.abs().max(1.0));
        assert!(
            (out.prescribed_loads[0] - x[1]).abs() <= TOL * x.norm().max(1.0),
            "{} vs {}",
            out.prescribed_loads[0],
            x[1]
        );
    }
}

/// Two free bodies held at rest under gravity by loops to ground: a ball
/// hung at its centre by a spherical loop, and an arm welded at its origin
/// with its centre of mass off the node. Statics gives the loads on the
/// ground nodes (b) in ground axes: the weights, and for the weld the
/// moment r × m g of the offset centre; λ itself is along the tilted body
/// axes of node a, so its components differ from these.
#[test]
fn loop_loads_are_the_held_weights_in_ground_axes() {
    let (m1, m2, g) = (1.7, 2.3, 9.81);
    let com = Vector3::new(0.2, 0.1, -0.05);
    let text = format!(
        "name = \"held\"\ngravity = [0.0, 0.0, {:?}]\n\
         [ground]\nnodes = {{ hook = [0.3, -0.2, 1.0], clamp = [-0.5, 0.4, 0.7] }}\n\
         [[body]]\nname = \"ball\"\nmass = {m1:?}\nprincipal_inertia = [0.01, 0.02, 0.03]\n\
         [[body]]\nname = \"arm\"\nmass = {m2:?}\ncenter_of_mass = [{:?}, {:?}, {:?}]\nprincipal_inertia = [0.04, 0.05, 0.06]\n\
         [[joint]]\nname = \"float1\"\nkind = \"free\"\nparent = \"ground\"\nchild = \"ball\"\n\
         initial = {{ orientation = {{ axis = [1.0, 0.0, 0.0], angle_deg = 30.0 }}, position = [0.3, -0.2, 1.0] }}\n\
         [[joint]]\nname = \"float2\"\nkind = \"free\"\nparent = \"ground\"\nchild = \"arm\"\n\
         initial = {{ orientation = {{ axis = [0.6, 0.8, 0.0], angle_deg = 50.0 }}, position = [-0.5, 0.4, 0.7] }}\n\
         [[loop]]\nname = \"hang\"\nkind = \"spherical\"\na = \"ball\"\nb = \"ground.hook\"\n\
         [[loop]]\nname = \"mount\"\nkind = \"weld\"\na = \"arm\"\nb = \"ground.clamp\"\n\
         rotation = {{ axis = [0.6, 0.8, 0.0], angle_deg = -50.0 }}\n",
        -g, com.x, com.y, com.z
    );
    let r = reference(&text);
    let s = r.initial_state();
    let out = r.evaluate(&s, &[], &[]).unwrap();
    // Both bodies are locked (3 + 6 independent rows on 6 + 6 speeds less
    // the ball's 3 free rotations, which its centred mass leaves at rest).
    assert!(out.udot.amax() <= TOL * g, "U̇ = {}", out.udot);
    let loads = r.loop_loads(&s.q, &out.lambda).unwrap();
    let arm = r.node_kinematics(&s.q, r.model().loops[1].a).unwrap();
    let weight2 = Vector3::new(0.0, 0.0, -m2 * g);
    let expect = [
        (Vector3::new(0.0, 0.0, -m1 * g), Vector3::zeros()),
        (weight2, (arm.rotation * com).cross(&weight2)),
    ];
    for (load, (force, moment)) in loads.iter().zip(expect) {
        assert!(
            (load.force - force).amax() <= TOL * m2 * g,
            "{} vs {force}",
            load.force
        );
        assert!(
            (load.moment - moment).amax() <= TOL * m2 * g,
            "{} vs {moment}",
            load.moment
        );
    }
    // λ of the spherical loop: the same force in the ball's tilted axes.
    assert!(out.lambda[1].abs() > 0.4 * m1 * g, "λ = {}", out.lambda);
}
