//! The samples of a run kept for plotting, and the panels drawn from them.

use crate::plot::Panel;
use flexloop_model::{JointKind, Model, NodeRef, Plan};
use flexloop_reference::Reference;
use flexloop_runtime::driver::{Columns, Sample};
use nalgebra::{DVector, Matrix3xX};
use std::ops::Range;

/// Quantities derived from the coordinates for the plots: the rotation
/// angle of every quaternion joint (the sail's slew angle, paper Fig. 3)
/// and the elastic deflection φ_Q η of every named node of a flexible body
/// (boom and link tips, Figs. 4, 8, 12).
pub struct Views {
    /// (joint name, index of its qw).
    angles: Vec<(String, usize)>,
    /// (body.node, the body's modal coordinates, φ_Q).
    deflections: Vec<(String, Range<usize>, Matrix3xX<f64>)>,
    /// Each body drawn as segments from its origin to its nodes, placed by
    /// the reference kinematics (elastic deflection included).
    reference: Reference,
    segments: Vec<(NodeRef, NodeRef)>,
}

impl Views {
    pub fn new(model: &Model, plan: &Plan) -> Self {
        let mut angles = Vec::new();
        let mut deflections = Vec::new();
        let mut segments = Vec::new();
        for (b, body) in model.bodies.iter().enumerate() {
            let at = |node| NodeRef { body: Some(b), node };
            segments.extend((1..body.nodes.len()).map(|n| (at(0), at(n))));
            // The joint's own offset (sliders), parent node to origin.
            segments.push((body.joint.parent, at(0)));
        }
        for (body, slots) in model.bodies.iter().zip(&plan.layout.bodies) {
            if matches!(body.joint.kind, JointKind::Spherical | JointKind::Free) {
                angles.push((body.joint.name.clone(), slots.joint_coordinates.start));
            }
            for node in body.nodes.iter().filter(|n| n.phi.amax() > 0.0) {
                deflections.push((
                    format!("{}.{}", body.name, node.name),
                    slots.modal_coordinates.clone(),
                    node.phi.clone(),
                ));
            }
        }
        Views {
            angles,
            deflections,
            reference: Reference::new(model.clone()),
            segments,
        }
    }
}

/// The plots keep at most this many samples of a run (every stride-th, the
/// stride doubling whenever the store fills) and the latest one, so that
/// memory and the SVG stay bounded however long the run; the CSV keeps
/// every sample. 4 096 is four per pixel column of the 1 000-pixel plots.
const PLOT_SAMPLES: usize = 4096;

/// The sampled values the plots show, by column.
pub struct History {
    pub t: Vec<f64>,
    q: Vec<Vec<f64>>,
    lambda: Vec<Vec<f64>>,
    loads: Vec<Vec<f64>>,
    energy: Vec<f64>,
    position_drift: Vec<f64>,
    /// `simulate --nodes`: their names, and x, y, z of each by column.
    pub node_names: Vec<String>,
    node_positions: Vec<Vec<f64>>,
    /// Every `stride`-th sample of the run is kept; `seen` were recorded.
    stride: usize,
    seen: usize,
    /// The last stored sample is off the stride, kept only as the latest.
    provisional: bool,
}

impl Default for History {
    fn default() -> Self {
        History {
            t: Vec::new(),
            q: Vec::new(),
            lambda: Vec::new(),
            loads: Vec::new(),
            energy: Vec::new(),
            position_drift: Vec::new(),
            node_names: Vec::new(),
            node_positions: Vec::new(),
            stride: 1,
            seen: 0,
            provisional: false,
        }
    }
}

impl History {
    fn columns_mut(&mut self) -> impl Iterator<Item = &mut Vec<f64>> {
        [&mut self.t, &mut self.energy, &mut self.position_drift]
            .into_iter()
            .chain(self.q.iter_mut())
            .chain(self.lambda.iter_mut())
            .chain(self.loads.iter_mut())
            .chain(self.node_positions.iter_mut())
    }

