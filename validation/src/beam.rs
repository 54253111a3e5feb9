//! A beam on a hub, written two ways: as a flexible body (modal data from
//! the FE preprocessor) and as a chain of N rigid slices joined by
//! revolute joints with torsional springs — flexloop's rigid-body path,
//! which shares no flexible-body code with the first.
//!
//! Two beams. The pendulum's (issue: flexible bodies under gravity): L =
//! 1 m, a 10 × 40 mm rectangle bending in the hub's plane through its
//! 10 mm side, ρ = 2700, E = 26 GPa (1.08 kg, first in-plane bending
//! 5.0 Hz), clamped to a 1 kg hub that turns about z. The spin-up beam of
//! `mechanisms/spin_up_beam.toml` ([`SPIN_UP`]), whose modal form is that
//! file. Slices: EI/ℓ springs at the N − 1 interior hinges and 2EI/ℓ at the
//! clamp, the trapezoidal lumping of ∫M²/2EI dx (second order in ℓ).

use std::fmt::Write;

pub const LENGTH: f64 = 1.0;
/// In-plane (y) and out-of-plane (z) section sides.
pub const WIDTH: f64 = 0.01;
pub const HEIGHT: f64 = 0.04;
pub const DENSITY: f64 = 2700.0;
pub const YOUNGS: f64 = 26.0e9;
pub const SHEAR: f64 = 10.0e9;
pub const HUB_MASS: f64 = 1.0;
pub const HUB_INERTIA: f64 = 1.0e-3;

/// A uniform beam as its slices see it.
#[derive(Clone, Copy, Debug)]
pub struct Slices {
    pub length: f64,
    /// ρA (kg/m).
    pub mass_per_length: f64,
    /// Bending stiffness in the hub's plane (N·m²).
    pub ei: f64,
    /// The section's ∫z² dA / A and ∫y² dA / A (m²): the slices' rotary
    /// inertia per unit mass about the section axes.
    pub gyration: [f64; 2],
}

/// The pendulum's beam.
pub const PENDULUM: Slices = Slices {
    length: LENGTH,
    mass_per_length: DENSITY * WIDTH * HEIGHT,
    ei: YOUNGS * HEIGHT * WIDTH * WIDTH * WIDTH / 12.0,
    gyration: [HEIGHT * HEIGHT / 12.0, WIDTH * WIDTH / 12.0],
};

/// The spin-up beam of Kane, Ryan & Banerjee (mechanisms/spin_up_beam.toml):
/// L = 10 m, ρA = 1.2 kg/m, EI = 1.4e4 N·m², I/A = 5e-4 m² in both planes.
pub const SPIN_UP: Slices = Slices {
    length: 10.0,
    mass_per_length: 1.2,
    ei: 1.4e4,
    gyration: [5e-4, 5e-4],
};

/// How the hub turns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drive {
    /// Freely.
    Free,
    /// Under a torque input.
    Torque,
    /// At a prescribed speed (its rate the input).
    Prescribed,
}

/// What acts on the beam.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    /// Gravity along −y (m/s²).
    pub gravity: f64,
    /// Initial hub angle (rad, from +x).
    pub angle: f64,
    pub drive: Drive,
    /// Young's modulus relative to the beam's.
    pub stiffness: f64,
}

fn header(out: &mut String, name: &str, case: &Case) {
    writeln!(out, "name = \"{name}\"").unwrap();
    writeln!(out, "gravity = [0.0, {:?}, 0.0]\n", -case.gravity).unwrap();
}

fn hub_joint(out: &mut String, child: &str, case: &Case) {
    let drive = match case.drive {
        Drive::Free => "",
        Drive::Torque => "actuated = true\n",
        Drive::Prescribed => "prescribed = [\"r\"]\n",
    };
    writeln!(
        out,
        "[[joint]]\nname = \"pivot\"\nkind = \"revolute\"\nparent = \"ground\"\nchild = \"{child}\"\naxis = [0.0, 0.0, 1.0]\n{drive}initial = {{ coordinates = [{:?}] }}\n",
        case.angle
    )
    .unwrap();
}

