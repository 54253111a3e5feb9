//! Lowering (DESIGN §4, stage 3): each method's live nodes cut into steps
//! ([`step`]: one per body of each pass), each step a function of the
//! values it reads, shared by every step of the same form ([`body`] renders
//! them), and the method a sequence of step calls between the inputs it
//! destructures (no indexing, so no panic paths) and the results it builds
//! from literal arrays.
//!
//! Why functions per step and not one straight-line method: the debug
//! information of tens of thousands of nested `let`s in one scope
//! overflows rustc's stack (and takes minutes); each function stays small
//! enough to read against the paper, and identical bodies share theirs.
//! Step functions of up to [`INLINE_LIMIT`] nodes are `#[inline(always)]`:
//! measured on the peer benchmark's chains (`benches/peers`), calls that
//! marshal each step's ~130 inputs and outputs through memory cost twice
//! the arithmetic (985 ns against 463 ns a `derivatives` call at 8 links,
//! 9.9 µs against 5.9 µs at 64), more than the instruction-cache pressure
//! of the inlined code (58 ns per link at 8 links, 92 at 32 and 64).
//! Larger steps (the modal eliminations of multi-mode bodies) are left to
//! the optimizer: forcing them inline too made multiloop_12's release build
//! 22 s instead of 17 s for no measurable gain.

pub mod body;
pub mod names;
pub mod step;

use crate::analyse::{Analysis, Method};
use crate::ir::graph::{LANES, Op};
use crate::ir::{Field, Graph, Id, Mat};
pub use body::literal;
use body::{Local, comment, render};
pub use names::Names;
use std::collections::{HashMap, HashSet};
use std::fmt::Write;
use step::{Step, steps};

/// One generated step function and the steps it serves.
struct Function {
    name: String,
    /// (method, region) of every step it serves.
    instances: Vec<(&'static str, usize)>,
    step: Step,
    fallible: bool,
}

/// The lowered methods of a solver: step functions and method bodies.
pub struct Lowered {
    /// The step functions' text.
    pub functions: String,
    /// Per method (by name): its statements and its outputs' expressions.
    pub methods: HashMap<&'static str, MethodBody>,
    /// Step functions, and steps served by a function of another step.
    pub function_count: usize,
    pub shared_steps: usize,
    /// Values passed between steps that no algorithm step named (they get
    /// `t1, t2, …`); none is the goal.
    pub unnamed_exports: usize,
}

/// A method's statements and its roots' expressions.
pub struct MethodBody {
    pub statements: String,
    roots: HashMap<Id, String>,
    /// The roots that are lane values.
    lane_roots: HashSet<Id>,
}

impl MethodBody {
    /// The expression of a root node (a name or a literal).
    pub fn root(&self, id: Id) -> &str {
        &self.roots[&id]
    }

    /// A fixed-size matrix value from its entries:
    /// `SMatrix::from_array_storage(ArrayStorage([[column 0], …]))`, or for
    /// a large matrix mostly zero, a zero array with its nonzero entries set.
    pub fn matrix(&self, m: &Mat) -> String {
        let (rows, cols) = m.shape();
        let nonzero = m.ids().iter().filter(|&&x| x != Id::ZERO).count();
        if rows * cols > 64 && nonzero * 4 < rows * cols {
            let mut s = format!("{{ let mut a = [[0.0; {rows}]; {cols}];");
            for j in 0..cols {
                for i in 0..rows {
                    let id = m.id(i, j);
                    if id != Id::ZERO {
                        let _ = write!(s, " a[{j}][{i}] = {};", self.root(id));
                    }
                }
            }
            s.push_str(" SMatrix::from_array_storage(ArrayStorage(a)) }");
            return s;
        }
        let columns: Vec<String> = (0..cols)
            .map(|j| {
                let col: Vec<&str> = (0..rows).map(|i| self.root(m.id(i, j))).collect();
                format!("[{}]", col.join(", "))
            })
            .collect();
        format!(
            "SMatrix::from_array_storage(ArrayStorage([{}]))",
            columns.join(", ")
        )
    }

