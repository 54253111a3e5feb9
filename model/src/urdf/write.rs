//! The imported mechanism as a commented mechanism file.

use super::{GRAVITY, Kind, Mechanism};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write;

/// Shortest round-trip text of a float (always with a `.` or exponent, as
/// TOML floats need).
fn num(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:?}")
}

fn vec3(v: &Vector3<f64>) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

fn mat3(m: &Matrix3<f64>) -> String {
    let rows: Vec<String> = (0..3)
        .map(|i| format!("[{}, {}, {}]", num(m[(i, 0)]), num(m[(i, 1)]), num(m[(i, 2)])))
        .collect();
    format!("[{}]", rows.join(", "))
}

fn nodes(nodes: &[(String, Vector3<f64>)]) -> String {
    let entries: Vec<String> = nodes.iter().map(|(n, p)| format!("{n} = {}", vec3(p))).collect();
    format!("{{ {} }}", entries.join(", "))
}

/// Off-diagonal entries this small beside the diagonal are round-off of a
/// rotated diagonal tensor.
fn is_diagonal(m: &Matrix3<f64>) -> bool {
    let scale = m.diagonal().amax();
    (0..3).all(|i| (0..3).all(|j| i == j || m[(i, j)].abs() <= 1e-15 * scale))
}

pub fn mechanism(m: &Mechanism) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Robot `{}`, imported from URDF by `flexloop import urdf`. Bodies are the\n\
         # URDF's moving links (body frame = URDF joint frame); joints are attached\n\
         # at nodes named after them. Replace a link by a [body.beam] or a\n\
         # modal_file to make it flexible, or add [[loop]]s.",
        m.robot
    );
    let _ = writeln!(out, "name = \"{}\"", m.name);
    let _ = writeln!(
        out,
        "description = \"URDF robot {}\"",
        m.robot.replace(['"', '\\'], "_")
    );
    let _ = writeln!(out, "# URDF carries no gravity: ROS's convention, -z.");
    let _ = writeln!(out, "gravity = {}", vec3(&Vector3::from(GRAVITY)));
    if !m.ground_nodes.is_empty() {
        let _ = writeln!(out, "\n[ground]\nnodes = {}", nodes(&m.ground_nodes));
    }
    for b in &m.bodies {
        let _ = writeln!(out, "\n[[body]]\n# link `{}`\nname = \"{}\"", b.link, b.name);
        let _ = writeln!(out, "mass = {}", num(b.mass));
        let _ = writeln!(out, "center_of_mass = {}", vec3(&b.center_of_mass));
        if is_diagonal(&b.inertia) {
            let d = b.inertia.diagonal();
            let _ = writeln!(out, "principal_inertia = {}", vec3(&d));
        } else {
            let _ = writeln!(out, "inertia = {}", mat3(&b.inertia));
        }
        if !b.nodes.is_empty() {
            let _ = writeln!(out, "nodes = {}", nodes(&b.nodes));
        }
    }
    for j in &m.joints {
        let _ = writeln!(
            out,
            "\n[[joint]]\n# URDF joint `{}` ({})",
            j.urdf_name, j.urdf_kind
        );
        let _ = writeln!(out, "name = \"{}\"", j.name);
        let kind = match j.kind {
            Kind::Revolute { .. } => "revolute",
            Kind::Slider { .. } => "slider",
            Kind::Free => "free",
            Kind::Weld => "weld",
        };
        let _ = writeln!(
            out,
            "kind = \"{kind}\"\nparent = \"{}\"\nchild = \"{}\"",
            j.parent, j.child
        );
        match j.kind {
            Kind::Revolute { axis } | Kind::Slider { axis } => {
                let _ = writeln!(out, "# The URDF axis in the parent node frame (R_origin · axis).");
                let _ = writeln!(out, "axis = {}", vec3(&axis));
            }
            Kind::Free | Kind::Weld => {}
        }
        let identity = (j.rotation - Matrix3::identity()).amax() == 0.0;
        match j.kind {
            Kind::Free => {
                let _ = writeln!(
                    out,
                    "initial = {{ orientation = {{ matrix = {} }}, position = {} }}",
                    mat3(&j.rotation),
                    vec3(&j.position)
                );
            }
            _ if !identity => {
                let _ = writeln!(out, "rotation = {{ matrix = {} }}", mat3(&j.rotation));
            }
            _ => {}
        }
        if matches!(j.kind, Kind::Revolute { .. } | Kind::Slider { .. }) {
            let _ = writeln!(out, "actuated = true");
            if j.damping != 0.0 {
                let _ = writeln!(out, "spring = {{ damping = {} }}", num(j.damping));
            }
        }
    }
    out
}
