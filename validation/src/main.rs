//! Prints the cross-check tables (`cargo run --release -p flexloop-validation --features tables [rtol]`):
//! the modal beam on each kinematics against the slice chains, whose
//! N = 20 and 40 runs extrapolated in N are the reference.

use flexloop_validation::cases::*;
use flexloop_validation::compare::{difference, energy_drift, extrapolate};
use flexloop_validation::run::Run;

fn table(name: &str, modal: Vec<(&str, Run)>, segments: [Run; 3]) {
    let truth = extrapolate(&segments[1], &segments[2]);
    println!(
        "{name}: peak tip deflection {:.3} mm",
        1e3 * difference(&segments[2].points, &truth).peak
    );
    let labels = ["segments 10", "segments 20", "segments 40"];
    for (label, r) in modal
        .iter()
        .map(|(l, r)| (*l, r))
        .chain(labels.into_iter().zip(&segments))
    {
        let d = difference(&r.points, &truth);
        println!(
            "  {label:14} tip {:7.3} % of peak, hub {:8.4} mrad, energy drift {:.1e} J, {} steps",
            100.0 * d.tip,
            1e3 * d.hub,
            energy_drift(r),
            r.steps
        );
    }
}

fn main() {
    let rtol = std::env::args().nth(1).map_or(1e-9, |a| a.parse().expect("rtol"));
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
        ],
        [
            pendulum_segments_10(t_end, rtol, none),
            pendulum_segments_20(t_end, rtol, none),
            pendulum_segments_40(t_end, rtol, none),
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
        ],
        [
            slew_segments_10(t_end, rtol, slew_torque),
            slew_segments_20(t_end, rtol, slew_torque),
            slew_segments_40(t_end, rtol, slew_torque),
        ],
    );
}
