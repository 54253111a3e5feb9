//! The `flexloop check` report.

use flexloop_codegen::Report;
use flexloop_model::modal::{BeamBody, BeamSpec, pinned_frequencies};
use flexloop_model::{Body, BodySource, JointKind, Kinematics, Model, Plan};
use std::fmt::Write;

const KINDS: [&str; 6] = ["revolute", "hooke", "spherical", "slider", "free", "weld"];

/// Counts first (one `key value` per line), then per-body, loop, input and
/// mode tables. `flops` are the generated solver's and its dense ablation's.
/// `rank` is the constraint-rank report of [`crate::redundancy::report`].
pub fn summary(model: &Model, plan: &Plan, flops: (&Report, &Report), rank: &str) -> String {
    let l = &plan.layout;
    let mut out = String::new();
    let mut line = |key: &str, value: String| writeln!(out, "{key:<13}{value}").unwrap();
    line("mechanism", model.name.clone());
    line("file", model.source.display().to_string());
    if !model.description.is_empty() {
        line("description", model.description.trim().replace('\n', " "));
    }
    let flexible = model.bodies.iter().filter(|b| b.is_flexible()).count();
    line(
        "bodies",
        format!(
            "{} ({} rigid, {flexible} flexible)",
            model.bodies.len(),
            model.bodies.len() - flexible
        ),
    );
    let kinds: Vec<String> = KINDS
        .iter()
        .filter_map(|k| {
            let n = model.bodies.iter().filter(|b| b.joint.kind.name() == *k).count();
            (n > 0).then(|| format!("{k} {n}"))
        })
        .collect();
    line("joints", format!("{} ({})", model.bodies.len(), kinds.join(", ")));
    let quats = l.quaternions.len();
    line(
        "coordinates",
        format!(
            "{} ({quats} quaternion{})",
            l.coordinates,
            if quats == 1 { "" } else { "s" }
        ),
    );
    let modes = model.modes();
    line(
        "speeds",
        format!("{} ({} joint, {modes} modal)", l.speeds, l.speeds - modes),
    );
    line("loops", model.loops.len().to_string());
    line("constraints", l.constraint_rows.to_string());
    line(
        "mobility",
        format!(
            "{} (Grübler estimate: {} speeds − {} constraints, exact when the constraints are independent)",
            plan.mobility(),
            l.speeds,
            l.constraint_rows
        ),
    );
    line("modes", modes.to_string());
    line("inputs", l.inputs.len().to_string());
    line("prescribed", l.prescribed.len().to_string());
    let (fast, dense) = flops;
    let passes: Vec<String> = fast.passes.iter().map(|(p, f)| format!("{p} {f}")).collect();
    line(
        "flops",
        format!(
            "{} per derivatives call, {} without structure exploitation; per pass: {}",
            fast.derivative_flops,
            dense.derivative_flops,
            passes.join(", ")
        ),
    );
    line(
        "methods",
        format!("flops of the other solver methods: {}", fast.other_methods()),
    );
    out.push_str(rank);
    body_table(&mut out, model, plan);
    if !model.loops.is_empty() {
        writeln!(out, "\nloops:").unwrap();
        for (lp, rows) in model.loops.iter().zip(&l.constraints) {
            writeln!(
                out,
                "  {:<14} {:<11} {} -> {}   λ rows {}..{}",
                lp.name,
                lp.kind.name(),
                model.node_label(lp.a),
                model.node_label(lp.b),
                rows.start,
                rows.end
            )
            .unwrap();
        }
    }
    if !l.inputs.is_empty() {
        writeln!(out, "\ninputs:").unwrap();
        for i in &l.inputs {
            writeln!(out, "  {:>3}  {}", i.index, i.name).unwrap();
        }
    }
    let nodes = flexloop_model::SlotNames::new(model, plan).nodes;
    writeln!(out, "\nnodes (eval, simulate --nodes):\n  {}", nodes.join(", ")).unwrap();
    mode_table(&mut out, model);
    out
}

fn body_table(out: &mut String, model: &Model, plan: &Plan) {
    let range = |a: usize, b: usize| {
        if a == b {
            "-".to_string()
        } else {
            format!("{a}..{b}")
        }
    };
    let mut rows =
        vec![["body", "parent", "joint", "kind", "q", "U", "modes", "mass (kg)"].map(String::from)];
    for &b in &plan.order {
        let body = &model.bodies[b];
        let s = &plan.layout.bodies[b];
        rows.push([
            body.name.clone(),
            model.node_label(body.joint.parent),
            body.joint.name.clone(),
            body.joint.kind.name().to_string(),
            range(s.joint_coordinates.start, s.modal_coordinates.end),
            range(s.joint_speeds.start, s.modal_speeds.end),
            body.modal.modes().to_string(),
            format!("{:.6}", body.mass.mass),
        ]);
    }
    let widths: Vec<usize> = (0..8)
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    writeln!(out, "\nbodies (inboard to outboard):").unwrap();
    for r in rows {
        let cells: Vec<String> = r
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(c, (v, w))| {
                if c >= 6 {
                    format!("{v:>w$}")
                } else {
                    format!("{v:<w$}")
                }
            })
            .collect();
        writeln!(out, "  {}", cells.join("  ").trim_end()).unwrap();
    }
}

