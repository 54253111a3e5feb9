//! The single-body terms of Kane's equations (paper Sec. II) in the body's
//! own speeds w = (ω, v^O, σ): inertia forces −M_b ẇ − g(w) and gravity.

use flexloop_model::Body;
use nalgebra::{DVector, Vector3};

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
