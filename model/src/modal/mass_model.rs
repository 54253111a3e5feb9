use super::ModalData;
use crate::mechanism::MassProperties;
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// One rigid piece of a body's discrete mass model. In mode k it translates
/// by `translation[k]` (u_k) and rotates by the small angle `rotation[k]`
/// (θ_k), so a particle at `center + ρ` is displaced by u_k + θ_k × ρ.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    pub mass: f64,
    /// Undeformed position of the slice's center of mass from O.
    pub center: Vector3<f64>,
    /// Inertia about the slice's own center of mass.
    pub inertia: Matrix3<f64>,
    /// u_k, 3×n.
    pub translation: Matrix3xX<f64>,
    /// θ_k, 3×n.
    pub rotation: Matrix3xX<f64>,
}

impl Slice {
    /// ∫ρρᵀ dm about the slice center: ½ tr(J) I − J.
    pub fn second_moment(&self) -> Matrix3<f64> {
        Matrix3::identity() * (0.5 * self.inertia.trace()) - self.inertia
    }
}

/// The single discrete mass model of a body. Every rigid and modal integral
/// is a sum over its slices, so all of them are mutually consistent.
#[derive(Debug, Clone, PartialEq)]
pub struct MassModel {
    pub modes: usize,
    pub slices: Vec<Slice>,
}

impl MassModel {
    /// m, center of mass and inertia about O.
    pub fn mass_properties(&self) -> MassProperties {
        let mut mass = 0.0;
        let mut first = Vector3::zeros();
        let mut inertia = Matrix3::zeros();
        for s in &self.slices {
            mass += s.mass;
            first += s.center * s.mass;
            inertia += s.inertia + crate::mechanism::steiner(s.mass, &s.center);
        }
        MassProperties {
            mass,
            center_of_mass: first / mass,
            inertia_origin: inertia,
        }
    }

    /// The modal integrals of [`ModalData`], with the given stiffness, damping and labels.
    ///
    /// Per slice (mass m, center c, inertia J, second moment K = ∫ρρᵀ dm):
    /// E_ik = m u_i·u_k + θ_iᵀJθ_k; ∫φ_k dm = m u_k; ∫r̃φ_k dm = m c×u_k + Jθ_k;
    /// ∫φ_k×φ_i dm = m u_k×u_i + K(θ_k×θ_i); ∫φ_k rᵀ dm = m u_k cᵀ + θ̃_k K;
    /// ∫φ_k φ_iᵀ dm = m u_k u_iᵀ + θ̃_k K θ̃_iᵀ.
    pub fn modal_data(
        &self,
        stiffness: DMatrix<f64>,
        damping: DMatrix<f64>,
        labels: Vec<String>,
    ) -> ModalData {
        let n = self.modes;
        let mut e = DMatrix::zeros(n, n);
        let mut phi = Matrix3xX::zeros(n);
        let mut r_cross_phi = Matrix3xX::zeros(n);
        let mut cross = [DMatrix::zeros(n, n), DMatrix::zeros(n, n), DMatrix::zeros(n, n)];
        let mut phi_r = vec![Matrix3::zeros(); n];
        let mut phi_phi = vec![Matrix3::zeros(); n * n];
        for s in &self.slices {
            let k_rho = s.second_moment();
            let jt = s.inertia * &s.rotation;
            for k in 0..n {
                let (uk, tk) = (s.translation.column(k), s.rotation.column(k));
                phi.column_mut(k).axpy(s.mass, &uk, 1.0);
                let mut rk = r_cross_phi.column_mut(k);
                rk += s.center.cross(&uk) * s.mass + jt.column(k);
                phi_r[k] += uk * s.center.transpose() * s.mass + tk.cross_matrix() * k_rho;
                for i in 0..n {
                    let (ui, ti) = (s.translation.column(i), s.rotation.column(i));
                    e[(i, k)] += s.mass * ui.dot(&uk) + ti.dot(&jt.column(k));
                    phi_phi[k * n + i] += uk * ui.transpose() * s.mass
                        + tk.cross_matrix() * k_rho * ti.cross_matrix().transpose();
                    let c = uk.cross(&ui) * s.mass + k_rho * tk.cross(&ti);
                    for (axis, m) in cross.iter_mut().enumerate() {
                        m[(k, i)] += c[axis];
                    }
                }
            }
        }
        ModalData {
            modal_mass: e,
            stiffness,
            damping,
            phi,
            r_cross_phi,
            phi_cross_phi: cross,
            phi_r,
            phi_phi: Some(phi_phi),
            shortening: Vec::new(),
            labels,
        }
    }
}
