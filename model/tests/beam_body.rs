//! Bodies of several clamped beams (`[[body.beams]]`): the union of the
//! beams' cantilever modes, against each beam solved alone and closed forms.

use flexloop_model::modal::{BeamSpec, Direction, MassModelKind, Section};
use flexloop_model::{Model, load_str};
use nalgebra::{DMatrix, Matrix3, Vector3};

const L: f64 = 2.0;
const RHO: f64 = 1600.0;
const E: f64 = 100e9;
const G: f64 = 38e9;
const HUB: f64 = 5.0;

/// A cross of four tubes along ±x, ±y on a 5 kg hub, free-floating.
fn cross() -> Model {
    let beam = |dir: &str| {
        format!(
            "[[body.beams]]\nlength = {L}\ndirection = \"{dir}\"\nelements = 8\nmodes = 3\n\
             density = {RHO}\nyoungs_modulus = {E}\nshear_modulus = {G}\n\
             section = {{ shape = \"tube\", outer_diameter = 0.05, wall_thickness = 0.001 }}\n"
        )
    };
    let text = format!(
        "name = \"cross\"\n[[body]]\nname = \"hub\"\nmass = {HUB}\nprincipal_inertia = [0.1, 0.1, 0.2]\n\
         nodes = {{ tip_x = [{L}, 0.0, 0.0], tip_my = [0.0, -{L}, 0.0], above = [0.0, 0.0, 0.3] }}\n\
         {}{}{}{}\n[[joint]]\nname = \"float\"\nkind = \"free\"\nparent = \"ground\"\nchild = \"hub\"\n",
        beam("+x"),
        beam("-x"),
        beam("+y"),
        beam("-y")
    );
    load_str(&text, "cross.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn alone(direction: Direction) -> flexloop_model::modal::BeamModes {
    BeamSpec {
        length: L,
        direction,
        elements: 8,
        modes: 3,
        mass_model: MassModelKind::Consistent,
        density: RHO,
        youngs_modulus: E,
        shear_modulus: G,
        section: Section::tube(0.05, 0.001),
        damping_ratio: 0.0,
        static_correction: false,
    }
    .solve()
    .unwrap()
}

const DIRECTIONS: [Direction; 4] = [
    Direction::PlusX,
    Direction::MinusX,
    Direction::PlusY,
    Direction::MinusY,
];

#[test]
fn the_modes_are_each_beams_cantilever_modes() {
    let body = &cross().bodies[0];
    let m = &body.modal;
    assert_eq!(m.modes(), 12);
    // Closed form: the first bending root of a clamped-free beam, βL = 1.8751.
    let s = Section::tube(0.05, 0.001);
    let first = 1.875_104_068_711_961_f64.powi(2) * (E * s.iyy / (RHO * s.area * L.powi(4))).sqrt();
    let mut union = Vec::new();
    for (b, dir) in DIRECTIONS.iter().enumerate() {
        let own = alone(*dir);
        union.extend(own.frequencies.iter().copied());
        for k in 0..3 {
            assert!(m.labels[3 * b + k].starts_with(&format!("beam {} ", b + 1)));
        }
        // Rotary inertia and 8 elements lower it by < 0.1 %.
        assert!(
            (own.frequencies[0] / first - 1.0).abs() < 1e-3,
            "{} vs {first}",
            own.frequencies[0]
        );
    }
    // The body's spectrum (ascending) is the union of the beams' (the same
    // eigen-solve each: equal to round-off).
    union.sort_by(f64::total_cmp);
    let freqs = m.natural_frequencies();
    for (a, b) in freqs.iter().zip(&union) {
        assert!((a - b).abs() < 1e-9 * b, "{freqs:?} vs {union:?}");
    }
    // Mass-normalized, and modes of different beams are orthogonal in mass
    // (each beam's slices move in its own modes only).
    assert!((&m.modal_mass - DMatrix::identity(12, 12)).amax() < 1e-9);
    // Block-diagonal stiffness, each beam's ω² in its own modes.
    let own: Vec<f64> = DIRECTIONS.iter().flat_map(|d| alone(*d).frequencies).collect();
    let k = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(12, own.iter().map(|w| w * w)));
    assert!((&m.stiffness - k).amax() < 1e-9 * m.stiffness.amax());
}

#[test]
fn the_rigid_properties_are_the_hub_plus_four_tubes() {
    let body = &cross().bodies[0];
    let s = Section::tube(0.05, 0.001);
    let mb = RHO * s.area * L;
    assert!((body.mass.mass - (HUB + 4.0 * mb)).abs() < 1e-12 * body.mass.mass);
    assert!(body.mass.center_of_mass.norm() < 1e-12);
    // About O: each tube m L²/3 about the axes across it, plus its section's
    // rotary inertia; the hub's principal inertia.
    let rod = mb * L * L / 3.0;
    let (polar, bend) = (RHO * L * s.polar(), RHO * L * s.iyy);
    let exact = Matrix3::from_diagonal(&Vector3::new(
        0.1 + 2.0 * polar + 2.0 * (rod + bend),
        0.1 + 2.0 * polar + 2.0 * (rod + bend),
        0.2 + 4.0 * (rod + bend),
    ));
    let got = body.mass.inertia_origin;
    assert!((got - exact).amax() < 1e-10 * exact.amax(), "{got} vs {exact}");
}

#[test]
fn nodes_move_with_the_beam_they_lie_on() {
    let body = &cross().bodies[0];
    let node = |name: &str| body.nodes.iter().find(|n| n.name == name).unwrap();
    let (tx, tmy) = (node("tip_x"), node("tip_my"));
    let (own_x, own_my) = (
        alone(Direction::PlusX)
            .node_shapes(&Vector3::new(L, 0.0, 0.0))
            .unwrap(),
        alone(Direction::MinusY)
            .node_shapes(&Vector3::new(0.0, -L, 0.0))
            .unwrap(),
    );
    for k in 0..12 {
        let (beam, j) = (k / 3, k % 3);
        let expect_x = if beam == 0 {
            own_x.0.column(j).into_owned()
        } else {
            Vector3::zeros()
        };
        let expect_my = if beam == 3 {
            own_my.0.column(j).into_owned()
        } else {
            Vector3::zeros()
        };
        assert!((tx.phi.column(k) - expect_x).norm() < 1e-12, "tip_x mode {k}");
        assert!((tmy.phi.column(k) - expect_my).norm() < 1e-12, "tip_my mode {k}");
    }
    // Ahead of no beam's root: on the rigid hub.
    assert_eq!(node("above").phi.amax(), 0.0);
}

#[test]
fn beam_and_beams_together_are_refused() {
    let text = "name = \"x\"\n[[body]]\nname = \"b\"\n[body.beam]\nlength = 1.0\nelements = 2\nmodes = 1\n\
                density = 1.0\nyoungs_modulus = 1.0\nshear_modulus = 1.0\nsection = { shape = \"circle\", diameter = 0.1 }\n\
                [[body.beams]]\nlength = 1.0\nelements = 2\nmodes = 1\ndensity = 1.0\nyoungs_modulus = 1.0\n\
                shear_modulus = 1.0\nsection = { shape = \"circle\", diameter = 0.1 }\n\
                [[joint]]\nname = \"j\"\nkind = \"free\"\nparent = \"ground\"\nchild = \"b\"\n";
    let err = load_str(text, "x.toml").unwrap_err().to_string();
    assert!(err.contains("not both") && err.contains("x.toml:"), "{err}");
}
