//! The scalar expression graph: every number the algorithm computes is a
//! node, hash-consed (equal expressions are one node) and simplified by
//! rule as it is made, so that structural zeros and ones never reach the
//! generated code and shared subexpressions are computed once.
//!
//! Rules (all exact in IEEE arithmetic for the finite values a solver
//! continues with): x + 0 = x, x − x = 0, 0·x = 0, ±1·x = ±x, 0/x = 0,
//! −(−x) = x, −(x − y) = y − x, negations and negative constants pulled
//! out of products and folded into sums (x + (−y) = x − y), constants
//! folded. Commutative operands are ordered (constants first), so x·y and
//! y·x are one node. With `specialize` off (the ablation build) constants
//! are opaque: no rule sees through them.

use flexloop_runtime::SolverError;
use rustc_hash::FxHashMap;
use std::collections::BTreeMap;

/// A node of the graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(u32);

impl Id {
    pub const ZERO: Id = Id(0);
    pub const ONE: Id = Id(1);
    pub const MINUS_ONE: Id = Id(2);

    pub fn index(self) -> usize {
        self.0 as usize
    }

    pub(crate) fn from_index(i: usize) -> Id {
        Id(i as u32)
    }
}

/// A vector the generated solver reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Field {
    Q,
    U,
    Inputs,
    Prescribed,
    /// Loop constraint forces, read by the loop-load outputs only.
    Lambda,
    /// A direction (δq, δU, δinputs) per lane ([`LANES`] of them), read by
    /// the directional derivatives only.
    DirectionQ,
    DirectionU,
    DirectionInputs,
    /// The unit vector of lane i mod [`LANES`] (a lane value, of seed
    /// group i / LANES), read by the lane-wise Jacobian only
    /// ([`super::diff::lanes`]).
    Lane,
}

/// How many columns of a Jacobian one lane value holds.
pub const LANES: usize = flexloop_runtime::lanes::LANES;

impl Field {
    pub const ALL: [Field; 9] = [
        Field::Q,
        Field::U,
        Field::Inputs,
        Field::Prescribed,
        Field::Lambda,
        Field::DirectionQ,
        Field::DirectionU,
        Field::DirectionInputs,
        Field::Lane,
    ];

