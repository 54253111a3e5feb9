//! ModalData::rotation_outside_span on mode sets whose span is known.

use flexloop_model::modal::{MassModel, Slice};
use nalgebra::{DMatrix, Matrix3, Matrix3xX, Vector3};

/// One point-like slice translating along the given unit directions, one
/// mode per direction.
fn translating(directions: &[Vector3<f64>]) -> f64 {
    let n = directions.len();
    let slice = Slice {
        mass: 2.0,
        center: Vector3::new(1.0, 0.0, 0.0),
        inertia: Matrix3::zeros(),
        translation: Matrix3xX::from_columns(directions),
        rotation: Matrix3xX::zeros(n),
    };
    let data = MassModel {
        modes: n,
        slices: vec![slice],
    }
    .modal_data(DMatrix::identity(n, n), DMatrix::zeros(n, n), Vec::new());
    data.rotation_outside_span().unwrap()
}

#[test]
fn the_share_of_omega_cross_phi_outside_the_modes() {
    let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
    // One translation mode along y: e_x × y = z and e_z × y = −x are both
    // outside (e_y × y = 0): everything is dropped.
    assert!((translating(&[y]) - 1.0).abs() < 1e-15);
    // Three translations span every e_a × e_b: nothing is dropped.
    assert!(translating(&[x, y, z]).abs() < 1e-15);
    // y and z: e_x × y = z and e_x × z = −y inside, e_z × y = −x and
    // e_y × z = x outside, of equal norm: half.
    assert!((translating(&[y, z]) - 0.5).abs() < 1e-15);
}
