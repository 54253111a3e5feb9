//! Shared by the tests of compiled solvers: random states laid out by the
//! generated name tables, and the reference solver of the same file.

use flexloop_reference::{FixedSize, Reference};
use flexloop_runtime::{Inputs, State};
use std::path::{Path, PathBuf};

/// xorshift64*: deterministic, seedable, dependency-free.
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        a + (b - a) * (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The reference solver of `file` (relative to the repository root).
pub fn reference<const NQ: usize, const NU: usize, const NC: usize, const NI: usize, const NP: usize>(
    file: &str,
) -> FixedSize<NQ, NU, NC, NI, NP> {
    let model = flexloop_model::load(root().join(file)).unwrap_or_else(|e| panic!("{e}"));
    FixedSize::new(Reference::new(model)).expect("generated sizes match the reference's")
}

/// A random state: angles and displacements in [−2, 2], unit quaternions of
/// random orientation, modal coordinates (named `body.modeK`) of a few
/// centimetres, speeds in [−1, 1]; random inputs and prescribed accelerations.
pub fn random_state<const NQ: usize, const NU: usize, const NI: usize, const NP: usize>(
    rng: &mut Rng,
    coordinates: &[&str],
    quaternions: &[usize],
) -> (State<NQ, NU>, Inputs<NI, NP>) {
    let mut s = State::<NQ, NU>::zeros();
    for (i, name) in coordinates.iter().enumerate() {
        s.q[i] = if name.contains(".mode") {
            rng.uniform(-0.02, 0.02)
        } else {
            rng.uniform(-2.0, 2.0)
        };
    }
    for &at in quaternions {
        for k in 0..4 {
            s.q[at + k] = rng.uniform(-1.0, 1.0);
        }
    }
    s.normalize_quaternions(quaternions);
    for x in s.u.iter_mut() {
        *x = rng.uniform(-1.0, 1.0);
    }
    let mut inputs = Inputs::<NI, NP>::zeros();
    for x in inputs.loads.iter_mut().chain(inputs.prescribed.iter_mut()) {
        *x = rng.uniform(-3.0, 3.0);
    }
    (s, inputs)
}
