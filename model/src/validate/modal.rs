//! Given modal data (inline `[body.modal]` or a modal file).

use super::body::node_name;
use super::check::{Checker, Definiteness};
use crate::mechanism::{MassProperties, Node, steiner};
use crate::modal::{ModalData, NodeShortening, Shortening, body_mass_matrix};
use crate::schema::RawModal;
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};
use toml::Spanned;

/// Largest mode count accepted in given modal data.
pub const MAX_MODES: usize = 500;

/// Checks dimensions, symmetry and definiteness, and builds the body's
/// mass properties, modal data and nodes.
pub fn modal_data(ck: &mut Checker, m: &Spanned<RawModal>) -> Option<(MassProperties, ModalData, Vec<Node>)> {
    let raw = m.get_ref();
    let n = ck.count(&raw.modes, "modes", 0, MAX_MODES)?;
    let mass = ck
        .positive(&raw.mass, "mass")
        .filter(|m| ck.mass_property(raw.mass.span(), &[*m], "mass"));
    let com = ck
        .vector(&raw.center_of_mass, "center_of_mass")
        .filter(|c| ck.mass_property(raw.center_of_mass.span(), c.as_slice(), "center_of_mass"));
    let io = ck
        .matrix(&raw.inertia_origin, "inertia_origin")
        .filter(|m| ck.mass_property(raw.inertia_origin.span(), m.as_slice(), "inertia_origin"));
    let props = match (mass, com, io) {
        (Some(mass), Some(c), Some(io)) => {
            let p = MassProperties {
                mass,
                center_of_mass: c,
                inertia_origin: (io + io.transpose()) * 0.5,
            };
            // A real body's inertia about its center of mass is positive definite
            // and obeys the triangle inequality; checking it catches I about the
            // wrong point. (The symmetry of I_O is checked with it.)
            let what = "inertia about the center of mass (from inertia_origin)";
            ck.inertia(raw.inertia_origin.span(), io - steiner(mass, &c), what)
                .map(|_| p)
        }
        _ => None,
    };
    let e = ck
        .rows(&raw.modal_mass, "modal_mass", n, n)
        .and_then(|e| ck.symmetric(raw.modal_mass.span(), e, "modal_mass", Definiteness::Positive));
    let (k, c) = stiffness_and_damping(ck, raw, n, e.as_ref());
    let phi = ck.rows(&raw.phi_dm, "phi_dm", 3, n).map(to3xn);
    let rphi = ck.rows(&raw.r_cross_phi_dm, "r_cross_phi_dm", 3, n).map(to3xn);
    let cross = cross_integrals(ck, raw, n);
    let phi_r = phi_r(ck, raw, n);
    let phi_phi = match &raw.phi_phi_dm {
        Some(f) => match (&e, &cross) {
            (Some(e), Some(cross)) => second_moments(ck, f, n, e, cross).map(Some),
            _ => None,
        },
        None => Some(None),
    };
    if !raw.labels.is_empty() && raw.labels.len() != n {
        ck.error(
            raw.modes.span(),
            format!("labels has {} entries for {n} modes", raw.labels.len()),
            "give one label per mode or none",
        );
    }
    let nodes = nodes(ck, raw, n);
    let shortening: Option<Vec<Shortening>> = raw
        .shortening
        .iter()
        .map(|sh| {
            let axis = ck.unit(&sh.axis, "shortening axis");
            let u = semidefinite(ck, &sh.uniform, "shortening uniform", n);
            let l = semidefinite(ck, &sh.linear, "shortening linear", n);
            Some(Shortening {
                axis: axis?,
                uniform: u?,
                linear: l?,
            })
        })
        .collect();
    let modal = ModalData {
        modal_mass: e?,
        stiffness: k?,
        damping: c?,
        phi: phi?,
        r_cross_phi: rphi?,
        phi_cross_phi: cross?,
        phi_r: phi_r?,
        phi_phi: phi_phi?,
        shortening: shortening?,
        labels: raw.labels.clone(),
    };
    let props = props?;
    // Consistent integrals make the body's kinetic energy positive: its mass
    // matrix (Eqs. 12–13) is positive definite. Integrals from different
    // mass models, or in other units, typically break that.
    let mb = body_mass_matrix(&props, &modal);
    if mb.clone().cholesky().is_none() {
        ck.error(
            raw.modal_mass.span(),
            "the body mass matrix [[I_O, S̃, ∫r̃φ], [S̃ᵀ, m·1, ∫φ], [·ᵀ, ·ᵀ, E]] is not positive definite",
            "the modal integrals are not mutually consistent: take them all from one mass model, in SI units",
        );
        return None;
    }
    Some((props, modal, nodes?))
}

/// An n×n symmetric positive semidefinite matrix.
fn semidefinite(ck: &mut Checker, m: &Spanned<Vec<Vec<f64>>>, what: &str, n: usize) -> Option<DMatrix<f64>> {
    ck.rows(m, what, n, n)
        .and_then(|x| ck.symmetric(m.span(), x, what, Definiteness::Semi))
}

