//! The single-body terms of Kane's equations (paper Sec. II): inertia
//! forces −M_b ẇ − g(w) and gravity, in the body's efficient speeds
//! w = (ω, v^O, σ) for the paper's kinematics (Eq. 5), and in its
//! customary speeds w' = (ω, v^O, q̇) for the exact ones (Eq. 1,
//! [`Deformed`]). The generated solver writes the exact kinematics in
//! efficient speeds instead: the two meet only in the results.

use crate::scalar::{Scalar, c};
use flexloop_model::Body;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, Vector3};

/// g(w) = ∫ Bᵀ (ω × v^P) dm with v^P = B w = v^O + ω × r + φσ, the
/// velocity-product part of the inertia force of Eq. 9 (the particle
/// acceleration is B ẇ + ω × B w because r and φ are constant in the body).
/// Each block is the integral written out with the modal integrals:
///
/// - rotation: ∫r × (ω × v^P) dm = ω(S·v) − v(S·ω) + ω × I_Oω + Σσ_k[ω ∫r·φ_k dm − (∫φ_k rᵀ dm) ω]
/// - translation: ∫ω × v^P dm = ω × (m v + ω × S + Φσ)
/// - mode k: ∫φ_k·(ω × v^P) dm = Φ_k·(ω × v) + ωᵀ(∫φ_k rᵀ dm)ω − |ω|² ∫r·φ_k dm + ω·Σ_i σ_i ∫φ_i × φ_k dm
pub fn gyroscopic(body: &Body, w: &DVector<f64>) -> DVector<f64> {
    let d = &body.modal;
    let n = d.modes();
    let p = &body.mass;
    let s = p.first_moment();
    let om = Vector3::new(w[0], w[1], w[2]);
    let v = Vector3::new(w[3], w[4], w[5]);
    let sigma = w.rows(6, n);
    let mut rot = om * s.dot(&v) - v * s.dot(&om) + om.cross(&(p.inertia_origin * om));
    for k in 0..n {
        rot += (om * d.r_dot_phi(k) - d.phi_r[k] * om) * sigma[k];
    }
    let trans = om.cross(&(v * p.mass + om.cross(&s) + &d.phi * sigma));
    let mut out = DVector::zeros(6 + n);
    out.rows_mut(0, 3).copy_from(&rot);
    out.rows_mut(3, 3).copy_from(&trans);
    let wv = om.cross(&v);
    for k in 0..n {
        let mut e =
            d.phi.column(k).dot(&wv) + om.dot(&(d.phi_r[k] * om)) - om.norm_squared() * d.r_dot_phi(k);
        for i in 0..n {
            e += om.dot(&d.phi_cross_phi(i, k)) * sigma[i];
        }
        out[6 + k] = e;
    }
    out
}

/// Generalized gravity force in w: ∫ Bᵀ g dm = (S × g, m g, Φᵀ g), with g
/// in body axes.
pub fn gravity(body: &Body, g: &Vector3<f64>) -> DVector<f64> {
    let n = body.modal.modes();
    let mut out = DVector::zeros(6 + n);
    out.rows_mut(0, 3).copy_from(&body.mass.first_moment().cross(g));
    out.rows_mut(3, 3).copy_from(&(g * body.mass.mass));
    out.rows_mut(6, n).copy_from(&(body.modal.phi.transpose() * g));
    out
}

/// The body mass matrix at modal coordinates `q`: M'(q) in w' on exact
/// kinematics, the constant one of Eqs. 12–13 (`constant`) in w otherwise.
pub fn mass_matrix<T: Scalar>(body: &Body, prepared: &crate::prepared::PBody<T>, q: &[T]) -> DMatrix<T> {
    match Deformed::new(body, q) {
        Some(d) => d.mass_matrix(body),
        None => prepared.mass_matrix.clone(),
    }
}

