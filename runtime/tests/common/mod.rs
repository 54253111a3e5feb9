//! Hand-written solvers with closed forms and no allocation.
#![allow(dead_code)]

use flexloop_runtime::{Constraints, Derivatives, Inputs, Solver, SolverError, State};
use nalgebra::{SMatrix, SVector, Vector1, Vector2};

/// The derivatives of a solver without loops or prescribed dofs.
fn unconstrained<const NQ: usize, const NU: usize>(rate: State<NQ, NU>) -> Derivatives<NQ, NU, 0, 0> {
    Derivatives {
        rate,
        lambda: SVector::zeros(),
        prescribed_loads: SVector::zeros(),
        rank: 0,
    }
}

/// q̈ = −ω²q as (q̇, u̇) = (u, −ω²q): q = cos ωt, u = −ω sin ωt from (1, 0).
pub struct Oscillator {
    pub omega: f64,
}

impl Solver<1, 1, 0, 0, 0> for Oscillator {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    fn derivatives(&self, s: &State<1, 1>, _: &Inputs<0, 0>) -> Result<Derivatives<1, 1, 0, 0>, SolverError> {
        let rate = State {
            q: s.u,
            u: -s.q * self.omega * self.omega,
        };
        Ok(unconstrained(rate))
    }
    fn rate_matrix(&self, _: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, SolverError> {
        Ok(SMatrix::identity())
    }
    fn constraints(&self, _: &SVector<f64, 1>) -> Result<Constraints<0, 1>, SolverError> {
        Ok(Constraints {
            residual: SVector::zeros(),
            jacobian: SMatrix::zeros(),
        })
    }
    fn energy(&self, s: &State<1, 1>) -> Result<f64, SolverError> {
        Ok(0.5 * (s.u[0] * s.u[0] + self.omega * self.omega * s.q[0] * s.q[0]))
    }
}

/// A unit mass pushed by its one input: q̈ = F.
pub struct PushedMass;

impl Solver<1, 1, 0, 1, 0> for PushedMass {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    fn derivatives(&self, s: &State<1, 1>, i: &Inputs<1, 0>) -> Result<Derivatives<1, 1, 0, 0>, SolverError> {
        Ok(Derivatives {
            rate: State { q: s.u, u: i.loads },
            lambda: SVector::zeros(),
            prescribed_loads: SVector::zeros(),
            rank: 0,
        })
    }
    fn rate_matrix(&self, _: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, SolverError> {
        Ok(SMatrix::identity())
    }
    fn constraints(&self, _: &SVector<f64, 1>) -> Result<Constraints<0, 1>, SolverError> {
        Ok(Constraints {
            residual: SVector::zeros(),
            jacobian: SMatrix::zeros(),
        })
    }
    fn energy(&self, s: &State<1, 1>) -> Result<f64, SolverError> {
        Ok(0.5 * s.u[0] * s.u[0])
    }
}

/// Kepler's problem, q̈ = −q/|q|³, on the circular orbit from (1, 0) with
/// speed (0, 1): q = (cos t, sin t), a nonlinear problem with a closed form.
pub struct Kepler;

impl Kepler {
    pub fn exact(t: f64) -> State<2, 2> {
        State {
            q: Vector2::new(t.cos(), t.sin()),
            u: Vector2::new(-t.sin(), t.cos()),
        }
    }
}

impl Solver<2, 2, 0, 0, 0> for Kepler {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    fn derivatives(&self, s: &State<2, 2>, _: &Inputs<0, 0>) -> Result<Derivatives<2, 2, 0, 0>, SolverError> {
        let r = s.q.norm();
        let rate = State {
            q: s.u,
            u: -s.q / (r * r * r),
        };
        Ok(unconstrained(rate))
    }
    fn rate_matrix(&self, _: &SVector<f64, 2>) -> Result<SMatrix<f64, 2, 2>, SolverError> {
        Ok(SMatrix::identity())
    }
    fn constraints(&self, _: &SVector<f64, 2>) -> Result<Constraints<0, 2>, SolverError> {
        Ok(Constraints {
            residual: SVector::zeros(),
            jacobian: SMatrix::zeros(),
        })
    }
    fn energy(&self, s: &State<2, 2>) -> Result<f64, SolverError> {
        Ok(0.5 * s.u.norm_squared() - 1.0 / s.q.norm())
    }
}

/// A unit-mass particle in the plane under gravity g along −y, held on the
/// circle x² + y² = R² (a pendulum in Cartesian coordinates). With
/// `second_circle`, it must also lie on (x − 5)² + y² = R²: no such point
/// exists, so projection cannot converge.
pub struct Circle {
    pub radius: f64,
    pub second_circle: bool,
    pub gravity: f64,
}

impl Circle {
    fn rows(&self, q: &SVector<f64, 2>) -> (Vector2<f64>, SMatrix<f64, 2, 2>) {
        let (x, y) = (q[0], q[1]);
        let r2 = self.radius * self.radius;
        if self.second_circle {
            (
                Vector2::new(x * x + y * y - r2, (x - 5.0).powi(2) + y * y - r2),
                SMatrix::<f64, 2, 2>::new(2.0 * x, 2.0 * y, 2.0 * (x - 5.0), 2.0 * y),
            )
        } else {
            (
                Vector2::new(x * x + y * y - r2, 0.0),
                SMatrix::<f64, 2, 2>::new(2.0 * x, 2.0 * y, 0.0, 0.0),
            )
        }
    }
}

impl Solver<2, 2, 1, 0, 0> for Circle {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    /// ü = f + Aᵀλ with A = [2x, 2y] and A ü = −2|u|².
    fn derivatives(&self, s: &State<2, 2>, _: &Inputs<0, 0>) -> Result<Derivatives<2, 2, 1, 0>, SolverError> {
        let (x, y) = (s.q[0], s.q[1]);
        let a = Vector2::new(2.0 * x, 2.0 * y);
        let f = Vector2::new(0.0, -self.gravity);
        let lambda = (-2.0 * s.u.norm_squared() - a.dot(&f)) / a.norm_squared();
        if !lambda.is_finite() {
            return Err(SolverError::NonFiniteResult);
        }
        let rate = State {
            q: s.u,
            u: f + a * lambda,
        };
        Ok(Derivatives {
            rate,
            lambda: Vector1::new(lambda),
            prescribed_loads: SVector::zeros(),
            rank: 1,
        })
    }
    fn rate_matrix(&self, _: &SVector<f64, 2>) -> Result<SMatrix<f64, 2, 2>, SolverError> {
        Ok(SMatrix::identity())
    }
    fn constraints(&self, q: &SVector<f64, 2>) -> Result<Constraints<1, 2>, SolverError> {
        let (p, a) = self.rows(q);
        Ok(Constraints {
            residual: Vector1::new(p[0]),
            jacobian: a.fixed_rows::<1>(0).into_owned(),
        })
    }
    fn energy(&self, s: &State<2, 2>) -> Result<f64, SolverError> {
        Ok(0.5 * s.u.norm_squared() + self.gravity * s.q[1])
    }
}

/// The same particle held on both circles (two constraints, no solution).
pub struct TwoCircles(pub Circle);

impl Solver<2, 2, 2, 0, 0> for TwoCircles {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    fn derivatives(&self, _: &State<2, 2>, _: &Inputs<0, 0>) -> Result<Derivatives<2, 2, 2, 0>, SolverError> {
        Err(SolverError::SingularMassMatrix)
    }
    fn rate_matrix(&self, _: &SVector<f64, 2>) -> Result<SMatrix<f64, 2, 2>, SolverError> {
        Ok(SMatrix::identity())
    }
    fn constraints(&self, q: &SVector<f64, 2>) -> Result<Constraints<2, 2>, SolverError> {
        let (residual, jacobian) = self.0.rows(q);
        Ok(Constraints { residual, jacobian })
    }
    fn energy(&self, _: &State<2, 2>) -> Result<f64, SolverError> {
        Ok(0.0)
    }
}

pub fn no_inputs<const NQ: usize, const NU: usize>() -> impl FnMut(f64, &State<NQ, NU>) -> Inputs<0, 0> {
    |_, _| Inputs::zeros()
}

/// q̈ = −ω²q − c q̇: with c ≫ ω, one slow mode (λ ≈ −ω²/c) and one fast,
/// stiff one (λ ≈ −c). `exact`: it also has the (exact) directional
/// derivative, so `Solver::jacobian` returns the Jacobian.
pub struct Damped {
    pub omega: f64,
    pub c: f64,
    pub exact: bool,
}

impl Damped {
    /// The eigenvalues λ₁ (slow), λ₂ (fast) of s² + c s + ω² = 0.
    pub fn eigenvalues(&self) -> (f64, f64) {
        let d = (self.c * self.c - 4.0 * self.omega * self.omega).sqrt();
        ((-self.c + d) / 2.0, (-self.c - d) / 2.0)
    }