    /// The letter of the field in generated identifiers and docs.
    pub fn name(self) -> &'static str {
        match self {
            Field::Q => "q",
            Field::U => "u",
            Field::Inputs => "inputs",
            Field::Prescribed => "prescribed",
            Field::Lambda => "lambda",
            Field::DirectionQ => "dq",
            Field::DirectionU => "du",
            Field::DirectionInputs => "dinputs",
            Field::Lane => "lane",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Bin {
    Add,
    Sub,
    Mul,
    Div,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Un {
    Neg,
    Sqrt,
    /// The operand itself, as a leaf no rule looks through: a value other
    /// nodes are differentiated with respect to (λ).
    Hold,
}

/// A runtime helper with several outputs (read by [`Op::Out`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    /// (sin x, cos x).
    SinCos,
    /// The Rodrigues coefficients of s = |θ|² (series near 0):
    /// (sin t/t, (1 − cos t)/t², their derivatives in s, (1 − sin t/t)/t²).
    Rodrigues,
    /// The s-derivatives of Rodrigues's rates, (a'', b'', c'): made only by
    /// differentiation with respect to a rotation vector.
    RodriguesRates,
    /// The minimum-norm x of A x = B for A n×n (row-major), B n×m, then
    /// A's numerical rank: complete pivoting (`linalg::solve_rank_revealing`).
    Solve { n: u16, m: u16 },
    /// A⁻¹ for A n×n: LU with partial pivoting.
    Inverse { n: u16 },
    /// The dense kernels of `flexloop_runtime::linalg::dense` (modal
    /// eliminations; arguments row-major, concatenated):
    /// A (n×n) ↦ L (n×n, strict lower part) then 1/D (n), A = L D Lᵀ.
    DenseFactor { n: u16 },
    /// L (n×n), B (n×m) ↦ L⁻¹B.
    DenseSolveLower { n: u16, m: u16 },
    /// Y (n×r), 1/D (n), P (n×c) ↦ YᵀD⁻¹P (r×c).
    DenseProduct { n: u16, r: u16, c: u16 },
    /// L (n×n), 1/D (n), P (n×c), Y (n×k), V (k×c) ↦ L⁻ᵀD⁻¹(P − YV).
    DenseBack { n: u16, k: u16, c: u16 },
}

impl Func {
    pub fn outputs(self) -> usize {
        match self {
            Func::SinCos => 2,
            Func::Rodrigues => 5,
            Func::RodriguesRates => 3,
            Func::Solve { n, m } => n as usize * m as usize + 1,
            Func::Inverse { n } => n as usize * n as usize,
            Func::DenseFactor { n } => n as usize * (n as usize + 1),
            Func::DenseSolveLower { n, m } => n as usize * m as usize,
            Func::DenseProduct { r, c, .. } => r as usize * c as usize,
            Func::DenseBack { n, c, .. } => n as usize * c as usize,
        }
    }

    /// The arguments' blocks (rows, columns) in order.
    pub fn arguments(self) -> Vec<(usize, usize)> {
        let u = |x: u16| x as usize;
        match self {
            Func::SinCos | Func::Rodrigues | Func::RodriguesRates => vec![(1, 1)],
            Func::Solve { n, m } => vec![(u(n), u(n)), (u(n), u(m))],
            Func::Inverse { n } | Func::DenseFactor { n } => vec![(u(n), u(n))],
            Func::DenseSolveLower { n, m } => vec![(u(n), u(n)), (u(n), u(m))],
            Func::DenseProduct { n, r, c } => vec![(u(n), u(r)), (u(n), 1), (u(n), u(c))],
            Func::DenseBack { n, k, c } => {
                vec![(u(n), u(n)), (u(n), 1), (u(n), u(c)), (u(n), u(k)), (u(k), u(c))]
            }
        }
    }

    /// The arguments the outputs are linear in (jointly), by block index;
    /// derivatives flow through these alone.
    pub fn linear_arguments(self) -> &'static [usize] {
        match self {
            Func::DenseSolveLower { .. } => &[1],
            Func::DenseProduct { .. } => &[2],
            Func::DenseBack { .. } => &[2, 4],
            _ => &[],
        }
    }

    /// The failure a call reports, if it can fail.
    pub fn failure(self) -> Option<SolverError> {
        match self {
            Func::SinCos
            | Func::Rodrigues
            | Func::RodriguesRates
            | Func::DenseSolveLower { .. }
            | Func::DenseProduct { .. }
            | Func::DenseBack { .. } => None,
            Func::Solve { .. } => Some(SolverError::NonFiniteResult),
            Func::Inverse { .. } | Func::DenseFactor { .. } => Some(SolverError::SingularMassMatrix),
        }
    }

    /// Floating-point operations of one call (the counts of the helpers:
    /// elimination n³/3 multiply–adds plus the substitutions; complete
    /// pivoting's comparisons not counted).
    pub fn flops(self) -> u64 {
        match self {
            Func::SinCos => 2,
            Func::Rodrigues => 20,
            Func::RodriguesRates => 30,
            Func::Solve { n, m } => {
                let (n, m) = (n as u64, m as u64);
                2 * n * n * n / 3 + 2 * n * n * m
            }
            Func::Inverse { n } => 2 * (n as u64).pow(3),
            Func::DenseFactor { n } => {
                let n = n as u64;
                n * (n - 1) * (n + 1) / 3 + n + n * (n - 1) / 2
            }
            Func::DenseSolveLower { n, m } => m as u64 * n as u64 * (n as u64 - 1),
            Func::DenseProduct { n, r, c } => 3 * n as u64 * r as u64 * c as u64,
            Func::DenseBack { n, k, c } => {
                let (n, k, c) = (n as u64, k as u64, c as u64);
                n * c * (2 * k + 1) + c * n * (n - 1)
            }
        }
    }
}

/// What a node computes.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    /// A constant (bits of a finite or non-finite f64, never −0).
    Const(u64),
    /// A constant no rule may look through (ablation builds).
    Opaque(u64),
    /// Entry `index` of an input vector.
    Input(Field, u32),
    Bin(Bin, [Id; 2]),
    Un(Un, [Id; 1]),
    Call(Func, Box<[Id]>),
    /// Output `k` of a [`Op::Call`].
    Out([Id; 1], u32),
}

