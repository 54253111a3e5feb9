//! The statements of one step: its live nodes in graph order as `let`
//! bindings of scalar expressions. A node used once, with no name, is
//! written into its user's expression instead (up to a size, for
//! readability); named values keep their names and the first entry of each
//! gets a comment citing its equation.

use super::step::Step;
use crate::ir::graph::{Bin, Func, Guard, LANES, Op, Test, Un};
use crate::ir::{Graph, Id};
use std::collections::{HashMap, HashSet};
use std::fmt::Write;

/// Operands inlined into one expression at most (beyond, a temporary).
const INLINE_SIZE: u32 = 12;

/// A float literal that reads back to exactly `x` (shortest round trip).
pub fn literal(x: f64) -> String {
    format!("{x:?}")
}

/// `__comment!("…");`: a statement the formatter turns into `// …`.
pub fn comment(out: &mut String, text: &str) {
    let _ = writeln!(out, "__comment!({text:?});");
}

/// The identifiers of one function: given names for its parameters and
/// named values, `t1, t2, …` for the other bound nodes. A value passed to
/// or from another step that the algorithm did not name is named after a
/// value it is a term of (`export`).
pub struct Local<'a> {
    pub name: &'a dyn Fn(Id) -> Option<String>,
    export: &'a dyn Fn(Id) -> Option<String>,
    used: HashSet<String>,
    temps: usize,
}

impl<'a> Local<'a> {
    pub fn new(name: &'a dyn Fn(Id) -> Option<String>, export: &'a dyn Fn(Id) -> Option<String>) -> Self {
        // `x` is a step function's parameter array.
        Local {
            name,
            export,
            used: HashSet::from(["x".to_string()]),
            temps: 0,
        }
    }

    /// A unique identifier for node `id` in this function.
    pub fn bind(&mut self, id: Id) -> String {
        let given = (self.name)(id);
        self.unique(given)
    }

    /// A unique identifier for a node passed between steps.
    pub fn bind_export(&mut self, id: Id) -> String {
        let given = (self.name)(id).or_else(|| (self.export)(id));
        self.unique(given)
    }

    pub fn unique(&mut self, given: Option<String>) -> String {
        let base = match given {
            Some(n) => n,
            None => loop {
                self.temps += 1;
                let t = format!("t{}", self.temps);
                if !self.used.contains(&t) {
                    break t;
                }
            },
        };
        let mut name = base.clone();
        let mut k = 1;
        while !self.used.insert(name.clone()) {
            k += 1;
            name = format!("{base}_{k}");
        }
        name
    }
}

/// The text of a step's body and what it needs.
pub struct Rendered {
    /// `let` statements (parameters destructured from `x` first).
    pub text: String,
    /// The expressions of the outputs, in order.
    pub outputs: Vec<String>,
    /// Whether it can return an error (a guard or a fallible call).
    pub fallible: bool,
}

struct Printer<'g> {
    g: &'g Graph,
    /// Whether each node is a lane value ([`Graph::lane_nodes`]).
    lane: &'g [bool],
    bound: HashMap<Id, String>,
    /// Results of dense kernels kept as arrays: (variable, entries
    /// row-major, whether only the strict lower part is meaningful).
    arrays: Vec<(String, Vec<Id>, bool)>,
}

