//! `flexloop check` and `flexloop modal beam`, run as a user runs them.

mod common;

use common::flexloop;
use std::collections::HashMap;
use std::process::Output;

/// The `key value` lines at the top of the report.
fn counts(out: &Output) -> HashMap<String, String> {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone())
        .unwrap()
        .lines()
        .take_while(|l| !l.is_empty())
        .filter_map(|l| {
            l.split_once(' ')
                .map(|(k, v)| (k.to_string(), v.trim().to_string()))
        })
        .collect()
}

#[test]
fn check_reports_the_counts_of_the_four_bar() {
    let c = counts(&flexloop(&["check", "mechanisms/four_bar.toml"]));
    // Three revolute joints (one coordinate and one speed each); the loop
    // constrains the two in-plane translations: mobility 3 − 2 = 1.
    assert_eq!(c["bodies"], "3 (3 rigid, 0 flexible)");
    assert_eq!(c["joints"], "3 (revolute 3)");
    assert_eq!(c["coordinates"], "3 (0 quaternions)");
    assert_eq!(c["speeds"], "3 (3 joint, 0 modal)");
    assert_eq!(c["loops"], "1");
    assert_eq!(c["constraints"], "2");
    assert!(c["mobility"].starts_with("1 "), "{}", c["mobility"]);
    assert_eq!(c["inputs"], "1");
    // The operation count is the one `flexloop generate` writes in the
    // header, and the dense ablation's is larger.
    let flops: Vec<u64> = c["flops"]
        .split(|ch: char| !ch.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    let generated = flexloop(&["generate", "mechanisms/four_bar.toml"]);
    let header = String::from_utf8(generated.stdout).unwrap();
    let per_call = format!("Floating-point operations: {} per derivatives call", flops[0]);
    assert!(
        header.lines().nth(2).unwrap().contains(&per_call),
        "{}",
        c["flops"]
    );
    assert!(flops[0] > 0 && flops[1] > flops[0], "{}", c["flops"]);
}

#[test]
fn check_reports_the_counts_of_the_satellite() {
    let c = counts(&flexloop(&["check", "mechanisms/satellite_boom.toml"]));
    // Free joint: quaternion + position = 7 coordinates, 6 speeds; the hinge
    // 1 + 1; the boom's modal file holds 6 modes. Inputs: the hinge torque and
    // the thruster's 3 forces and 3 torques.
    assert_eq!(c["joints"], "2 (revolute 1, free 1)");
    assert_eq!(c["coordinates"], "14 (1 quaternion)");
    assert_eq!(c["speeds"], "13 (7 joint, 6 modal)");
    assert_eq!(c["modes"], "6");
    assert_eq!(c["inputs"], "7");
    assert!(c["mobility"].starts_with("13 "));
}

#[test]
fn check_of_a_bad_file_fails_with_the_location() {
    let out = flexloop(&["check", "model/tests/data/invalid/axis_not_unit.toml"]);
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("axis_not_unit.toml:12:8"), "{err}");
    assert!(
        err.contains("is not a unit vector") && err.contains("help:"),
        "{err}"
    );
}