fn to3xn(m: DMatrix<f64>) -> Matrix3xX<f64> {
    Matrix3xX::from_fn(m.ncols(), |i, j| m[(i, j)])
}

/// K and C from `frequencies_hz` (+ `damping_ratios`) or from `stiffness` (+ `damping`).
fn stiffness_and_damping(
    ck: &mut Checker,
    raw: &RawModal,
    n: usize,
    e: Option<&DMatrix<f64>>,
) -> (Option<DMatrix<f64>>, Option<DMatrix<f64>>) {
    match (&raw.frequencies_hz, &raw.stiffness) {
        (Some(_), Some(k)) => {
            ck.error(
                k.span(),
                "give `frequencies_hz` or `stiffness`, not both",
                "remove one of them",
            );
            (None, None)
        }
        (None, None) => {
            ck.error(
                raw.modes.span(),
                "modal data needs `frequencies_hz` or a `stiffness` matrix",
                "add `frequencies_hz = [...]` (one per mode)",
            );
            (None, None)
        }
        (Some(f), None) => {
            ck.forbid(
                &raw.damping,
                "damping",
                "modal data given by frequencies (use damping_ratios)",
            );
            let w = ck.list(f, "frequencies_hz", n);
            if w.as_ref().is_some_and(|w| w.iter().any(|x| *x < 0.0)) {
                ck.error(
                    f.span(),
                    "frequencies_hz must not be negative",
                    "write frequencies in Hz, zero or positive",
                );
                return (None, None);
            }
            let zeta = match &raw.damping_ratios {
                Some(z) => ck.list(z, "damping_ratios", n).filter(|z| {
                    let ok = z.iter().all(|x| *x >= 0.0);
                    if !ok {
                        ck.error(
                            raw.damping_ratios.as_ref().map_or(0..0, |z| z.span()),
                            "damping_ratios must not be negative",
                            "write ratios ζ ≥ 0 (0.01 is 1 % of critical damping)",
                        );
                    }
                    ok
                }),
                None => Some(nalgebra::DVector::zeros(n)),
            };
            let (Some(w), Some(zeta), Some(e)) = (w, zeta, e) else {
                return (None, None);
            };
            let off_diagonal = (e - DMatrix::from_diagonal(&e.diagonal())).amax();
            if off_diagonal > 1e-9 * e.amax() {
                ck.error(f.span(), format!("frequencies need uncoupled modes, but modal_mass has off-diagonal entries up to {off_diagonal}"), "give the modal `stiffness` (and `damping`) matrices instead");
                return (None, None);
            }
            let omega = w * std::f64::consts::TAU;
            let k = DMatrix::from_fn(n, n, |i, j| {
                if i == j {
                    omega[i] * omega[i] * e[(i, i)]
                } else {
                    0.0
                }
            });
            let c = DMatrix::from_fn(n, n, |i, j| {
                if i == j {
                    2.0 * zeta[i] * omega[i] * e[(i, i)]
                } else {
                    0.0
                }
            });
            (Some(k), Some(c))
        }
        (None, Some(k)) => {
            ck.forbid(
                &raw.damping_ratios,
                "damping_ratios",
                "modal data given by a stiffness matrix (use damping)",
            );
            let k = ck
                .rows(k, "stiffness", n, n)
                .and_then(|m| ck.symmetric(k.span(), m, "stiffness", Definiteness::Semi));
            let c = match &raw.damping {
                Some(c) => ck
                    .rows(c, "damping", n, n)
                    .and_then(|m| ck.symmetric(c.span(), m, "damping", Definiteness::Semi)),
                None => Some(DMatrix::zeros(n, n)),
            };
            (k, c)
        }
    }
}

fn cross_integrals(ck: &mut Checker, raw: &RawModal, n: usize) -> Option<[DMatrix<f64>; 3]> {
    let f = &raw.phi_cross_phi_dm;
    let a = f.get_ref();
    if a.len() != n || a.iter().any(|row| row.len() != n) {
        ck.error(
            f.span(),
            format!("phi_cross_phi_dm must be {n}×{n} vectors [x, y, z] (modes = {n})"),
            format!("give {n} rows of {n} entries, each a vector [x, y, z]"),
        );
        return None;
    }
    let v = |k: usize, i: usize| Vector3::from(a[k][i]);
    let scale = a.iter().flatten().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !scale.is_finite() {
        ck.error(
            f.span(),
            "phi_cross_phi_dm must contain finite numbers",
            "write finite numbers",
        );
        return None;
    }
    for k in 0..n {
        for i in 0..=k {
            let err = (v(k, i) + v(i, k)).amax();
            if err > 1e-9 * scale {
                ck.error(
                    f.span(),
                    format!("phi_cross_phi_dm is not antisymmetric: entries [{k}][{i}] and [{i}][{k}] differ by more than a sign"),
                    "∫φ_k × φ_i dm = −∫φ_i × φ_k dm, and the diagonal is zero",
                );
                return None;
            }
        }
    }
    Some([0, 1, 2].map(|c| DMatrix::from_fn(n, n, |k, i| 0.5 * (a[k][i][c] - a[i][k][c]))))
}

