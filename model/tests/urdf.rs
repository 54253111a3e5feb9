//! The URDF import: conventions checked against hand-written equivalents
//! and closed forms, the naming rule, and located errors for malformed
//! robots. (The bundled robots against Pinocchio: generated/tests/solvers/urdf.rs.)

use flexloop_model::urdf::import;
use flexloop_model::{Diagnostic, Model, Source, load_str};

fn imported(urdf: &str) -> (String, Vec<String>) {
    let i = import(&Source::new("r.urdf", urdf)).unwrap_or_else(|e| panic!("{e}"));
    (i.toml, i.notes)
}

fn model(urdf: &str) -> Model {
    let (toml, _) = imported(urdf);
    load_str(&toml, "r.toml").unwrap_or_else(|e| panic!("{e}\n{toml}"))
}

/// `<robot>` around `body`.
fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n{body}</robot>\n")
}

fn link(name: &str, inertial: &str) -> String {
    format!("  <link name=\"{name}\">{inertial}</link>\n")
}

const INERTIAL: &str = "<inertial><mass value=\"2\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.3\"/></inertial>";

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        "  <joint name=\"{name}\" type=\"{kind}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>{extra}\n  </joint>\n"
    )
}

/// The errors of importing `urdf`, as `file:line:column: message`.
fn errors(urdf: &str) -> Vec<String> {
    import(&Source::new("r.urdf", urdf))
        .expect_err("must be refused")
        .0
        .iter()
        .map(Diagnostic::short)
        .collect()
}

#[test]
fn an_inertial_frame_rotates_the_inertia_into_the_link_frame() {
    // Principal inertia [0.1, 0.2, 0.3] in a frame turned 90° about z is
    // [0.2, 0.1, 0.3] in the link frame; the center of mass is where the
    // inertial origin puts it.
    let rotated = "<inertial><origin xyz=\"0.1 0.2 0.3\" rpy=\"0 0 1.5707963267948966\"/><mass value=\"2\"/>\
                   <inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.3\"/></inertial>";
    let m = model(&robot(
        &(link("base", "") + &link("arm", rotated) + &joint("j", "continuous", "base", "arm", "")),
    ));
    let arm = &m.bodies[0].mass;
    let com = nalgebra::Vector3::new(0.1, 0.2, 0.3);
    let inertia = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(0.2, 0.1, 0.3));
    let want = flexloop_model::MassProperties::from_center(2.0, com, inertia);
    assert_eq!((arm.mass, arm.center_of_mass), (2.0, com));
    // The rotation of the diagonal tensor rounds at 1e-17.
    assert!(
        (arm.inertia_origin - want.inertia_origin).amax() < 1e-15,
        "{}",
        arm.inertia_origin
    );
}

#[test]
fn a_joint_origin_becomes_a_node_a_rotation_and_the_axis_in_the_parent_frame() {
    // Origin turned 90° about x: the joint's URDF axis z is -y in the parent
    // (Rx(90°) z = -y), the child frame is that rotation.
    let extra = "\n    <origin xyz=\"0 0 0.5\" rpy=\"1.5707963267948966 0 0\"/>\n    <axis xyz=\"0 0 2\"/>\n    <dynamics damping=\"0.7\" friction=\"0.1\"/>\n    <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";
    let urdf =
        robot(&(link("base", "") + &link("arm", INERTIAL) + &joint("j", "revolute", "base", "arm", extra)));
    let (toml, notes) = imported(&urdf);
    assert!(toml.contains("nodes = { j = [0.0, 0.0, 0.5] }"), "{toml}");
    assert!(toml.contains("parent = \"ground.j\""), "{toml}");
    assert!(toml.contains("spring = { damping = 0.7 }"), "{toml}");
    let m = load_str(&toml, "r.toml").unwrap();
    let j = &m.bodies[0].joint;
    let axis = match &j.kind {
        flexloop_model::JointKind::Revolute { axis } => *axis,
        other => panic!("{other:?}"),
    };
    assert!(
        (axis - nalgebra::Vector3::new(0.0, -1.0, 0.0)).amax() < 1e-15,
        "{axis}"
    );
    let expected = nalgebra::Rotation3::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
    assert!((j.rotation.matrix() - expected.matrix()).amax() < 1e-15);
    for note in [
        "joint `j`: axis of length 2 normalized",
        "joint `j`: friction 0.1 dropped (no Coulomb friction in the model)",
        "1 joint <limit>s dropped (the model has no joint limits)",
    ] {
        assert!(notes.iter().any(|n| n == note), "{note} not in {notes:#?}");
    }
}

#[test]
fn fixed_links_become_welds_nodes_or_ground() {
    // base ─fixed→ plate (massive, on ground: part of ground)
    //      ─revolute→ arm ─fixed→ tool (massless: a node of arm)
    //                     ─fixed→ weight (massive: a welded body)
    let origin = "\n    <origin xyz=\"1 0 0\"/>";
    let urdf = robot(
        &(link("base", "")
            + &link("plate", INERTIAL)
            + &link("arm", INERTIAL)
            + &link("tool", "")
            + &link("weight", INERTIAL)
            + &joint("to_plate", "fixed", "base", "plate", origin)
            + &joint("pivot", "revolute", "plate", "arm", origin)
            + &joint("to_tool", "fixed", "arm", "tool", origin)
            + &joint("to_weight", "fixed", "arm", "weight", origin)),
    );
    let (toml, notes) = imported(&urdf);
    let m = load_str(&toml, "r.toml").unwrap();
    let names: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["arm", "weight"]);
    // The pivot sits at plate's origin (1 m) plus its own (1 m).
    assert!(
        toml.contains("nodes = { plate = [1.0, 0.0, 0.0], pivot = [2.0, 0.0, 0.0] }"),
        "{toml}"
    );
    assert!(
        toml.contains("nodes = { tool = [1.0, 0.0, 0.0], to_weight = [1.0, 0.0, 0.0] }"),
        "{toml}"
    );
    assert!(toml.contains("kind = \"weld\""), "{toml}");
    assert!(
        notes.iter().any(|n| n.contains("`plate` is fixed to the root")),
        "{notes:#?}"
    );
}