impl Op {
    pub fn operands(&self) -> &[Id] {
        match self {
            Op::Bin(_, a) => a,
            Op::Un(_, a) | Op::Out(a, _) => a,
            Op::Call(_, a) => a,
            Op::Const(_) | Op::Opaque(_) | Op::Input(..) => &[],
        }
    }

    /// Floating-point operations of the node.
    pub fn flops(&self) -> u64 {
        match self {
            Op::Un(Un::Hold, _) => 0,
            Op::Bin(..) | Op::Un(..) => 1,
            Op::Call(f, _) => f.flops(),
            _ => 0,
        }
    }

    pub fn is_constant(&self) -> bool {
        matches!(self, Op::Const(_) | Op::Opaque(_))
    }
}

/// What a guarded node must be for the evaluation to go on (NaN fails both).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Test {
    Above(f64),
    NonZero,
}

impl Test {
    pub fn passes(self, x: f64) -> bool {
        match self {
            Test::Above(a) => x > a,
            Test::NonZero => x != 0.0 && !x.is_nan(),
        }
    }
}

/// A run-time test of a node: the solver returns `failure` unless it passes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guard {
    pub test: Test,
    pub failure: SolverError,
}

/// The part of the algorithm a node was made in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Pass {
    Kinematics,
    Closure,
    Articulated,
    LoopForces,
    Accelerations,
    Energy,
    /// W(q) = ∂q̇/∂U.
    RateMatrix,
    /// A_c(q) = ∂(A_c U)/∂U.
    ConstraintJacobian,
    /// M⁻¹A_cᵀ = ∂U̇/∂λ.
    ConstraintResponse,
    /// ∂(q̇, U̇, λ)/∂(q, U, inputs).
    Jacobian,
    /// The standard formulation's partial velocities, mass matrix, forces
    /// and multipliers (Eq. 117).
    Standard,
}

impl Pass {
    pub fn name(self) -> &'static str {
        match self {
            Pass::Kinematics => "kinematics",
            Pass::Closure => "closure",
            Pass::Articulated => "articulated",
            Pass::LoopForces => "loop_forces",
            Pass::Accelerations => "accelerations",
            Pass::Energy => "energy",
            Pass::RateMatrix => "rate_matrix",
            Pass::ConstraintJacobian => "constraint_jacobian",
            Pass::ConstraintResponse => "constraint_response",
            Pass::Jacobian => "jacobian",
            Pass::Standard => "standard",
        }
    }
}

/// A contiguous span of nodes made by one step of one pass (one body, one
/// loop, …); regions are the unit of comments and of shared step functions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Region {
    pub pass: Pass,
    /// What the step is about: a body or loop name, or empty.
    pub label: String,
    /// The equations it implements, for the comment.
    pub doc: String,
    /// The seed group of a lane sweep's tangent region
    /// ([`Graph::enter_seed`]).
    pub seed: Option<u32>,
}

/// A named matrix value: its entries' names in generated code are
/// `<owner>_<role>` plus their index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Value {
    pub owner: String,
    pub role: String,
    /// Equation reference for the comment (e.g. "Eq. 56").
    pub eq: String,
    pub rows: usize,
    pub cols: usize,
}

/// Where a node's name comes from: entry (i, j) of a named value, or its
/// negation (x of an entry −x, which the rules hand to its users), or its
/// derivative with respect to a node (`wrt`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NameRef {
    pub value: u32,
    pub row: u16,
    pub col: u16,
    pub negated: bool,
    pub wrt: Option<Id>,
}

/// Which formulation of the equations of motion is traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Formulation {
    /// The O(n) recursive algorithm in efficient variables (the product).
    #[default]
    Recursive,
    /// The standard, non-recursive formulation of paper Eq. 117 (Kane's
    /// equations with a dense mass matrix and Lagrange multipliers), traced
    /// and specialized like the recursive one: the baseline of the paper's
    /// CPU-time comparison.
    Standard,
    /// The same recursive algorithm in the customary speeds the paper
    /// compares against (Secs. I, VII): relative rates of the joints (angle
    /// rates, a spherical joint's relative angular velocity) and modal
    /// coordinate rates q̇, so that the efficient variables' gain is
    /// measured at equal code-generation quality. Free and slider joints
    /// keep their speeds (they are relative rates already).
    RecursiveCustomary,
}

