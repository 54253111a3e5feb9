//! The topology plan: body order, parents and children, loop paths, and the
//! layout of the state, input and constraint vectors that every solver uses.

use crate::mechanism::{BodyId, Model, NodeLoad, NodeRef};
use std::ops::Range;

/// Where one body's variables live in the coordinate vector q and the speed
/// vector U. Each body's block is its joint's variables, then its modal ones.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BodySlots {
    pub joint_coordinates: Range<usize>,
    pub modal_coordinates: Range<usize>,
    pub joint_speeds: Range<usize>,
    pub modal_speeds: Range<usize>,
}

/// What an input drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputSource {
    /// The load on dof `dof` of `body`'s inboard joint, acting along its
    /// relative rate (torque about a revolute axis, force along a slider axis, …).
    Actuator { body: BodyId, dof: usize },
    /// Component `component` (0–2 force, 3–5 torque; see `NodeLoad::COMPONENTS`)
    /// of `model.loads[load]`.
    Load { load: usize, component: usize },
}

/// A named input (actuator dof or load component) and its index in the input vector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Input {
    /// `joint.dof` or `load.component`, e.g. `shoulder.r`, `thruster.fx`.
    pub name: String,
    pub index: usize,
    pub source: InputSource,
}

/// A prescribed speed: dof `dof` of `body`'s inboard joint, at `speed` in U.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PrescribedDof {
    pub body: BodyId,
    pub dof: usize,
    pub speed: usize,
}

/// Layout of the vectors a solver reads and writes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateLayout {
    /// Indexed by [`BodyId`]; blocks are laid out in [`Plan::order`].
    pub bodies: Vec<BodySlots>,
    pub coordinates: usize,
    pub speeds: usize,
    /// Offset in q of every unit quaternion `[w, x, y, z]`.
    pub quaternions: Vec<usize>,
    /// Rows of each loop in the constraint vector (λ), in loop order.
    pub constraints: Vec<Range<usize>>,
    pub constraint_rows: usize,
    /// Actuator dofs (in body order, prescribed dofs excluded), then load components.
    pub inputs: Vec<Input>,
    /// Prescribed speeds, ascending in U; their derivatives are inputs of their own.
    pub prescribed: Vec<PrescribedDof>,
}

impl StateLayout {
    /// `true` for each joint speed, `false` for each modal one: the mask
    /// with which assembly closes the loops by the joint rates and keeps the
    /// modal speeds given.
    pub fn joint_speed_mask(&self) -> Vec<bool> {
        (0..self.speeds)
            .map(|i| self.bodies.iter().any(|b| b.joint_speeds.contains(&i)))
            .collect()
    }

    /// `true` for each joint coordinate, `false` for each modal one. The
    /// modal ones are in the order of the modal speeds: the k-th of each
    /// pair (a body's modal block in q and in U are in the same order).
    pub fn joint_coordinate_mask(&self) -> Vec<bool> {
        (0..self.coordinates)
            .map(|i| self.bodies.iter().any(|b| b.joint_coordinates.contains(&i)))
            .collect()
    }
}

/// The bodies a loop's closure depends on: the path from each end's body up
/// to, not including, their deepest common ancestor (ground when `None`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoopPath {
    pub a_path: Vec<BodyId>,
    pub b_path: Vec<BodyId>,
    pub ancestor: Option<BodyId>,
}

impl LoopPath {
    /// Whether body `b` lies on the loop (its motion enters the constraint).
    pub fn contains(&self, b: BodyId) -> bool {
        self.a_path.contains(&b) || self.b_path.contains(&b)
    }
}

/// Everything derived from the tree structure of a model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// Bodies from inboard to outboard: depth-first preorder from ground,
    /// children in file order, so every parent precedes its children.
    pub order: Vec<BodyId>,
    /// Parent body of each body (`None`: attached to ground).
    pub parent: Vec<Option<BodyId>>,
    /// Children of each body, in file order.
    pub children: Vec<Vec<BodyId>>,
    /// Depth of each body (1 for bodies attached to ground).
    pub depth: Vec<usize>,
    pub loops: Vec<LoopPath>,
    pub layout: StateLayout,
}

impl Plan {
    /// The initial coordinates and speeds written in the mechanism file
    /// (loops not yet closed), in this plan's layout.
    pub fn initial_state(&self, model: &Model) -> (nalgebra::DVector<f64>, nalgebra::DVector<f64>) {
        let l = &self.layout;
        let (mut q, mut u) = (
            nalgebra::DVector::zeros(l.coordinates),
            nalgebra::DVector::zeros(l.speeds),
        );
        for (b, s) in model.bodies.iter().zip(&l.bodies) {
            q.rows_mut(s.joint_coordinates.start, s.joint_coordinates.len())
                .copy_from(&b.joint.initial_coordinates);
            q.rows_mut(s.modal_coordinates.start, s.modal_coordinates.len())
                .copy_from(&b.initial_modal);
            u.rows_mut(s.joint_speeds.start, s.joint_speeds.len())
                .copy_from(&b.joint.initial_speeds);
            u.rows_mut(s.modal_speeds.start, s.modal_speeds.len())
                .copy_from(&b.initial_modal_speeds);
        }
        (q, u)
    }

