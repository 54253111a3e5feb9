//! Input as a hostile or careless user gives it: every case ends with a
//! clear error (or quietly, for a closed pipe) within seconds, never a
//! panic or a hang, and never overwrites or empties a file it should not.

mod common;

use common::{command, flexloop};
use std::path::{Path, PathBuf};
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

fn temp(name: &str) -> PathBuf {
    common::temp("hostile", name)
}

/// `flexloop args` started with its output piped to this test.
fn spawn(args: &[&str]) -> Child {
    command()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Runs `flexloop args`, killed after `limit` (a hang is a failure, not a
/// stuck test run).
fn bounded(args: &[&str], limit: Duration) -> Output {
    let mut child = spawn(args);
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("`flexloop {}` still ran after {limit:?}", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// The error text of a run that must fail cleanly.
fn refused(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    // `generate F | head -1`: the reader goes away while the source (far
    // more than a pipe buffer) is written. Exit 141 (128 + SIGPIPE), as a
    // shell reports a command the signal ended, and nothing on stderr but
    // the generator's own report, which is written after the source.
    let mut child = spawn(&["generate", "mechanisms/multiloop_4.toml"]);
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
}

#[test]
fn a_full_disk_on_stdout_is_a_clear_error() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        return; // Linux only.
    }
    for args in [
        &["eval", "mechanisms/pendulum.toml"][..],
        &["check", "mechanisms/pendulum.toml"],
    ] {
        let out = command()
            .args(args)
            .stdout(std::fs::File::create(full).unwrap())
            .output()
            .unwrap();
        let stderr = refused(&out);
        assert!(
            stderr.contains("error: cannot write to standard output"),
            "{stderr}"
        );
    }
}

#[test]
fn options_that_cannot_work_are_refused_before_any_file_is_touched() {
    // Each once hung at full CPU (zero or NaN tolerances: an error norm of
    // 0/0 that neither accepts nor shrinks the step) or emptied the CSV and
    // overwrote the plot before failing. Now: refused at once, files intact.
    let (csv, plot) = (temp("keep.csv"), temp("keep.svg"));
    let cases: [&[&str]; 6] = [
        &["--rtol", "0", "--atol", "0"],
        &["--rtol=-1"],
        &["--atol", "nan"],
        &["--newton-tol", "0"],
        &["--interval", "0"],
        &["--integrator", "rk4", "--step=-1"],
    ];
    for extra in cases {
        std::fs::write(&csv, "keep").unwrap();
        std::fs::write(&plot, "keep").unwrap();
        let mut args = vec![
            "simulate",
            "mechanisms/four_bar.toml",
            "-o",
            csv.to_str().unwrap(),
        ];
        args.extend(["--plot", plot.to_str().unwrap()]);
        args.extend(extra);
        let stderr = refused(&bounded(&args, Duration::from_secs(30)));
        assert!(stderr.contains("error: invalid options: "), "{extra:?}: {stderr}");
        assert_eq!(std::fs::read_to_string(&csv).unwrap(), "keep", "{extra:?}");
        assert_eq!(std::fs::read_to_string(&plot).unwrap(), "keep", "{extra:?}");
    }
}

#[test]
fn no_output_path_may_overwrite_an_input_or_another_output() {
    let mechanism = temp("fb.toml");
    let original = std::fs::read_to_string(common::root().join("mechanisms/four_bar.toml")).unwrap();
    std::fs::write(&mechanism, &original).unwrap();
    let (state, profile, csv) = (temp("st.json"), temp("profile.csv"), temp("x.csv"));
    std::fs::write(&state, "{}").unwrap();
    std::fs::write(&profile, "t\n0\n").unwrap();
    let m = mechanism.to_str().unwrap();
    let (s, p, c) = (
        state.to_str().unwrap(),
        profile.to_str().unwrap(),
        csv.to_str().unwrap(),
    );
    let cases: [(&[&str], &str); 5] = [
        (&["simulate", m, "-o", m], "is the mechanism file"),
        (&["simulate", m, "-o", c, "--plot", c], "is the CSV (-o)"),
        (
            &["simulate", m, "--state", s, "-o", c, "--plot", s],
            "is the state file (--state)",
        ),
        (
            &["simulate", m, "--inputs", p, "-o", p],
            "is the input profile (--inputs)",
        ),
        (&["generate", m, "-o", m], "is the mechanism file itself"),
    ];
    for (args, says) in cases {
        let stderr = refused(&flexloop(args));
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert_eq!(std::fs::read_to_string(&mechanism).unwrap(), original);
        assert_eq!(std::fs::read_to_string(&state).unwrap(), "{}");
        assert_eq!(std::fs::read_to_string(&profile).unwrap(), "t\n0\n");
        assert!(!csv.exists(), "{args:?}");
    }
    // A plot that cannot be written is found before the run, not after it.
    let stderr = refused(&flexloop(&[
        "simulate",
        m,
        "-o",
        c,
        "--plot",
        "/nonexistent/dir/p.svg",
    ]));
    assert!(stderr.contains("cannot write /nonexistent/dir/p.svg"), "{stderr}");
    assert!(!csv.exists());
}

#[test]
fn loops_stay_closed_at_unwrapped_angles_of_thousands_of_radians() {
    // A four-bar whose crank and coupler angles have run to ±4 000 rad (a
    // long run at 5 rad/s): p(q) can be computed no better than ε|q| times
    // A_c's scale, ~1.2e-12 here, so a fixed 1e-12 tolerance once stopped the
    // run ("did not converge"). Newton now stops at the rounding floor
    // (runtime::projection::rounding_floor, ≈ 5.7e-12 here).
    let turns = 636.0 * std::f64::consts::TAU;
    let state = temp("far.json");
    let q = [
        std::f64::consts::FRAC_PI_2 + turns,
        -0.9634703342657338 - turns,
        1.6127688890867264,
    ];
    std::fs::write(&state, format!(r#"{{"q": {q:?}, "u": [5.0, 0.0, 0.0]}}"#)).unwrap();
    let csv = temp("far.csv");
    let out = flexloop(&[
        "simulate",
        "mechanisms/four_bar.toml",
        "--state",
        state.to_str().unwrap(),
        "--end",
        "2",
        "--no-plot",
        "-o",
        csv.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let drift = header.iter().position(|h| *h == "position_drift").unwrap();
    let worst = (text.lines().skip(1))
        .map(|l| l.split(',').nth(drift).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    // The floor at |q| ≈ 4 000 with ‖A_c‖∞ ≈ 6.5 m: 5.7e-12; 1e-11 bounds it.
    assert!(worst < 1e-11, "closure drift {worst:e}");
}

#[test]
fn modal_beam_errors_say_error() {
    let out = flexloop(&[
        "modal",
        "beam",
        "--length",
        "1",
        "--elements",
        "2",
        "--modes",
        "20",
        "--density",
        "1",
        "--youngs-modulus",
        "1",
        "--shear-modulus",
        "1",
        "--section",
        "circle",
        "--diameter",
        "0.1",
        "-o",
        temp("b.toml").to_str().unwrap(),
    ]);
    let stderr = refused(&out);
    assert!(
        stderr.starts_with("error: --modes 20 exceeds the 12 dofs"),
        "{stderr}"
    );
}

#[test]
fn ctrl_c_keeps_the_rows_the_plot_and_the_summary() {
    // SIGINT during a 1 000 s run: it ends at the next sample like at its end
    // time (CSV flushed and renamed into place, plot written, summary
    // printed, "interrupted at t = …"), exit 130 (128 + SIGINT).
    let (csv, plot) = (temp("interrupted.csv"), temp("interrupted.svg"));
    let child = spawn(&[
        "simulate",
        "mechanisms/four_bar.toml",
        "--end",
        "1000",
        "--interval",
        "0.01",
        "-o",
        csv.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    // Rows are written under the CSV's temporary name while the run goes.
    let partial = csv.with_file_name(format!(".interrupted.csv.partial-{}", child.id()));
    let start = Instant::now();
    while std::fs::read_to_string(&partial).map_or(0, |t| t.lines().count()) < 3 {
        assert!(start.elapsed() < Duration::from_secs(60), "no rows after 60 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted at t = "), "{stderr}");
    assert!(
        stdout.contains("samples written to") && stdout.contains("plot written to"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let last: f64 = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(text.lines().count() >= 3 && last < 1000.0, "{last}");
    assert!(std::fs::read_to_string(&plot).unwrap().ends_with("</svg>\n"));
    assert!(!partial.exists());
}

#[test]
fn state_file_quaternions_are_made_unit_or_refused_naming_the_joint() {
    // multiloop_0 starts with the joint `ball1`'s quaternion in q[0..4].
    let initial: serde_json::Value =
        serde_json::from_slice(&flexloop(&["eval", "mechanisms/multiloop_0.toml"]).stdout).unwrap();
    let q: Vec<f64> = serde_json::from_value(initial["q"].clone()).unwrap();
    let with = |head: [f64; 4], name: &str| {
        let mut q = q.clone();
        q[..4].copy_from_slice(&head);
        let path = temp(name);
        std::fs::write(&path, serde_json::json!({ "q": q }).to_string()).unwrap();
        path
    };
    // Norm √5: divided by it, with a note; the evaluated point is unit.
    let long = with([2.0, 0.0, 0.0, 1.0], "q-long.json");
    let out = flexloop(&[
        "eval",
        "mechanisms/multiloop_0.toml",
        "--state",
        long.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the quaternion of joint `ball1` has norm 2.236"),
        "{stderr}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let head: Vec<f64> = serde_json::from_value(v["q"].clone()).unwrap();
    let expect = [2.0 / 5f64.sqrt(), 0.0, 0.0, 1.0 / 5f64.sqrt()];
    assert!(
        head.iter().zip(expect).all(|(a, b)| (a - b).abs() < 1e-15),
        "{:?}",
        &head[..4]
    );
    // Zero: refused, naming the joint.
    let zero = with([0.0; 4], "q-zero.json");
    let stderr = refused(&flexloop(&[
        "simulate",
        "mechanisms/multiloop_0.toml",
        "--state",
        zero.to_str().unwrap(),
    ]));
    assert!(
        stderr.contains("quaternion of joint `ball1`") && stderr.contains("gives no orientation"),
        "{stderr}"
    );
}

#[test]
fn a_far_assembly_is_reported_with_the_coordinate_it_moved() {
    // The four-bar's rocker started 1 rad off its closed angle: Newton
    // closes the loop and says which coordinate it moved, by how much.
    let initial: serde_json::Value =
        serde_json::from_slice(&flexloop(&["eval", "mechanisms/four_bar.toml"]).stdout).unwrap();
    let mut q: Vec<f64> = serde_json::from_value(initial["q"].clone()).unwrap();
    q[2] += 1.0;
    let state = temp("rocker-off.json");
    std::fs::write(&state, serde_json::json!({ "q": q }).to_string()).unwrap();
    let csv = temp("rocker-off.csv");
    let out = flexloop(&[
        "simulate",
        "mechanisms/four_bar.toml",
        "--state",
        state.to_str().unwrap(),
        "--end",
        "0.01",
        "--no-plot",
        "-o",
        csv.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("note: closing the loops moved `"), "{stderr}");
    // The bundled start is closed already: no note.
    let out = flexloop(&[
        "simulate",
        "mechanisms/four_bar.toml",
        "--end",
        "0.01",
        "--no-plot",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("note:"));
}
