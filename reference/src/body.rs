//! The single-body terms of Kane's equations (paper Sec. II): inertia
//! forces −M_b ẇ − g(w) and gravity, from the body's moments ([`Moments`]):
//! in its efficient speeds w = (ω, v^O, σ) on the paper's kinematics
//! (Eq. 5), where the moments are the constant ones of the undeformed
//! body, and in its customary speeds w' = (ω, v^O, q̇) on the exact ones
//! (Eq. 1), where they are those of the deformed body. The generated solver
//! writes the exact kinematics in efficient speeds instead: the two meet
//! only in the results.

use crate::scalar::{Scalar, c};
use flexloop_model::Body;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, Vector3};

/// A body's moments in the speeds its kinematics use. On exact kinematics
/// (Eq. 1) v^P = v^O + ω × s + φq̇ with s = r + φq (plus the beams'
/// shortening with geometric stiffness), and every moment is that of the
/// deformed body; on the paper's (Eq. 5) v^P = v^O + ω × r + φσ, the same
/// formulas at q = 0, with the σ-linear velocity products counted once
/// instead of twice (r and φ do not move in the body).
pub struct Moments<T: Scalar> {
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
    /// 2 on exact kinematics (d/dt s = φq̇ in the body adds a second
    /// ω × φq̇), 1 on the paper's.
    coriolis: T,
}

impl<T: Scalar> Moments<T> {
    /// At modal coordinates `q` (unused on the paper's kinematics).
    pub fn new(body: &Body, q: &[T]) -> Self {
        let d = &body.modal;
        let exact = d.phi_phi.as_ref().filter(|_| body.exact_kinematics());
        let n = d.modes();
        let m3 = |m: &Matrix3<f64>| m.map(c::<T>);
        let mut first_moment = body.mass.first_moment().map(c::<T>);
        let mut coupling = d.r_cross_phi.map(c::<T>);
        let cross: Vec<Vec<Vector3<T>>> = (0..n)
            .map(|k| (0..n).map(|i| d.phi_cross_phi(k, i).map(c::<T>)).collect())
            .collect();
        let mut f: Vec<Matrix3<T>> = d.phi_r.iter().map(m3).collect();
        let mut phi_eff = d.phi.map(c::<T>);
        let mut shortening = Vec::new();
        // D = J(q) − J(0) of J = ∫ssᵀ dm: Σ q_k (F⁰_k + F⁰_kᵀ) + Σ q_k q_i C_ki.
        let mut dj = Matrix3::zeros();
        if let Some(pp) = exact {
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
        }
        let inertia = body.mass.inertia_origin.map(c::<T>) + Matrix3::identity() * dj.trace() - dj;
        Moments {
            first_moment,
            inertia,
            f,
            coupling,
            phi_eff,
            shortening,
            cross,
            coriolis: c(if exact.is_some() { 2.0 } else { 1.0 }),
        }
    }

    /// M'(q) = [[I(q), S̃(q), ∫s̃φ], [S̃ᵀ, m1, ∂S/∂q], [·ᵀ, ·ᵀ, E]] in w'
    /// (at q = 0: the constant matrix of Eqs. 12–13).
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
    /// −Σ e_b (U_b ν)ᵀ), with ν = q̇ (σ and the factor 2 → 1 on the paper's
    /// kinematics, where g = ∫Bᵀ(ω × v^P) dm):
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
        let two = self.coriolis;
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

    /// Generalized gravity force: (S(q) × g, m g, Φ_effᵀ g), body axes.
    pub fn gravity(&self, body: &Body, g: &Vector3<T>) -> DVector<T> {
        let n = body.modal.modes();
        let mut out = DVector::zeros(6 + n);
        out.rows_mut(0, 3).copy_from(&self.first_moment.cross(g));
        out.rows_mut(3, 3).copy_from(&(g * c::<T>(body.mass.mass)));
        out.rows_mut(6, n).copy_from(&(self.phi_eff.transpose() * g));
        out
    }
}