impl Printer<'_> {
    /// The expression of a node and its precedence (1 sums, 2 products,
    /// 3 negation, 4 atoms).
    fn expr(&self, id: Id) -> (String, u8) {
        if let Some(n) = self.bound.get(&id) {
            return (n.clone(), 4);
        }
        match self.g.op(id) {
            Op::Const(b) | Op::Opaque(b) => {
                let x = f64::from_bits(*b);
                (literal(x), if x < 0.0 { 3 } else { 4 })
            }
            Op::Bin(op, [a, b]) => {
                let (prec, sym) = match op {
                    Bin::Add => (1, "+"),
                    Bin::Sub => (1, "-"),
                    Bin::Mul => (2, "*"),
                    Bin::Div => (2, "/"),
                };
                // Floating-point sums and products are not associative:
                // Rust groups a + b + c as (a + b) + c, so a right operand
                // of equal precedence keeps its parentheses.
                let left = self.operand(*a, prec);
                let right = self.operand(*b, prec + 1);
                (format!("{left} {sym} {right}"), prec)
            }
            Op::Un(Un::Neg, [a]) => (format!("-{}", self.operand(*a, 4)), 3),
            Op::Un(Un::Sqrt, [a]) => (format!("spatial::sqrt({})", self.expr(*a).0), 4),
            Op::Un(Un::Hold, [a]) => self.expr(*a),
            Op::Input(..) | Op::Call(..) | Op::Out(..) => {
                unreachable!("inputs, calls and their outputs are bound")
            }
        }
    }

    /// An operand, parenthesized when it binds looser than `min`.
    fn operand(&self, id: Id, min: u8) -> String {
        let (e, p) = self.expr(id);
        if p < min { format!("({e})") } else { e }
    }

    fn array(&self, ids: &[Id], rows: usize, cols: usize) -> String {
        let rows: Vec<String> = (0..rows)
            .map(|i| {
                let row: Vec<String> = (0..cols).map(|j| self.expr(ids[i * cols + j]).0).collect();
                format!("[{}]", row.join(", "))
            })
            .collect();
        format!("[{}]", rows.join(", "))
    }

    /// The array variable holding exactly these entries (r × c), if a dense
    /// kernel of this step made them.
    fn array_of(&self, block: &[Id], r: usize, c: usize) -> Option<String> {
        self.arrays.iter().find_map(|(var, ids, lower)| {
            let fits = ids.len() == block.len()
                && if *lower {
                    (0..r).all(|i| {
                        (0..c).all(|j| {
                            if i > j {
                                block[i * c + j] == ids[i * c + j]
                            } else {
                                block[i * c + j] == Id::ZERO
                            }
                        })
                    })
                } else {
                    block == ids.as_slice()
                };
            fits.then(|| var.clone())
        })
    }

    /// A dense kernel's call with its results bound as arrays, entries read
    /// as `var[i][j]`.
    fn dense_call(&mut self, out: &mut String, call: Id, f: Func, args: &[Id], local: &mut Local) {
        let g = self.g;
        let outs: Vec<Id> = (0..f.outputs())
            .map(|k| g.output_of(call, k).unwrap_or(Id::ZERO))
            .collect();
        // The array's name: its first named entry's, without the index.
        let base = outs
            .iter()
            .find_map(|&o| (local.name)(o))
            .map(|n| {
                n.trim_end_matches(|c: char| c.is_ascii_digit() || c == '_')
                    .to_string()
            })
            .unwrap_or_else(|| "dense".to_string());
        let var = local.unique(Some(base));
        let (rows, cols) = match f {
            Func::DenseFactor { n } => (n as usize, n as usize),
            Func::DenseSolveLower { n, m } => (n as usize, m as usize),
            Func::DenseProduct { r, c, .. } => (r as usize, c as usize),
            Func::DenseBack { n, c, .. } => (n as usize, c as usize),
            _ => unreachable!("dense kernels only"),
        };
        for i in 0..rows {
            for j in 0..cols {
                self.bound.insert(outs[i * cols + j], format!("{var}[{i}][{j}]"));
            }
        }
        let pattern = if let Func::DenseFactor { n } = f {
            let n = n as usize;
            let d = local.unique(Some(format!("{var}_pivot_inv")));
            for i in 0..n {
                self.bound.insert(outs[n * n + i], format!("{d}[{i}]"));
            }
            format!("({var}, {d})")
        } else {
            var.clone()
        };
        let names: Vec<Option<String>> = vec![None; outs.len()];
        let mut line = String::new();
        self.call(&mut line, f, args, &names);
        // `let <pattern> = …;` with the call's own pattern replaced.
        let rhs = line.split_once(" = ").map_or(line.as_str(), |(_, r)| r);
        let _ = write!(out, "let {pattern} = {rhs}");
        self.arrays.push((
            var,
            outs[..rows * cols].to_vec(),
            matches!(f, Func::DenseFactor { .. }),
        ));
    }

    /// A call with lane arguments: the helper once per lane, on that lane
    /// of each (its arguments are bound, [`render`]), its outputs packed
    /// back into lane values.
    fn lane_call(&mut self, out: &mut String, f: Func, args: &[Id], outs: &[Option<String>]) {
        if let Func::Solve { n, m } = f
            && !args[..n as usize * n as usize]
                .iter()
                .any(|a| self.lane[a.index()])
        {
            return self.lane_solve(out, f, n as usize, m as usize, args, outs);
        }
        let lane_args: Vec<(Id, String)> = args
            .iter()
            .filter(|a| self.lane[a.index()])
            .map(|&a| (a, self.bound[&a].clone()))
            .collect();
        for k in 0..LANES {
            for (a, name) in &lane_args {
                self.bound.insert(*a, format!("{name}.lane({k})"));
            }
            let lane_outs: Vec<Option<String>> = outs
                .iter()
                .map(|o| o.as_ref().map(|o| format!("{o}_lane{k}")))
                .collect();
            self.call(out, f, args, &lane_outs);
        }
        for (a, name) in lane_args {
            self.bound.insert(a, name);
        }
        for o in outs.iter().flatten() {
            let lanes: Vec<String> = (0..LANES).map(|k| format!("{o}_lane{k}")).collect();
            let _ = writeln!(
                out,
                "let {o} = ::flexloop_runtime::lanes::Lanes::new([{}]);",
                lanes.join(", ")
            );
        }
    }

    /// A solve with lane right-hand sides and a matrix of scalars: one
    /// solve of the lanes side by side (B's m columns per lane), one
    /// factorization for all lanes.
    fn lane_solve(
        &mut self,
        out: &mut String,
        f: Func,
        n: usize,
        m: usize,
        args: &[Id],
        outs: &[Option<String>],
    ) {
        let (a, b) = args.split_at(n * n);
        let entry = |x: Id, k: usize| {
            let (e, _) = self.expr(x);
            if self.lane[x.index()] {
                format!("{e}.lane({k})")
            } else {
                e
            }
        };
        let rows = |f: &dyn Fn(usize, usize, usize) -> String| -> String {
            let rows: Vec<String> = (0..n)
                .map(|i| {
                    let row: Vec<String> = (0..LANES)
                        .flat_map(|k| (0..m).map(move |j| (k, j)))
                        .map(|(k, j)| f(i, j, k))
                        .collect();
                    format!("[{}]", row.join(", "))
                })
                .collect();
            format!("[{}]", rows.join(", "))
        };
        let wide_b = rows(&|i, j, k| entry(b[i * m + j], k));
        let call = format!("linalg::solve_rank_revealing({}, {wide_b})", self.array(a, n, n));
        let name = |i: usize, j: usize, k: usize| {
            outs[i * m + j]
                .as_ref()
                .map_or("_".to_string(), |o| format!("{o}_lane{k}"))
        };
        let pattern = rows(&name);
        let rank = outs[n * m]
            .as_ref()
            .map_or("_".to_string(), |o| format!("{o}_lane0"));
        let _ = writeln!(out, "let ({pattern}, {rank}) = {};", fallible(&call, f));
        if let Some(o) = &outs[n * m] {
            let _ = writeln!(
                out,
                "let {o} = ::flexloop_runtime::lanes::Lanes::new([{o}_lane0; ::flexloop_runtime::lanes::LANES]);"
            );
        }
        for (o, _) in outs[..n * m]
            .iter()
            .zip(0..)
            .filter_map(|(o, i)| o.as_ref().map(|o| (o, i)))
        {
            let lanes: Vec<String> = (0..LANES).map(|k| format!("{o}_lane{k}")).collect();
            let _ = writeln!(
                out,
                "let {o} = ::flexloop_runtime::lanes::Lanes::new([{}]);",
                lanes.join(", ")
            );
        }
    }

    /// `let [[o00, …], …] = <helper>(…);` for a call node.
    fn call(&self, out: &mut String, f: Func, args: &[Id], outs: &[Option<String>]) {
        let pattern = |outs: &[Option<String>], rows: usize, cols: usize| -> String {
            let rows: Vec<String> = (0..rows)
                .map(|i| {
                    let row: Vec<&str> = (0..cols)
                        .map(|j| outs[i * cols + j].as_deref().unwrap_or("_"))
                        .collect();
                    format!("[{}]", row.join(", "))
                })
                .collect();
            format!("[{}]", rows.join(", "))
        };
        // The argument blocks as array literals: `&` for those the helper
        // borrows, one-dimensional for the pivots 1/D.
        let blocks = f.arguments();
        let mut rest = args;
        let mut arg = |k: usize, by_ref: bool| -> String {
            let (r, c) = blocks[k];
            let (block, tail) = rest.split_at(r * c);
            rest = tail;
            if let Some(var) = self.array_of(block, r, c) {
                return if by_ref { format!("&{var}") } else { var };
            }
            let a = if c == 1 && matches!(f, Func::DenseProduct { .. } | Func::DenseBack { .. }) && k == 1 {
                let v: Vec<String> = block.iter().map(|&x| self.expr(x).0).collect();
                format!("[{}]", v.join(", "))
            } else {
                self.array(block, r, c)
            };
            if by_ref { format!("&{a}") } else { a }
        };
        let (line, (rows, cols)) = match f {
            Func::SinCos | Func::Rodrigues | Func::RodriguesRates => {
                let name = match f {
                    Func::SinCos => "sin_cos",
                    Func::Rodrigues => "rodrigues",
                    _ => "rodrigues_rates",
                };
                let p: Vec<&str> = outs.iter().map(|o| o.as_deref().unwrap_or("_")).collect();
                let _ = writeln!(
                    out,
                    "let [{}] = spatial::{name}({});",
                    p.join(", "),
                    self.expr(args[0]).0
                );
                return;
            }
            Func::Solve { n, m } => {
                let (n, m) = (n as usize, m as usize);
                let c = format!(
                    "linalg::solve_rank_revealing({}, {})",
                    arg(0, false),
                    arg(1, false)
                );
                let rank = outs[n * m].as_deref().unwrap_or("_");
                let p = format!("({}, {rank})", pattern(&outs[..n * m], n, m));
                let _ = writeln!(out, "let {p} = {};", fallible(&c, f));
                return;
            }
            Func::Inverse { n } => (format!("linalg::inverse({})", arg(0, false)), (n, n)),
            Func::DenseFactor { n } => {
                let n = n as usize;
                let d: Vec<&str> = outs[n * n..]
                    .iter()
                    .map(|o| o.as_deref().unwrap_or("_"))
                    .collect();
                let c = format!("linalg::dense::factor({})", arg(0, false));
                let p = format!("({}, [{}])", pattern(&outs[..n * n], n, n), d.join(", "));
                let _ = writeln!(out, "let {p} = {};", fallible(&c, f));
                return;
            }
            Func::DenseSolveLower { n, m } => (
                format!("linalg::dense::solve_lower({}, {})", arg(0, true), arg(1, false)),
                (n, m),
            ),
            Func::DenseProduct { r, c, .. } => (
                format!(
                    "linalg::dense::product({}, {}, {})",
                    arg(0, true),
                    arg(1, true),
                    arg(2, true)
                ),
                (r, c),
            ),
            Func::DenseBack { n, c, .. } => (
                format!(
                    "linalg::dense::back({}, {}, {}, {}, {})",
                    arg(0, true),
                    arg(1, true),
                    arg(2, false),
                    arg(3, true),
                    arg(4, true)
                ),
                (n, c),
            ),
        };
        let p = pattern(outs, rows as usize, cols as usize);
        let rhs = if f.failure().is_some() {
            fallible(&line, f)
        } else {
            line
        };
        let _ = writeln!(out, "let {p} = {rhs};");
    }
}

