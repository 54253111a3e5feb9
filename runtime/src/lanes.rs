//! Lane values: [`LANES`] numbers that move together, one per column of a
//! Jacobian. A generated `jacobian` differentiates with respect to a
//! group of state entries at once (one body's block, whose tangents share
//! their sparsity), so each tangent it computes is one lane value: the same
//! operations on all lanes, as vector instructions (`wide::f64x4`: two
//! SSE2 halves on the baseline x86-64 target, one AVX register where it is
//! enabled). Each lane gets exactly the scalar operation's IEEE result.

use core::ops::{Add, Div, Mul, Neg, Sub};
use wide::f64x4;

/// How many Jacobian columns one lane value holds.
pub const LANES: usize = 4;

/// [`LANES`] numbers, one per column of a group.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Lanes(f64x4);

impl Lanes {
    /// The lane value with these lanes.
    #[inline(always)]
    pub const fn new(lanes: [f64; LANES]) -> Lanes {
        Lanes(f64x4::from_array(lanes))
    }

    /// The unit lane value of lane `k` (`k < LANES`): one in lane k, zero
    /// in the others, the tangent of a seed.
    #[inline(always)]
    pub const fn unit(k: usize) -> Lanes {
        let mut lanes = [0.0; LANES];
        lanes[k % LANES] = 1.0;
        Lanes::new(lanes)
    }

    /// Lane `k` (`k < LANES`).
    #[inline(always)]
    pub fn lane(self, k: usize) -> f64 {
        self.0.as_array()[k % LANES]
    }
}

/// Whether every lane of every value is finite: x · 0 is 0 for a finite x
/// and NaN for an infinite or NaN one, summed over four partial sums (no
/// branch per value, vector instructions).
pub fn all_finite(values: &[Lanes]) -> bool {
    let zero = Lanes::default();
    let mut sums = [zero; 4];
    for chunk in values.chunks(4) {
        for (s, v) in sums.iter_mut().zip(chunk) {
            *s = *s + *v * 0.0;
        }
    }
    let total = (sums[0] + sums[1]) + (sums[2] + sums[3]);
    (0..LANES).all(|k| total.lane(k) == 0.0)
}

/// The lane values of `LANES` vectors, entry by entry: lane k of entry i
/// is `columns[k][i]` (the directions of a generated solver's
/// `directional_derivatives`).
pub fn gather<const N: usize>(columns: [&nalgebra::SVector<f64, N>; LANES]) -> nalgebra::SVector<Lanes, N> {
    // `get` for an index from_fn keeps below N: no panic path.
    nalgebra::SVector::from_fn(|i, _| Lanes::new(columns.map(|c| c.get(i).copied().unwrap_or(0.0))))
}

impl Add for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn add(self, other: Lanes) -> Lanes {
        Lanes(self.0 + other.0)
    }
}

impl Sub for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn sub(self, other: Lanes) -> Lanes {
        Lanes(self.0 - other.0)
    }
}

impl Neg for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn neg(self) -> Lanes {
        Lanes(-self.0)
    }
}

impl Mul<f64> for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn mul(self, b: f64) -> Lanes {
        Lanes(self.0 * f64x4::splat(b))
    }
}

impl Mul<Lanes> for f64 {
    type Output = Lanes;
    #[inline(always)]
    fn mul(self, b: Lanes) -> Lanes {
        Lanes(f64x4::splat(self) * b.0)
    }
}

impl Div<f64> for Lanes {
    type Output = Lanes;
    #[inline(always)]
    fn div(self, b: f64) -> Lanes {
        Lanes(self.0 / f64x4::splat(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One infinite or NaN lane anywhere makes the values non-finite; huge
    /// finite ones do not (x · 0 does not overflow).
    #[test]
    fn all_finite_finds_any_lane() {
        let values = [Lanes::new([1.0, -2.0, f64::MAX, 0.0]); 7];
        assert!(all_finite(&values));
        assert!(all_finite(&[]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            for (i, k) in [(0, 0), (4, 2), (6, 3)] {
                let mut v = values;
                let mut lanes = [1.0; LANES];
                lanes[k] = bad;
                v[i] = Lanes::new(lanes);
                assert!(!all_finite(&v), "{bad} in value {i}, lane {k}");
            }
        }
    }
}