/// A body in exact floating-frame kinematics (Eq. 1), in its customary
/// speeds w' = (ω, v^O, q̇): v^P = v^O + ω × s + φq̇ with s = r + φq, the
/// deformed position. Everything depends on q through the deformed
/// moments, computed here from the modal integrals.
pub struct Deformed<T: Scalar> {
    /// S(q) = S + Φq.
    pub first_moment: Vector3<T>,
    /// I(q) = ∫s̃ᵀs̃ dm about O.
    pub inertia: Matrix3<T>,
    /// F_k = ∫φ_k sᵀ dm = ∫φ_k rᵀ dm + Σ_i q_i ∫φ_k φ_iᵀ dm.
    pub f: Vec<Matrix3<T>>,
    /// Column i: ∫s̃φ_i dm = ∫r̃φ_i dm + Σ_k q_k ∫φ_k × φ_i dm.
    pub coupling: Matrix3xX<T>,
    /// ∂S/∂q = Φ − Σ_b e_b (U_b q)ᵀ, the rate map of ∫s dm (3 × n).
    pub phi_eff: Matrix3xX<T>,
    /// U_b and e_b of each beam's shortening.
    shortening: Vec<(Vector3<T>, DMatrix<T>)>,
    /// ∫φ_k × φ_i dm at [k][i].
    cross: Vec<Vec<Vector3<T>>>,
}

impl<T: Scalar> Deformed<T> {
    /// At modal coordinates `q`; `None` for bodies on the paper's efficient
    /// kinematics (no second moments ∫φφᵀ dm).
    pub fn new(body: &Body, q: &[T]) -> Option<Self> {
        let d = &body.modal;
        let pp = d.phi_phi.as_ref().filter(|_| body.exact_kinematics())?;
        let n = d.modes();
        let m3 = |m: &Matrix3<f64>| m.map(c::<T>);
        let mut first_moment = body.mass.first_moment().map(c::<T>);
        let mut coupling = d.r_cross_phi.map(c::<T>);
        let cross: Vec<Vec<Vector3<T>>> = (0..n)
            .map(|k| (0..n).map(|i| d.phi_cross_phi(k, i).map(c::<T>)).collect())
            .collect();
        let mut f: Vec<Matrix3<T>> = d.phi_r.iter().map(m3).collect();
        // D = J(q) − J(0) of J = ∫ssᵀ dm: Σ q_k (F⁰_k + F⁰_kᵀ) + Σ q_k q_i C_ki.
        let mut dj = Matrix3::zeros();
        for k in 0..n {
            first_moment += d.phi.column(k).map(c::<T>) * q[k];
            dj += (f[k] + f[k].transpose()) * q[k];
            for i in 0..n {
                let cki = m3(&pp[k * n + i]);
                dj += cki * (q[k] * q[i]);
                f[k] += cki * q[i];
                let mut col = coupling.column_mut(i);
                col += cross[k][i] * q[k];
            }
        }
        // The beams' shortening (model::modal::Shortening): S += −½ qᵀUq e,
        // ∫ssᵀ dm += −qᵀLq eeᵀ, F_k += −(Lq)_k eeᵀ, ∂S/∂q −= e (Uq)ᵀ.
        let qv = DVector::from_column_slice(q);
        let mut phi_eff = d.phi.map(c::<T>);
        let mut shortening = Vec::new();
        for sh in d.shortening.iter().filter(|_| body.shortening()) {
            let e = sh.axis.map(c::<T>);
            let (u, l) = (sh.uniform.map(c::<T>), sh.linear.map(c::<T>));
            let (uq, lq) = (&u * &qv, &l * &qv);
            let eet = e * e.transpose();
            first_moment -= e * (qv.dot(&uq) * c::<T>(0.5));
            dj -= eet * qv.dot(&lq);
            for k in 0..n {
                f[k] -= eet * lq[k];
            }
            phi_eff -= e * uq.transpose();
            shortening.push((e, u));
        }
        let inertia = body.mass.inertia_origin.map(c::<T>) + Matrix3::identity() * dj.trace() - dj;
        Some(Deformed {
            first_moment,
            inertia,
            f,
            coupling,
            phi_eff,
            shortening,
            cross,
        })
    }