    /// [`Self::matrix`] of lane values, each entry's lane `lane` (an
    /// expression of the generated code).
    pub fn lane_matrix(&self, m: &Mat, lane: &str) -> String {
        let columns: Vec<String> = (0..m.cols())
            .map(|j| {
                let col: Vec<String> = (0..m.rows())
                    .map(|i| {
                        let id = m.id(i, j);
                        let e = self.root(id);
                        if self.lane_roots.contains(&id) {
                            format!("{e}.lane({lane})")
                        } else {
                            e.to_string()
                        }
                    })
                    .collect();
                format!("[{}]", col.join(", "))
            })
            .collect();
        format!(
            "SMatrix::from_array_storage(ArrayStorage([{}]))",
            columns.join(", ")
        )
    }

    /// Statements that store a matrix of lane values into `target` (an
    /// `SMatrix` place) in place, column j from lane `lanes[j]` of its
    /// entries: the zero array, then the nonzero entries (a Jacobian block
    /// is too large to build on the stack and move).
    pub fn store_lanes(&self, target: &str, m: &Mat, lanes: &[usize]) -> String {
        let (rows, cols) = m.shape();
        let mut s = format!("{{ let a = &mut {target}.data.0; *a = [[0.0; {rows}]; {cols}];");
        for (j, lane) in lanes.iter().enumerate().take(cols) {
            for i in 0..rows {
                let id = m.id(i, j);
                if id == Id::ZERO {
                    continue;
                }
                let e = self.root(id);
                if self.lane_roots.contains(&id) {
                    let _ = write!(s, " a[{j}][{i}] = {e}.lane({lane});");
                } else {
                    let _ = write!(s, " a[{j}][{i}] = {e};");
                }
            }
        }
        s.push_str(" }");
        s
    }
}

/// Where a method finds each input vector it is given (field, expression,
/// length).
pub type Sources = Vec<(Field, &'static str, usize)>;

/// Names of nodes in one function (see [`Local`]).
type Namer<'a> = &'a dyn Fn(Id) -> Option<String>;

/// A method's steps, each with the function that computes it.
struct MethodSteps<'a> {
    method: &'a Method,
    analysis: &'a Analysis,
    steps: Vec<(Step, usize)>,
}

/// Lowers every method.
pub fn lower(
    g: &Graph,
    names: &Names,
    methods: &[(Method, Analysis)],
    sources: &dyn Fn(&Method) -> Sources,
) -> Lowered {
    let lane = g.lane_nodes();
    // Steps of every method and their canonical forms.
    let mut per_method: Vec<MethodSteps> = Vec::new();
    let mut functions: Vec<Function> = Vec::new();
    let mut by_key: HashMap<String, usize> = HashMap::new();
    for (m, a) in methods {
        let roots: Vec<Id> = m
            .outputs
            .iter()
            .flat_map(|(_, x)| x.ids().iter().copied())
            .collect();
        let mut list = Vec::new();
        for s in steps(g, a, &roots, m.passes) {
            let k = s.key(g, &lane);
            let f = *by_key.entry(k).or_insert_with(|| {
                functions.push(Function {
                    name: String::new(),
                    instances: Vec::new(),
                    step: s.clone(),
                    fallible: false,
                });
                functions.len() - 1
            });
            functions[f].instances.push((m.name, s.region));
            list.push((s, f));
        }
        per_method.push(MethodSteps {
            method: m,
            analysis: a,
            steps: list,
        });
    }
    // Function names and texts.
    let mut taken: HashMap<String, usize> = HashMap::new();
    let mut text = String::new();
    let mut shared_steps = 0;
    for f in &mut functions {
        let shared = f.instances.len() > 1;
        shared_steps += f.instances.len() - 1;
        let r = &g.regions[f.step.region];
        let labels: Vec<&str> = f
            .instances
            .iter()
            .map(|(_, r)| g.regions[*r].label.as_str())
            .collect();
        let stem = if shared {
            common_stem(&labels)
        } else {
            r.label.clone()
        };
        let base = names::sanitize(&format!("{}_{stem}", r.pass.name()));
        let k = taken.entry(base.clone()).or_insert(0);
        *k += 1;
        f.name = if *k == 1 { base } else { format!("{base}_{k}") };
        let full = |id: Id| names.get(id).map(str::to_string);
        let role = |id: Id| names.role(id);
        let full_term = |id: Id| names.term(id);
        let role_term = |id: Id| names.role_term(id);
        let (name_of, term_of): (Namer, Namer) = if shared {
            (&role, &role_term)
        } else {
            (&full, &full_term)
        };
        let mut local = Local::new(name_of, term_of);
        let body = render(g, &lane, &f.step, &mut local, true);
        f.fallible = body.fallible;
        let mut served: Vec<String> = Vec::new();
        for (m, r) in &f.instances {
            let label = &g.regions[*r].label;
            let s = format!("`{label}` ({m})");
            if !served.contains(&s) {
                served.push(s);
            }
        }
        let what = if shared {
            format!("bodies {}", served.join(", "))
        } else {
            served.join(", ")
        };
        let is_lane: Vec<bool> = f.step.outputs.iter().map(|o| lane[o.index()]).collect();
        let (ty, value) = typed(&body.outputs, &is_lane);
        let (ret, ok) = if f.fallible {
            (format!("Result<{ty}, SolverError>"), format!("Ok({value})"))
        } else {
            (ty, value)
        };
        let params = signature(&f.step.params, &lane);
        let _ = writeln!(
            text,
            "/// {}: {}. For {what}.\n{}fn {}({params}) -> {ret} {{\n{}{ok}\n}}\n",
            r.pass.name(),
            r.doc,
            inline_attribute(&f.step, shared && r.pass == crate::ir::Pass::Jacobian),
            f.name,
            body.text
        );
    }
    // Method bodies: the calls.
    let mut bodies = HashMap::new();
    let mut unnamed_exports = 0;
    for MethodSteps {
        method: m,
        analysis: a,
        steps: list,
    } in per_method
    {
        let full = |id: Id| names.get(id).map(str::to_string);
        let term = |id: Id| names.term(id);
        let mut local = Local::new(&full, &term);
        let mut out = String::new();
        let mut bound: HashMap<Id, String> = HashMap::new();
        // The unit lane values: lane input i is unit k = i mod LANES (of
        // seed group i / LANES).
        for id in g.ids().filter(|id| a.live[id.index()]) {
            if let Op::Input(Field::Lane, i) = g.op(id) {
                let n = local.bind(id);
                bound.insert(id, n.clone());
                let _ = writeln!(
                    out,
                    "let {n} = ::flexloop_runtime::lanes::Lanes::unit({});",
                    *i as usize % LANES
                );
            }
        }
        for (field, source, len) in sources(m) {
            if !a.reads.contains(&field) || field == Field::Lane {
                continue;
            }
            let entries: Vec<String> = (0..len)
                .map(|i| match g.input_node(field, i) {
                    Some(id) if a.live[id.index()] => {
                        let n = local.bind(id);
                        bound.insert(id, n.clone());
                        n
                    }
                    _ => "_".to_string(),
                })
                .collect();
            let _ = writeln!(out, "let [[{}]] = {source}.data.0;", entries.join(", "));
        }
        for (s, f) in &list {
            let fun = &functions[*f];
            let r = &g.regions[s.region];
            let what = if r.label.is_empty() {
                String::new()
            } else {
                format!(" `{}`", r.label)
            };
            comment(&mut out, &format!("{}{what}", r.pass.name()));
            let args: Vec<String> = s.params.iter().map(|p| bound[p].clone()).collect();
            let outs: Vec<String> = s
                .outputs
                .iter()
                .map(|o| {
                    unnamed_exports += usize::from(names.get(*o).is_none() && names.term(*o).is_none());
                    let n = local.bind_export(*o);
                    bound.insert(*o, n.clone());
                    n
                })
                .collect();
            let arg_lanes: Vec<bool> = s.params.iter().map(|p| lane[p.index()]).collect();
            let out_lanes: Vec<bool> = s.outputs.iter().map(|o| lane[o.index()]).collect();
            let call = format!("{}({})", fun.name, split(&args, &arg_lanes, false).join(", "));
            let outs = split(&outs, &out_lanes, true);
            let outs = if outs.len() == 1 {
                outs[0].clone()
            } else {
                format!("({})", outs.join(", "))
            };
            let q = if fun.fallible { "?" } else { "" };
            let _ = writeln!(out, "let {outs} = {call}{q};");
        }
        let roots: HashMap<Id, String> = m
            .outputs
            .iter()
            .flat_map(|(_, x)| x.ids().iter().copied())
            .map(|id| {
                let e = bound.get(&id).cloned().unwrap_or_else(|| {
                    literal(
                        g.any_constant(id)
                            .expect("a root computed by no step is a constant"),
                    )
                });
                (id, e)
            })
            .collect();
        bodies.insert(
            m.name,
            MethodBody {
                statements: out,
                lane_roots: roots.keys().copied().filter(|id| lane[id.index()]).collect(),
                roots,
            },
        );
    }
    Lowered {
        functions: text,
        methods: bodies,
        function_count: functions.len(),
        shared_steps,
        unnamed_exports,
    }
}

/// Values as the arrays a step function takes or returns: the scalars
/// (`[a, b]`) then the lane values, each array present only when it has
/// entries, except that values with no lane value at all are one array even
/// when empty (`[]`) when `keep_empty`.
fn split(values: &[String], lane: &[bool], keep_empty: bool) -> Vec<String> {
    let pick = |want: bool| -> Vec<&str> {
        values
            .iter()
            .zip(lane)
            .filter(|(_, l)| **l == want)
            .map(|(v, _)| v.as_str())
            .collect()
    };
    let (scalars, lanes) = (pick(false), pick(true));
    let mut arrays = Vec::new();
    if !scalars.is_empty() || (keep_empty && lanes.is_empty()) {
        arrays.push(format!("[{}]", scalars.join(", ")));
    }
    if !lanes.is_empty() {
        arrays.push(format!("[{}]", lanes.join(", ")));
    }
    arrays
}

/// A step function's return type and value: `[f64; n]`, or with lane
/// values `[Lanes; m]` or `([f64; n], [Lanes; m])`.
fn typed(outputs: &[String], lane: &[bool]) -> (String, String) {
    let lanes = lane.iter().filter(|l| **l).count();
    let scalars = lane.len() - lanes;
    let arrays = split(outputs, lane, true);
    let lane_ty = format!("[::flexloop_runtime::lanes::Lanes; {lanes}]");
    match (scalars, lanes) {
        (_, 0) => (format!("[f64; {scalars}]"), arrays[0].clone()),
        (0, _) => (lane_ty, arrays[0].clone()),
        _ => (
            format!("([f64; {scalars}], {lane_ty})"),
            format!("({})", arrays.join(", ")),
        ),
    }
}

/// A step function's parameters: `x` the scalars, `y` the lane values.
fn signature(params: &[Id], lane: &[bool]) -> String {
    let lanes = params.iter().filter(|p| lane[p.index()]).count();
    let scalars = params.len() - lanes;
    let mut list = Vec::new();
    if scalars > 0 {
        list.push(format!("x: [f64; {scalars}]"));
    }
    if lanes > 0 {
        list.push(format!("y: [::flexloop_runtime::lanes::Lanes; {lanes}]"));
    }
    list.join(", ")
}

/// Steps of at most this many nodes are `#[inline(always)]` (see the
/// module doc for the measurements behind the number).
const INLINE_LIMIT: usize = 500;

/// `#[inline(always)]` for steps small enough that passing their values
/// through memory would cost more than their arithmetic; larger ones are
/// left to the optimizer (forcing them inline multiplies the code of a
/// step shared by many bodies and the optimizer's time on it).
fn inline_attribute(step: &Step, shared_tangents: bool) -> &'static str {
    if step.nodes.len() <= INLINE_LIMIT && !shared_tangents {
        "#[inline(always)]\n"
    } else {
        ""
    }
}

/// The common leading part of labels (`link1`, `link2` → `link`), or
/// `shared` when they have none.
fn common_stem(labels: &[&str]) -> String {
    let first: Vec<char> = labels.first().map_or(Vec::new(), |l| l.chars().collect());
    let n = labels.iter().fold(first.len(), |n, l| {
        first
            .iter()
            .zip(l.chars())
            .take(n)
            .take_while(|(a, b)| **a == *b)
            .count()
    });
    let stem: String = first[..n].iter().collect();
    let stem = stem.trim_end_matches(|c: char| c.is_ascii_digit() || c == '_');
    if stem.is_empty() {
        "shared".to_string()
    } else {
        stem.to_string()
    }
}
