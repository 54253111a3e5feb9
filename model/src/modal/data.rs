use super::symmetric_eigen;
use crate::mechanism::MassProperties;
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// Modal data of one flexible body with n modes (paper Sec. II), body axes,
/// integrals over the undeformed body about its origin O.
///
/// These are exactly the quantities the single-body equations need: the
/// constant mass-matrix blocks M₂ = [∫r̃φ dm; ∫φ dm] (Eq. 13) and E (Eq. 7),
/// G_q of Eq. 8 from ∫φ_k × φ_i dm, the remainder terms from ∫φ_k rᵀ dm
/// (whose trace is ∫r·φ_k dm), and the elastic and damping forces of
/// Eqs. 16–20 from K and C. Eq. 20 is written for mass-normalized modes
/// (E = I, K = diag ω², C = diag 2ζω); here K and C are general, which is
/// what Eq. 16 gives for P = ½qᵀKq and D = ½q̇ᵀCq̇.
///
/// With the second moments ∫φ_k φ_iᵀ dm (`phi_phi`) a body can run the
/// exact floating-frame kinematics v^P = v^O + ω × (r + φq) + φq̇ (Eq. 1)
/// in the efficient speeds of Eq. 7, and with the beams' `shortening` their
/// geometric stiffness (see [`ModalData::has_second_moments`]).
///
/// The inertia-load-dependent geometric stiffness K_g of Eq. 17 is not
/// modelled yet; it will join K here as a set of load-case matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalData {
    /// E = ∫φᵀφ dm, n×n, symmetric positive definite.
    pub modal_mass: DMatrix<f64>,
    /// Modal stiffness K, n×n, symmetric positive semidefinite.
    pub stiffness: DMatrix<f64>,
    /// Modal damping C, n×n, symmetric positive semidefinite.
    pub damping: DMatrix<f64>,
    /// ∫φ dm, 3×n.
    pub phi: Matrix3xX<f64>,
    /// ∫r̃φ dm, 3×n.
    pub r_cross_phi: Matrix3xX<f64>,
    /// Component c of ∫φ_k × φ_i dm at `phi_cross_phi[c][(k, i)]`, so that
    /// column c of G_q (Eq. 8) is `phi_cross_phi[c].transpose() * q`.
    pub phi_cross_phi: [DMatrix<f64>; 3],
    /// ∫φ_k rᵀ dm for each mode k.
    pub phi_r: Vec<Matrix3<f64>>,
    /// ∫φ_k φ_iᵀ dm at `[k * n + i]`: the second moment of the mode
    /// shapes (its trace is E_ki, its antisymmetric part ∫φ_k × φ_i dm).
    /// `None` for modal files that do not carry it.
    pub phi_phi: Option<Vec<Matrix3<f64>>>,
    /// The axial shortening of each beam (beam bodies and the modal files
    /// `flexloop modal beam` writes).
    pub shortening: Vec<super::Shortening>,
    /// Optional description of each mode (e.g. "bending-y 1").
    pub labels: Vec<String>,
}

impl ModalData {
    /// No modes: a rigid body.
    pub fn rigid() -> Self {
        let empty = || DMatrix::zeros(0, 0);
        ModalData {
            modal_mass: empty(),
            stiffness: empty(),
            damping: empty(),
            phi: Matrix3xX::zeros(0),
            r_cross_phi: Matrix3xX::zeros(0),
            phi_cross_phi: [empty(), empty(), empty()],
            phi_r: Vec::new(),
            phi_phi: Some(Vec::new()),
            shortening: Vec::new(),
            labels: Vec::new(),
        }
    }

    /// Whether the data allow the exact floating-frame kinematics (Eq. 1,
    /// [`Kinematics::Exact`](crate::Kinematics)): v^P = v^O + ω × (r + φq) +
    /// φq̇ with q̇ = σ − E⁻¹G_q ω (Eq. 7). The paper's Eq. 5 takes
    /// v^P = v^O + ω × r + φσ instead, exact only when ω × φ_k lies in the
    /// span of the modes; the difference, the part of ω × φq orthogonal to
    /// the modes, is first order in q (the gravity moment of the deflected
    /// mass, the centrifugal softening of modes). It needs `phi_phi`.
    pub fn has_second_moments(&self) -> bool {
        self.phi_phi.is_some()
    }

