//! Eliminating one block of a 2×2 block system [[M₁₁, M₁₂], [M₂₁, M₂₂]]:
//! the Schur complement M₁₁ − M₁₂M₂₂⁻¹M₂₁, right-hand sides reduced the
//! same way, and the eliminated unknowns back from the kept ones. The
//! backward pass eliminates the modes this way (𝕄₂₂, Eqs. 53–56) and then
//! the free joint speeds (ν = R_fᵀM̂R_f, Eqs. 57–64).
//!
//! Symmetric systems (M₁₂ = M₂₁ᵀ) use M₂₂ = LDLᵀ: the complement is
//! M₁₁ − YᵀD⁻¹Y with Y = L⁻¹M₂₁, symmetric node for node, and no inverse
//! is formed. Unsymmetric ones (a prescribed rotation below) invert M₂₂
//! by a runtime LU call.

use crate::ir::{DenseLdl, Ldl, Mat, linalg, with};
use flexloop_runtime::SolverError;

enum Kind {
    Symmetric {
        f: Ldl,
        y: Mat,
    },
    /// Symmetric, by the dense kernels: a large block of computed entries.
    Dense {
        f: DenseLdl,
        y: Mat,
    },
    General {
        k: Mat,
        t: Mat,
    },
}

/// In compact builds, blocks of at least this order with at least 3/4 of
/// their entries computed (a body's modes coupled by its children) go to
/// the dense kernels; smaller or mostly constant ones stay scalar, where
/// entry-wise structure pays.
const DENSE_ORDER: usize = 4;

/// Whether `m22` is eliminated by the dense kernels.
fn dense(m22: &Mat) -> bool {
    let computed = with(|g| m22.ids().iter().filter(|&&x| !g.op(x).is_constant()).count());
    m22.rows() >= DENSE_ORDER && with(|g| g.specialize && g.compact) && 4 * computed >= 3 * m22.ids().len()
}

pub struct Schur {
    kind: Kind,
    m21: Mat,
}

impl Schur {
    /// Prepares the elimination of M₂₂; the solver fails with
    /// `SingularMassMatrix` when M₂₂ is not positive definite (or singular).
    /// Its factors are named `<owner>_<role>_…` (`eq` cites their equation).
    pub fn new(
        m22: &Mat,
        m12: &Mat,
        m21: &Mat,
        symmetric: bool,
        (owner, role, eq): (&str, &str, &str),
    ) -> Schur {
        let failure = SolverError::SingularMassMatrix;
        let kind = if symmetric && dense(m22) {
            let f = DenseLdl::new(m22);
            let f = DenseLdl {
                l: f.l.name(owner, &format!("{role}_l"), eq),
                d_inv: f.d_inv.name(owner, &format!("{role}_pivot_inv"), eq),
            };
            let y = f.forward(m21).name(owner, &format!("{role}_y"), eq);
            Kind::Dense { f, y }
        } else if symmetric {
            let mut f = Ldl::new(m22, failure);
            f.l = f.l.name(owner, &format!("{role}_l"), eq);
            f.d_inv = f.d_inv.name(owner, &format!("{role}_pivot_inv"), eq);
            let y = f.forward(m21).name(owner, &format!("{role}_y"), eq);
            Kind::Symmetric { f, y }
        } else {
            let k = linalg::inverse(m22, failure).name(owner, &format!("{role}_inv"), eq);
            let t = (m12 * &k).name(owner, &format!("{role}_t"), eq);
            Kind::General { k, t }
        };
        Schur {
            kind,
            m21: m21.clone(),
        }
    }

    /// M₁₁ − M₁₂M₂₂⁻¹M₂₁.
    pub fn complement(&self, m11: &Mat) -> Mat {
        match &self.kind {
            Kind::Symmetric { f, y } => m11 - f.inverse_congruence(y),
            Kind::Dense { f, y } => m11 - f.inverse_congruence(y),
            Kind::General { t, .. } => m11 - t * &self.m21,
        }
    }

    /// A right-hand side x₂ of the eliminated rows in the form the other
    /// methods take (L⁻¹x₂, or x₂ itself); linear in x₂.
    pub fn prepare(&self, x2: &Mat) -> Mat {
        match &self.kind {
            Kind::Symmetric { f, .. } => f.forward(x2),
            Kind::Dense { f, .. } => f.forward(x2),
            Kind::General { .. } => x2.clone(),
        }
    }

    /// x₁ − M₁₂M₂₂⁻¹x₂ for a prepared x₂.
    pub fn reduce(&self, x1: &Mat, prepared: &Mat) -> Mat {
        match &self.kind {
            Kind::Symmetric { f, y } => x1 - y.t() * f.scale(prepared),
            Kind::Dense { f, y } => x1 - f.product(y, prepared),
            Kind::General { t, .. } => x1 - t * prepared,
        }
    }

    /// M₂₂⁻¹(x₂ − M₂₁v) for a prepared x₂: the eliminated unknowns once
    /// the kept ones v are known.
    pub fn back(&self, prepared: &Mat, v: &Mat) -> Mat {
        match &self.kind {
            Kind::Symmetric { f, y } => f.backward(&f.scale(&(prepared - y * v))),
            Kind::Dense { f, y } => f.back(prepared, y, v),
            Kind::General { k, .. } => k * &(prepared - &self.m21 * v),
        }
    }
}