impl Formulation {
    pub fn name(self) -> &'static str {
        match self {
            Formulation::Recursive => "recursive",
            Formulation::Standard => "standard",
            Formulation::RecursiveCustomary => "customary",
        }
    }
}

/// How the algorithm is traced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Settings {
    /// Constants visible to the rules (off: the ablation build).
    pub specialize: bool,
    /// Large modal eliminations by dense loop kernels instead of unrolled
    /// scalar code: less code to compile, slower to run.
    pub compact: bool,
    /// Also trace the Jacobian of the derivatives (forward mode, [`super::diff`],
    /// one tangent per coordinate, speed and input: O(n) times the graph;
    /// for evaluation at generation time).
    pub jacobian: bool,
    /// Also trace the derivatives' directional derivative (one tangent along
    /// the direction inputs: a few times the graph; for generated solvers).
    pub directional: bool,
    pub formulation: Formulation,
}

impl Default for Settings {
    /// The product build: specialized, unrolled, recursive, no derivatives.
    fn default() -> Self {
        Settings {
            specialize: true,
            compact: false,
            jacobian: false,
            directional: false,
            formulation: Formulation::Recursive,
        }
    }
}

/// The graph: nodes in creation order (a topological order), their
/// regions, names and guards.
#[derive(Debug)]
pub struct Graph {
    pub specialize: bool,
    pub compact: bool,
    ops: Vec<Op>,
    index: FxHashMap<Op, Id>,
    region_of: Vec<u32>,
    name_of: Vec<Option<NameRef>>,
    pub regions: Vec<Region>,
    /// The region new nodes go to.
    current: u32,
    /// While a lane sweep splits its tangents by seed group.
    split: Option<SeedRegions>,
    pub values: Vec<Value>,
    pub guards: BTreeMap<Id, Guard>,
    /// Tangents sweeps move from coefficients to right-hand sides.
    pub redirects: super::redirect::Redirects,
}

/// A lane sweep's tangent regions: one per region it differentiates and
/// seed group, so that the same step of two bodies or two groups (a link
/// of a uniform chain) is one function. `base` takes the tangent rules'
/// nodes that no seed's tangent is made of.
#[derive(Debug, Clone)]
struct SeedRegions {
    base: u32,
    by_seed: FxHashMap<(u32, u32), u32>,
}

fn canonical(x: f64) -> u64 {
    // −0 and +0 are one constant: no rule depends on the sign of zero.
    if x == 0.0 { 0 } else { x.to_bits() }
}

impl Graph {
    pub fn new(settings: Settings) -> Self {
        let mut g = Graph {
            specialize: settings.specialize,
            compact: settings.compact,
            ops: Vec::new(),
            index: FxHashMap::default(),
            region_of: Vec::new(),
            name_of: Vec::new(),
            regions: vec![Region {
                pass: Pass::Kinematics,
                label: String::new(),
                doc: String::new(),
                seed: None,
            }],
            current: 0,
            split: None,
            values: Vec::new(),
            guards: BTreeMap::new(),
            redirects: Default::default(),
        };
        for x in [0.0, 1.0, -1.0] {
            g.intern(Op::Const(canonical(x)));
        }
        g
    }

