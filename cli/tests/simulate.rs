//! `flexloop simulate`, run as a user runs it: generated and reference
//! solvers integrate the same trajectories, loops stay closed, energy is
//! conserved where it should be, and failures exit non-zero with a clear
//! message and keep the CSV rows written before them.

mod common;

use common::flexloop;
use flexloop_testkit::check;
use std::path::{Path, PathBuf};

fn temp(name: &str) -> PathBuf {
    common::temp("simulate", name)
}

/// The CSV's header and rows.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Runs `simulate` (1 s, defaults: Dormand–Prince, rtol 1e-8, atol 1e-10,
/// projection after every step at 1e-12) and returns the summary text.
fn simulate(file: &str, solver: &str, csv: &Path, extra: &[&str]) -> String {
    let mut args = vec!["simulate", file, "--solver", solver, "-o", csv.to_str().unwrap()];
    args.extend(extra);
    let out = flexloop(&args);
    assert!(
        out.status.success(),
        "{file}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains(&format!("solver: {solver}")));
    String::from_utf8(out.stdout).unwrap()
}

/// The number after `key` in the summary.
fn summary_value(summary: &str, key: &str) -> f64 {
    let at = summary
        .find(key)
        .unwrap_or_else(|| panic!("no `{key}` in\n{summary}"))
        + key.len();
    summary[at..].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn generated_and_reference_trajectories_agree() {
    for name in flexloop_generated::names() {
        let file = format!("mechanisms/{name}.toml");
        // Constant loads on every input and accelerations on every
        // prescribed dof, so that every mechanism moves.
        let eval = flexloop(&["eval", &file]);
        let eval: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
        let ni = eval["inputs"].as_array().unwrap().len();
        let np = eval["prescribed_accelerations"].as_array().unwrap().len();
        let state = temp(&format!("{name}.json"));
        std::fs::write(
            &state,
            format!(
                "{{\"inputs\": {:?}, \"prescribed_accelerations\": {:?}}}",
                vec![0.2; ni],
                vec![0.2; np]
            ),
        )
        .unwrap();
        let state = ["--state", state.to_str().unwrap()];
        let (g, r) = (temp(&format!("{name}-g.csv")), temp(&format!("{name}-r.csv")));
        // 1 s of the small mechanisms. The paper's step at ~1e-5–1e-4 s under
        // rtol 1e-8 (their stiffest modes are 0.1–1.3 kHz), and the dense
        // reference then needs minutes per simulated second: they run for
        // 0.02 s (hundreds of steps and projections), a row every 0.2 ms,
        // and for 1 s with FLEXLOOP_LONG_SIMULATIONS=1 (~10 min).
        let long = std::env::var_os("FLEXLOOP_LONG_SIMULATIONS").is_some();
        let (end, interval) = if eval["u"].as_array().unwrap().len() > 20 && !long {
            ("0.02", "0.0002")
        } else {
            ("1", "0.01")
        };
        let args = [&state[..], &["--end", end, "--interval", interval]].concat();
        let summary = simulate(&file, "generated", &g, &args);
        simulate(&file, "reference", &r, &args);
        let ((hg, rows_g), (hr, rows_r)) = (csv(&g), csv(&r));
        assert_eq!(hg, hr);
        assert_eq!(rows_g.len(), 101, "{name}: 100 intervals and the start");
        // Same equations, same integrator: the step sequences coincide and
        // the runs differ by round-off (≈1e-13 seen); 1e-6 relative is 100×
        // the integrator's rtol, the bound should step decisions diverge.
        // λ and the prescribed-dof loads are outputs of each evaluation, not
        // integrated: they differ as one evaluation does, by up to the
        // conditioning bound of check::tolerance on the thin-link chains
        // (1.5e-6 seen on multiloop_12 over 1 s, with identical steps).
        let q0: Vec<f64> = eval["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let reference =
            flexloop_reference::Reference::new(flexloop_model::load(common::root().join(&file)).unwrap());
        let per_evaluation = check::tolerance(&reference, &nalgebra::DVector::from_vec(q0)).unwrap();
        let mut worst: f64 = 0.0;
        for (a, b) in rows_g.iter().zip(&rows_r) {
            for ((x, y), h) in a.iter().zip(b).zip(&hg) {
                let output = h.starts_with("lambda:") || h.starts_with("load:");
                let bound = if output { per_evaluation.max(1e-6) } else { 1e-6 };
                worst = worst.max((x - y).abs() / y.abs().max(1.0) / bound);
            }
        }
        eprintln!("{name}: {end} s, generated and reference differ by {worst:.2e} of the bound");
        assert!(
            worst <= 1.0,
            "{name}: generated and reference differ by {worst:e} of the bound"
        );
        let nq = eval["q"].as_array().unwrap().len();
        let (first, last) = (&rows_g[0], rows_g.last().unwrap());
        let moved = (1..=nq).any(|i| first[i] != last[i]);
        assert!(moved, "{name}: the loads must move the mechanism");
        // The plot beside the CSV: a panel per kind of quantity it has.
        let svg = std::fs::read_to_string(g.with_extension("svg")).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("generated solver, complete"),
            "{name}"
        );
        assert!(svg.contains("energy change"), "{name}");
        // And the stroboscopic view (12 snapshots by default).
        let strobe = std::fs::read_to_string(g.with_extension("snapshots.svg")).unwrap();
        assert!(
            strobe.starts_with("<svg") && strobe.contains("12 snapshots"),
            "{name}"
        );
        assert_eq!(
            svg.contains("constraint forces"),
            !eval["names"]["constraints"].as_array().unwrap().is_empty()
        );
        assert_eq!(
            svg.contains("modal coordinates"),
            hg.iter().any(|h| h.contains(".mode")),
            "{name}"
        );
        // Loops stay closed at the projection tolerance (1e-12 by default).
        let drift = summary_value(&summary, "max constraint drift");
        assert!(drift <= 1e-12, "{name}: constraint drift {drift:e}");
    }
}

#[test]
fn conservative_mechanisms_keep_their_energy() {
    // No loads, no dampers: the pendulums, the four-bar and the rigid
    // multiloop (three loops) conserve energy. (Loops through flexible
    // bodies do not, quite: see the README's limitations.)
    for name in ["pendulum", "double_pendulum", "four_bar", "multiloop_0"] {
        let out = temp(&format!("{name}-energy.csv"));
        let summary = simulate(&format!("mechanisms/{name}.toml"), "generated", &out, &[]);
        let (header, rows) = csv(&out);
        let e = header.iter().position(|h| h == "energy").unwrap();
        let e0 = rows[0][e];
        let drift = rows.iter().map(|r| (r[e] - e0).abs()).fold(0.0, f64::max);
        // Each step's error is held to rtol = 1e-8 relative; over ~100–150
        // steps the energy error stays within that order (3.7e-9 seen).
        assert!(drift <= 1e-7 * e0.abs(), "{name}: energy drift {drift:e} of {e0}");
        assert!(summary.contains("max drift"), "{summary}");
    }
    // The slider-crank's gas spring is damped: its energy change is the
    // damper's work, and the summary says so instead of calling it drift.
    let out = temp("slider-crank-energy.csv");
    let summary = simulate("mechanisms/slider_crank.toml", "generated", &out, &["--no-plot"]);
    assert!(
        summary.contains("max change (inputs and damping do work)"),
        "{summary}"
    );
}

#[test]
fn the_torque_holding_the_antennas_prescribed_dof_is_the_same_from_both_solvers() {
    // Paper Fig. 6: antenna C's spin wz is held at zero while hinge A is
    // driven (1 N·m); the load that holds it, from one --compare run.
    let state = temp("antenna.json");
    std::fs::write(&state, r#"{"inputs": [1.0]}"#).unwrap();
    let out = temp("antenna.csv");
    let summary = simulate(
        "mechanisms/antenna_spacecraft.toml",
        "generated",
        &out,
        &[
            "--state",
            state.to_str().unwrap(),
            "--end",
            "0.1",
            "--interval",
            "0.002",
            "--compare",
        ],
    );
    assert!(summary.contains("comparison plot written to"), "{summary}");
    let ((hg, g), (hr, r)) = (csv(&out), csv(&out.with_extension("reference.csv")));
    assert_eq!((hg.len(), g.len()), (hr.len(), r.len()));
    let k = hg.iter().position(|h| h == "load:ball_c.wz").unwrap();
    let peak = r.iter().map(|row| row[k].abs()).fold(0.0, f64::max);
    assert!(peak > 0.1, "the drive loads the held dof ({peak} N·m)");
    // The torque crosses zero, so each sample is compared relative to the
    // run's peak: the issue's 1e-9 (5e-13 seen; the step sequences coincide).
    for (a, b) in g.iter().zip(&r) {
        let e = (a[k] - b[k]).abs() / peak;
        assert!(e <= 1e-9, "t = {}: {} vs {} ({e:e})", a[0], a[k], b[k]);
    }
    let svg = std::fs::read_to_string(out.with_extension("compare.svg")).unwrap();
    assert!(svg.contains("load:ball_c.wz generated") && svg.contains("load:ball_c.wz reference"));
}

#[test]
fn the_solar_sail_slews_ninety_degrees_under_its_bang_bang_profile() {
    // Paper Figs. 3–4: ±0.1682 N·m about the sail normal for 150 s each
    // (mechanisms/solar_sail.slew.csv), 300 s, held piecewise constant.
    let out = temp("sail.csv");
    simulate(
        "mechanisms/solar_sail.toml",
        "generated",
        &out,
        &[
            "--end",
            "300",
            "--interval",
            "1",
            "--inputs",
            "mechanisms/solar_sail.slew.csv",
        ],
    );
    let (header, rows) = csv(&out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (qw, qz, e) = (col("float.qw"), col("float.qz"), col("energy"));
    let angle = |r: &Vec<f64>| 2.0 * r[qz].atan2(r[qw]).to_degrees();
    // Closed form of the rigid sail (I_zz = 2408.6 kg·m² from the file's
    // hub and booms): α = T/I, 45° at the switch, 90° and at rest at the
    // end, peak energy ½ I (α · 150 s)². The booms' deflection (mm at 20 m)
    // moves the hub's angle by ~0.03° here: 0.1° bounds it.
    let (i_zz, torque): (f64, f64) = (15.0 + 4.0 * 1870.0 * 1.2e-4 * 20.0 * 400.0 / 3.0, 0.1682);
    let alpha = torque / i_zz;
    let at = |t: f64| rows.iter().find(|r| r[0] >= t).unwrap();
    assert!((angle(at(150.0)) - 45.0).abs() < 0.1, "{}", angle(at(150.0)));
    assert!((angle(rows.last().unwrap()) - 90.0).abs() < 0.1);
    let peak = rows.iter().map(|r| r[e]).fold(0.0, f64::max);
    let rigid = 0.5 * i_zz * (alpha * 150.0).powi(2);
    assert!((peak / rigid - 1.0).abs() < 1e-2, "peak energy {peak} vs {rigid}");
    // The profile's last row (0 N·m from 300 s): no work after it.
    assert!(rows.last().unwrap()[e] < 1e-3 * peak);
}

#[test]
fn a_renamed_copy_of_a_bundled_file_runs_on_its_compiled_solver() {
    // The solver's digest ignores the file's name and folder.
    let copy = temp("my_four_bar.toml");
    std::fs::copy(common::root().join("mechanisms/four_bar.toml"), &copy).unwrap();
    let (a, b) = (temp("renamed.csv"), temp("original.csv"));
    let args = ["--end", "0.5", "--no-plot"];
    let renamed = flexloop(
        &[
            &["simulate", copy.to_str().unwrap(), "-o", a.to_str().unwrap()],
            &args[..],
        ]
        .concat(),
    );
    let stderr = String::from_utf8_lossy(&renamed.stderr);
    assert!(stderr.contains("solver: generated (compiled in)"), "{stderr}");
    simulate("mechanisms/four_bar.toml", "generated", &b, &args);
    assert_eq!(
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap()
    );
}

/// Runs a simulation expected to fail; returns its message and the CSV.
fn failing(args: &[&str], csv_path: &Path) -> (String, Vec<Vec<f64>>) {
    let mut all = vec!["simulate"];
    all.extend(args);
    all.extend(["-o", csv_path.to_str().unwrap()]);
    let out = flexloop(&all);
    assert!(!out.status.success(), "{args:?} must fail");
    let message = String::from_utf8_lossy(&out.stderr).into_owned();
    let rows = if csv_path.exists() {
        csv(csv_path).1
    } else {
        Vec::new()
    };
    (message, rows)
}

#[test]
fn failures_exit_nonzero_and_keep_the_rows_before_them() {
    // A stiff flexible arm under RK4 with a step far beyond its stability
    // limit diverges: the rows before the blow-up stay in the file.
    let state = temp("arm.json");
    std::fs::write(&state, r#"{"inputs": [0.5, 0, 0, 0]}"#).unwrap();
    let out = temp("arm.csv");
    let args = ["mechanisms/flexible_arm.toml", "--state", state.to_str().unwrap()];
    let (message, rows) = failing(
        &[
            &args[..],
            &["--integrator", "rk4", "--step", "0.05", "--end", "5"],
        ]
        .concat(),
        &out,
    );
    assert!(message.contains("the simulation stopped at t = "), "{message}");
    assert!(message.contains("non-finite"), "{message}");
    assert!(
        message.contains("holds every sample before the failure"),
        "{message}"
    );
    assert!(rows.len() >= 2, "rows before the failure are kept");
    assert!(
        rows.iter().flatten().all(|v| v.is_finite()),
        "and they are finite"
    );
    assert_eq!(rows[1][0], 0.01);
    let svg = std::fs::read_to_string(out.with_extension("svg")).unwrap();
    assert!(
        svg.contains("stopped early"),
        "the plot shows the samples before the failure"
    );
    assert!(message.contains("arm.svg plots them"), "{message}");

    // One Newton iteration cannot reach 1e-15 after a large RK4 step.
    let out = temp("newton.csv");
    let (message, rows) = failing(
        &[
            "mechanisms/four_bar.toml",
            "--integrator",
            "rk4",
            "--step",
            "0.05",
            "--newton-iterations",
            "1",
            "--newton-tol",
            "1e-15",
        ],
        &out,
    );
    assert!(
        message.contains("loop-closure projection did not converge"),
        "{message}"
    );
    assert!(
        message.contains("in `coupler_rocker.force"),
        "names the loop: {message}"
    );
    assert!(!rows.is_empty(), "the samples before the failure are kept");

    // A malformed mechanism file: where, what, and no CSV.
    let bad = temp("bad.toml");
    std::fs::write(&bad, "gravity = [0.0, 0.0, -9.81]\n[[body]]\nname = 3\n").unwrap();
    let out = temp("bad.csv");
    let (message, rows) = failing(&[bad.to_str().unwrap()], &out);
    assert!(message.contains("bad.toml:3:8"), "{message}");
    assert!(rows.is_empty() && !out.exists() && !out.with_extension("svg").exists());
}

#[test]
fn a_bad_input_profile_is_refused_before_the_run() {
    let profile = temp("bad-profile.csv");
    std::fs::write(&profile, "t,slew.tz\n0,0.1\n0,0.2\n").unwrap();
    let out = temp("bad-profile-run.csv");
    let (message, rows) = failing(
        &[
            "mechanisms/solar_sail.toml",
            "--inputs",
            profile.to_str().unwrap(),
        ],
        &out,
    );
    assert!(
        message.contains("bad-profile.csv:3:1: t = 0 does not follow"),
        "{message}"
    );
    assert!(rows.is_empty(), "nothing integrated");
}

#[test]
fn loop_end_nodes_coincide_along_assembled_runs() {
    // --nodes writes each node's position (ground axes, elastic deflection
    // included); the loops' two ends must coincide to the closure residual
    // of the same row (max |p|, ≤ the 1e-12 projection tolerance), checked
    // through an independent output: the node kinematics, not p(q).
    let column = |header: &[String], name: &str| header.iter().position(|h| h == name).unwrap();
    let out = temp("four-bar-nodes.csv");
    let nodes = ["--nodes", "coupler.tip,rocker.tip", "--no-plot"];
    simulate("mechanisms/four_bar.toml", "generated", &out, &nodes);
    let (header, rows) = csv(&out);
    let drift = column(&header, "position_drift");
    for axis in ["x", "z"] {
        let (a, b) = (
            column(&header, &format!("coupler.tip.{axis}")),
            column(&header, &format!("rocker.tip.{axis}")),
        );
        for r in &rows {
            assert!((r[a] - r[b]).abs() <= r[drift] + 1e-14, "t = {}: {axis}", r[0]);
        }
    }
    // The multiloop's flexible link tips stay on their ground pins (the
    // file's [ground] nodes) with the links vibrating.
    let out = temp("multiloop-nodes.csv");
    let args = [
        "--end",
        "0.005",
        "--nodes",
        "link3.tip,link6.tip,link8.tip",
        "--no-plot",
    ];
    simulate("mechanisms/multiloop_4.toml", "generated", &out, &args);
    let (header, rows) = csv(&out);
    let pins = [
        ("link3.tip", 2.732050807569),
        ("link6.tip", 5.464101615138),
        ("link8.tip", 6.996190501376),
    ];
    let drift = column(&header, "position_drift");
    for (tip, x) in pins {
        let (cx, cy, cz) = (
            column(&header, &format!("{tip}.x")),
            column(&header, &format!("{tip}.y")),
            column(&header, &format!("{tip}.z")),
        );
        for r in &rows {
            let gap = (r[cx] - x).abs().max(r[cy].abs()).max(r[cz].abs());
            // p(q) is the same difference in ground axes; 1e-14 for the
            // rounding of a 7 m coordinate.
            assert!(gap <= r[drift] + 1e-14, "{tip} at t = {}: {gap:e}", r[0]);
        }
    }
    // A node that does not exist: the list of nodes, nothing written.
    let out = temp("no-such-node.csv");
    let (message, rows) = failing(&["mechanisms/four_bar.toml", "--nodes", "coupler.tipp"], &out);
    assert!(message.contains("`coupler.tipp` is not a node"), "{message}");
    assert!(message.contains("coupler.tip, rocker.origin"), "{message}");
    assert!(rows.is_empty() && !out.exists());
}

#[test]
fn loop_loads_in_ground_axes_are_the_references_at_every_row() {
    // --loop-loads writes each loop's λ as its load on node b in ground
    // axes. Recomputed by the reference from the same row's q and λ (the
    // CSV's shortest round-trip text is exact), they agree to the node
    // frames' round-off times |λ| (check::NODE_TOL relative).
    for (file, end) in [
        ("mechanisms/four_bar.toml", "1"),
        ("mechanisms/multiloop_4.toml", "0.005"),
    ] {
        let out = temp("loop-loads.csv");
        simulate(
            file,
            "generated",
            &out,
            &["--end", end, "--loop-loads", "--no-plot"],
        );
        let (header, rows) = csv(&out);
        let model = flexloop_model::load(common::root().join(file)).unwrap();
        let reference = flexloop_reference::Reference::new(model);
        let (model, layout) = (reference.model(), &reference.plan().layout);
        let q_at = header.iter().position(|h| h == "t").unwrap() + 1;
        let lambda_at = header.iter().position(|h| h.starts_with("lambda:")).unwrap();
        for r in &rows {
            let q = nalgebra::DVector::from_column_slice(&r[q_at..q_at + layout.coordinates]);
            let lambda =
                nalgebra::DVector::from_column_slice(&r[lambda_at..lambda_at + layout.constraint_rows]);
            let want = reference.loop_loads(&q, &lambda).unwrap();
            for (lp, w) in model.loops.iter().zip(&want) {
                let parts = ["fx", "fy", "fz", "mx", "my", "mz"];
                let expect = w.force.iter().chain(w.moment.iter());
                for (part, e) in parts.iter().zip(expect) {
                    let name = format!("{}.{part}", lp.name);
                    let c = header
                        .iter()
                        .position(|h| *h == name)
                        .unwrap_or_else(|| panic!("no {name}"));
                    let tol = check::NODE_TOL * lambda.amax().max(1.0);
                    assert!(
                        (r[c] - e).abs() <= tol,
                        "{file} t = {}: {name} {} vs {e}",
                        r[0],
                        r[c]
                    );
                }
            }
        }
    }
}

/// `--relax` with the stiff integrator watching the joints, as a user of a
/// flexible mechanism runs it: the joint coordinates follow a tight
/// Dormand–Prince run from the same relaxed start, in far fewer steps; run
/// without either option, the stiff integrator says what they do; the
/// option is refused where it means nothing.
#[test]
fn a_relaxed_start_lets_the_stiff_integrator_step_over_the_modes() {
    let file = "mechanisms/whirling_chain_4.toml";
    let run = |name: &str, extra: &[&str]| {
        let path = temp(name);
        let mut args = vec!["--relax", "--end", "0.1", "--no-plot"];
        args.extend(extra);
        let summary = simulate(file, "generated", &path, &args);
        (summary, csv(&path))
    };
    let (_, (header, tight)) = run("relaxed_dp.csv", &["--rtol", "1e-10", "--atol", "1e-12"]);
    let (summary, (_, stiff)) = run(
        "relaxed_rosenbrock.csv",
        &[
            "--integrator",
            "rosenbrock",
            "--error-on",
            "joints",
            "--rtol",
            "1e-6",
            "--atol",
            "1e-8",
        ],
    );
    let joints: Vec<usize> = (1..header.len())
        .filter(|&c| header[c].contains(".q") && !header[c].contains(".mode"))
        .collect();
    assert!(joints.len() >= 16, "{header:?}");
    let worst = tight
        .iter()
        .zip(&stiff)
        .flat_map(|(a, b)| joints.iter().map(move |&c| (a[c] - b[c]).abs()))
        .fold(0.0, f64::max);
    let steps = summary_value(&summary, "steps");
    eprintln!("relaxed whirling_chain_4, 0.1 s: Rosenbrock {steps} steps, joint error {worst:.1e}");
    // rtol 1e-6 on the joints over 0.1 s of a 0.5 rev/s whirl: measured
    // 2.4e-8 rad. Steps: measured 37, where Dormand–Prince is held to ~160
    // by the 1.3 kHz modes' stability limit; 60 allows for another
    // platform's step sequence.
    assert!(worst < 1e-6, "{worst:e}");
    assert!(steps <= 60.0, "{steps} steps");
    // Run as a user first would (neither option): the notes name both.
    let out = flexloop(&[
        "simulate",
        file,
        "--integrator",
        "rosenbrock",
        "--end",
        "0.001",
        "--no-plot",
        "-o",
        temp("rosenbrock_as_is.csv").to_str().unwrap(),
    ]);
    let notes = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{notes}");
    for help in ["--relax starts them deflected", "--error-on joints controls"] {
        assert!(notes.contains(help), "no `{help}` in\n{notes}");
    }
    let (message, _) = failing(
        &[file, "--error-on", "joints", "--end", "0.1", "--no-plot"],
        &temp("error_on_without_rosenbrock.csv"),
    );
    assert!(
        message.contains("--error-on applies to --integrator rosenbrock"),
        "{message}"
    );
}
