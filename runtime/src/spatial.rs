//! The scalar functions generated solvers call: libm's sin, cos and sqrt
//! (for `no_std`) and the Rodrigues coefficients of small rotations. Pure.

/// sin, cos and sqrt for `no_std` callers.
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Below this t² the Rodrigues coefficients use their Taylor series (the
/// closed forms lose digits to cancellation near zero).
const SERIES: f64 = 1e-2;

/// (sin x, cos x).
pub fn sin_cos(x: f64) -> [f64; 2] {
    [libm::sin(x), libm::cos(x)]
}

/// The coefficients of the rotation exp(θ̃) = I + a θ̃ + b θ̃² and its rates,
/// as functions of s = |θ|² = t²: `[a, b, da/ds, db/ds, c]` with
/// a = sin t / t, b = (1 − cos t)/t², c = (1 − a)/t² (the right Jacobian
/// J_r = I − b θ̃ + c θ̃²). Taylor series below s = 10⁻² (truncation below
/// 1e-14 relative), where the closed forms lose digits to cancellation.
pub fn rodrigues(s: f64) -> [f64; 5] {
    if s < SERIES {
        let a = 1.0 - s / 6.0 * (1.0 - s / 20.0 * (1.0 - s / 42.0 * (1.0 - s / 72.0)));
        let b = 0.5 - s / 24.0 * (1.0 - s / 30.0 * (1.0 - s / 56.0 * (1.0 - s / 90.0)));
        let da = -1.0 / 6.0 + s / 60.0 - s * s / 1680.0 + s * s * s / 90720.0;
        let db = -1.0 / 24.0 + s / 360.0 - s * s / 13440.0 + s * s * s / 907200.0;
        let c = 1.0 / 6.0 - s / 120.0 * (1.0 - s / 42.0 * (1.0 - s / 72.0 * (1.0 - s / 110.0)));
        [a, b, da, db, c]
    } else {
        let t = libm::sqrt(s);
        let (st, ct) = (libm::sin(t), libm::cos(t));
        let a = st / t;
        let b = (1.0 - ct) / s;
        let da = (t * ct - st) / (2.0 * s * t);
        let db = (t * st - 2.0 * (1.0 - ct)) / (2.0 * s * s);
        [a, b, da, db, (1.0 - a) / s]
    }
}

/// Below this s the second derivatives use their series: the closed forms
/// divide cancelling sums by t⁵ and t⁶.
const SECOND_SERIES: f64 = 1.0;

/// The s-derivatives of the rates of [`rodrigues`], for differentiating
/// solvers with respect to a rotation vector: `[a'', b'', c']` (' = d/ds).
/// Series below s = 1 (nine terms: truncation below 1e-17 relative).
pub fn rodrigues_rates(s: f64) -> [f64; 3] {
    if s < SECOND_SERIES {
        // a = Σ (−s)ᵏ/(2k+1)!, b = Σ (−s)ᵏ/(2k+2)!, c = Σ (−s)ᵏ/(2k+3)!,
        // summed from the highest term down.
        let mut out = [0.0; 3];
        for j in (0..9).rev() {
            let jf = j as f64;
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            let f5 = factorial(2 * j + 5);
            out[0] += sign * (jf + 2.0) * (jf + 1.0) * power(s, j) / f5;
            out[1] += sign * (jf + 2.0) * (jf + 1.0) * power(s, j) / (f5 * (2.0 * jf + 6.0));
            out[2] -= sign * (jf + 1.0) * power(s, j) / f5;
        }
        out
    } else {
        let t = libm::sqrt(s);
        let (st, ct) = (libm::sin(t), libm::cos(t));
        let (t3, t5) = (s * t, s * s * t);
        let m = t * ct - st;
        let n = t * st - 2.0 * (1.0 - ct);
        let a2 = -st / (4.0 * t3) - 3.0 * m / (4.0 * t5);
        let b2 = m / (4.0 * t5) - n / (s * s * s);
        let da = m / (2.0 * t3);
        let c = (1.0 - st / t) / s;
        [a2, b2, -(da + c) / s]
    }
}

/// n! as a float (n ≤ 23 here: exact to the last bit through 22!).
fn factorial(n: usize) -> f64 {
    (2..=n).fold(1.0, |p, k| p * k as f64)
}

fn power(x: f64, k: usize) -> f64 {
    (0..k).fold(1.0, |p, _| p * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed forms, accurate away from s = 0.
    fn closed(s: f64) -> [f64; 5] {
        let t = libm::sqrt(s);
        let (a, b) = (libm::sin(t) / t, (1.0 - libm::cos(t)) / s);
        [
            a,
            b,
            (t * libm::cos(t) - libm::sin(t)) / (2.0 * s * t),
            (t * libm::sin(t) - 2.0 * (1.0 - libm::cos(t))) / (2.0 * s * s),
            (1.0 - a) / s,
        ]
    }

    #[test]
    fn series_and_closed_forms_agree_at_the_switch() {
        // Just below the switch the closed forms still hold ~13 digits
        // (1 − cos t loses |log10 t²| ≈ 2 to cancellation, the derivatives
        // up to 6): the series must match them there.
        for s in [0.9e-2, 0.99e-2, 0.999e-2] {
            let (x, y) = (rodrigues(s), closed(s));
            for k in 0..5 {
                let tol = if k < 2 { 1e-13 } else { 1e-9 };
                assert!(
                    (x[k] - y[k]).abs() <= tol * y[k].abs(),
                    "s {s} k {k}: {} vs {}",
                    x[k],
                    y[k]
                );
            }
        }
    }

    #[test]
    fn derivatives_are_the_slopes_of_a_and_b() {
        for s in [1e-6, 5e-3, 0.02, 0.7, 3.0_f64] {
            let h = 1e-7 * s.max(1e-3);
            let (p, m, c) = (rodrigues(s + h), rodrigues(s - h), rodrigues(s));
            for k in 0..2 {
                let fd = (p[k] - m[k]) / (2.0 * h);
                assert!((fd - c[k + 2]).abs() < 1e-6, "s {s} k {k}: {fd} vs {}", c[k + 2]);
            }
        }
        // a = 1 − c s, the definition of c.
        for s in [1e-4, 0.5] {
            let r = rodrigues(s);
            assert!((r[0] - (1.0 - r[4] * s)).abs() < 1e-15);
        }
    }

    #[test]
    fn second_derivatives_are_the_rates_of_the_first() {
        // Central differences of [a', b', c] with h = 1e-5 (s + 1) (from
        // s = 2h, the series's range, to the closed forms'): the
        // truncation h² f⁽³⁾/6 and the rounding ε|f|/h are both ~1e-12
        // here, so 1e-9 relative tests the formulas, not the differencing.
        for s in [2e-5_f64, 1e-3, 0.3, 0.99, 1.0, 1.01, 4.0, 30.0] {
            let h = 1e-5 * (s + 1.0);
            let (lo, hi) = (rodrigues(s - h), rodrigues(s + h));
            let r = rodrigues_rates(s);
            for (k, j) in [(0, 2), (1, 3), (2, 4)] {
                let fd = (hi[j] - lo[j]) / (2.0 * h);
                assert!(
                    (r[k] - fd).abs() <= 1e-9 * fd.abs().max(1e-3),
                    "s {s} k {k}: {} vs {fd}",
                    r[k]
                );
            }
        }
        // The series and the closed forms at the switch.
        let (below, at) = (rodrigues_rates(1.0 - 1e-15), rodrigues_rates(1.0));
        for k in 0..3 {
            assert!((below[k] - at[k]).abs() < 1e-13 * at[k].abs(), "k {k}");
        }
    }
}