    /// Plans a validated model (whose joints form a tree rooted at ground).
    pub fn new(model: &Model) -> Plan {
        let n = model.bodies.len();
        let parent: Vec<Option<BodyId>> = model.bodies.iter().map(|b| b.joint.parent.body).collect();
        let mut children = vec![Vec::new(); n];
        for (b, p) in parent.iter().enumerate() {
            if let Some(p) = p {
                children[*p].push(b);
            }
        }
        let mut order = Vec::with_capacity(n);
        let mut stack: Vec<BodyId> = (0..n).rev().filter(|&b| parent[b].is_none()).collect();
        while let Some(b) = stack.pop() {
            order.push(b);
            stack.extend(children[b].iter().rev());
        }
        let mut depth = vec![0; n];
        for &b in &order {
            depth[b] = parent[b].map_or(1, |p| depth[p] + 1);
        }
        let loops = model
            .loops
            .iter()
            .map(|l| loop_path(&parent, &depth, l.a, l.b))
            .collect();
        let layout = layout(model, &order);
        Plan {
            order,
            parent,
            children,
            depth,
            loops,
            layout,
        }
    }

    /// Grübler mobility estimate: speeds minus constraint rows. It equals the
    /// true mobility when the loop constraints are independent.
    pub fn mobility(&self) -> isize {
        self.layout.speeds as isize - self.layout.constraint_rows as isize
    }
}

fn loop_path(parent: &[Option<BodyId>], depth: &[usize], a: NodeRef, b: NodeRef) -> LoopPath {
    let (mut x, mut y) = (a.body, b.body);
    let (mut a_path, mut b_path) = (Vec::new(), Vec::new());
    let d = |v: Option<BodyId>| v.map_or(0, |b| depth[b]);
    while x != y {
        if d(x) >= d(y) {
            let bx = x.expect("depth > 0 means a body");
            a_path.push(bx);
            x = parent[bx];
        } else {
            let by = y.expect("depth > 0 means a body");
            b_path.push(by);
            y = parent[by];
        }
    }
    LoopPath {
        a_path,
        b_path,
        ancestor: x,
    }
}

fn layout(model: &Model, order: &[BodyId]) -> StateLayout {
    let mut bodies = vec![
        BodySlots {
            joint_coordinates: 0..0,
            modal_coordinates: 0..0,
            joint_speeds: 0..0,
            modal_speeds: 0..0
        };
        model.bodies.len()
    ];
    let (mut q, mut u) = (0, 0);
    let mut quaternions = Vec::new();
    let mut prescribed = Vec::new();
    let mut inputs = Vec::new();
    for &b in order {
        let body = &model.bodies[b];
        let kind = &body.joint.kind;
        let n = body.modal.modes();
        if let Some(off) = kind.quaternion_offset() {
            quaternions.push(q + off);
        }
        prescribed.extend(body.joint.prescribed.iter().map(|&dof| PrescribedDof {
            body: b,
            dof,
            speed: u + dof,
        }));
        if body.joint.actuated {
            for (d, dof) in kind.dof_names().iter().enumerate() {
                if !body.joint.prescribed.contains(&d) {
                    inputs.push((
                        format!("{}.{dof}", body.joint.name),
                        InputSource::Actuator { body: b, dof: d },
                    ));
                }
            }
        }
        let jq = kind.coordinates();
        let ju = kind.dofs();
        bodies[b] = BodySlots {
            joint_coordinates: q..q + jq,
            modal_coordinates: q + jq..q + jq + n,
            joint_speeds: u..u + ju,
            modal_speeds: u + ju..u + ju + n,
        };
        q += jq + n;
        u += ju + n;
    }
    for (l, load) in model.loads.iter().enumerate() {
        for component in load.components() {
            let name = format!("{}.{}", load.name, NodeLoad::COMPONENTS[component]);
            inputs.push((name, InputSource::Load { load: l, component }));
        }
    }
    let mut rows = 0;
    let constraints = model
        .loops
        .iter()
        .map(|l| {
            let r = rows..rows + l.kind.constraints();
            rows = r.end;
            r
        })
        .collect();
    StateLayout {
        bodies,
        coordinates: q,
        speeds: u,
        quaternions,
        constraints,
        constraint_rows: rows,
        inputs: inputs
            .into_iter()
            .enumerate()
            .map(|(index, (name, source))| Input { name, index, source })
            .collect(),
        prescribed,
    }
}