fn phi_r(ck: &mut Checker, raw: &RawModal, n: usize) -> Option<Vec<Matrix3<f64>>> {
    let f = &raw.phi_r_dm;
    let a = f.get_ref();
    if a.len() != n {
        ck.error(
            f.span(),
            format!(
                "phi_r_dm must hold {n} 3×3 matrices (modes = {n}), found {}",
                a.len()
            ),
            format!("give one matrix [[..], [..], [..]] per mode, {n} in all"),
        );
        return None;
    }
    let out: Vec<Matrix3<f64>> = a.iter().map(|m| Matrix3::from_fn(|i, j| m[i][j])).collect();
    if out.iter().any(|m| m.iter().any(|x| !x.is_finite())) {
        ck.error(
            f.span(),
            "phi_r_dm must contain finite numbers",
            "write finite numbers",
        );
        return None;
    }
    Some(out)
}

/// `phi_phi_dm`: n×n matrices C_ki = ∫φ_k φ_iᵀ dm with C_ik = C_kiᵀ, whose
/// traces are E and whose antisymmetric parts are `phi_cross_phi_dm`
/// ((φ_k × φ_i)_x = (φ_k φ_iᵀ)_yz − (φ_k φ_iᵀ)_zy): one mass model.
fn second_moments(
    ck: &mut Checker,
    f: &Spanned<crate::schema::MatrixGrid>,
    n: usize,
    e: &DMatrix<f64>,
    cross: &[DMatrix<f64>; 3],
) -> Option<Vec<Matrix3<f64>>> {
    let a = f.get_ref();
    if a.len() != n || a.iter().any(|row| row.len() != n) {
        ck.error(
            f.span(),
            format!("phi_phi_dm must be {n}×{n} matrices 3×3 (modes = {n})"),
            format!("give {n} rows of {n} entries, each a matrix [[..], [..], [..]]"),
        );
        return None;
    }
    let c: Vec<Matrix3<f64>> = a
        .iter()
        .flatten()
        .map(|m| Matrix3::from_fn(|i, j| m[i][j]))
        .collect();
    let scale = c.iter().map(|m| m.amax()).fold(0.0_f64, f64::max);
    if !scale.is_finite() {
        ck.error(
            f.span(),
            "phi_phi_dm must contain finite numbers",
            "write finite numbers",
        );
        return None;
    }
    // Rounding of FE sums is ~1e-15 relative; 1e-9 flags only integrals
    // from another mass model (or a transposed layout).
    let tol = 1e-9 * scale;
    for k in 0..n {
        for i in 0..n {
            let m = &c[k * n + i];
            let skew = nalgebra::Vector3::new(
                m[(1, 2)] - m[(2, 1)],
                m[(2, 0)] - m[(0, 2)],
                m[(0, 1)] - m[(1, 0)],
            );
            let given = nalgebra::Vector3::new(cross[0][(k, i)], cross[1][(k, i)], cross[2][(k, i)]);
            let (what, fix) = if (m - c[i * n + k].transpose()).amax() > tol {
                (
                    "entries [k][i] and [i][k] are not transposes",
                    "∫φ_k φ_iᵀ dm = (∫φ_i φ_kᵀ dm)ᵀ",
                )
            } else if (m.trace() - e[(k, i)]).abs() > tol {
                (
                    "the trace of [k][i] is not modal_mass[k][i]",
                    "tr ∫φ_k φ_iᵀ dm = ∫φ_k·φ_i dm: take both from one mass model",
                )
            } else if (skew - given).amax() > tol {
                (
                    "the antisymmetric part of [k][i] is not phi_cross_phi_dm[k][i]",
                    "take both from one mass model",
                )
            } else {
                continue;
            };
            ck.error(f.span(), format!("phi_phi_dm: {what} (k = {k}, i = {i})"), fix);
            return None;
        }
    }
    Some(c)
}

fn nodes(ck: &mut Checker, raw: &RawModal, n: usize) -> Option<Vec<Node>> {
    let mut out = vec![Node::origin(n)];
    let mut ok = true;
    for (name, node) in &raw.nodes {
        ok &= node_name(ck, name);
        let nd = node.get_ref();
        let position = ck.vector(&nd.position, "node position");
        let phi = ck.rows(&nd.phi, "node phi", 3, n).map(to3xn);
        let psi = ck.rows(&nd.psi, "node psi", 3, n).map(to3xn);
        let shortening = match &nd.shortening {
            None => Some(None),
            Some(sh) => {
                let axis = ck.unit(&sh.axis, "node shortening axis");
                let slopes = semidefinite(ck, &sh.slopes, "node shortening slopes", n);
                match (axis, slopes) {
                    (Some(axis), Some(slopes)) => Some(Some(NodeShortening { axis, slopes })),
                    _ => None,
                }
            }
        };
        match (position, phi, psi, shortening) {
            (Some(position), Some(phi), Some(psi), Some(shortening)) => out.push(Node {
                name: name.get_ref().clone(),
                position,
                phi,
                psi,
                shortening,
            }),
            _ => ok = false,
        }
    }
    ok.then_some(out)
}
