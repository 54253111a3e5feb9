//! Modal data written by `modal::to_toml` reads back, inline or by file.

use flexloop_model::modal::{BeamSpec, Direction, MassModelKind, Section, to_toml};
use flexloop_model::{BodySource, load_str};
use nalgebra::Vector3;

fn beam() -> BeamSpec {
    BeamSpec {
        length: 2.0,
        direction: Direction::PlusY,
        elements: 8,
        modes: 5,
        mass_model: MassModelKind::Consistent,
        density: 2700.0,
        youngs_modulus: 70e9,
        shear_modulus: 26e9,
        section: Section::tube(0.05, 0.002),
        damping_ratio: 0.02,
        static_correction: false,
    }
}

#[test]
fn written_modal_data_reads_back_to_round_off() {
    let modes = beam().solve().unwrap();
    let tip = Vector3::new(0.0, 2.0, 0.0);
    let (phi, psi) = modes.node_shapes(&tip).unwrap();
    let nodes = vec![
        flexloop_model::Node {
            name: "origin".into(),
            position: Vector3::zeros(),
            phi: phi.clone() * 0.0,
            psi: psi.clone() * 0.0,
            shortening: None,
        },
        flexloop_model::Node {
            name: "tip".into(),
            position: tip,
            phi,
            psi,
            shortening: Some(flexloop_model::modal::NodeShortening {
                axis: modes.axis(),
                slopes: modes.slopes_to(&tip),
            }),
        },
    ];
    let (mass, data) = (modes.mass_properties(), modes.modal_data());
    let text = to_toml("test beam", &mass, &data, &nodes);
    // Loading cleans the round-off of modal data (`model::modal::clean`):
    // the file reads back as the cleaned original.
    let (data, nodes) = flexloop_model::modal::clean(data, nodes);
    let dir = std::env::temp_dir().join(format!("flexloop-modal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("boom.modal.toml"), &text).unwrap();
    let mechanism = r#"
        [[body]]
        name = "boom"
        modal_file = "boom.modal.toml"
        [[joint]]
        name = "root"
        kind = "weld"
        parent = "ground"
        child = "boom"
    "#;
    let model = load_str(mechanism, dir.join("m.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let b = &model.bodies[0];
    assert!(matches!(&b.source, BodySource::Modal { file: Some(_) }));
    // Numbers are written in shortest round-trip form, so only the
    // Hz ↔ rad/s conversion of frequencies and ζ costs a few ulps.
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    assert_eq!(b.mass, mass);
    assert_eq!(b.modal.modal_mass, data.modal_mass);
    assert_eq!(b.modal.phi, data.phi);
    assert_eq!(b.modal.r_cross_phi, data.r_cross_phi);
    assert_eq!(b.modal.phi_cross_phi, data.phi_cross_phi);
    assert_eq!(b.modal.phi_r, data.phi_r);
    assert_eq!(b.modal.labels, data.labels);
    assert_eq!(b.modal.phi_phi, data.phi_phi);
    assert_eq!(b.modal.shortening, data.shortening);
    for k in 0..5 {
        assert!(rel(b.modal.stiffness[(k, k)], data.stiffness[(k, k)]) < 1e-14);
        assert!(rel(b.modal.damping[(k, k)], data.damping[(k, k)]) < 1e-14);
    }
    assert_eq!(b.nodes[1], nodes[1]);
    std::fs::remove_dir_all(&dir).ok();
}