/// How the modal body moves: the paper's kinematics (Eq. 5), exact ones
/// (Eq. 1), or exact with the beam's geometric stiffness.
#[derive(Clone, Copy, Debug)]
pub enum Variant {
    Paper,
    Exact,
    Stiffened,
}

impl Variant {
    fn keys(self) -> &'static str {
        match self {
            Variant::Paper => "kinematics = \"paper\"",
            Variant::Exact => "kinematics = \"exact\"",
            Variant::Stiffened => "kinematics = \"exact\"\ngeometric_stiffness = true",
        }
    }
}

/// The hub and beam as one flexible body with `modes` modes, and with
/// `correction` their static correction.
pub fn modal(name: &str, modes: usize, variant: Variant, correction: bool, case: &Case) -> String {
    let mut s = String::new();
    header(&mut s, name, case);
    writeln!(
        s,
        "[[body]]\nname = \"beam\"\nmass = {HUB_MASS:?}\ncenter_of_mass = [0.0, 0.0, 0.0]\nprincipal_inertia = [{HUB_INERTIA:?}, {HUB_INERTIA:?}, {HUB_INERTIA:?}]\nnodes = {{ tip = [{LENGTH:?}, 0.0, 0.0] }}\n{}\n\n[body.beam]\nlength = {LENGTH:?}\ndirection = \"+x\"\nelements = 40\nmodes = {modes}\ndensity = {DENSITY:?}\nyoungs_modulus = {:?}\nshear_modulus = {:?}\nsection = {{ shape = \"rectangle\", width = {WIDTH:?}, height = {HEIGHT:?} }}\nstatic_correction = {correction}\n",
        variant.keys(),
        YOUNGS * case.stiffness,
        SHEAR * case.stiffness
    )
    .unwrap();
    hub_joint(&mut s, "beam", case);
    s
}

/// The hub and `beam` as N rigid slices.
pub fn segments(name: &str, n: usize, beam: &Slices, case: &Case) -> String {
    let l = beam.length / n as f64;
    let m = beam.mass_per_length * l;
    let ei = case.stiffness * beam.ei;
    let mut s = String::new();
    header(&mut s, name, case);
    writeln!(
        s,
        "[[body]]\nname = \"hub\"\nmass = {HUB_MASS:?}\ncenter_of_mass = [0.0, 0.0, 0.0]\nprincipal_inertia = [{HUB_INERTIA:?}, {HUB_INERTIA:?}, {HUB_INERTIA:?}]\n"
    )
    .unwrap();
    let [gy, gz] = beam.gyration;
    let (ixx, iyy, izz) = (m * (gy + gz), m * (l * l / 12.0 + gy), m * (l * l / 12.0 + gz));
    for i in 0..n {
        writeln!(
            s,
            "[[body]]\nname = \"s{i}\"\nmass = {m:?}\ncenter_of_mass = [{:?}, 0.0, 0.0]\nprincipal_inertia = [{ixx:?}, {iyy:?}, {izz:?}]\nnodes = {{ end = [{l:?}, 0.0, 0.0] }}\n",
            l / 2.0
        )
        .unwrap();
    }
    hub_joint(&mut s, "hub", case);
    for i in 0..n {
        let (parent, k) = match i {
            0 => ("hub".to_string(), 2.0 * ei / l),
            _ => (format!("s{}.end", i - 1), ei / l),
        };
        writeln!(
            s,
            "[[joint]]\nname = \"h{i}\"\nkind = \"revolute\"\nparent = \"{parent}\"\nchild = \"s{i}\"\naxis = [0.0, 0.0, 1.0]\nspring = {{ stiffness = {k:?} }}\n"
        )
        .unwrap();
    }
    s
}

/// Tip position in the hub frame of a slice chain of `length` from its
/// hinge angles (the hub's excluded): Σ ℓ (cos φ_j, sin φ_j), φ_j = θ_0 +
/// … + θ_j.
pub fn segment_tip(length: f64, angles: &[f64]) -> [f64; 2] {
    let l = length / angles.len() as f64;
    let (mut phi, mut x, mut y) = (0.0, 0.0, 0.0);
    for a in angles {
        phi += a;
        x += l * phi.cos();
        y += l * phi.sin();
    }
    [x, y]
}