fn has_identifier(e: &str) -> bool {
    e.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .any(|t| t.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
}

/// `match <call> { Some(x) => x, None => return Err(..) }`.
fn fallible(call: &str, f: Func) -> String {
    let e = f.failure().expect("a helper that can fail");
    format!("match {call} {{ Some(x) => x, None => return Err(SolverError::{e:?}) }}")
}

fn guard(out: &mut String, name: &str, guard: &Guard) {
    let test = match guard.test {
        Test::Above(a) => format!("{name}.is_nan() || {name} <= {}", literal(a)),
        Test::NonZero => format!("{name}.is_nan() || {name} == 0.0"),
    };
    let _ = writeln!(
        out,
        "if {test} {{ return Err(SolverError::{:?}); }}",
        guard.failure
    );
}

/// The pattern that binds the entries `used` (position, name; sorted) of
/// an array: `_` for the others up to the last one used, then `..`.
pub fn array_pattern(used: &[(usize, &str)]) -> String {
    let mut items = Vec::new();
    let mut next = 0;
    for &(i, n) in used {
        items.extend((next..i).map(|_| "_"));
        items.push(n);
        next = i + 1;
    }
    items.push("..");
    items.join(", ")
}

/// Renders a step's statements, its parameters destructured from `x` (the
/// scalars), `y` (the lane values) and, where `refs[k] = Some((j, i))`,
/// from position i of the array `r{j}` it takes by reference.
pub fn render(
    g: &Graph,
    lane: &[bool],
    step: &Step,
    local: &mut Local,
    refs: &[Option<(usize, usize)>],
) -> Rendered {
    let mut p = Printer {
        g,
        lane,
        bound: HashMap::new(),
        arrays: Vec::new(),
    };
    let mut out = String::new();
    // The arrays' parameter names, before any value can take them.
    let count = refs.iter().flatten().map(|&(j, _)| j + 1).max().unwrap_or(0);
    for j in 0..count {
        local.unique(Some(format!("r{j}")));
    }
    let params: Vec<String> = step.params.iter().map(|&x| local.bind_export(x)).collect();
    for (x, n) in step.params.iter().zip(&params) {
        p.bound.insert(*x, n.clone());
    }
    let by_ref = |k: usize| refs.get(k).copied().flatten();
    let (mut scalars, mut lanes) = (Vec::new(), Vec::new());
    let mut arrays: Vec<Vec<(usize, &str)>> = Vec::new();
    for (k, (x, n)) in step.params.iter().zip(&params).enumerate() {
        match by_ref(k) {
            Some((j, i)) => {
                if arrays.len() <= j {
                    arrays.resize(j + 1, Vec::new());
                }
                arrays[j].push((i, n.as_str()));
            }
            None if lane[x.index()] => lanes.push(n.as_str()),
            None => scalars.push(n.as_str()),
        }
    }
    for (array, list) in [("x", scalars), ("y", lanes)] {
        if !list.is_empty() {
            let _ = writeln!(out, "let [{}] = {array};", list.join(", "));
        }
    }
    for (j, used) in arrays.iter_mut().enumerate() {
        used.sort_unstable();
        let _ = writeln!(out, "let [{}] = *r{j};", array_pattern(used));
    }
    let in_step: HashSet<Id> = step.nodes.iter().copied().collect();
    let outputs: HashSet<Id> = step.outputs.iter().copied().collect();
    let mut uses: HashMap<Id, u32> = HashMap::new();
    for &n in &step.nodes {
        for &x in g.op(n).operands() {
            *uses.entry(x).or_insert(0) += 1;
        }
    }
    // Which nodes get a `let`.
    let mut size: HashMap<Id, u32> = HashMap::new();
    let mut binds: HashSet<Id> = HashSet::new();
    // A lane argument of a call is read lane by lane: bound, not inlined.
    for &n in &step.nodes {
        if let Op::Call(_, args) = g.op(n) {
            binds.extend(args.iter().filter(|a| lane[a.index()] && in_step.contains(a)));
        }
    }
    for &n in &step.nodes {
        let op = g.op(n);
        let bind = match op {
            Op::Call(..) => false,
            Op::Out(..) | Op::Const(_) | Op::Opaque(_) => true,
            _ => {
                let s = 1 + op
                    .operands()
                    .iter()
                    .filter(|x| in_step.contains(x) && !binds.contains(x))
                    .map(|x| size.get(x).copied().unwrap_or(0))
                    .sum::<u32>();
                size.insert(n, s);
                outputs.contains(&n)
                    || uses.get(&n).copied().unwrap_or(0) > 1
                    || (local.name)(n).is_some()
                    || g.guards.contains_key(&n)
                    || binds.contains(&n)
                    || s > INLINE_SIZE
            }
        };
        if bind {
            binds.insert(n);
        }
    }
    let mut fallible = false;
    let mut commented = HashSet::new();
    for &n in &step.nodes {
        let op = g.op(n);
        if let Some(nr) = g.name_of(n)
            && commented.insert(nr.value)
        {
            let v = &g.values[nr.value as usize];
            comment(&mut out, &format!("{}.{} ({})", v.owner, v.role, v.eq));
        }
        match op {
            Op::Call(
                f @ (Func::DenseFactor { .. }
                | Func::DenseSolveLower { .. }
                | Func::DenseProduct { .. }
                | Func::DenseBack { .. }),
                args,
            ) => {
                p.dense_call(&mut out, n, *f, args, local);
                fallible |= f.failure().is_some();
            }
            Op::Call(f, args) => {
                let outs: Vec<Option<String>> = (0..f.outputs())
                    .map(|k| {
                        g.output_of(n, k).filter(|o| binds.contains(o)).map(|o| {
                            let name = local.bind(o);
                            p.bound.insert(o, name.clone());
                            name
                        })
                    })
                    .collect();
                if args.iter().any(|a| lane[a.index()]) {
                    p.lane_call(&mut out, *f, args, &outs);
                } else {
                    p.call(&mut out, *f, args, &outs);
                }
                fallible |= f.failure().is_some();
            }
            Op::Out(..) => {}
            _ if binds.contains(&n) => {
                let e = p.expr(n).0;
                let name = if outputs.contains(&n) {
                    local.bind_export(n)
                } else {
                    local.bind(n)
                };
                // An expression of literals alone (ablation builds) needs its type.
                let ty = if has_identifier(&e) { "" } else { ": f64" };
                let _ = writeln!(out, "let {name}{ty} = {e};");
                p.bound.insert(n, name.clone());
                if let Some(gd) = g.guards.get(&n) {
                    guard(&mut out, &name, gd);
                    fallible = true;
                }
            }
            _ => {}
        }
    }
    let outputs = step.outputs.iter().map(|&o| p.expr(o).0).collect();
    Rendered {
        text: out,
        outputs,
        fallible,
    }
}