    pub fn len(&self) -> usize {
        self.ops.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    pub fn op(&self, id: Id) -> &Op {
        &self.ops[id.index()]
    }

    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// Every node id, in creation order.
    pub fn ids(&self) -> impl Iterator<Item = Id> + use<> {
        (0..self.ops.len() as u32).map(Id)
    }

    pub fn region_of(&self, id: Id) -> usize {
        self.region_of[id.index()] as usize
    }

    pub fn name_of(&self, id: Id) -> Option<NameRef> {
        self.name_of[id.index()]
    }

    /// Starts a new region: nodes made from now on belong to it.
    pub fn begin_region(&mut self, pass: Pass, label: &str, doc: &str) {
        self.regions.push(Region {
            pass,
            label: label.to_string(),
            doc: doc.to_string(),
            seed: None,
        });
        self.current = self.regions.len() as u32 - 1;
        if let Some(split) = &mut self.split {
            split.base = self.current;
        }
    }

    pub fn current_region(&self) -> &Region {
        &self.regions[self.current as usize]
    }

    /// Splits the tangent regions begun from now on by seed group (on)
    /// or stops (off): see [`Self::enter_seed`].
    pub fn split_by_seed(&mut self, on: bool) {
        self.current = self.regions.len() as u32 - 1;
        self.split = on.then(|| SeedRegions {
            base: self.current,
            by_seed: FxHashMap::default(),
        });
    }

    /// While splitting: nodes made from now on belong to the region of the
    /// current base region and seed group `k` (made on first use; its
    /// label is the base's, so that equal steps get one function).
    pub fn enter_seed(&mut self, k: u32) {
        let Some(split) = &mut self.split else {
            return;
        };
        let key = (split.base, k);
        let current = match split.by_seed.get(&key) {
            Some(&r) => r,
            None => {
                let base = Region {
                    seed: Some(k),
                    ..self.regions[split.base as usize].clone()
                };
                self.regions.push(base);
                let r = self.regions.len() as u32 - 1;
                split.by_seed.insert(key, r);
                r
            }
        };
        self.current = current;
    }

    /// While splitting: back to the base region (nodes of no seed).
    pub fn leave_seed(&mut self) {
        if let Some(split) = &self.split {
            self.current = split.base;
        }
    }

    /// Whether tangents are split by seed group ([`Self::split_by_seed`]).
    pub fn splitting(&self) -> bool {
        self.split.is_some()
    }

    fn intern(&mut self, op: Op) -> Id {
        if let Some(&id) = self.index.get(&op) {
            return id;
        }
        let id = Id(self.ops.len() as u32);
        self.index.insert(op.clone(), id);
        self.ops.push(op);
        self.region_of.push(self.current);
        self.name_of.push(None);
        id
    }

    /// The value of a constant the rules may use.
    pub fn constant(&self, id: Id) -> Option<f64> {
        match self.ops[id.index()] {
            Op::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    /// The value of any constant, opaque ones included.
    pub fn any_constant(&self, id: Id) -> Option<f64> {
        match self.ops[id.index()] {
            Op::Const(b) | Op::Opaque(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    fn negated(&self, id: Id) -> Option<Id> {
        match self.ops[id.index()] {
            Op::Un(Un::Neg, [x]) => Some(x),
            _ => None,
        }
    }

    /// A model constant: a foldable node, or an opaque one in ablation builds.
    pub fn konst(&mut self, x: f64) -> Id {
        if self.specialize {
            self.number(x)
        } else {
            self.intern(Op::Opaque(canonical(x)))
        }
    }

    /// A constant the rules see (structural numbers of the algorithm and
    /// folded results).
    pub fn number(&mut self, x: f64) -> Id {
        self.intern(Op::Const(canonical(x)))
    }

    pub fn input(&mut self, field: Field, index: usize) -> Id {
        self.intern(Op::Input(field, index as u32))
    }

    /// Commutative operands in canonical order: a constant first, else by id.
    fn ordered(&self, a: Id, b: Id) -> [Id; 2] {
        match (
            self.ops[a.index()].is_constant(),
            self.ops[b.index()].is_constant(),
        ) {
            (false, true) => [b, a],
            (true, false) => [a, b],
            _ => [a.min(b), a.max(b)],
        }
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        if a == Id::ZERO {
            return b;
        }
        if b == Id::ZERO {
            return a;
        }
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.number(x + y);
        }
        if let Some(y) = self.negated(b) {
            return self.sub(a, y);
        }
        if let Some(x) = self.negated(a) {
            return self.sub(b, x);
        }
        if let Some(y) = self.constant(b).filter(|y| *y < 0.0) {
            let c = self.number(-y);
            return self.sub(a, c);
        }
        if let Some(x) = self.constant(a).filter(|x| *x < 0.0) {
            let c = self.number(-x);
            return self.sub(b, c);
        }
        let ops = self.ordered(a, b);
        self.intern(Op::Bin(Bin::Add, ops))
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if a == b {
            return Id::ZERO;
        }
        if b == Id::ZERO {
            return a;
        }
        if a == Id::ZERO {
            return self.neg(b);
        }
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.number(x - y);
        }
        if let Some(y) = self.negated(b) {
            return self.add(a, y);
        }
        if let Some(x) = self.negated(a) {
            let s = self.add(x, b);
            return self.neg(s);
        }
        if let Some(y) = self.constant(b).filter(|y| *y < 0.0) {
            let c = self.number(-y);
            return self.add(a, c);
        }
        self.intern(Op::Bin(Bin::Sub, [a, b]))
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        if a == Id::ZERO || b == Id::ZERO {
            return Id::ZERO;
        }
        if a == Id::ONE {
            return b;
        }
        if b == Id::ONE {
            return a;
        }
        if a == Id::MINUS_ONE {
            return self.neg(b);
        }
        if b == Id::MINUS_ONE {
            return self.neg(a);
        }
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.number(x * y);
        }
        if let Some(x) = self.negated(a) {
            let p = self.mul(x, b);
            return self.neg(p);
        }
        if let Some(y) = self.negated(b) {
            let p = self.mul(a, y);
            return self.neg(p);
        }
        for (c, other) in [(a, b), (b, a)] {
            if let Some(x) = self.constant(c).filter(|x| *x < 0.0) {
                let k = self.number(-x);
                let p = self.mul(k, other);
                return self.neg(p);
            }
        }
        let ops = self.ordered(a, b);
        self.intern(Op::Bin(Bin::Mul, ops))
    }

    /// a / b. The divisor of a generated division is a guarded pivot or a
    /// constant, so 0 / b = 0 holds.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        if a == Id::ZERO {
            return Id::ZERO;
        }
        if b == Id::ONE {
            return a;
        }
        if b == Id::MINUS_ONE {
            return self.neg(a);
        }
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.number(x / y);
        }
        if let Some(x) = self.negated(a) {
            let q = self.div(x, b);
            return self.neg(q);
        }
        if let Some(y) = self.negated(b) {
            let q = self.div(a, y);
            return self.neg(q);
        }
        self.intern(Op::Bin(Bin::Div, [a, b]))
    }

