//! Bad states and degenerate models give errors, never panics or NaN.

use flexloop_model::{load, load_str};
use flexloop_reference::{Error, Reference};
use std::path::Path;

fn bundled(name: &str) -> Reference {
    Reference::new(
        load(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../mechanisms")
                .join(name),
        )
        .unwrap(),
    )
}

#[test]
fn non_finite_or_misshapen_inputs_are_reported() {
    let r = bundled("satellite_boom.toml");
    let mut s = r.initial_state();
    let inputs = vec![0.0; 7];
    s.q[9] = f64::NAN;
    assert!(matches!(
        r.evaluate(&s, &inputs, &[]),
        Err(Error::NonFinite {
            what: "q",
            index: 9,
            ..
        })
    ));
    let s = r.initial_state();
    assert!(matches!(
        r.evaluate(&s, &[0.0; 3], &[]),
        Err(Error::Length {
            what: "inputs",
            expected: 7,
            found: 3
        })
    ));
    assert!(matches!(
        r.evaluate(&s, &[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0], &[]),
        Err(Error::NonFinite {
            what: "inputs",
            index: 2,
            ..
        })
    ));
    let mut zero = r.initial_state();
    zero.q.rows_mut(0, 4).fill(0.0);
    assert_eq!(
        r.evaluate(&zero, &inputs, &[]).unwrap_err(),
        Error::ZeroQuaternion {
            joint: "float".into()
        }
    );
}

#[test]
fn a_singular_mass_matrix_is_an_error() {
    // Modal integrals that no mass distribution has (validation rejects
    // them in files; a model built in code can still carry them).
    let mut model =
        load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../mechanisms/flexible_arm.toml")).unwrap();
    model.bodies[0].modal.r_cross_phi *= 100.0;
    let r = Reference::new(model);
    let err = r.evaluate(&r.initial_state(), &[0.0; 4], &[]).unwrap_err();
    assert_eq!(err, Error::SingularMassMatrix);
    assert!(err.to_string().contains("not positive definite"));
}

#[test]
fn a_zero_length_spring_is_an_error() {
    let text = "[[body]]\nname = \"b\"\nmass = 1.0\nprincipal_inertia = [0.1, 0.1, 0.1]\n\
        [[joint]]\nname = \"j\"\nkind = \"slider\"\nparent = \"ground\"\nchild = \"b\"\naxis = [1.0, 0.0, 0.0]\n\
        [[spring]]\nname = \"s\"\na = \"ground\"\nb = \"b\"\nstiffness = 10.0\nrest_length = 0.5\n";
    let r = Reference::new(load_str(text, "s.toml").unwrap());
    let s = r.initial_state();
    assert_eq!(
        r.evaluate(&s, &[], &[]).unwrap_err(),
        Error::DegenerateSpring { spring: "s".into() }
    );
}