#[test]
fn a_floating_joint_is_a_free_joint_starting_at_its_origin() {
    let extra = "\n    <origin xyz=\"0 0 1\" rpy=\"0.3 -0.2 0.1\"/>";
    let urdf = robot(
        &(link("world", "") + &link("body", INERTIAL) + &joint("float", "floating", "world", "body", extra)),
    );
    let m = model(&urdf);
    let j = &m.bodies[0].joint;
    assert!(matches!(j.kind, flexloop_model::JointKind::Free));
    // Coordinates: the quaternion [w, x, y, z] of R = Rz Ry Rx, then the position.
    let r = nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.2, 0.1);
    let c = &j.initial_coordinates;
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(c[0], c[1], c[2], c[3]));
    assert!(q.angle_to(&r) < 1e-15, "{q} vs {r}");
    assert_eq!((c[4], c[5], c[6]), (0.0, 0.0, 1.0));
}

#[test]
fn names_become_identifiers_by_the_documented_rule() {
    let urdf = robot(
        &(link("base link", "")
            + &link("elbow-link", INERTIAL)
            + &link("2nd", INERTIAL)
            + &link("origin", INERTIAL)
            + &link("elbow_link", INERTIAL)
            + &joint("a", "revolute", "base link", "elbow-link", "")
            + &joint("b", "revolute", "elbow-link", "2nd", "")
            + &joint("c", "revolute", "2nd", "origin", "")
            + &joint("d", "revolute", "origin", "elbow_link", "")),
    );
    let (toml, notes) = imported(&urdf);
    let m = load_str(&toml, "r.toml").unwrap();
    let names: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["elbow_link", "_2nd", "origin_", "elbow_link_2"]);
    assert!(
        notes
            .iter()
            .any(|n| n == "`elbow-link` is named `elbow_link` (names must be identifiers)"),
        "{notes:#?}"
    );
    assert!(
        notes
            .iter()
            .any(|n| n == "`elbow_link` is named `elbow_link_2` (names must be identifiers)")
    );
}

#[test]
fn malformed_robots_are_refused_naming_the_element_and_line() {
    let two = link("base", "") + &link("arm", INERTIAL);
    let cases: Vec<(String, &str)> = vec![
        (
            robot("  <link name=\"base\">\n"),
            "r.urdf:4:1: not well-formed XML: expected 'link' tag, not 'robot'",
        ),
        (
            robot(&(two.clone() + &joint("j", "revolute", "bsae", "arm", ""))),
            "r.urdf:6:5: joint `j` names link `bsae`, which is not in the file",
        ),
        (
            robot(
                &(two.clone()
                    + &link("hand", INERTIAL)
                    + &joint("j", "revolute", "base", "arm", "")
                    + &joint("k", "revolute", "hand", "arm", "")),
            ),
            "r.urdf:12:5: link `arm` has two parent joints, `j` and `k`",
        ),
        (
            robot(
                &(two.clone()
                    + &link("hand", INERTIAL)
                    + &joint("j", "revolute", "hand", "arm", "")
                    + &joint("k", "revolute", "arm", "hand", "")),
            ),
            "r.urdf:4:3: link `arm` is not connected to the root link: its joints form a cycle",
        ),
        (robot(&two), "r.urdf:4:3: links `base` and `arm` are both roots"),
        (
            robot(&(link("base", "") + &link("arm", "") + &joint("j", "revolute", "base", "arm", ""))),
            "r.urdf:4:3: link `arm` moves on joint `j` but has no mass",
        ),
        (
            robot(&(link("base", "") + &link("arm", "<inertial><mass value=\"1\"/></inertial>"))),
            "r.urdf:4:20: <inertial> has no <inertia>",
        ),
        (
            robot(&(two.clone() + &joint("j", "revolute", "base", "arm", "<axis xyz=\"0 0\"/>"))),
            "r.urdf:7:24: <axis xyz=\"0 0\">: expected 3 finite number(s)",
        ),
        (
            robot(&(two.clone() + &joint("j", "planar", "base", "arm", ""))),
            "r.urdf:5:3: joint `j` is planar, which flexloop cannot import yet",
        ),
        (
            robot(&(two.clone() + &joint("j", "revolute", "base", "arm", "<axis xyz=\"0 0 0\"/>"))),
            "r.urdf:5:3: joint `j` has a zero axis",
        ),
        (
            robot("  <linkk name=\"x\"/>\n")
                .replace("robot name", "robto name")
                .replace("</robot>", "</robto>"),
            "r.urdf:2:1: the root element is <robto>, not <robot>",
        ),
    ];
    let mut wrong = Vec::new();
    for (urdf, want) in cases {
        let got = errors(&urdf);
        if !got.iter().any(|e| e.starts_with(want)) {
            wrong.push(format!("want `{want}`, got {got:#?}\n{urdf}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
