//! `flexloop linearize`, run as a user runs it, against closed forms: a
//! welded beam's modal frequencies and damping ratios, a pendulum's
//! small-oscillation frequency, and the four-bar's one-dof frequency about
//! its hanging equilibrium, derived here from the reference's energy.

mod common;

use common::{flexloop, root};
use flexloop_model::load_str;
use flexloop_reference::{Reference, State};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use std::path::PathBuf;

fn temp(name: &str, text: &str) -> PathBuf {
    let path = common::temp("linearize", name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The JSON the command writes with `--json`, after it succeeded.
fn linearize(file: &str, extra: &[&str], name: &str) -> Value {
    let json = common::temp("linearize", &format!("{name}.json"));
    let mut args = vec!["linearize", file, "--json", json.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = flexloop(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

/// (natural frequency Hz, damping ratio) of every mode with λ ≠ 0.
fn oscillations(v: &Value) -> Vec<(f64, f64)> {
    v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| !m["damping_ratio"].is_null())
        .map(|m| {
            (
                m["frequency_hz"].as_f64().unwrap(),
                m["damping_ratio"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_welded_beam_has_its_modal_frequencies_and_damping() {
    use flexloop_model::modal::{BeamSpec, Direction, MassModelKind, Section};
    let spec = BeamSpec {
        length: 1.5,
        direction: Direction::PlusZ,
        elements: 16,
        modes: 4,
        mass_model: MassModelKind::Consistent,
        density: 7850.0,
        youngs_modulus: 210e9,
        shear_modulus: 80.8e9,
        section: Section::rectangle(0.03, 0.01),
        damping_ratio: 0.02,
        static_correction: false,
    };
    let fe = spec.solve().unwrap();
    let file = temp(
        "welded_beam.toml",
        "gravity = [0.0, 0.0, -9.81]\n[[body]]\nname = \"beam\"\n[body.beam]\nlength = 1.5\ndirection = \"+z\"\n\
         elements = 16\nmodes = 4\ndensity = 7850.0\nyoungs_modulus = 210.0e9\nshear_modulus = 80.8e9\n\
         damping_ratio = 0.02\nsection = { shape = \"rectangle\", width = 0.03, height = 0.01 }\n\
         [[joint]]\nname = \"clamp\"\nkind = \"weld\"\nparent = \"ground\"\nchild = \"beam\"\n",
    );
    let v = linearize(file.to_str().unwrap(), &["--equilibrium"], "welded_beam");
    let modes = oscillations(&v);
    assert_eq!(modes.len(), 4);
    // Welded, the modal equations are E q̈ + 2ζωE q̇ + ω²E q = 0 (gravity
    // only loads them): λ = ω(−ζ ± i√(1 − ζ²)) exactly, to the eigen-solve's
    // rounding (~1e-13 of the 2e3 rad/s spectrum).
    for ((f, z), want) in modes.iter().zip(&fe.frequencies) {
        let want = want / std::f64::consts::TAU;
        assert!((f / want - 1.0).abs() < 1e-10, "{f} Hz vs {want} Hz");
        assert!((z - 0.02).abs() < 1e-10, "damping {z}");
    }
    // And the first is the Euler–Bernoulli cantilever's, βL = 1.8751, less
    // the rotary inertia's and the 16 elements' < 0.1 %.
    let (e, rho, l) = (210e9, 7850.0, 1.5_f64);
    let i = 0.03 * 0.01_f64.powi(3) / 12.0;
    let a = 0.03 * 0.01;
    let first =
        1.875_104_068_711_961_f64.powi(2) * (e * i / (rho * a * l.powi(4))).sqrt() / std::f64::consts::TAU;
    assert!(
        (modes[0].0 / first - 1.0).abs() < 1e-3,
        "{} vs {first}",
        modes[0].0
    );
}

#[test]
fn a_pendulum_at_rest_swings_at_its_small_oscillation_frequency() {
    // From the file's 60°, --equilibrium finds the hanging rod; then
    // ω² = m g c / (I_pin), I_pin = I_c + m c² across the pin (0.083358 +
    // 0.25 kg m², c = 0.5 m, m = 1 kg).
    let v = linearize(
        root().join("mechanisms/pendulum.toml").to_str().unwrap(),
        &["--equilibrium"],
        "pendulum",
    );
    let q = v["state"]["q"][0].as_f64().unwrap();
    assert!((q + std::f64::consts::FRAC_PI_2).abs() < 1e-12, "rest at {q}");
    let omega = (9.81 * 0.5 / (0.083358 + 0.25_f64)).sqrt();
    let modes = oscillations(&v);
    assert_eq!(modes.len(), 1);
    // The Jacobian is exact: only the eigen-solve's rounding is left.
    assert!((modes[0].0 * std::f64::consts::TAU / omega - 1.0).abs() < 1e-12);
    assert!(modes[0].1.abs() < 1e-12);
    // The minimal A of one dof is [[0, 1], [−ω², 0]].
    let a = &v["minimal"]["a"];
    assert!((a[1][0].as_f64().unwrap() + omega * omega).abs() < 1e-11 * omega * omega);
    assert_eq!(a[0][1].as_f64().unwrap(), 1.0);
}

/// The four-bar as one dof, the crank angle θ: the other two joint angles
/// closed by Newton on the reference's loop rows.
struct OneDof {
    reference: Reference,
}

impl OneDof {
    fn closed(&self, theta: f64, guess: &DVector<f64>) -> DVector<f64> {
        let mut q = guess.clone();
        q[0] = theta;
        for _ in 0..50 {
            let (a, p) = self.reference.constraints(&q).unwrap();
            if p.amax() < 1e-15 {
                break;
            }
            let step = a.columns(1, 2).into_owned().lu().solve(&p).unwrap();
            q[1] -= step[0];
            q[2] -= step[1];
        }
        q
    }

    /// Potential energy at rest.
    fn potential(&self, q: &DVector<f64>) -> f64 {
        let e = self.reference.energy(&State {
            q: q.clone(),
            u: DVector::zeros(3),
        });
        e.unwrap().total()
    }

    /// M_eff(θ) with T = ½ M_eff θ̇²: the speeds the loop allows at θ̇ = 1.
    fn inertia(&self, q: &DVector<f64>) -> f64 {
        let (a, _) = self.reference.constraints(q).unwrap();
        let rest = -a
            .columns(1, 2)
            .into_owned()
            .lu()
            .solve(&a.column(0).into_owned())
            .unwrap();
        let u = DVector::from_vec(vec![1.0, rest[0], rest[1]]);
        let e = self.reference.energy(&State { q: q.clone(), u }).unwrap();
        2.0 * e.kinetic
    }
}

#[test]
fn the_four_bar_oscillates_about_its_hanging_equilibrium() {
    let path = root().join("mechanisms/four_bar.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let model = load_str(&text, "four_bar.toml").unwrap();
    let dof = OneDof {
        reference: Reference::new(model),
    };
    let mut q = dof.reference.initial_state().q;
    // V'(θ) = 0 by Newton on central differences, from the crank hanging
    // down; h = 1e-3 keeps the truncation (h²V⁗/12) and the rounding
    // (εV/h²) of V'' both near 1e-7 relative.
    let h = 1e-3;
    let v = |t: f64, q: &DVector<f64>| dof.potential(&dof.closed(t, q));
    let mut theta = -1.2;
    q = dof.closed(theta, &q);
    for _ in 0..30 {
        let d1 = (v(theta + h, &q) - v(theta - h, &q)) / (2.0 * h);
        let d2 = (v(theta + h, &q) - 2.0 * v(theta, &q) + v(theta - h, &q)) / (h * h);
        theta -= d1 / d2;
        q = dof.closed(theta, &q);
        if d1.abs() < 1e-12 {
            break;
        }
    }
    let d2 = (v(theta + h, &q) - 2.0 * v(theta, &q) + v(theta - h, &q)) / (h * h);
    assert!(d2 > 0.0, "a stable equilibrium");
    let omega = (d2 / dof.inertia(&q)).sqrt();
    // Start the command near (not at) it: --equilibrium must find it.
    let start = dof.closed(theta + 0.05, &q);
    let state = temp(
        "four_bar_state.json",
        &format!("{{\"q\": [{}, {}, {}]}}", start[0], start[1], start[2]),
    );
    let v = linearize(
        path.to_str().unwrap(),
        &["--equilibrium", "--state", state.to_str().unwrap()],
        "four_bar",
    );
    let rest = v["state"]["q"][0].as_f64().unwrap();
    assert!((rest - theta).abs() < 1e-6, "rest at {rest} vs {theta}");
    let modes = oscillations(&v);
    assert_eq!(modes.len(), 1, "{modes:?}");
    // The derivation's differences leave ~1e-7 in ω²: 1e-6 in ω.
    assert!(
        (modes[0].0 * std::f64::consts::TAU / omega - 1.0).abs() < 1e-6,
        "{} Hz vs {} Hz",
        modes[0].0,
        omega / std::f64::consts::TAU
    );
    let basis = &v["minimal"]["basis"];
    let n = DMatrix::from_fn(3, 1, |i, _| basis[i][0].as_f64().unwrap());
    assert!((n.norm() - 1.0).abs() < 1e-12, "an orthonormal basis");
}

#[test]
fn the_table_names_the_modes_and_bad_files_get_errors() {
    let out = flexloop(&[
        "linearize",
        root().join("mechanisms/flexible_arm.toml").to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("2 zero eigenvalues"), "{text}");
    assert!(text.contains("arm.mode1"), "{text}");
    let pendulum = root().join("mechanisms/pendulum.toml");
    let pendulum = pendulum.to_str().unwrap();
    let fails = |args: &[&str], says: &str| {
        let out = flexloop(args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says) && !err.contains("panicked"), "{err}");
    };
    fails(&["linearize", "no/such/file.toml"], "error");
    let dir = common::temp("linearize", "a_directory");
    std::fs::create_dir_all(&dir).unwrap();
    fails(
        &["linearize", pendulum, "--json", dir.to_str().unwrap()],
        "is a directory",
    );
    // The JSON may not replace the mechanism or the state file.
    let copy = temp("pendulum_copy.toml", &std::fs::read_to_string(pendulum).unwrap());
    let copy = copy.to_str().unwrap();
    fails(&["linearize", copy, "--json", copy], "is an input of the command");
    assert!(
        std::fs::read_to_string(copy).unwrap().contains("[[body]]"),
        "the file survives"
    );
    let state = temp("state_kept.json", "{\"q\": [-1.0]}");
    let state = state.to_str().unwrap();
    fails(
        &["linearize", pendulum, "--state", state, "--json", state],
        "is an input of the command",
    );
    assert_eq!(std::fs::read_to_string(state).unwrap(), "{\"q\": [-1.0]}");
    let far = temp("far.json", "{\"q\": [1e308]}");
    fails(
        &[
            "linearize",
            pendulum,
            "--equilibrium",
            "--state",
            far.to_str().unwrap(),
        ],
        "no rest state found",
    );
}
