//! The JSON state file of `flexloop eval` and `flexloop simulate --state`:
//! coordinates, speeds, inputs and prescribed accelerations, each optional
//! (the mechanism file's initial state and zero inputs stand in).

use flexloop_model::SlotNames;
use flexloop_reference::Reference;
use flexloop_runtime::{Inputs, State};
use nalgebra::SVector;
use serde::Deserialize;
use std::path::Path;

/// What a state file holds, as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateFile {
    q: Option<Vec<f64>>,
    u: Option<Vec<f64>>,
    inputs: Option<Vec<f64>>,
    prescribed_accelerations: Option<Vec<f64>>,
}

/// A complete point of evaluation, checked against the mechanism's layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub q: Vec<f64>,
    pub u: Vec<f64>,
    pub inputs: Vec<f64>,
    pub prescribed_accelerations: Vec<f64>,
}

impl Point {
    /// Where a command starts: the mechanism file's initial state (q₀, U₀)
    /// and zero inputs, with whatever the state file, if given, replaces.
    pub fn start(reference: &Reference, names: &SlotNames, state: Option<&Path>) -> Result<Self, String> {
        let initial = reference.initial_state();
        let point = Point {
            q: initial.q.as_slice().to_vec(),
            u: initial.u.as_slice().to_vec(),
            inputs: vec![0.0; names.inputs.len()],
            prescribed_accelerations: vec![0.0; names.prescribed.len()],
        };
        match state {
            Some(path) => {
                point
                    .read(path, names)?
                    .unit_quaternions(path, &reference.plan().layout.quaternions, names)
            }
            None => Ok(point),
        }
    }

    /// The state file's orientation quaternions made unit (with a note when
    /// one was not, to 1e-9); a zero or non-finite one is an error naming
    /// its joint.
    fn unit_quaternions(mut self, path: &Path, offsets: &[usize], names: &SlotNames) -> Result<Self, String> {
        for &k in offsets {
            let joint = names.coordinates[k].trim_end_matches(".qw");
            let q = &mut self.q[k..k + 4];
            let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                return Err(format!(
                    "error: {}: the orientation quaternion of joint `{joint}` ({joint}.qw … .qz) is \
                     {q:?}, which gives no orientation\n  = help: give [1, 0, 0, 0] for the joint's \
                     initial orientation, or any nonzero quaternion",
                    path.display()
                ));
            }
            if (norm - 1.0).abs() > 1e-9 {
                eprintln!(
                    "note: {}: the quaternion of joint `{joint}` has norm {norm}; it is divided by it",
                    path.display()
                );
                q.iter_mut().for_each(|x| *x /= norm);
            }
        }
        Ok(self)
    }

    /// The point at a compiled solver's sizes. The lengths were checked
    /// against the layout, which the compiled solver shares: a mismatch is
    /// a bug, reported as one.
    pub fn fixed<const NQ: usize, const NU: usize, const NI: usize, const NP: usize>(
        &self,
    ) -> Result<(State<NQ, NU>, Inputs<NI, NP>), String> {
        let state = State {
            q: fixed(&self.q)?,
            u: fixed(&self.u)?,
        };
        let inputs = Inputs {
            loads: fixed(&self.inputs)?,
            prescribed: fixed(&self.prescribed_accelerations)?,
        };
        Ok((state, inputs))
    }

    /// Reads `path`, taking what it omits from `self`.
    fn read(self, path: &Path, names: &SlotNames) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("error: cannot read state file {}: {e}", path.display()))?;
        let file: StateFile = serde_json::from_str(&text).map_err(|e| {
            // serde_json's message ends in " at line L column C": say it once.
            let message = e.to_string();
            let message = message.split(" at line ").next().unwrap_or_default();
            format!(
                "error: {}:{}:{}: {message}\n  = help: a state file is a JSON object with any of \
                 \"q\", \"u\", \"inputs\", \"prescribed_accelerations\", each an array of numbers",
                path.display(),
                e.line(),
                e.column()
            )
        })?;
        let take = |given: Option<Vec<f64>>, default: Vec<f64>, key: &str, slots: &[String], what: &str| {
            let v = given.unwrap_or(default);
            if v.len() == slots.len() {
                return Ok(v);
            }
            Err(format!(
                "error: {}: \"{key}\" has {} entries; the mechanism has {} {what}{}",
                path.display(),
                v.len(),
                slots.len(),
                listed(slots)
            ))
        };
        Ok(Point {
            q: take(file.q, self.q, "q", &names.coordinates, "coordinates")?,
            u: take(file.u, self.u, "u", &names.speeds, "speeds")?,
            inputs: take(file.inputs, self.inputs, "inputs", &names.inputs, "inputs")?,
            prescribed_accelerations: take(
                file.prescribed_accelerations,
                self.prescribed_accelerations,
                "prescribed_accelerations",
                &names.prescribed,
                "prescribed speeds",
            )?,
        })
    }
}

/// A slice as a fixed-size vector.
fn fixed<const N: usize>(v: &[f64]) -> Result<SVector<f64, N>, String> {
    if v.len() != N {
        return Err(format!(
            "internal error: {} entries where the compiled solver has {N}; please report it",
            v.len()
        ));
    }
    Ok(SVector::from_column_slice(v))
}

/// ` (a, b, c)`, or nothing for an empty list.
fn listed(slots: &[String]) -> String {
    if slots.is_empty() {
        String::new()
    } else {
        format!(" ({})", slots.join(", "))
    }
}
