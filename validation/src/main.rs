//! Prints the cross-check tables (`cargo run --release -p flexloop-validation --features tables [rtol]`):
//! the modal beam on each kinematics against the slice chains, whose two
//! finest runs (N = 80 and 160; 20 and 40 for the spin-up) extrapolated in
//! N are the reference; and draws the
//! spin-up's tip deflection on each to `docs/spin_up.svg`.

use flexloop::plot::{Panel, write_svg};
use flexloop_validation::cases::*;
use flexloop_validation::compare::{difference, energy_drift, extrapolate};
use flexloop_validation::run::{Point, Run};

/// One case's table: each modal run and each slice chain against the two
/// finest chains extrapolated in N.
fn table(name: &str, modal: Vec<(&str, Run)>, segments: Vec<(usize, Run)>) {
    let [.., (_, coarse), (_, fine)] = &segments[..] else {
        unreachable!("at least two chains")
    };
    let truth = extrapolate(coarse, fine);
    println!(
        "{name}: peak tip deflection {:.3} mm",
        1e3 * difference(&fine.points, &truth).peak
    );
    let chains = segments.iter().map(|(n, r)| (format!("segments {n}"), r));
    for (label, r) in modal.iter().map(|(l, r)| (l.to_string(), r)).chain(chains) {
        let d = difference(&r.points, &truth);
        // Off by more than ten peaks: a diverging run.
        let tip = if d.tip > 10.0 {
            format!("diverges ({:.1e} m)", d.tip * d.peak)
        } else {
            format!("{:7.3} % of peak", 100.0 * d.tip)
        };
        println!(
            "  {label:24} tip {tip}, hub {:8.4} mrad, energy drift {:.1e} J, {} steps",
            1e3 * d.hub,
            energy_drift(r),
            r.steps
        );
    }
}

/// The spin-up's table, and its plot: with geometric stiffness against the
/// slice chains and the paper's kinematics, and without it (clipped).
fn spin_up_beam(rtol: f64) {
    let t_end = 20.0;
    let runs = [
        ("paper 8", spin_paper_8(t_end, rtol, spin_up)),
        ("exact 8", spin_exact_8(t_end, rtol, spin_up)),
        ("stiffened 8", spin_stiffened_8(t_end, rtol, spin_up)),
    ];
    let segments = [
        spin_segments_10(t_end, rtol, spin_up),
        spin_segments_20(t_end, rtol, spin_up),
        spin_segments_40(t_end, rtol, spin_up),
    ];
    let truth = extrapolate(&segments[1], &segments[2]);
    let deflection =
        |r: &[Point], clip: f64| -> Vec<f64> { r.iter().map(|p| p.tip[1].clamp(-clip, clip)).collect() };
    let t: Vec<f64> = truth.iter().map(|p| p.t).collect();
    let panels = [
        Panel {
            title: "in-plane tip deflection in the hub frame (m)".into(),
            curves: vec![
                (
                    "slice chains, N = 20 and 40 extrapolated".into(),
                    deflection(&truth, f64::INFINITY),
                ),
                (
                    "modal, exact kinematics + geometric stiffness".into(),
                    deflection(&runs[2].1.points, f64::INFINITY),
                ),
                (
                    "modal, paper kinematics (Eq. 5)".into(),
                    deflection(&runs[0].1.points, f64::INFINITY),
                ),
            ],
            paired: false,
        },
        Panel {
            title: "modal, exact kinematics without geometric stiffness (m, clipped at ±2 m)".into(),
            curves: vec![(
                "diverges past Ω = 3.80 rad/s".into(),
                deflection(&runs[1].1.points, 2.0),
            )],
            paired: false,
        },
    ];
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/spin_up.svg");
    write_svg(&path, "spin-up beam: 10 m, to 6 rad/s in 15 s", &t, &panels).expect("the plot");
    table(
        "spin-up to 6 rad/s in 15 s",
        runs.into(),
        [10, 20, 40].into_iter().zip(segments).collect(),
    );
    println!("  plot written to docs/spin_up.svg");
}

fn main() {
    let rtol = std::env::args().nth(1).map_or(1e-9, |a| a.parse().expect("rtol"));
    spin_up_beam(rtol);
    let t_end = 2.0;
    let none = |_: f64| 0.0;
    table(
        "free pendulum from 60°, gravity on",
        vec![
            ("paper 4", pendulum_paper_4(t_end, rtol, none)),
            ("paper 8", pendulum_paper_8(t_end, rtol, none)),
            ("exact 4", pendulum_exact_4(t_end, rtol, none)),
            ("exact 8", pendulum_exact_8(t_end, rtol, none)),
            ("stiffened 4", pendulum_stiffened_4(t_end, rtol, none)),
            ("stiffened 8", pendulum_stiffened_8(t_end, rtol, none)),
            (
                "stiffened 4 + correction",
                pendulum_corrected_4(t_end, rtol, none),
            ),
            (
                "stiffened 8 + correction",
                pendulum_corrected_8(t_end, rtol, none),
            ),
        ],
        vec![
            (10, pendulum_segments_10(t_end, rtol, none)),
            (20, pendulum_segments_20(t_end, rtol, none)),
            (40, pendulum_segments_40(t_end, rtol, none)),
            (80, pendulum_segments_80(t_end, rtol, none)),
            (160, pendulum_segments_160(t_end, rtol, none)),
        ],
    );
    table(
        "torque slew, gravity off",
        vec![
            ("paper 4", slew_paper_4(t_end, rtol, slew_torque)),
            ("paper 8", slew_paper_8(t_end, rtol, slew_torque)),
            ("exact 4", slew_exact_4(t_end, rtol, slew_torque)),
            ("exact 8", slew_exact_8(t_end, rtol, slew_torque)),
            ("stiffened 4", slew_stiffened_4(t_end, rtol, slew_torque)),
            ("stiffened 8", slew_stiffened_8(t_end, rtol, slew_torque)),
            (
                "stiffened 4 + correction",
                slew_corrected_4(t_end, rtol, slew_torque),
            ),
            (
                "stiffened 8 + correction",
                slew_corrected_8(t_end, rtol, slew_torque),
            ),
        ],
        vec![
            (10, slew_segments_10(t_end, rtol, slew_torque)),
            (20, slew_segments_20(t_end, rtol, slew_torque)),
            (40, slew_segments_40(t_end, rtol, slew_torque)),
            (80, slew_segments_80(t_end, rtol, slew_torque)),
            (160, slew_segments_160(t_end, rtol, slew_torque)),
        ],
    );
}