    /// M'(q) = [[I(q), S̃(q), ∫s̃φ], [S̃ᵀ, m1, ∂S/∂q], [·ᵀ, ·ᵀ, E]] in w'.
    pub fn mass_matrix(&self, body: &Body) -> DMatrix<T> {
        let n = body.modal.modes();
        let mut mb = flexloop_model::modal::body_mass_matrix(&body.mass, &body.modal).map(c::<T>);
        let s = self.first_moment.cross_matrix();
        mb.view_mut((0, 0), (3, 3)).copy_from(&self.inertia);
        mb.view_mut((0, 3), (3, 3)).copy_from(&s);
        mb.view_mut((3, 0), (3, 3)).copy_from(&s.transpose());
        mb.view_mut((0, 6), (3, n)).copy_from(&self.coupling);
        mb.view_mut((6, 0), (n, 3)).copy_from(&self.coupling.transpose());
        mb.view_mut((3, 6), (3, n)).copy_from(&self.phi_eff);
        mb.view_mut((6, 3), (n, 3)).copy_from(&self.phi_eff.transpose());
        mb
    }

    /// g'(w') = ∫B'ᵀ(ω × v + ω × (ω × s) + 2ω × ṡ + s̈|_{ν̇=0}) dm, the
    /// velocity-product part of Eq. 9 (d/dt s = φq̇ in the body adds one
    /// ω × ṡ; the shortening's rate map Φ_eff = ∂S/∂q changes at the rate
    /// −Σ e_b (U_b ν)ᵀ), with ν = q̇:
    /// - rotation: S × (ω × v) + ω × Iω + 2Σν_k [ω tr F_k − F_k ω]
    /// - translation: ω × (m v + ω × S + 2Φ_eff ν) − Σ_b e_b νᵀU_bν
    /// - mode k: Φ_eff,k·(ω × v) + ωᵀF_kω − |ω|² tr F_k + 2ω·Σ_i ν_i ∫φ_i × φ_k dm
    ///
    /// (the Boltzmann–Hamel equations of T = ½w'ᵀM'(q)w', to second order
    /// in the shortening).
    pub fn gyroscopic(&self, body: &Body, w: &DVector<T>) -> DVector<T> {
        let d = &body.modal;
        let n = d.modes();
        let (om, v) = (
            w.fixed_rows::<3>(0).into_owned(),
            w.fixed_rows::<3>(3).into_owned(),
        );
        let nu = w.rows(6, n);
        let two = c::<T>(2.0);
        let s = self.first_moment;
        let mut rot = s.cross(&om.cross(&v)) + om.cross(&(self.inertia * om));
        for k in 0..n {
            rot += (om * self.f[k].trace() - self.f[k] * om) * (nu[k] * two);
        }
        let phi = &self.phi_eff;
        let mut trans = om.cross(&(v * c::<T>(body.mass.mass) + om.cross(&s) + phi * nu * two));
        for (e, u) in &self.shortening {
            trans -= e * (u * nu).dot(&nu);
        }
        let mut out = DVector::zeros(6 + n);
        out.rows_mut(0, 3).copy_from(&rot);
        out.rows_mut(3, 3).copy_from(&trans);
        let wv = om.cross(&v);
        for k in 0..n {
            let mut e =
                phi.column(k).dot(&wv) + om.dot(&(self.f[k] * om)) - om.norm_squared() * self.f[k].trace();
            for i in 0..n {
                e += om.dot(&self.cross[i][k]) * nu[i] * two;
            }
            out[6 + k] = e;
        }
        out
    }

    /// Generalized gravity force in w': (S(q) × g, m g, Φ_effᵀ g), body axes.
    pub fn gravity(&self, body: &Body, g: &Vector3<T>) -> DVector<T> {
        let n = body.modal.modes();
        let mut out = DVector::zeros(6 + n);
        out.rows_mut(0, 3).copy_from(&self.first_moment.cross(g));
        out.rows_mut(3, 3).copy_from(&(g * c::<T>(body.mass.mass)));
        out.rows_mut(6, n).copy_from(&(self.phi_eff.transpose() * g));
        out
    }
}
