//! Butcher tableaux of the explicit Runge–Kutta methods, as constants.

/// Most stages of any method here.
pub const MAX_STAGES: usize = 7;

/// An explicit (embedded) Runge–Kutta method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tableau {
    pub name: &'static str,
    pub stages: usize,
    pub c: [f64; MAX_STAGES],
    /// Strictly lower triangular.
    pub a: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Weights of the propagated solution.
    pub b: [f64; MAX_STAGES],
    /// Weights of the local error estimate (b − b̂); `None`: no estimate.
    pub e: Option<[f64; MAX_STAGES]>,
    /// Order of the propagated solution.
    pub order: u32,
    /// Order of the lower formula of the embedded pair: the estimate is
    /// O(h^(order_low+1)), so steps scale with err^(−1/(order_low+1)).
    pub order_low: u32,
    /// The last stage is f at the new point (first same as last).
    pub fsal: bool,
}

const Z: [f64; MAX_STAGES] = [0.0; MAX_STAGES];

/// The classical fourth-order Runge–Kutta method (fixed step).
pub const RK4: Tableau = Tableau {
    name: "rk4",
    stages: 4,
    c: [0.0, 0.5, 0.5, 1.0, 0.0, 0.0, 0.0],
    a: [
        Z,
        [0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        Z,
        Z,
        Z,
    ],
    b: [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0, 0.0, 0.0, 0.0],
    e: None,
    order: 4,
    order_low: 4,
    fsal: false,
};

/// Merson's method (Kutta–Merson), the integrator of the seed paper: a
/// fourth-order solution with the estimate (y₄ − y₃)/5 of Merson (1957),
/// h/30 (−2k₁ + 9k₃ − 8k₄ + k₅).
pub const KUTTA_MERSON: Tableau = Tableau {
    name: "kutta-merson",
    stages: 5,
    c: [0.0, 1.0 / 3.0, 1.0 / 3.0, 0.5, 1.0, 0.0, 0.0],
    a: [
        Z,
        [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 6.0, 1.0 / 6.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 8.0, 0.0, 3.0 / 8.0, 0.0, 0.0, 0.0, 0.0],
        [0.5, 0.0, -1.5, 2.0, 0.0, 0.0, 0.0],
        Z,
        Z,
    ],
    b: [1.0 / 6.0, 0.0, 0.0, 2.0 / 3.0, 1.0 / 6.0, 0.0, 0.0],
    e: Some([-2.0 / 30.0, 0.0, 9.0 / 30.0, -8.0 / 30.0, 1.0 / 30.0, 0.0, 0.0]),
    order: 4,
    order_low: 3,
    fsal: false,
};

/// Dormand–Prince 5(4) (DOPRI5): fifth-order solution, fourth-order
/// embedded estimate, first same as last.
pub const DORMAND_PRINCE: Tableau = Tableau {
    name: "dormand-prince",
    stages: 7,
    c: [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0],
    a: [
        Z,
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
            0.0,
        ],
    ],
    b: [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    e: Some([
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ]),
    order: 5,
    order_low: 4,
    fsal: true,
};

#[cfg(test)]
mod tests {
    use super::*;

    /// Row sums of a equal c, and b sums to one (consistency); the error
    /// weights sum to zero (both formulas are consistent).
    #[test]
    fn tableaux_are_consistent() {
        for t in [RK4, KUTTA_MERSON, DORMAND_PRINCE] {
            for i in 0..t.stages {
                let row: f64 = t.a[i].iter().sum();
                assert!((row - t.c[i]).abs() < 1e-15, "{} row {i}", t.name);
            }
            assert!((t.b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            if let Some(e) = t.e {
                assert!(e.iter().sum::<f64>().abs() < 1e-15, "{}", t.name);
            }
        }
        // FSAL: the last stage of Dormand–Prince is the propagated solution.
        assert_eq!(DORMAND_PRINCE.a[6], DORMAND_PRINCE.b);
    }
}
