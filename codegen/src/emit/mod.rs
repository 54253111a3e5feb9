//! The emitter: every value the algorithm computes is created here, once,
//! as both a Rust expression bound to a name in the generated code and a
//! numeric value (its "shadow", computed on the spot).
//!
//! Values know their structure: exact zeros and identities are never
//! multiplied or added, and products of constants are folded at generation
//! time. Products of a constant with a variable expand element-wise when the
//! constant has zero or ±1 entries, so only the nonzero products are emitted
//! and counted. With `specialize` off (the ablation build) every constant is
//! materialized as a variable and all of that is lost, while the emitted
//! solver computes the same numbers.
//!
//! Each emitted operation adds its floating-point operation count to the
//! current pass.

mod tokens;

pub use tokens::{matrix_literal, matrix_path, matrix_type, number, vector_type};

use nalgebra::DMatrix;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};
use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};

/// The structure of a value, known at generation time.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    Zero,
    Identity,
    /// A constant item (index into the constant table).
    Const(usize),
    /// A named variable bound in pass `pass`.
    Var {
        name: String,
        pass: usize,
    },
}

/// A matrix value (1×1: a scalar `f64`) with its numeric shadow.
#[derive(Clone, Debug)]
pub struct Val {
    pub rows: usize,
    pub cols: usize,
    pub kind: Kind,
    pub num: DMatrix<f64>,
}

impl Val {
    pub fn is_zero(&self) -> bool {
        self.kind == Kind::Zero
    }
    pub fn is_scalar(&self) -> bool {
        self.rows == 1 && self.cols == 1
    }
    fn is_known(&self) -> bool {
        matches!(self.kind, Kind::Zero | Kind::Identity | Kind::Const(_))
    }
}

/// Why an intrinsic can fail at run time; the generated code returns it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Failure {
    SingularMassMatrix,
    NonFiniteResult,
    DegenerateSpring,
    SingularConstraints,
}

impl Failure {
    /// The runtime error the generated code returns.
    pub fn error(self) -> flexloop_runtime::SolverError {
        use flexloop_runtime::SolverError as E;
        match self {
            Failure::SingularMassMatrix => E::SingularMassMatrix,
            Failure::NonFiniteResult => E::NonFiniteResult,
            Failure::DegenerateSpring => E::DegenerateSpring,
            Failure::SingularConstraints => E::SingularConstraints,
        }
    }

    fn tokens(self) -> TokenStream {
        match self {
            Failure::SingularMassMatrix => quote!(SolverError::SingularMassMatrix),
            Failure::NonFiniteResult => quote!(SolverError::NonFiniteResult),
            Failure::DegenerateSpring => quote!(SolverError::DegenerateSpring),
            Failure::SingularConstraints => quote!(SolverError::SingularConstraints),
        }
    }
}

/// What a statement does.
pub enum StmtKind {
    /// `let <defines>: ty = expr;`
    Let {
        ty: TokenStream,
        expr: TokenStream,
    },
    /// A statement written as is: the assembly of a mutable value, or a
    /// run-time failure check.
    Raw(TokenStream),
    Comment(String),
}

/// One statement of a pass, with what liveness analysis needs.
pub struct Stmt {
    pub kind: StmtKind,
    /// The variable it binds or updates; it is live when that variable is.
    pub defines: Option<String>,
    /// The variables it reads, as (pass, name).
    pub reads: Vec<(usize, String)>,
    /// The fields of the evaluation's input it reads (`q`, `u`, …).
    pub inputs: Vec<&'static str>,
    /// The constant items it reads.
    pub consts: Vec<usize>,
    pub flops: u64,
}

/// One generated function: its statements, the fields it exports to later
/// passes, and its operation count (filled in by [`Emitter::finish`]).
pub struct Pass {
    /// Variable the pass's result is bound to in later passes.
    pub var: &'static str,
    pub struct_name: &'static str,
    pub fn_name: &'static str,
    /// What the pass computes, for its doc comment.
    pub doc: &'static str,
    pub stmts: Vec<Stmt>,
    /// Types of the variables bound in the pass.
    types: HashMap<String, TokenStream>,
    /// Fields read by later passes (or roots), with their types.
    pub exports: BTreeMap<String, TokenStream>,
    /// Earlier passes it reads.
    pub reads: BTreeSet<usize>,
    /// Fields of the evaluation's input it reads.
    pub inputs: BTreeSet<&'static str>,
    pub flops: u64,
    /// Output vectors assembled by this pass (name, length).
    pub outputs: Vec<(String, usize)>,
}

pub struct ConstItem {
    pub name: String,
    pub value: DMatrix<f64>,
}