    pub fn record<const NQ: usize, const NU: usize, const NC: usize, const NP: usize>(
        &mut self,
        s: &Sample<'_, NQ, NU, NC, NP>,
    ) {
        if self.provisional {
            let n = self.t.len() - 1;
            self.columns_mut().for_each(|c| c.truncate(n));
        }
        let on_stride = self.seen.is_multiple_of(self.stride);
        self.seen += 1;
        self.provisional = !on_stride;
        let push = |to: &mut Vec<Vec<f64>>, from: &[f64]| {
            to.resize_with(from.len(), Vec::new);
            to.iter_mut().zip(from).for_each(|(c, v)| c.push(*v));
        };
        self.t.push(s.t);
        push(&mut self.q, s.state.q.as_slice());
        push(&mut self.lambda, s.derivatives.lambda.as_slice());
        push(&mut self.loads, s.derivatives.prescribed_loads.as_slice());
        self.energy.push(s.energy);
        self.position_drift.push(s.position_drift);
        let positions: Vec<f64> = s.nodes.iter().flat_map(|n| n.position.iter().copied()).collect();
        push(&mut self.node_positions, &positions);
        if on_stride && self.t.len() > PLOT_SAMPLES {
            // Stored sample k is sample k·stride of the run: keeping the
            // even ones doubles the stride.
            for c in self.columns_mut() {
                let mut k = 0;
                c.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
            }
            self.stride *= 2;
        }
    }

    /// Joint coordinates, modal coordinates, constraint forces,
    /// prescribed-dof loads, the derived views, the `--nodes` positions,
    /// energy change and loop-closure error: each
    /// panel only when the mechanism has such quantities.
    pub fn panels(&self, columns: &Columns, views: &Views) -> Vec<Panel> {
        let named = |names: &[String], values: &[Vec<f64>], keep: &dyn Fn(&str) -> bool| {
            names
                .iter()
                .zip(values)
                .filter(|(n, _)| keep(n))
                .map(|(n, v)| (n.clone(), v.clone()))
                .collect::<Vec<_>>()
        };
        let modal = |n: &str| n.contains(".mode");
        let quaternion = |n: &str| [".qw", ".qx", ".qy", ".qz"].iter().any(|s| n.ends_with(s));
        let mut panels = vec![
            Panel {
                title: "joint coordinates (rad, m)".into(),
                curves: named(&columns.coordinates, &self.q, &|n| !modal(n) && !quaternion(n)),
                paired: false,
            },
            Panel {
                title: "orientation quaternions".into(),
                curves: named(&columns.coordinates, &self.q, &quaternion),
                paired: false,
            },
            Panel {
                title: "modal coordinates".into(),
                curves: named(&columns.coordinates, &self.q, &modal),
                paired: false,
            },
            Panel {
                title: "constraint forces λ (N, N·m)".into(),
                curves: named(&columns.constraints, &self.lambda, &|_| true),
                paired: false,
            },
            Panel {
                title: "loads holding the prescribed dofs (N·m, N)".into(),
                curves: named(&columns.prescribed, &self.loads, &|_| true),
                paired: false,
            },
        ];
        panels.extend(self.derived(views));
        let axes = self
            .node_names
            .iter()
            .flat_map(|n| ["x", "y", "z"].map(|a| format!("{n}.{a}")));
        panels.push(Panel {
            title: "node positions, ground axes (m)".into(),
            curves: axes
                .zip(&self.node_positions)
                .map(|(n, v)| (n, v.clone()))
                .collect(),
            paired: false,
        });
        let e0 = self.energy.first().copied().unwrap_or(0.0);
        panels.push(Panel {
            title: format!("energy change E(t) − E(0), E(0) = {e0:.6e} J"),
            curves: vec![("E − E(0)".into(), self.energy.iter().map(|e| e - e0).collect())],
            paired: false,
        });
        if !columns.constraints.is_empty() {
            panels.push(Panel {
                title: "loop-closure error max |p(q)| (m, rad)".into(),
                curves: vec![("max |p|".into(), self.position_drift.clone())],
                paired: false,
            });
        }
        panels.retain(|p| !p.curves.is_empty());
        panels
    }