    /// The share of the fields ω × φ_k (ω along each body axis, every mode)
    /// that lies outside the span of the modes, mass-weighted:
    /// Σ‖(1 − P)(e_a × φ_k)‖² / Σ‖e_a × φ_k‖² with P the mass-orthogonal
    /// projection onto the modes. The paper's kinematics (Eq. 5) drop
    /// exactly this part of ω × φq. From ‖e_a × φ_k‖² = E_kk − (C_kk)_aa
    /// and the projection coefficients ∫φ_i·(e_a × φ_k) dm = (∫φ_k × φ_i dm)_a;
    /// `None` without the second moments C = ∫φφᵀ dm or without modes.
    pub fn rotation_outside_span(&self) -> Option<f64> {
        let n = self.modes();
        let pp = self.phi_phi.as_ref().filter(|_| n > 0)?;
        let chol = self.modal_mass.clone().cholesky()?;
        let (mut outside, mut total) = (0.0, 0.0);
        for a in 0..3 {
            for k in 0..n {
                let norm = self.modal_mass[(k, k)] - pp[k * n + k][(a, a)];
                let c = nalgebra::DVector::from_fn(n, |i, _| self.phi_cross_phi[a][(k, i)]);
                let inside = c.dot(&chol.solve(&c));
                total += norm;
                outside += (norm - inside).max(0.0);
            }
        }
        (total > 0.0).then(|| outside / total)
    }

    pub fn modes(&self) -> usize {
        self.modal_mass.nrows()
    }

    /// ∫φ_k × φ_i dm.
    pub fn phi_cross_phi(&self, k: usize, i: usize) -> Vector3<f64> {
        Vector3::from_fn(|c, _| self.phi_cross_phi[c][(k, i)])
    }

    /// ∫r·φ_k dm, the trace of ∫φ_k rᵀ dm.
    pub fn r_dot_phi(&self, k: usize) -> f64 {
        self.phi_r[k].trace()
    }

    /// Each mode's own natural frequency √(K_kk/E_kk) (rad/s), in mode
    /// order, when the modes are decoupled (E and K diagonal to 1e-9, as
    /// FE modes are); `None` otherwise.
    pub fn mode_frequencies(&self) -> Option<Vec<f64>> {
        let n = self.modes();
        let diagonal = |m: &DMatrix<f64>| {
            (0..n).all(|i| {
                (0..n).all(|j| i == j || m[(i, j)].abs() <= 1e-9 * (m[(i, i)] * m[(j, j)]).abs().sqrt())
            })
        };
        (diagonal(&self.modal_mass) && diagonal(&self.stiffness)).then(|| {
            (0..n)
                .map(|k| (self.stiffness[(k, k)] / self.modal_mass[(k, k)]).max(0.0).sqrt())
                .collect()
        })
    }

    /// Undamped natural frequencies (rad/s), ascending: √ of the eigenvalues
    /// of K x = ω² E x. Empty when E is not positive definite or
    /// the matrices are not finite.
    pub fn natural_frequencies(&self) -> Vec<f64> {
        let Some(chol) = self.modal_mass.clone().cholesky() else {
            return Vec::new();
        };
        // L⁻¹ K L⁻ᵀ has the same eigenvalues as E⁻¹K and is symmetric.
        let l = chol.l();
        let Some(l_inv) = l.try_inverse() else {
            return Vec::new();
        };
        let a = &l_inv * &self.stiffness * l_inv.transpose();
        let Some(eig) = symmetric_eigen((&a + a.transpose()) * 0.5) else {
            return Vec::new();
        };
        let mut w: Vec<f64> = eig.eigenvalues.iter().map(|l| l.max(0.0).sqrt()).collect();
        w.sort_by(f64::total_cmp);
        w
    }
}

/// The constant mass matrix of one body in its own speeds (ω, v^O, σ)
/// (Eqs. 12–13): [[I_O, S̃, ∫r̃φ], [S̃ᵀ, m1, ∫φ], [·ᵀ, ·ᵀ, E]], from the
/// kinetic energy ½∫|v^O + ω × r + φσ|² dm.
pub fn body_mass_matrix(mass: &MassProperties, modal: &ModalData) -> DMatrix<f64> {
    let n = modal.modes();
    let s = mass.first_moment().cross_matrix();
    let mut mb = DMatrix::zeros(6 + n, 6 + n);
    mb.view_mut((0, 0), (3, 3)).copy_from(&mass.inertia_origin);
    mb.view_mut((0, 3), (3, 3)).copy_from(&s);
    mb.view_mut((3, 0), (3, 3)).copy_from(&s.transpose());
    mb.view_mut((3, 3), (3, 3))
        .copy_from(&(Matrix3::identity() * mass.mass));
    mb.view_mut((0, 6), (3, n)).copy_from(&modal.r_cross_phi);
    mb.view_mut((6, 0), (n, 3))
        .copy_from(&modal.r_cross_phi.transpose());
    mb.view_mut((3, 6), (3, n)).copy_from(&modal.phi);
    mb.view_mut((6, 3), (n, 3)).copy_from(&modal.phi.transpose());
    mb.view_mut((6, 6), (n, n)).copy_from(&modal.modal_mass);
    mb
}
