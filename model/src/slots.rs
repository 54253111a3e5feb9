//! Readable names of the state, constraint and input slots, in layout
//! order: column headers of simulation output and the name tables of
//! generated solvers.

use crate::topology::Plan;
use crate::{JointKind, Model};

/// One name per slot of each vector of the [`crate::topology::StateLayout`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SlotNames {
    /// `joint.angle`, `joint.qw`…, `joint.x`…, then `body.mode1`….
    pub coordinates: Vec<String>,
    /// `joint.<dof>` (as inputs name them), `body.mode1_rate`….
    pub speeds: Vec<String>,
    /// `loop.force1`… (translation rows), `loop.moment1`… (rotation rows).
    pub constraints: Vec<String>,
    /// The mechanism's input names.
    pub inputs: Vec<String>,
    /// `joint.<dof>` of each prescribed speed.
    pub prescribed: Vec<String>,
    /// `body.node` of every node of every body, in body order, each body's
    /// `origin` first: the nodes whose kinematics solvers report.
    pub nodes: Vec<String>,
}

impl SlotNames {
    pub fn new(model: &Model, plan: &Plan) -> Self {
        let mut coordinates = vec![String::new(); plan.layout.coordinates];
        let mut speeds = vec![String::new(); plan.layout.speeds];
        for (body, slots) in model.bodies.iter().zip(&plan.layout.bodies) {
            let (b, j) = (&body.name, &body.joint.name);
            let kind = &body.joint.kind;
            let joint: Vec<String> = match kind {
                JointKind::Spherical => ["qw", "qx", "qy", "qz"].map(String::from).to_vec(),
                JointKind::Free => ["qw", "qx", "qy", "qz", "x", "y", "z"].map(String::from).to_vec(),
                JointKind::Revolute { .. } => vec!["angle".into()],
                JointKind::Hooke { .. } => vec!["angle1".into(), "angle2".into()],
                _ => kind.dof_names().iter().map(|d| d.to_string()).collect(),
            };
            for (slot, n) in slots.joint_coordinates.clone().zip(&joint) {
                coordinates[slot] = format!("{j}.{n}");
            }
            for (slot, n) in slots.joint_speeds.clone().zip(kind.dof_names()) {
                speeds[slot] = format!("{j}.{n}");
            }
            for (k, slot) in slots.modal_coordinates.clone().enumerate() {
                coordinates[slot] = format!("{b}.mode{}", k + 1);
            }
            for (k, slot) in slots.modal_speeds.clone().enumerate() {
                speeds[slot] = format!("{b}.mode{}_rate", k + 1);
            }
        }
        let mut constraints = Vec::with_capacity(plan.layout.constraint_rows);
        for lp in &model.loops {
            let t = lp.kind.translation_directions().len();
            let r = lp.kind.rotation_directions().len();
            constraints.extend((1..=t).map(|k| format!("{}.force{k}", lp.name)));
            constraints.extend((1..=r).map(|k| format!("{}.moment{k}", lp.name)));
        }
        let prescribed = plan
            .layout
            .prescribed
            .iter()
            .map(|p| {
                let body = &model.bodies[p.body];
                format!("{}.{}", body.joint.name, body.joint.kind.dof_names()[p.dof])
            })
            .collect();
        SlotNames {
            coordinates,
            speeds,
            constraints,
            inputs: plan.layout.inputs.iter().map(|i| i.name.clone()).collect(),
            prescribed,
            nodes: model
                .bodies
                .iter()
                .flat_map(|b| b.nodes.iter().map(move |n| format!("{}.{}", b.name, n.name)))
                .collect(),
        }
    }
}