pub struct Emitter {
    pub specialize: bool,
    pub passes: Vec<Pass>,
    current: usize,
    pub consts: Vec<ConstItem>,
    const_index: HashMap<(usize, usize, Vec<u64>), usize>,
    names: HashSet<(usize, String)>,
    outputs: HashMap<String, DMatrix<f64>>,
    /// The first run-time failure the numeric shadow met, if any.
    pub failure: Option<Failure>,
    /// Reads of the expressions built since the last statement.
    pending: Vec<(usize, String)>,
    pending_inputs: Vec<&'static str>,
    pending_consts: Vec<usize>,
    /// The constant items live statements read (filled in by [`Self::finish`]).
    pub live_consts: BTreeSet<usize>,
    /// Values the generated code returns besides the outputs: (pass, name).
    roots: Vec<(usize, String)>,
    /// Variables bound as −operand: (pass, name) → operand.
    negations: HashMap<(usize, String), Val>,
    /// Variables some statement reads.
    read: HashSet<(usize, String)>,
    /// Renamed variables: (pass, old name) → new name.
    aliases: HashMap<(usize, String), String>,
}

/// Identifiers of the generated functions that variables must not shadow:
/// the input and the pass results.
const RESERVED: [&str; 7] = ["x", "kin", "clo", "art", "lam", "acc", "en"];

/// The numeric shadow of a freshly created value of given size.
fn zeros(r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::zeros(r, c)
}

impl Emitter {
    pub fn new(specialize: bool) -> Self {
        Emitter {
            specialize,
            passes: Vec::new(),
            current: 0,
            consts: Vec::new(),
            const_index: HashMap::new(),
            names: HashSet::new(),
            outputs: HashMap::new(),
            failure: None,
            pending: Vec::new(),
            pending_inputs: Vec::new(),
            pending_consts: Vec::new(),
            live_consts: BTreeSet::new(),
            roots: Vec::new(),
            read: HashSet::new(),
            negations: HashMap::new(),
            aliases: HashMap::new(),
        }
    }

