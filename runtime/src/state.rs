//! The integrated state: coordinates q and speeds U.

use nalgebra::SVector;

/// Coordinates q (quaternions included) and generalized speeds U. Also
/// used for state rates (q̇, U̇), which have the same shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<const NQ: usize, const NU: usize> {
    pub q: SVector<f64, NQ>,
    pub u: SVector<f64, NU>,
}

impl<const NQ: usize, const NU: usize> State<NQ, NU> {
    pub fn zeros() -> Self {
        State {
            q: SVector::zeros(),
            u: SVector::zeros(),
        }
    }

    pub fn is_finite(&self) -> bool {
        crate::solver::all_finite(self.q.as_slice()) && crate::solver::all_finite(self.u.as_slice())
    }

    /// a · self.
    pub fn scaled(&self, a: f64) -> Self {
        State {
            q: self.q * a,
            u: self.u * a,
        }
    }

    /// self + a · rate.
    pub fn add_scaled(&self, a: f64, rate: &State<NQ, NU>) -> Self {
        State {
            q: self.q + rate.q * a,
            u: self.u + rate.u * a,
        }
    }

    /// Rescales each unit quaternion `[w, x, y, z]` starting at the given
    /// offsets to unit length; a zero quaternion is left as it is (the
    /// solver reports it).
    pub fn normalize_quaternions(&mut self, offsets: &[usize]) {
        for &at in offsets {
            if at + 4 > NQ {
                continue;
            }
            let n = libm::sqrt((0..4).map(|i| self.q[at + i] * self.q[at + i]).sum::<f64>());
            if n > 0.0 && n.is_finite() {
                for i in 0..4 {
                    self.q[at + i] /= n;
                }
            }
        }
    }

    /// Weighted RMS of `err` (Hairer's error norm): each component scaled by
    /// atol + rtol · max(|self|, |other|).
    pub fn error_norm(&self, other: &Self, err: &Self, rtol: f64, atol: f64) -> f64 {
        self.error_norm_over(other, err, rtol, atol, None)
    }

    /// [`Self::error_norm`] over the coordinates marked in `watched` alone
    /// (the speeds left out), or over every component for `None`.
    pub fn error_norm_over(
        &self,
        other: &Self,
        err: &Self,
        rtol: f64,
        atol: f64,
        watched: Option<&SVector<bool, NQ>>,
    ) -> f64 {
        let pairs = self.q.iter().zip(other.q.iter()).zip(err.q.iter()).enumerate();
        let q = pairs
            .filter(|(i, _)| watched.is_none_or(|w| w[*i]))
            .map(|(_, p)| p);
        let u = self.u.iter().zip(other.u.iter()).zip(err.u.iter());
        let u = u.filter(|_| watched.is_none());
        let (sum, n) = q.chain(u).fold((0.0, 0usize), |(sum, n), ((a, b), e)| {
            let scale = atol + rtol * libm::fmax(libm::fabs(*a), libm::fabs(*b));
            let r = e / scale;
            (sum + r * r, n + 1)
        });
        libm::sqrt(sum / n.max(1) as f64)
    }
}
