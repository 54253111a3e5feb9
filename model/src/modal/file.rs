//! Writing modal data in the format `[body.modal]` and `modal_file` read.

use super::ModalData;
use crate::mechanism::{MassProperties, Node};
use nalgebra::{DMatrix, Dim, Matrix, RawStorage};
use std::f64::consts::TAU;
use std::fmt::Write;

/// A number in shortest round-trip form (`1.0`, `2.5e-17`), valid TOML.
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn list(v: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = v.into_iter().map(num).collect();
    format!("[{}]", items.join(", "))
}

/// A matrix as an array of rows, one row per line.
fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> String {
    let mut out = String::from("[\n");
    for r in m.row_iter() {
        writeln!(out, "  {},", list(r.iter().copied())).unwrap();
    }
    out.push(']');
    out
}

/// Off-diagonal entries at round-off level only.
fn is_diagonal(m: &DMatrix<f64>) -> bool {
    (m - DMatrix::from_diagonal(&m.diagonal())).amax() <= 1e-12 * m.amax()
}

/// TOML text of a body's modal data, preceded by `header` as comment lines.
///
/// Uncoupled modes (diagonal E, K and C to round-off) are written as
/// `frequencies_hz` and `damping_ratios`, others as `stiffness` and
/// `damping` matrices. Numbers are exact: reading the text back gives the
/// same values, up to the Hz ↔ rad/s conversion of frequencies.
pub fn to_toml(header: &str, mass: &MassProperties, modal: &ModalData, nodes: &[Node]) -> String {
    let n = modal.modes();
    let mut out = String::new();
    for line in header.lines() {
        writeln!(out, "# {line}").unwrap();
    }
    let w = &mut out;
    writeln!(
        w,
        "\n# Integrals over the undeformed body, body axes, about the body origin O."
    )
    .unwrap();
    writeln!(w, "modes = {n}").unwrap();
    writeln!(w, "mass = {}", num(mass.mass)).unwrap();
    writeln!(
        w,
        "center_of_mass = {}",
        list(mass.center_of_mass.iter().copied())
    )
    .unwrap();
    writeln!(w, "# Inertia about O (not about the center of mass).").unwrap();
    writeln!(w, "inertia_origin = {}", rows(&mass.inertia_origin)).unwrap();
    writeln!(w, "# E = ∫φᵀφ dm").unwrap();
    writeln!(w, "modal_mass = {}", rows(&modal.modal_mass)).unwrap();
    if is_diagonal(&modal.modal_mass) && is_diagonal(&modal.stiffness) && is_diagonal(&modal.damping) {
        let e = |k: usize| modal.modal_mass[(k, k)];
        let omega: Vec<f64> = (0..n).map(|k| (modal.stiffness[(k, k)] / e(k)).sqrt()).collect();
        let zeta = (0..n).map(|k| match modal.damping[(k, k)] {
            0.0 => 0.0,
            c => c / (2.0 * omega[k] * e(k)),
        });
        writeln!(w, "frequencies_hz = {}", list(omega.iter().map(|w| w / TAU))).unwrap();
        writeln!(w, "damping_ratios = {}", list(zeta)).unwrap();
    } else {
        writeln!(w, "stiffness = {}", rows(&modal.stiffness)).unwrap();
        writeln!(w, "damping = {}", rows(&modal.damping)).unwrap();
    }
    writeln!(w, "# ∫φ dm and ∫r̃φ dm, 3 rows of n").unwrap();
    writeln!(w, "phi_dm = {}", rows(&modal.phi)).unwrap();
    writeln!(w, "r_cross_phi_dm = {}", rows(&modal.r_cross_phi)).unwrap();
    writeln!(w, "# [k][i] = ∫φ_k × φ_i dm").unwrap();
    writeln!(w, "phi_cross_phi_dm = [").unwrap();
    for k in 0..n {
        let row: Vec<String> = (0..n)
            .map(|i| list(modal.phi_cross_phi(k, i).iter().copied()))
            .collect();
        writeln!(w, "  [{}],", row.join(", ")).unwrap();
    }
    writeln!(w, "]").unwrap();
    writeln!(w, "# [k] = ∫φ_k rᵀ dm").unwrap();
    writeln!(w, "phi_r_dm = [").unwrap();
    for m in &modal.phi_r {
        let r: Vec<String> = m.row_iter().map(|r| list(r.iter().copied())).collect();
        writeln!(w, "  [{}],", r.join(", ")).unwrap();
    }
    writeln!(w, "]").unwrap();
    if let Some(pp) = &modal.phi_phi {
        writeln!(w, "# [k][i] = ∫φ_k φ_iᵀ dm (exact floating-frame kinematics)").unwrap();
        writeln!(w, "phi_phi_dm = [").unwrap();
        for k in 0..n {
            let row: Vec<String> = (0..n)
                .map(|i| {
                    let r: Vec<String> = pp[k * n + i]
                        .row_iter()
                        .map(|r| list(r.iter().copied()))
                        .collect();
                    format!("[{}]", r.join(", "))
                })
                .collect();
            writeln!(w, "  [{}],", row.join(", ")).unwrap();
        }
        writeln!(w, "]").unwrap();
    }
    if !modal.labels.is_empty() {
        let labels: Vec<String> = modal.labels.iter().map(|l| format!("{l:?}")).collect();
        writeln!(w, "labels = [{}]", labels.join(", ")).unwrap();
    }
    for sh in &modal.shortening {
        writeln!(
            w,
            "\n# Axial shortening of a beam by its bending (geometric stiffness):"
        )
        .unwrap();
        writeln!(w, "# U = ∫ρA P(x) dx, L = ∫ρA x P(x) dx, P(x) = ∫₀ˣ φ'ᵀφ' dξ").unwrap();
        writeln!(w, "[[shortening]]").unwrap();
        writeln!(w, "axis = {}", list(sh.axis.iter().copied())).unwrap();
        writeln!(w, "uniform = {}", rows(&sh.uniform)).unwrap();
        writeln!(w, "linear = {}", rows(&sh.linear)).unwrap();
    }
    for node in nodes.iter().skip(1) {
        writeln!(w, "\n[nodes.{}]", node.name).unwrap();
        writeln!(w, "position = {}", list(node.position.iter().copied())).unwrap();
        writeln!(w, "# φ_Q and ψ_Q, 3 rows of n").unwrap();
        writeln!(w, "phi = {}", rows(&node.phi)).unwrap();
        writeln!(w, "psi = {}", rows(&node.psi)).unwrap();
        if let Some(sh) = &node.shortening {
            writeln!(w, "# P(x_Q): the node moves by −½ qᵀP q along the axis").unwrap();
            writeln!(w, "shortening.axis = {}", list(sh.axis.iter().copied())).unwrap();
            writeln!(w, "shortening.slopes = {}", rows(&sh.slopes)).unwrap();
        }
    }
    out
}