    /// Starts a new pass named (variable, struct, function); values bound
    /// from now on belong to it.
    pub fn begin_pass(&mut self, names: (&'static str, &'static str, &'static str), doc: &'static str) {
        let (var, struct_name, fn_name) = names;
        self.passes.push(Pass {
            var,
            struct_name,
            fn_name,
            doc,
            stmts: Vec::new(),
            types: HashMap::new(),
            exports: BTreeMap::new(),
            reads: BTreeSet::new(),
            inputs: BTreeSet::new(),
            flops: 0,
            outputs: Vec::new(),
        });
        self.current = self.passes.len() - 1;
    }

    pub fn comment(&mut self, text: impl Into<String>) {
        self.push(StmtKind::Comment(text.into()), None, 0);
    }

    /// Appends a statement to the current pass; it reads what the
    /// expressions built since the previous statement read.
    fn push(&mut self, kind: StmtKind, defines: Option<String>, flops: u64) {
        let reads = core::mem::take(&mut self.pending);
        self.read.extend(reads.iter().cloned());
        let inputs = core::mem::take(&mut self.pending_inputs);
        let consts = core::mem::take(&mut self.pending_consts);
        self.passes[self.current].stmts.push(Stmt {
            kind,
            defines,
            reads,
            inputs,
            consts,
            flops,
        });
    }

    /// A name unique within the current pass, from a hint.
    fn fresh(&mut self, hint: &str) -> String {
        let base: String = hint
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '_'
                }
            })
            .collect();
        let base = if base.is_empty() || base.starts_with(|c: char| c.is_ascii_digit()) {
            format!("v_{base}")
        } else if RESERVED.contains(&base.as_str()) || flexloop_model::is_keyword(&base) {
            format!("{base}_")
        } else {
            base
        };
        let mut name = base.clone();
        let mut i = 1;
        while !self.names.insert((self.current, name.clone())) {
            i += 1;
            name = format!("{base}_{i}");
        }
        name
    }

    /// Binds `expr` (of the given size and shadow) to a fresh variable.
    pub fn bind(
        &mut self,
        hint: &str,
        rows: usize,
        cols: usize,
        expr: TokenStream,
        num: DMatrix<f64>,
        flops: u64,
    ) -> Val {
        let name = self.fresh(hint);
        let ty = matrix_type(rows, cols);
        self.passes[self.current].types.insert(name.clone(), ty.clone());
        self.push(StmtKind::Let { ty, expr }, Some(name.clone()), flops);
        Val {
            rows,
            cols,
            kind: Kind::Var {
                name,
                pass: self.current,
            },
            num,
        }
    }

    /// Gives a value a readable name in the generated code (a no-op for
    /// constants, zeros and identities).
    ///
    /// A value not read yet is renamed in place (holders of the old value
    /// see the new name); one already read, or from another pass, keeps its
    /// name.
    pub fn name(&mut self, hint: &str, v: Val) -> Val {
        let v = self.resolved(&v);
        let Kind::Var { name, pass } = &v.kind else {
            return v;
        };
        let pass = *pass;
        let key = (pass, name.clone());
        if pass != self.current || self.read.contains(&key) || self.pending.contains(&key) {
            return v;
        }
        let bound_by_let = self.passes[pass]
            .stmts
            .iter()
            .any(|st| matches!(st.kind, StmtKind::Let { .. }) && st.defines.as_ref() == Some(name));
        if !bound_by_let {
            return v;
        }
        let new = self.fresh(hint);
        let p = &mut self.passes[pass];
        // The binding, and a failure check that lives with it.
        for st in p.stmts.iter_mut().filter(|st| st.defines.as_ref() == Some(name)) {
            st.defines = Some(new.clone());
        }
        if let Some(ty) = p.types.remove(name) {
            p.types.insert(new.clone(), ty);
        }
        self.aliases.insert((pass, name.clone()), new.clone());
        Val {
            kind: Kind::Var { name: new, pass },
            ..v
        }
    }

    /// The value under its current name (see [`Self::name`]).
    pub fn resolved(&self, v: &Val) -> Val {
        let Kind::Var { name, pass } = &v.kind else {
            return v.clone();
        };
        let mut name = name;
        while let Some(n) = self.aliases.get(&(*pass, name.clone())) {
            name = n;
        }
        Val {
            kind: Kind::Var {
                name: name.clone(),
                pass: *pass,
            },
            ..v.clone()
        }
    }

    /// The expression that denotes a value in the current pass.
    pub fn expr(&mut self, v: &Val) -> TokenStream {
        let v = &self.resolved(v);
        let (r, c) = (v.rows, v.cols);
        match &v.kind {
            Kind::Zero if v.is_scalar() => quote!(0.0),
            Kind::Zero => {
                let t = matrix_path(r, c);
                quote!(#t::zeros())
            }
            Kind::Identity if v.is_scalar() => quote!(1.0),
            Kind::Identity => {
                let t = matrix_path(r, c);
                quote!(#t::identity())
            }
            Kind::Const(_) if v.is_scalar() => number(v.num[(0, 0)]),
            Kind::Const(i) => {
                self.pending_consts.push(*i);
                let n = format_ident!("{}", self.consts[*i].name);
                quote!(#n)
            }
            Kind::Var { name, pass } => {
                self.pending.push((*pass, name.clone()));
                let n = format_ident!("{}", name);
                if *pass == self.current {
                    quote!(#n)
                } else {
                    let var = format_ident!("{}", self.passes[*pass].var);
                    quote!(#var.#n)
                }
            }
        }
    }

    /// A constant; zeros and identities are recognized. With `specialize`
    /// off it is materialized as a variable.
    pub fn constant(&mut self, hint: &str, value: DMatrix<f64>) -> Val {
        let (r, c) = value.shape();
        let kind = if value.iter().all(|x| *x == 0.0) {
            Kind::Zero
        } else if r == c && value == DMatrix::identity(r, c) {
            Kind::Identity
        } else {
            let key = (r, c, value.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            let index = match self.const_index.get(&key) {
                Some(i) => *i,
                None => {
                    let base: String = hint
                        .chars()
                        .map(|ch| {
                            if ch.is_ascii_alphanumeric() {
                                ch.to_ascii_uppercase()
                            } else {
                                '_'
                            }
                        })
                        .collect();
                    let mut name = base.clone();
                    let mut k = 1;
                    while self.consts.iter().any(|c| c.name == name) {
                        k += 1;
                        name = format!("{base}_{k}");
                    }
                    self.consts.push(ConstItem {
                        name,
                        value: value.clone(),
                    });
                    self.const_index.insert(key, self.consts.len() - 1);
                    self.consts.len() - 1
                }
            };
            Kind::Const(index)
        };
        let v = Val {
            rows: r,
            cols: c,
            kind,
            num: value,
        };
        if self.specialize || v.is_scalar() && !matches!(v.kind, Kind::Zero | Kind::Identity) {
            return v;
        }
        // Ablation: the constant lives in a variable the optimizer may not see through.
        let e = match &v.kind {
            Kind::Const(i) => {
                self.pending_consts.push(*i);
                let n = format_ident!("{}", self.consts[*i].name);
                quote!(#n)
            }
            _ => self.expr(&v),
        };
        self.bind(hint, r, c, e, v.num.clone(), 0)
    }

    pub fn scalar(&mut self, x: f64) -> Val {
        self.constant("scalar", DMatrix::from_element(1, 1, x))
    }

    pub fn zero(&mut self, rows: usize, cols: usize) -> Val {
        self.constant("zero", zeros(rows, cols))
    }

    pub fn identity(&mut self, n: usize) -> Val {
        self.constant("identity", DMatrix::identity(n, n))
    }

    /// Rows `start..start + num.len()` of the evaluation's input vector
    /// `x.<field>` (`q`, `u`, `inputs` or `prescribed`), a column.
    pub fn input(&mut self, hint: &str, field: &'static str, start: usize, num: DMatrix<f64>) -> Val {
        let f = format_ident!("{}", field);
        let (s, len) = (proc_macro2::Literal::usize_unsuffixed(start), num.nrows());
        let expr = if len == 1 {
            quote!(x.#f[#s])
        } else {
            let n = proc_macro2::Literal::usize_unsuffixed(len);
            quote!(x.#f.fixed_rows::<#n>(#s).into_owned())
        };
        self.pending_inputs.push(field);
        self.bind(hint, len, 1, expr, num, 0)
    }

    fn fold(&mut self, value: DMatrix<f64>) -> Val {
        self.constant("k", value)
    }

    /// a · b; a 1×1 factor on either side scales the other.
    pub fn mul(&mut self, a: &Val, b: &Val) -> Val {
        if a.is_scalar() != b.is_scalar() {
            return self.scale(a, b);
        }
        assert_eq!(a.cols, b.rows, "inner dimensions");
        let (r, c, k) = (a.rows, b.cols, a.cols);
        let num = &a.num * &b.num;
        if a.is_zero() || b.is_zero() {
            return Val {
                rows: r,
                cols: c,
                kind: Kind::Zero,
                num: zeros(r, c),
            };
        }
        if a.kind == Kind::Identity {
            return b.clone();
        }
        if b.kind == Kind::Identity {
            return a.clone();
        }
        if a.is_known() && b.is_known() {
            return self.fold(num);
        }
        if a.is_scalar() {
            return self.scale(a, b);
        }
        if let Some(v) = self.structured_product(a, b, &num) {
            return v;
        }
        let (ae, be) = (self.expr(a), self.expr(b));
        let flops = (r * c * (2 * k - 1)) as u64;
        let expr = if r == 1 && c == 1 {
            quote!((#ae * #be)[(0, 0)])
        } else {
            quote!(#ae * #be)
        };
        self.bind("t", r, c, expr, num, flops)
    }

    /// A product with a scalar factor (either side).
    fn scale(&mut self, a: &Val, b: &Val) -> Val {
        // The scalar factor; of two scalars, the known one (so ±1 is recognized).
        let (s, m) = if a.is_scalar() && (!b.is_scalar() || a.is_known()) {
            (a, b)
        } else {
            (b, a)
        };
        let num = &m.num * s.num[(0, 0)];
        if s.is_zero() || m.is_zero() {
            return Val {
                rows: m.rows,
                cols: m.cols,
                kind: Kind::Zero,
                num: zeros(m.rows, m.cols),
            };
        }
        if s.is_known() && m.is_known() {
            return self.fold(num);
        }
        if s.is_known() {
            let x = s.num[(0, 0)];
            if x == 1.0 {
                return m.clone();
            }
            if x == -1.0 {
                return self.neg(m);
            }
        }
        if let (Kind::Var { .. }, Kind::Const(_) | Kind::Identity) = (&s.kind, &m.kind)
            && !m.is_scalar()
        {
            return self.scaled_constant(s, m, num);
        }
        let (se, me) = (self.expr(s), self.expr(m));
        self.bind(
            "t",
            m.rows,
            m.cols,
            quote!(#me * #se),
            num,
            (m.rows * m.cols) as u64,
        )
    }

    /// s · K for a variable scalar s and a constant matrix K, skipping zero
    /// entries and multiplications by ±1.
    fn scaled_constant(&mut self, s: &Val, m: &Val, num: DMatrix<f64>) -> Val {
        let se = self.expr(s);
        let mut flops = 0u64;
        let mut cells = Vec::with_capacity(m.rows * m.cols);
        for i in 0..m.rows {
            for j in 0..m.cols {
                let x = m.num[(i, j)];
                cells.push(if x == 0.0 {
                    quote!(0.0)
                } else if x == 1.0 {
                    quote!(#se)
                } else if x == -1.0 {
                    quote!(-#se)
                } else {
                    flops += 1;
                    let lit = number(x);
                    quote!(#lit * #se)
                });
            }
        }
        let expr = matrix_literal(m.rows, m.cols, &cells);
        self.bind("t", m.rows, m.cols, expr, num, flops)
    }

    /// Const × Var or Var × Const written out entry by entry, skipping zero
    /// coefficients and multiplications by ±1, when that saves operations.
    fn structured_product(&mut self, a: &Val, b: &Val, num: &DMatrix<f64>) -> Option<Val> {
        let (r, c, k) = (a.rows, b.cols, a.cols);
        let (konst, left) = match (&a.kind, &b.kind) {
            (Kind::Const(_), Kind::Var { .. }) => (&a.num, true),
            (Kind::Var { .. }, Kind::Const(_)) => (&b.num, false),
            _ => return None,
        };
        let coef = |i: usize, j: usize, t: usize| if left { konst[(i, t)] } else { konst[(t, j)] };
        let mut flops = 0u64;
        for i in 0..r {
            for j in 0..c {
                let terms: Vec<f64> = (0..k).map(|t| coef(i, j, t)).filter(|x| *x != 0.0).collect();
                flops += terms.iter().filter(|x| x.abs() != 1.0).count() as u64
                    + terms.len().saturating_sub(1) as u64;
            }
        }
        let dense = (r * c * (2 * k - 1)) as u64;
        if flops * 10 > dense * 9 {
            return None;
        }
        let var = if left { b } else { a };
        let ve = self.expr(var);
        let entry = |x: usize, y: usize| -> TokenStream {
            let (x, y) = (
                proc_macro2::Literal::usize_unsuffixed(x),
                proc_macro2::Literal::usize_unsuffixed(y),
            );
            if var.cols == 1 {
                quote!(#ve[#x])
            } else if var.rows == 1 {
                quote!(#ve[(0, #y)])
            } else {
                quote!(#ve[(#x, #y)])
            }
        };
        let mut cells = Vec::with_capacity(r * c);
        for i in 0..r {
            for j in 0..c {
                let mut e: Option<TokenStream> = None;
                for t in 0..k {
                    let x = coef(i, j, t);
                    if x == 0.0 {
                        continue;
                    }
                    let v = if left { entry(t, j) } else { entry(i, t) };
                    let (neg, term) = if x == 1.0 {
                        (false, v)
                    } else if x == -1.0 {
                        (true, v)
                    } else {
                        let lit = number(x.abs());
                        (x < 0.0, quote!(#lit * #v))
                    };
                    e = Some(match (e, neg) {
                        (None, false) => term,
                        (None, true) => quote!(-#term),
                        (Some(p), false) => quote!(#p + #term),
                        (Some(p), true) => quote!(#p - #term),
                    });
                }
                cells.push(e.unwrap_or_else(|| quote!(0.0)));
            }
        }
        let expr = if r == 1 && c == 1 {
            cells.pop().unwrap_or_else(|| quote!(0.0))
        } else {
            matrix_literal(r, c, &cells)
        };
        Some(self.bind("t", r, c, expr, num.clone(), flops))
    }

    fn combine(&mut self, a: &Val, b: &Val, sign: f64) -> Val {
        assert_eq!((a.rows, a.cols), (b.rows, b.cols), "shapes");
        let num = &a.num + &b.num * sign;
        if sign < 0.0 && a.kind == b.kind && !a.is_zero() {
            // x − x: exactly zero for the finite values a solver continues with.
            return Val {
                rows: a.rows,
                cols: a.cols,
                kind: Kind::Zero,
                num: zeros(a.rows, a.cols),
            };
        }
        if b.is_zero() {
            return a.clone();
        }
        if a.is_zero() {
            return if sign > 0.0 { b.clone() } else { self.neg(b) };
        }
        if a.is_known() && b.is_known() {
            return self.fold(num);
        }
        let (ae, be) = (self.expr(a), self.expr(b));
        let expr = if sign > 0.0 {
            quote!(#ae + #be)
        } else {
            quote!(#ae - #be)
        };
        self.bind("t", a.rows, a.cols, expr, num, (a.rows * a.cols) as u64)
    }

    pub fn add(&mut self, a: &Val, b: &Val) -> Val {
        self.combine(a, b, 1.0)
    }

    pub fn sub(&mut self, a: &Val, b: &Val) -> Val {
        self.combine(a, b, -1.0)
    }

    pub fn neg(&mut self, a: &Val) -> Val {
        let num = -&a.num;
        if a.is_zero() {
            return a.clone();
        }
        if a.is_known() {
            return self.fold(num);
        }
        let a = self.resolved(a);
        if let Kind::Var { name, pass } = &a.kind
            && let Some(inner) = self.negations.get(&(*pass, name.clone()))
        {
            return self.resolved(inner);
        }
        let e = self.expr(&a);
        let v = self.bind("t", a.rows, a.cols, quote!(-#e), num, (a.rows * a.cols) as u64);
        if let Kind::Var { name, pass } = &v.kind {
            self.negations.insert((*pass, name.clone()), a.clone());
        }
        v
    }

    pub fn transpose(&mut self, a: &Val) -> Val {
        let num = a.num.transpose();
        match a.kind {
            Kind::Zero => Val {
                rows: a.cols,
                cols: a.rows,
                kind: Kind::Zero,
                num,
            },
            Kind::Identity => a.clone(),
            Kind::Const(_) => self.fold(num),
            Kind::Var { .. } if a.is_scalar() => a.clone(),
            Kind::Var { .. } => {
                let e = self.expr(a);
                self.bind("t", a.cols, a.rows, quote!(#e.transpose()), num, 0)
            }
        }
    }

    /// a × b for 3-vectors.
    pub fn cross(&mut self, a: &Val, b: &Val) -> Val {
        assert_eq!((a.rows, a.cols, b.rows, b.cols), (3, 1, 3, 1));
        let (x, y) = (&a.num, &b.num);
        let num = DMatrix::from_column_slice(
            3,
            1,
            &[
                x[1] * y[2] - x[2] * y[1],
                x[2] * y[0] - x[0] * y[2],
                x[0] * y[1] - x[1] * y[0],
            ],
        );
        if a.is_zero() || b.is_zero() {
            return Val {
                rows: 3,
                cols: 1,
                kind: Kind::Zero,
                num,
            };
        }
        if a.is_known() && b.is_known() {
            return self.fold(num);
        }
        if a.is_known() {
            let m = self.skew_const(&a.num);
            return self.mul(&m, b);
        }
        if b.is_known() {
            let m = self.skew_const(&b.num);
            let m = self.neg(&m);
            return self.mul(&m, a);
        }
        let (ae, be) = (self.expr(a), self.expr(b));
        self.bind("t", 3, 1, quote!(#ae.cross(&#be)), num, 9)
    }

    fn skew_const(&mut self, v: &DMatrix<f64>) -> Val {
        let s = DMatrix::from_row_slice(3, 3, &[0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0]);
        self.fold(s)
    }

    /// The skew-symmetric matrix ṽ of a 3-vector.
    pub fn skew(&mut self, v: &Val) -> Val {
        if v.is_known() {
            return self.skew_const(&v.num);
        }
        let n = &v.num;
        let num = DMatrix::from_row_slice(3, 3, &[0.0, -n[2], n[1], n[2], 0.0, -n[0], -n[1], n[0], 0.0]);
        let e = self.expr(v);
        self.bind("t", 3, 3, quote!(#e.cross_matrix()), num, 0)
    }

    /// aᵀ b for vectors of equal length, a scalar.
    pub fn dot(&mut self, a: &Val, b: &Val) -> Val {
        let at = self.transpose(a);
        self.mul(&at, b)
    }

    /// The `rows × cols` block of `a` at (`r0`, `c0`).
    pub fn block(&mut self, a: &Val, r0: usize, c0: usize, rows: usize, cols: usize) -> Val {
        let num = a.num.view((r0, c0), (rows, cols)).into_owned();
        if rows == a.rows && cols == a.cols {
            return a.clone();
        }
        if a.is_known() {
            return self.fold(num);
        }
        let e = self.expr(a);
        let (rl, cl) = (
            proc_macro2::Literal::usize_unsuffixed(r0),
            proc_macro2::Literal::usize_unsuffixed(c0),
        );
        let expr = if rows == 1 && cols == 1 {
            if a.cols == 1 {
                quote!(#e[#rl])
            } else {
                quote!(#e[(#rl, #cl)])
            }
        } else {
            let (rn, cn) = (
                proc_macro2::Literal::usize_unsuffixed(rows),
                proc_macro2::Literal::usize_unsuffixed(cols),
            );
            quote!(#e.fixed_view::<#rn, #cn>(#rl, #cl).into_owned())
        };
        self.bind("t", rows, cols, expr, num, 0)
    }

    /// A matrix from a grid of blocks (rows of equal heights, columns of
    /// equal widths); zero blocks cost nothing.
    pub fn grid(&mut self, hint: &str, blocks: &[Vec<Val>]) -> Val {
        let heights: Vec<usize> = blocks.iter().map(|row| row[0].rows).collect();
        let widths: Vec<usize> = blocks[0].iter().map(|b| b.cols).collect();
        let (r, c) = (heights.iter().sum::<usize>(), widths.iter().sum::<usize>());
        let mut num = zeros(r, c);
        let mut ro = 0;
        for (row, h) in blocks.iter().zip(&heights) {
            let mut co = 0;
            for (b, w) in row.iter().zip(&widths) {
                assert_eq!((b.rows, b.cols), (*h, *w), "grid block shape");
                num.view_mut((ro, co), (*h, *w)).copy_from(&b.num);
                co += w;
            }
            ro += h;
        }
        if blocks.len() == 1 && blocks[0].len() == 1 {
            return blocks[0][0].clone();
        }
        if blocks.iter().flatten().all(Val::is_known) {
            return self.fold(num);
        }
        let t = matrix_type(r, c);
        let name = self.fresh(hint);
        let id = format_ident!("{}", name);
        self.passes[self.current].types.insert(name.clone(), t.clone());
        self.push(
            StmtKind::Raw(quote!(let mut #id: #t = SMatrix::zeros();)),
            Some(name.clone()),
            0,
        );
        let mut ro = 0;
        for (row, h) in blocks.iter().zip(&heights) {
            let mut co = 0;
            for (b, w) in row.iter().zip(&widths) {
                if !b.is_zero() {
                    let e = self.expr(b);
                    let (rl, cl) = (
                        proc_macro2::Literal::usize_unsuffixed(ro),
                        proc_macro2::Literal::usize_unsuffixed(co),
                    );
                    let stmt = if b.is_scalar() {
                        if c == 1 {
                            quote!(#id[#rl] = #e;)
                        } else {
                            quote!(#id[(#rl, #cl)] = #e;)
                        }
                    } else {
                        let (hl, wl) = (
                            proc_macro2::Literal::usize_unsuffixed(*h),
                            proc_macro2::Literal::usize_unsuffixed(*w),
                        );
                        if c == 1 {
                            quote!(#id.fixed_rows_mut::<#hl>(#rl).copy_from(&#e);)
                        } else {
                            quote!(#id.fixed_view_mut::<#hl, #wl>(#rl, #cl).copy_from(&#e);)
                        }
                    };
                    self.push(StmtKind::Raw(stmt), Some(name.clone()), 0);
                }
                co += w;
            }
            ro += h;
        }

        Val {
            rows: r,
            cols: c,
            kind: Kind::Var {
                name: name.clone(),
                pass: self.current,
            },
            num,
        }
    }

    /// Stacks column vectors (or column blocks) side by side.
    pub fn hstack(&mut self, hint: &str, parts: &[Val]) -> Val {
        self.grid(hint, &[parts.to_vec()])
    }

    /// Stacks blocks on top of each other.
    pub fn vstack(&mut self, hint: &str, parts: &[Val]) -> Val {
        let rows: Vec<Vec<Val>> = parts.iter().map(|p| vec![p.clone()]).collect();
        self.grid(hint, &rows)
    }

    /// A scalar function of a scalar, evaluated by a runtime helper.
    pub fn scalar_fn(&mut self, hint: &str, f: &str, x: &Val, eval: fn(f64) -> f64) -> Val {
        let num = DMatrix::from_element(1, 1, eval(x.num[(0, 0)]));
        if x.is_known() {
            return self.fold(num);
        }
        let (xe, fi) = (self.expr(x), format_ident!("{}", f));
        self.bind(hint, 1, 1, quote!(spatial::#fi(#xe)), num, 1)
    }

    /// 1 / x, failing at run time when x is not positive (a pivot of a
    /// positive definite matrix).
    pub fn reciprocal_positive(&mut self, hint: &str, x: &Val, failure: Failure) -> Val {
        let v = x.num[(0, 0)];
        if v.is_nan() || v <= 0.0 {
            self.failure.get_or_insert(failure);
        }
        let num = DMatrix::from_element(1, 1, 1.0 / v);
        if x.is_known() {
            return self.fold(num);
        }
        let (xe, err) = (self.expr(x), failure.tokens());
        let check = quote!(if #xe.is_nan() || #xe <= 0.0 { return Err(#err); });
        self.checked(hint, 1, 1, check, quote!(1.0 / #xe), num, 1)
    }

    /// `if <check> { return Err(..) }` then `let <name> = <expr>;`, the
    /// check living and dying with the value (both read what the
    /// expressions built since the last statement read).
    #[allow(clippy::too_many_arguments)]
    fn checked(
        &mut self,
        hint: &str,
        rows: usize,
        cols: usize,
        check: TokenStream,
        expr: TokenStream,
        num: DMatrix<f64>,
        flops: u64,
    ) -> Val {
        let name = self.fresh(hint);
        let (reads, inputs, consts) = (
            self.pending.clone(),
            self.pending_inputs.clone(),
            self.pending_consts.clone(),
        );
        self.push(StmtKind::Raw(check), Some(name.clone()), 0);
        (self.pending, self.pending_inputs, self.pending_consts) = (reads, inputs, consts);
        let ty = matrix_type(rows, cols);
        self.passes[self.current].types.insert(name.clone(), ty.clone());
        self.push(StmtKind::Let { ty, expr }, Some(name.clone()), flops);
        Val {
            rows,
            cols,
            kind: Kind::Var {
                name,
                pass: self.current,
            },
            num,
        }
    }

    /// The inverse of a symmetric positive definite matrix (Cholesky), or of
    /// a general one (LU) when `symmetric` is false; folded for constants.
    pub fn inverse(&mut self, hint: &str, a: &Val, symmetric: bool, failure: Failure) -> Val {
        let n = a.rows;
        if n == 1 {
            return self.reciprocal_positive(hint, a, failure);
        }
        let num = if symmetric {
            a.num.clone().cholesky().map(|c| c.inverse())
        } else {
            a.num.clone().try_inverse()
        };
        let num = num.unwrap_or_else(|| {
            self.failure.get_or_insert(failure);
            DMatrix::from_element(n, n, f64::NAN)
        });
        if a.kind == Kind::Identity {
            return a.clone();
        }
        if a.is_known() {
            return self.fold(num);
        }
        let (ae, err) = (self.expr(a), failure.tokens());
        let n3 = (n * n * n) as u64;
        // A `match`, not `.ok_or(..)?`: clippy's `ok_or` lints take time
        // quadratic in the function's length on these long unrolled bodies.
        let (expr, flops) = if symmetric {
            // Factor n³/3, invert from the factor ≈ 2n³/3.
            let expr = quote!(match #ae.cholesky() { Some(f) => f.inverse(), None => return Err(#err) });
            (expr, n3)
        } else {
            (
                quote!(match #ae.try_inverse() { Some(inverse) => inverse, None => return Err(#err) }),
                2 * n3,
            )
        };
        self.bind(hint, n, n, expr, num, flops)
    }

    /// a⁻¹ b by LU (folded for constants); fails at run time on a singular a.
    pub fn solve(&mut self, hint: &str, a: &Val, b: &Val, failure: Failure) -> Val {
        let n = a.rows;
        let num = a.num.clone().lu().solve(&b.num).unwrap_or_else(|| {
            self.failure.get_or_insert(failure);
            DMatrix::from_element(n, b.cols, f64::NAN)
        });
        if a.is_known() && b.is_known() {
            return self.fold(num);
        }
        let (ae, be, err) = (self.expr(a), self.expr(b), failure.tokens());
        if n == 1 {
            // A scalar: the LU of a 1×1 matrix is the division itself.
            let check = quote!(if #ae == 0.0 { return Err(#err); });
            return self.checked(hint, 1, b.cols, check, quote!(#be / #ae), num, b.cols as u64);
        }
        let flops = (2 * n * n * n / 3 + 2 * n * n * b.cols) as u64;
        self.bind(
            hint,
            n,
            b.cols,
            quote!(match #ae.lu().solve(&#be) { Some(x) => x, None => return Err(#err) }),
            num,
            flops,
        )
    }

    /// Calls a runtime helper `spatial::<f>(args…)` returning a value of the
    /// given size; `fallible` helpers return a `Result`.
    #[allow(clippy::too_many_arguments)]
    pub fn call(
        &mut self,
        hint: &str,
        f: &str,
        args: &[&Val],
        rows: usize,
        cols: usize,
        num: DMatrix<f64>,
        flops: u64,
        fallible: bool,
    ) -> Val {
        let fi = format_ident!("{}", f);
        let es: Vec<TokenStream> = args.iter().map(|a| self.expr(a)).collect();
        let expr = if fallible {
            quote!(spatial::#fi(#(&#es),*)?)
        } else {
            quote!(spatial::#fi(#(&#es),*))
        };
        self.bind(hint, rows, cols, expr, num, flops)
    }

    /// Declares an output vector of the current pass, assembled by [`Self::write`].
    /// Its declaration comes with the first write; one never written is
    /// declared as zeros when the pass is rendered.
    pub fn output(&mut self, name: &str, len: usize) {
        let t = vector_type(len);
        self.names.insert((self.current, name.to_string()));
        self.passes[self.current].types.insert(name.to_string(), t);
        self.roots.push((self.current, name.to_string()));
        self.passes[self.current].outputs.push((name.to_string(), len));
        self.outputs.insert(name.to_string(), zeros(len, 1));
    }

    /// Writes a value into an output vector at `offset`.
    pub fn write(&mut self, name: &str, offset: usize, v: &Val) {
        if let Some(o) = self.outputs.get_mut(name) {
            o.view_mut((offset, 0), (v.rows, 1)).copy_from(&v.num);
        }
        if v.is_zero() {
            return;
        }
        let id = format_ident!("{}", name);
        let p = &self.passes[self.current];
        if !p.stmts.iter().any(|st| st.defines.as_deref() == Some(name)) {
            let t = &p.types[name];
            let decl = quote!(let mut #id: #t = SMatrix::zeros(););
            self.push(StmtKind::Raw(decl), Some(name.to_string()), 0);
        }
        let e = self.expr(v);
        let off = proc_macro2::Literal::usize_unsuffixed(offset);
        let stmt = if v.is_scalar() {
            quote!(#id[#off] = #e;)
        } else {
            let n = proc_macro2::Literal::usize_unsuffixed(v.rows);
            quote!(#id.fixed_rows_mut::<#n>(#off).copy_from(&#e);)
        };
        self.push(StmtKind::Raw(stmt), Some(name.to_string()), 0);
    }

    /// Numeric value of an output vector.
    pub fn output_value(&self, name: &str) -> Option<&DMatrix<f64>> {
        self.outputs.get(name)
    }

    pub fn record_failure(&mut self, f: Failure) {
        self.failure.get_or_insert(f);
    }

    /// Marks a value as returned by the generated code (λ, the energy);
    /// returns it under its final name.
    pub fn root(&mut self, v: &Val) -> Val {
        let v = self.resolved(v);
        if let Kind::Var { name, pass } = &v.kind {
            self.roots.push((*pass, name.clone()));
        }
        v
    }

    /// Liveness from the roots (outputs and [`Self::root`] values): drops
    /// every statement whose result is never used, and comments left
    /// without code, then fills in each pass's exports, the passes it reads
    /// and its operation count.
    pub fn finish(&mut self) {
        let mut live: HashSet<(usize, String)> = self.roots.iter().cloned().collect();
        for (p, name) in &self.roots {
            let ty = self.passes[*p].types[name].clone();
            self.passes[*p].exports.insert(name.clone(), ty);
        }
        let mut reads_from: Vec<(usize, usize, String)> = Vec::new();
        for p in (0..self.passes.len()).rev() {
            let pass = &mut self.passes[p];
            let mut keep = vec![false; pass.stmts.len()];
            for (i, st) in pass.stmts.iter().enumerate().rev() {
                let Some(d) = &st.defines else { continue };
                if !live.contains(&(p, d.clone())) {
                    continue;
                }
                keep[i] = true;
                pass.flops += st.flops;
                pass.inputs.extend(st.inputs.iter().copied());
                self.live_consts.extend(st.consts.iter().copied());
                for r in &st.reads {
                    live.insert(r.clone());
                    if r.0 != p {
                        reads_from.push((p, r.0, r.1.clone()));
                    }
                }
            }
            // A comment survives when code follows it before the next one.
            let mut code_follows = false;
            for (i, st) in pass.stmts.iter().enumerate().rev() {
                if matches!(st.kind, StmtKind::Comment(_)) {
                    keep[i] = code_follows;
                    code_follows = false;
                } else {
                    code_follows |= keep[i];
                }
            }
            let mut k = keep.into_iter();
            pass.stmts.retain(|_| k.next().unwrap_or(false));
        }
        for (reader, p, name) in reads_from {
            self.passes[reader].reads.insert(p);
            let ty = self.passes[p].types[&name].clone();
            self.passes[p].exports.insert(name, ty);
        }
    }
}