    /// q(t), u(t) from (1, 0).
    pub fn exact(&self, t: f64) -> State<1, 1> {
        let (l1, l2) = self.eigenvalues();
        // q = A e^{λ₁t} + B e^{λ₂t}, A + B = 1, λ₁A + λ₂B = 0.
        let a = l2 / (l2 - l1);
        let b = 1.0 - a;
        State {
            q: Vector1::new(a * (l1 * t).exp() + b * (l2 * t).exp()),
            u: Vector1::new(a * l1 * (l1 * t).exp() + b * l2 * (l2 * t).exp()),
        }
    }
}

impl Solver<1, 1, 0, 0, 0> for Damped {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    fn derivatives(&self, s: &State<1, 1>, _: &Inputs<0, 0>) -> Result<Derivatives<1, 1, 0, 0>, SolverError> {
        let rate = State {
            q: s.u,
            u: -s.q * self.omega * self.omega - s.u * self.c,
        };
        Ok(unconstrained(rate))
    }
    fn directional_derivative(
        &self,
        _: &State<1, 1>,
        _: &Inputs<0, 0>,
        d: &flexloop_runtime::Direction<1, 1, 0>,
    ) -> Result<Option<flexloop_runtime::Tangent<1, 1, 0>>, SolverError> {
        // Linear: the derivative along d is f(d).
        Ok(self.exact.then(|| flexloop_runtime::Tangent {
            rate: State {
                q: d.u,
                u: -d.q * self.omega * self.omega - d.u * self.c,
            },
            lambda: SVector::zeros(),
        }))
    }
    fn rate_matrix(&self, _: &SVector<f64, 1>) -> Result<SMatrix<f64, 1, 1>, SolverError> {
        Ok(SMatrix::identity())
    }
    fn constraints(&self, _: &SVector<f64, 1>) -> Result<Constraints<0, 1>, SolverError> {
        Ok(Constraints {
            residual: SVector::zeros(),
            jacobian: SMatrix::zeros(),
        })
    }
    fn energy(&self, s: &State<1, 1>) -> Result<f64, SolverError> {
        Ok(0.5 * (s.u[0] * s.u[0] + self.omega * self.omega * s.q[0] * s.q[0]))
    }
}

/// A joint coordinate a with one mode b, in efficient-style speeds
/// (u = ȧ, σ = ḃ + g u): ä = −ω²a + εb, b̈ = −k b + c a. Its relaxed
/// deflection (ḃ = 0, σ̇ = 0) is b = a (c − gω²) / (k − gε), σ = g u.
pub struct Flexed {
    pub omega: f64,
    pub eps: f64,
    pub k: f64,
    pub c: f64,
    pub g: f64,
}

impl Flexed {
    /// b of the relaxed state at a.
    pub fn relaxed(&self, a: f64) -> f64 {
        a * (self.c - self.g * self.omega * self.omega) / (self.k - self.g * self.eps)
    }
}

impl Solver<2, 2, 0, 0, 0> for Flexed {
    fn quaternions(&self) -> &[usize] {
        &[]
    }
    fn joint_speeds(&self) -> &[bool] {
        &[true, false]
    }
    fn joint_coordinates(&self) -> &[bool] {
        &[true, false]
    }
    fn derivatives(&self, s: &State<2, 2>, _: &Inputs<0, 0>) -> Result<Derivatives<2, 2, 0, 0>, SolverError> {
        let (a, b, u, sigma) = (s.q[0], s.q[1], s.u[0], s.u[1]);
        let udot = -self.omega * self.omega * a + self.eps * b;
        let bddot = -self.k * b + self.c * a;
        let rate = State {
            q: Vector2::new(u, sigma - self.g * u),
            u: Vector2::new(udot, bddot + self.g * udot),
        };
        Ok(unconstrained(rate))
    }
    fn rate_matrix(&self, _: &SVector<f64, 2>) -> Result<SMatrix<f64, 2, 2>, SolverError> {
        Ok(SMatrix::<f64, 2, 2>::new(1.0, 0.0, -self.g, 1.0))
    }
    fn constraints(&self, _: &SVector<f64, 2>) -> Result<Constraints<0, 2>, SolverError> {
        Ok(Constraints {
            residual: SVector::zeros(),
            jacobian: SMatrix::zeros(),
        })
    }
    fn energy(&self, s: &State<2, 2>) -> Result<f64, SolverError> {
        let bdot = s.u[1] - self.g * s.u[0];
        Ok(0.5
            * (s.u[0] * s.u[0]
                + bdot * bdot
                + self.omega * self.omega * s.q[0] * s.q[0]
                + self.k * s.q[1] * s.q[1]))
    }
}