    pub fn neg(&mut self, a: Id) -> Id {
        if a == Id::ZERO {
            return a;
        }
        if let Some(x) = self.constant(a) {
            return self.number(-x);
        }
        if let Some(x) = self.negated(a) {
            return x;
        }
        if let Op::Bin(Bin::Sub, [x, y]) = self.ops[a.index()] {
            return self.sub(y, x);
        }
        self.intern(Op::Un(Un::Neg, [a]))
    }

    pub fn sqrt(&mut self, a: Id) -> Id {
        if let Some(x) = self.constant(a) {
            return self.number(flexloop_runtime::spatial::sqrt(x));
        }
        self.intern(Op::Un(Un::Sqrt, [a]))
    }

    /// `a` as a leaf of the rules (see [`Un::Hold`]); constants stay constants.
    pub fn hold(&mut self, a: Id) -> Id {
        if self.ops[a.index()].is_constant() {
            return a;
        }
        self.intern(Op::Un(Un::Hold, [a]))
    }

    /// `a` held below its sign (−x held is −(x held)), so that the rules
    /// still fold the negation into sums: for values whose tangents
    /// [`Self::redirect`] moves, not for seeds, which must be the held nodes.
    pub fn hold_below_sign(&mut self, a: Id) -> Id {
        match self.negated(a) {
            Some(x) => {
                let held = self.hold(x);
                self.neg(held)
            }
            None => self.hold(a),
        }
    }

    /// `id` without its negation (−x is x).
    pub fn unnegated(&self, id: Id) -> Id {
        self.negated(id).unwrap_or(id)
    }