/// Which velocity field a flexible body runs, and what that leaves out.
fn kinematics_line(out: &mut String, model: &Model, body: &flexloop_model::Body) {
    let outside = body.modal.rotation_outside_span();
    let gravity = model.gravity.norm() > 0.0;
    let line = match body.kinematics {
        Kinematics::Paper => match outside {
            None => {
                "paper's (Eq. 5); the modal data carry no phi_phi_dm, so exact kinematics are unavailable"
                    .to_string()
            }
            Some(x) => format!(
                "paper's (Eq. 5): {:.0} % of ω × φq lies outside the modes and is dropped{}",
                100.0 * x,
                if gravity && x > 0.01 {
                    "\n  warning: under gravity this drops the moment of the deflected mass and does not conserve \
                     energy; set kinematics = \"exact\" and geometric_stiffness = true in this body's [[body]] table"
                } else {
                    ""
                }
            ),
        },
        Kinematics::Exact => format!(
            "exact (Eq. 1), without geometric stiffness{}",
            if body.modal.shortening.is_empty() {
                ""
            } else {
                "\n  note: centrifugal softening without the stiffening of the tension makes rotating beams too \
                 soft; add geometric_stiffness = true"
            }
        ),
        Kinematics::ExactWithShortening => {
            "exact (Eq. 1) with geometric stiffness (beam shortening, valid for slopes ≪ 0.3 rad)".to_string()
        }
    };
    writeln!(out, "  kinematics: {line}").unwrap();
}

/// For a beam body on a revolute joint without the static correction: its
/// first two frequencies pinned about the joint axis, with these modes and
/// with the correction, whose basis contains these modes, so each of its
/// frequencies is at most the same one here (Rayleigh–Ritz). Clamped modes
/// converge slowly once the root turns (mechanisms/README.md, "Static
/// correction").
fn basis_line(out: &mut String, body: &Body) {
    let (BodySource::Beam { beams, hub }, JointKind::Revolute { axis }) = (&body.source, &body.joint.kind)
    else {
        return;
    };
    if beams.iter().all(|b| b.static_correction) {
        return;
    }
    let axis = body.joint.rotation.inverse() * axis;
    let corrected: Result<Vec<_>, _> = beams
        .iter()
        .map(|b| {
            BeamSpec {
                static_correction: true,
                ..b.clone()
            }
            .solve()
        })
        .collect();
    let Ok(corrected) = corrected else {
        return;
    };
    let corrected = BeamBody::new(corrected, hub.as_ref());
    let (Some(now), Some(with)) = (
        pinned_frequencies(&body.mass, &body.modal, &axis),
        pinned_frequencies(&corrected.mass_properties(), &corrected.modal_data(), &axis),
    ) else {
        return;
    };
    let k = now.len().min(2);
    if k == 0 {
        return;
    }
    let list = |w: &[f64]| w.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", ");
    let excess = (0..k).map(|i| now[i] / with[i] - 1.0).fold(0.0, f64::max);
    writeln!(
        out,
        "  pinned about its joint axis: {} Hz with these modes, {} Hz with static_correction = true",
        list(&now[..k]),
        list(&with[..k])
    )
    .unwrap();
    if excess > 1e-3 {
        writeln!(
            out,
            "  note: these modes put the root-turning vibration {:.2} % too stiff; set static_correction = true in [body.beam]",
            100.0 * excess
        )
        .unwrap();
    }
}

fn mode_table(out: &mut String, model: &Model) {
    for body in model.bodies.iter().filter(|b| b.is_flexible()) {
        let origin = match &body.source {
            BodySource::Beam { beams, .. } => {
                let each: Vec<String> = beams
                    .iter()
                    .map(|b| format!("{} elements, {:?} mass", b.elements, b.mass_model).to_lowercase())
                    .collect();
                if each.len() == 1 {
                    format!("beam, {}", each[0])
                } else if each.iter().all(|e| *e == each[0]) {
                    format!("{} beams, {} each", each.len(), each[0])
                } else {
                    format!("{} beams: {}", each.len(), each.join("; "))
                }
            }
            BodySource::Modal { file: Some(f) } => format!("modal data from {}", f.display()),
            _ => "inline modal data".to_string(),
        };
        writeln!(out, "\nmodes of {} ({origin}):", body.name).unwrap();
        kinematics_line(out, model, body);
        basis_line(out, body);
        // Labels name modes; only decoupled modes have a frequency each.
        let (freqs, labelled) = match body.modal.mode_frequencies() {
            Some(f) => (f, true),
            None => (body.modal.natural_frequencies(), false),
        };
        for (k, w) in freqs.iter().enumerate() {
            let label = match labelled {
                true => body.modal.labels.get(k).map_or("", String::as_str),
                false => "",
            };
            writeln!(
                out,
                "  {:>3}  {:>12.4} Hz  {label}",
                k + 1,
                w / std::f64::consts::TAU
            )
            .unwrap();
        }
    }
}
