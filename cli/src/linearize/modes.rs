//! The eigenvalues of a linear model as modes: natural frequency (Hz),
//! damping ratio, and the coordinates that dominate each.

use nalgebra::{Complex, DMatrix, DVector};

/// One eigenvalue λ (one of each conjugate pair).
pub struct Mode {
    pub eigenvalue: Complex<f64>,
    /// |λ| / 2π: the undamped natural frequency.
    pub frequency_hz: f64,
    /// Im λ / 2π.
    pub damped_frequency_hz: f64,
    /// −Re λ / |λ|; none for λ = 0 (a rigid-body or neutral mode).
    pub damping_ratio: Option<f64>,
    /// The speeds (by name) whose coordinates move most in the mode, with
    /// their relative amplitudes, largest first.
    pub dominant: Vec<(String, f64)>,
}

/// Eigenvalues below this fraction of the largest are zero. An unrestrained
/// dof has a double zero eigenvalue (a Jordan block), which rounding δ ~
/// ε‖A‖ splits by √δ; with ‖A‖ ~ the largest |λ|², that is √ε ≈ 1.5e-8 of
/// the largest |λ| (multiloop_4: 2.4e-4 of 3.6e3 rad/s): 100× that.
const ZERO: f64 = 1.5e-6;

/// Damping ratios below −this are unstable modes; above, the rounding of a
/// conservative mode's Re λ (ε‖A‖/|λ| relative).
pub const UNSTABLE: f64 = 1e-6;

/// Amplitudes listed in `dominant`: at least this fraction of the largest.
const LISTED: f64 = 0.3;

/// The modes of `(δα, δβ)˙ = A (δα, δβ)`, δα the coordinates along the
/// columns of `basis` (speeds named `speeds`), by ascending frequency.
pub fn modes(a: &DMatrix<f64>, basis: &DMatrix<f64>, speeds: &[String]) -> Vec<Mode> {
    if a.is_empty() {
        return Vec::new();
    }
    let values = a.complex_eigenvalues();
    let largest = values.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut modes: Vec<Mode> = values
        .iter()
        .filter(|l| l.im >= 0.0 || l.norm() <= ZERO * largest)
        .map(|&l| {
            let l = if l.norm() <= ZERO * largest {
                Complex::new(0.0, 0.0)
            } else {
                l
            };
            let n = l.norm();
            let shape = eigenvector(a, l, largest);
            let m = basis.ncols();
            let position: Vec<f64> = (0..basis.nrows())
                .map(|i| {
                    (0..m)
                        .map(|k| shape[k] * basis[(i, k)])
                        .sum::<Complex<f64>>()
                        .norm()
                })
                .collect();
            Mode {
                eigenvalue: l,
                frequency_hz: n / std::f64::consts::TAU,
                damped_frequency_hz: l.im / std::f64::consts::TAU,
                damping_ratio: (n > 0.0).then(|| -l.re / n),
                dominant: dominant(&position, speeds),
            }
        })
        .collect();
    modes.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
    modes
}

/// The eigenvector of λ by two steps of inverse iteration, shifted off λ by
/// 1e-10 of the spectrum so that the solve is regular.
fn eigenvector(a: &DMatrix<f64>, l: Complex<f64>, largest: f64) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let shift = l + Complex::new(1e-10 * largest.max(1.0), 0.0);
    let m = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(a[(i, j)], 0.0) - if i == j { shift } else { Complex::new(0.0, 0.0) }
    });
    let lu = m.lu();
    let mut x = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.0));
    for _ in 0..2 {
        if let Some(y) = lu.solve(&x) {
            let norm = y.norm();
            if norm.is_finite() && norm > 0.0 {
                x = y / Complex::new(norm, 0.0);
            }
        }
    }
    x
}

fn dominant(amplitude: &[f64], names: &[String]) -> Vec<(String, f64)> {
    let top = amplitude.iter().copied().fold(0.0, f64::max);
    if top <= 0.0 {
        return Vec::new();
    }
    let mut listed: Vec<(String, f64)> = amplitude
        .iter()
        .zip(names)
        .filter(|(a, _)| **a >= LISTED * top)
        .map(|(a, n)| (n.trim_end_matches("_rate").to_string(), a / top))
        .collect();
    listed.sort_by(|x, y| y.1.total_cmp(&x.1));
    listed.truncate(4);
    listed
}