    /// Redirects the tangents of `coefficients` into `rhs` (see
    /// [`super::redirect::Redirects::add`]), both held by
    /// [`Self::hold_below_sign`]: their held nodes, signs moved to the gains.
    pub fn redirect(&mut self, coefficients: &[Id], rhs: &[Id], unknowns: &[Id]) {
        let signed = |g: &Self, x: Id| (g.unnegated(x), g.negated(x).is_some());
        let c: Vec<(Id, bool)> = coefficients.iter().map(|&x| signed(self, x)).collect();
        let r: Vec<(Id, bool)> = rhs.iter().map(|&x| signed(self, x)).collect();
        self.redirects.add(&c, &r, unknowns);
    }

    /// The outputs of a runtime helper; folded when every argument is a
    /// constant and the helper succeeds on them.
    pub fn call(&mut self, func: Func, args: &[Id]) -> Vec<Id> {
        let values: Option<Vec<f64>> = args.iter().map(|a| self.constant(*a)).collect();
        if let Some(Ok(out)) = values.map(|v| super::eval::call(func, &v)) {
            return out.into_iter().map(|x| self.number(x)).collect();
        }
        let call = self.intern(Op::Call(func, args.into()));
        (0..func.outputs() as u32)
            .map(|k| self.intern(Op::Out([call], k)))
            .collect()
    }

    /// Output `k` of call node `call`, if it was made.
    pub fn output_of(&self, call: Id, k: usize) -> Option<Id> {
        self.index.get(&Op::Out([call], k as u32)).copied()
    }

    /// Whether each node is a lane value: a lane input ([`Field::Lane`],
    /// and the directions, one per lane) or computed from one.
    pub fn lane_nodes(&self) -> Vec<bool> {
        let mut lane = vec![false; self.ops.len()];
        for (i, op) in self.ops.iter().enumerate() {
            lane[i] = matches!(
                op,
                Op::Input(
                    Field::Lane | Field::DirectionQ | Field::DirectionU | Field::DirectionInputs,
                    _
                )
            ) || op.operands().iter().any(|a| lane[a.index()]);
        }
        lane
    }

    /// The node of an input entry, if it was made.
    pub fn input_node(&self, field: Field, index: usize) -> Option<Id> {
        self.index.get(&Op::Input(field, index as u32)).copied()
    }

    /// Fails the evaluation with `failure` unless `value` passes `test`.
    /// A constant that passes needs no test; one that fails is tested at
    /// run time, so the solver reports it.
    pub fn guard(&mut self, value: Id, test: Test, failure: SolverError) -> Id {
        let value = match self.any_constant(value) {
            Some(x) if test.passes(x) => return value,
            Some(x) => self.intern(Op::Opaque(canonical(x))),
            None => value,
        };
        self.guards.entry(value).or_insert(Guard { test, failure });
        value
    }

    /// Names entry (row, col) of a value, unless the node is named already
    /// or is a constant or an input (which the renderer names). An entry −x
    /// names x too (as its negation): users of −x read x.
    pub fn set_name(&mut self, id: Id, value: u32, row: usize, col: usize) {
        let name = |g: &mut Graph, id: Id, negated: bool| {
            let op = &g.ops[id.index()];
            if op.is_constant() || matches!(op, Op::Input(..)) || g.name_of[id.index()].is_some() {
                return;
            }
            g.name_of[id.index()] = Some(NameRef {
                value,
                row: row as u16,
                col: col as u16,
                negated,
                wrt: None,
            });
        };
        name(self, id, false);
        if let Some(x) = self.negated(id) {
            name(self, x, true);
        }
    }

    /// Names `d` as the derivative of named node `of` with respect to `wrt`
    /// (and x of d = −x as its negation), unless named already, a constant
    /// or an input.
    pub fn name_derivative(&mut self, d: Id, of: Id, wrt: Id) {
        let Some(r) = self.name_of[of.index()].filter(|r| r.wrt.is_none()) else {
            return;
        };
        for (id, negated) in [(Some(d), r.negated), (self.negated(d), !r.negated)] {
            let Some(id) = id else { continue };
            let op = &self.ops[id.index()];
            if op.is_constant() || matches!(op, Op::Input(..)) || self.name_of[id.index()].is_some() {
                continue;
            }
            self.name_of[id.index()] = Some(NameRef {
                wrt: Some(wrt),
                negated,
                ..r
            });
        }
    }

    pub fn add_value(&mut self, value: Value) -> u32 {
        self.values.push(value);
        self.values.len() as u32 - 1
    }
}
