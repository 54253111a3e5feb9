//! The axial shortening of a bending beam, to second order: the geometric
//! stiffness of axial inertial loads (paper Eq. 17's K_g, as the
//! foreshortening of [19]).
//!
//! A beam clamped at O along the axis e bends with transverse slopes
//! φ'(x) q; its section at station x then moves along the axis by
//! −½ qᵀ P(x) q, P(x) = ∫₀ˣ φ'ᵀφ' dξ. Carried into the deformed moments
//! of the body (first moment S(q) += −½ qᵀU q e, second moment
//! ∫ssᵀ dm += −qᵀL q eeᵀ) and the nodes on the beam, the shortening puts
//! into the kinetic and potential energy, at second order, exactly the
//! terms that the axial loads on the beam do: gravity and base
//! acceleration along e (load per mass uniform: U = ∫ N_u φ'ᵀφ' dx,
//! N_u(x) = ∫ₓᴸ ρA dξ), rotation about axes across e (centrifugal load
//! growing with x: L = ∫ N_l φ'ᵀφ' dx, N_l(x) = ∫ₓᴸ ρA ξ dξ), and the
//! tension that outboard bodies pull on the tip through their joints.
//! Lateral loads' bending moments, the sections' rotary inertia and
//! torsion–bending coupling do not enter (higher order for slender beams).

use nalgebra::{DMatrix, Vector3};

/// The shortening integrals of one beam, in the body's mode indexing.
#[derive(Debug, Clone, PartialEq)]
pub struct Shortening {
    /// The beam axis e (body axes).
    pub axis: Vector3<f64>,
    /// U = ∫ρA P(x) dx, n×n symmetric.
    pub uniform: DMatrix<f64>,
    /// L = ∫ρA x P(x) dx, n×n symmetric.
    pub linear: DMatrix<f64>,
}

/// A node's shortening: it moves by −½ qᵀ P q along `axis`.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeShortening {
    pub axis: Vector3<f64>,
    /// P(x_Q) = ∫₀^{x_Q} φ'ᵀφ' dξ, n×n symmetric.
    pub slopes: DMatrix<f64>,
}