#[test]
fn modal_beam_writes_a_file_that_a_mechanism_can_use() {
    let dir = std::env::temp_dir().join(format!("flexloop-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = dir.join("arm.modal.toml");
    let beam: Vec<&str> = "modal beam --length 1 --elements 10 --modes 3 --density 2700 \
        --youngs-modulus 70e9 --shear-modulus 26e9 --section circle --diameter 0.02"
        .split_whitespace()
        .collect();
    let out = flexloop(&[&beam[..], &["--node", "tip=1,0,0", "-o", data.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mechanism = dir.join("arm.toml");
    std::fs::write(
        &mechanism,
        "[[body]]\nname = \"arm\"\nmodal_file = \"arm.modal.toml\"\n\
         [[joint]]\nname = \"pin\"\nkind = \"revolute\"\nparent = \"ground\"\nchild = \"arm\"\naxis = [0.0, 0.0, 1.0]\n\
         [[load]]\nname = \"tip_push\"\nnode = \"arm.tip\"\nforce = true\n",
    )
    .unwrap();
    let c = counts(&flexloop(&["check", mechanism.to_str().unwrap()]));
    assert_eq!(c["speeds"], "4 (1 joint, 3 modal)");
    assert_eq!(c["inputs"], "3");
    // With the static correction: the six root accelerations' residual
    // shapes after the three modes (model/tests/static_correction.rs).
    let out = flexloop(
        &[
            &beam[..],
            &[
                "--static-correction",
                "--node",
                "tip=1,0,0",
                "-o",
                data.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&data).unwrap();
    assert!(text.contains("(3 modes + 6 static corrections)"), "{text}");
    let c = counts(&flexloop(&["check", mechanism.to_str().unwrap()]));
    assert_eq!(c["speeds"], "10 (1 joint, 9 modal)");
    // A node beyond the tip is refused with a message, not a panic.
    let bad = dir.join("bad.toml");
    let out = flexloop(&[&beam[..], &["--node", "tip=2,0,0", "-o", bad.to_str().unwrap()]].concat());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("beyond the beam tip"));
    assert!(!bad.exists(), "nothing is written on error");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn check_says_which_kinematics_each_flexible_body_runs() {
    let arm = std::fs::read_to_string(common::root().join("mechanisms/flexible_arm.toml")).unwrap();
    let with = |extra: &str, gravity: bool| {
        let mut text = arm.replacen("[body.beam]", &format!("{extra}\n[body.beam]"), 1);
        if gravity {
            text = text.replacen("[[body]]", "gravity = [0.0, -9.81, 0.0]\n\n[[body]]", 1);
        }
        let path = common::temp("check-kinematics", "arm.toml");
        std::fs::write(&path, text).unwrap();
        let out = flexloop(&["check", path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    // The paper's kinematics drop half of ω × φ for a beam (the fields of
    // rotation across its axis are axial); under gravity that is a warning.
    let paper = with("", true);
    assert!(
        paper.contains("kinematics: paper's (Eq. 5): 50 % of ω × φq"),
        "{paper}"
    );
    assert!(paper.contains("warning: under gravity"), "{paper}");
    assert!(!with("", false).contains("warning: under gravity"));
    let exact = with("kinematics = \"exact\"", true);
    assert!(
        exact.contains("exact (Eq. 1), without geometric stiffness"),
        "{exact}"
    );
    let stiffened = with("kinematics = \"exact\"\ngeometric_stiffness = true", true);
    assert!(
        stiffened.contains("exact (Eq. 1) with geometric stiffness"),
        "{stiffened}"
    );
}

#[test]
fn check_says_when_clamped_modes_miss_a_turning_root() {
    // flexible_arm.toml: a beam on a revolute joint with clamped modes. Its
    // second frequency pinned about the joint axis comes out 4.6 % above
    // the one with the static correction (a Ritz bound from below: the
    // corrected basis contains these modes; model/tests/static_correction.rs
    // checks the corrected frequencies against the pinned-free closed form).
    let arm = std::fs::read_to_string(common::root().join("mechanisms/flexible_arm.toml")).unwrap();
    let check = |text: &str| {
        let path = common::temp("check-basis", "arm.toml");
        std::fs::write(&path, text).unwrap();
        let out = flexloop(&["check", path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let plain = check(&arm);
    assert!(plain.contains("pinned about its joint axis: "), "{plain}");
    assert!(
        plain.contains("too stiff; set static_correction = true"),
        "{plain}"
    );
    let corrected = check(&arm.replacen("[body.beam]", "[body.beam]\nstatic_correction = true", 1));
    assert!(!corrected.contains("pinned about its joint axis"), "{corrected}");
    assert!(corrected.contains("static bending"), "{corrected}");
}

#[test]
fn a_urdf_file_is_checked_directly_and_imports_to_the_same_mechanism() {
    // The Panda of mechanisms/urdf: 7 revolute arm joints, the hand welded
    // to the flange, two finger slides.
    let c = counts(&flexloop(&["check", "mechanisms/urdf/panda.urdf"]));
    assert_eq!(c["bodies"], "10 (10 rigid, 0 flexible)");
    assert_eq!(c["joints"], "10 (revolute 7, slider 2, weld 1)");
    assert_eq!(c["inputs"], "9");
    // `import urdf -o` writes a mechanism file `check` reads to the same report.
    let dir = common::temp("check", "");
    let toml = dir.join("panda.toml");
    let out = flexloop(&[
        "import",
        "urdf",
        "mechanisms/urdf/panda.urdf",
        "-o",
        toml.to_str().unwrap(),
    ]);
    let notes = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{notes}");
    assert!(
        notes.contains("note: joint `panda_finger_joint2`: <mimic> dropped"),
        "{notes}"
    );
    let direct = counts(&flexloop(&["check", "mechanisms/urdf/panda.urdf"]));
    let mut written = counts(&flexloop(&["check", toml.to_str().unwrap()]));
    written.insert("file".into(), direct["file"].clone());
    assert_eq!(written, direct);
    // The URDF itself is never the output.
    let out = flexloop(&[
        "import",
        "urdf",
        "mechanisms/urdf/panda.urdf",
        "-o",
        "mechanisms/urdf/panda.urdf",
    ]);
    assert_eq!(out.status.code(), Some(1));
    // A broken URDF names its line.
    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, "<robot name=\"r\">\n  <link name=\"a\"/>\n  <joint name=\"j\" type=\"revolute\">\n    <parent link=\"a\"/>\n    <child link=\"b\"/>\n  </joint>\n</robot>\n").unwrap();
    let out = flexloop(&["check", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("bad.urdf:5:5") && err.contains("joint `j` names link `b`, which is not in the file"),
        "{err}"
    );
}

/// Bricard's linkage closed by a full revolute cut: Grübler counts 5 − 5 =
/// 0 dof, but the linkage is known to move with 1 (Bricard 1897; the IFToMM
/// benchmark A04), so the cut's 5 rows have rank 4 at every configuration.
/// `check` says so, names the implied row (rows are taken rotations first,
/// so the loop keeps its two tilt rows) and offers the 4-row cut. The
/// planar four-bar closed by a revolute loop: rank 2 of 5 (in-plane
/// translations only), and the cut offered is `four_bar.toml`'s own.
#[test]
fn check_reports_the_constraint_rank_and_names_the_implied_rows() {
    let out = flexloop(&["check", "reference/tests/data/bricard.toml"]);
    let c = counts(&out);
    assert!(c["mobility"].starts_with("0 "), "{}", c["mobility"]);
    assert!(
        c["rank"].starts_with("4 of 5 constraint rows at the initial state: mobility 1"),
        "{}",
        c["rank"]
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("loop `j6`: row j6.force3 is implied by the others"),
        "{text}"
    );
    assert!(
        text.contains("translations = [[1, 0, 0], [0, 1, 0]], rotations = [[0, 0, 1], [0, -1, 0]]"),
        "{text}"
    );
    let out = flexloop(&["check", "reference/tests/data/four_bar_revolute.toml"]);
    assert!(counts(&out)["rank"].starts_with("2 of 5"));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("translations = [[1, 0, 0], [0, 0, 1]], rotations = []"),
        "{text}"
    );
}

/// A rod pinned to ground by a revolute joint whose tip is also held by a
/// spherical loop: one speed, and the loop's rows have rank 1 (the tip can
/// only move tangentially, along y): nothing can move, and `check` and
/// `simulate` say the linkage is locked.
#[test]
fn check_warns_of_a_locked_linkage() {
    let file = std::env::temp_dir().join(format!("locked_{}.toml", std::process::id()));
    std::fs::write(
        &file,
        "gravity = [0.0, 0.0, -9.81]\n[ground]\nnodes = { far = [1.0, 0.0, 0.0] }\n\
         [[body]]\nname = \"a\"\nmass = 1.0\ncenter_of_mass = [0.5, 0.0, 0.0]\n\
         principal_inertia = [1e-3, 0.08, 0.08]\nnodes = { tip = [1.0, 0.0, 0.0] }\n\
         [[joint]]\nname = \"ja\"\nkind = \"revolute\"\nparent = \"ground\"\nchild = \"a\"\naxis = [0.0, 0.0, 1.0]\n\
         [[loop]]\nname = \"pin\"\nkind = \"spherical\"\na = \"a.tip\"\nb = \"ground.far\"\n",
    )
    .unwrap();
    let out = flexloop(&["check", file.to_str().unwrap()]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("rank         1 of 3 constraint rows at the initial state: mobility 0"),
        "{text}"
    );
    assert!(text.contains("the linkage is locked there"), "{text}");
    // `simulate` says so too, naming the loop (on the reference: no compile).
    let csv = file.with_extension("csv");
    let args = [
        "simulate",
        file.to_str().unwrap(),
        "--end",
        "0.01",
        "--solver",
        "reference",
        "--no-plot",
    ];
    let out = flexloop(&[&args[..], &["-o", csv.to_str().unwrap()]].concat());
    let err = String::from_utf8(out.stderr).unwrap();
    std::fs::remove_file(&file).unwrap();
    std::fs::remove_file(&csv).unwrap();
    assert!(
        err.contains(
            "warning: the loops (`pin`) leave no motion at the assembled state (rank 1 = 1 free speeds)"
        ),
        "{err}"
    );
}

/// `generate --formulation customary`: the header names the customary
/// variables, and `INITIAL` holds the file's (efficient, absolute) speeds
/// as relative rates. Both rods of this double pendulum turn at 1.5 rad/s
/// absolute, so the elbow's relative rate is 0. The Jacobian is refused
/// for it with the reason.
#[test]
fn generate_customary_converts_the_initial_speeds_to_relative_rates() {
    let text = std::fs::read_to_string(common::root().join("mechanisms/double_pendulum.toml"))
        .unwrap()
        .replace(
            "initial = { coordinates = [0.0] }",
            "initial = { coordinates = [0.0], speeds = [1.5] }",
        )
        .replace("speeds = [0.0] }", "speeds = [1.5] }");
    let file = common::temp("generate", "double_pendulum_spinning.toml");
    std::fs::write(&file, text).unwrap();
    let f = file.to_str().unwrap();
    let source = |formulation: &str| {
        let out = flexloop(&["generate", f, "--formulation", formulation]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let (efficient, customary) = (source("recursive"), source("customary"));
    assert!(customary.contains("customary variables"), "{customary}");
    assert!(efficient.contains("ArrayStorage([[1.5, 1.5]])"), "{efficient}");
    assert!(customary.contains("ArrayStorage([[1.5, 0.0]])"), "{customary}");
    let refused = flexloop(&["generate", f, "--formulation", "customary", "--jacobian"]);
    assert!(!refused.status.success());
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("efficient variables only"),
        "{}",
        String::from_utf8_lossy(&refused.stderr)
    );
}

/// Joint speeds are the child's absolute rates: a child left at zero under
/// a turning parent starts still, and `check` says so with the speeds that
/// turn it along (the elbow's axis is the shoulder's, so they are the
/// shoulder's 1.5 rad/s).
#[test]
fn check_notes_a_child_held_still_under_a_turning_parent() {
    let pendulum = std::fs::read_to_string(common::root().join("mechanisms/double_pendulum.toml")).unwrap();
    let check = |shoulder: &str, elbow: &str| {
        let text = pendulum
            .replace(
                "initial = { coordinates = [0.0] }",
                &format!("initial = {{ coordinates = [0.0], speeds = [{shoulder}] }}"),
            )
            .replace("speeds = [0.0] }", &format!("speeds = [{elbow}] }}"));
        let path = common::temp("check-still", "double_pendulum.toml");
        std::fs::write(&path, text).unwrap();
        let out = flexloop(&["check", path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let still = check("1.5", "0.0");
    assert!(
        still.contains("note: joint `elbow`: `lower` starts turning at 1.5 rad/s relative to its parent"),
        "{still}"
    );
    assert!(
        still.contains("set `initial = { speeds = [1.5] }` on joint `elbow`"),
        "{still}"
    );
    assert!(!check("1.5", "1.5").contains("note: joint"));
    assert!(!check("0.0", "0.0").contains("note: joint"));
}