    /// This run (generated) beside `other` (reference) from the same start:
    /// the loads holding the prescribed dofs (else the constraint forces)
    /// of both drawn together, their difference, and the largest
    /// coordinate difference.
    pub fn comparison(&self, other: &History, columns: &Columns) -> Vec<Panel> {
        let (names, mine, theirs, what) = if columns.prescribed.is_empty() {
            (
                &columns.constraints,
                &self.lambda,
                &other.lambda,
                "constraint forces λ",
            )
        } else {
            (
                &columns.prescribed,
                &self.loads,
                &other.loads,
                "loads holding the prescribed dofs",
            )
        };
        let n = self.t.len().min(other.t.len());
        let mut together = Vec::new();
        let mut difference = Vec::new();
        for ((name, a), b) in names.iter().zip(mine).zip(theirs) {
            together.push((format!("{name} generated"), a[..n].to_vec()));
            together.push((format!("{name} reference"), b[..n].to_vec()));
            difference.push((name.clone(), (0..n).map(|k| a[k] - b[k]).collect()));
        }
        let dq = (0..n)
            .map(|k| {
                self.q
                    .iter()
                    .zip(&other.q)
                    .map(|(a, b)| (a[k] - b[k]).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        let mut panels = vec![
            Panel {
                title: format!("{what}: generated (wide) and reference (thin)"),
                curves: together,
                paired: true,
            },
            Panel {
                title: format!("{what}: generated − reference"),
                curves: difference,
                paired: false,
            },
            Panel {
                title: "max |q_generated − q_reference|".into(),
                curves: vec![("max |Δq|".into(), dq)],
                paired: false,
            },
        ];
        panels.retain(|p| !p.curves.is_empty());
        panels
    }

    /// Rotation angles 2 atan2(|e_v|, e_w) (deg) and, per node, the
    /// component of φ_Q η (body axes) that moves most over the run.
    fn derived(&self, views: &Views) -> Vec<Panel> {
        let n = self.t.len();
        let angles = views
            .angles
            .iter()
            .map(|(name, at)| {
                let q = |i: usize, k: usize| self.q[at + i][k];
                let a = (0..n)
                    .map(|k| {
                        let v = (q(1, k).powi(2) + q(2, k).powi(2) + q(3, k).powi(2)).sqrt();
                        2.0 * v.atan2(q(0, k)).to_degrees()
                    })
                    .collect();
                (format!("{name} angle"), a)
            })
            .collect();
        let deflections = views
            .deflections
            .iter()
            .map(|(name, modes, phi)| {
                let d: Vec<nalgebra::Vector3<f64>> = (0..n)
                    .map(|k| phi * DVector::from_iterator(modes.len(), modes.clone().map(|i| self.q[i][k])))
                    .collect();
                let axis = (0..3)
                    .max_by(|&a, &b| {
                        let rms = |c: usize| d.iter().map(|v| v[c] * v[c]).sum::<f64>();
                        rms(a).total_cmp(&rms(b))
                    })
                    .unwrap_or(0);
                (
                    format!("{name} {}", ["x", "y", "z"][axis]),
                    d.iter().map(|v| v[axis]).collect(),
                )
            })
            .collect();
        vec![
            Panel {
                title: "rotation angle of the free and spherical joints (deg)".into(),
                curves: angles,
                paired: false,
            },
            Panel {
                title: "elastic deflection at nodes, body axes (m)".into(),
                curves: deflections,
                paired: false,
            },
        ]
    }

    /// `count` evenly spaced samples (first and last included) of the
    /// mechanism's segments in ground axes, with their times.
    pub fn snapshots(&self, views: &Views, count: usize) -> Vec<(f64, Vec<[nalgebra::Vector3<f64>; 2]>)> {
        let n = self.t.len();
        if n == 0 || count == 0 {
            return Vec::new();
        }
        let picks = (0..count.min(n)).map(|i| {
            if count > 1 {
                i * (n - 1) / (count.min(n) - 1).max(1)
            } else {
                0
            }
        });
        picks
            .filter_map(|k| {
                let q = DVector::from_iterator(self.q.len(), self.q.iter().map(|c| c[k]));
                let place = |r: NodeRef| views.reference.node_kinematics(&q, r).ok().map(|x| x.position);
                let lines = views
                    .segments
                    .iter()
                    .map(|&(a, b)| Some([place(a)?, place(b)?]))
                    .collect::<Option<Vec<_>>>()?;
                Some((self.t[k], lines))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexloop_runtime::{Derivatives, State};

    #[test]
    fn a_long_run_keeps_a_bounded_evenly_spaced_history_and_its_last_sample() {
        let mut h = History::default();
        let d = Derivatives::<1, 1, 0, 0> {
            rate: State::zeros(),
            lambda: nalgebra::SVector::zeros(),
            prescribed_loads: nalgebra::SVector::zeros(),
            rank: 0,
        };
        let n = 100_003;
        for k in 0..n {
            let mut y = State::<1, 1>::zeros();
            y.q[0] = k as f64;
            h.record(&Sample {
                t: k as f64,
                state: &y,
                derivatives: &d,
                energy: 0.0,
                position_drift: 0.0,
                velocity_drift: 0.0,
                nodes: &[],
                loop_loads: &[],
            });
        }
        // 100 003 samples: stride 32 (3 126 on it, then the last).
        assert!(h.t.len() <= PLOT_SAMPLES + 1, "{}", h.t.len());
        assert_eq!(h.stride, 32);
        assert_eq!(*h.t.last().unwrap(), (n - 1) as f64);
        let body = &h.t[..h.t.len() - 1];
        assert!(body.iter().enumerate().all(|(i, t)| *t == (i * h.stride) as f64));
        assert_eq!(h.q[0], h.t, "every column decimated alike");
    }
}
