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
//! Step functions of up to [`INLINE_LIMIT`] nodes are `#[inline(always)]`
//! outside debug builds:
//! measured on the peer benchmark's chains (`benches/peers`), calls that
//! marshal each step's ~130 inputs and outputs through memory cost twice
//! the arithmetic (985 ns against 463 ns a `derivatives` call at 8 links,
//! 9.9 µs against 5.9 µs at 64), more than the instruction-cache pressure
//! of the inlined code (58 ns per link at 8 links, 92 at 32 and 64).
//! Larger steps (the modal eliminations of multi-mode bodies) are left to
//! the optimizer: forcing them inline too made multiloop_12's release build
//! 22 s instead of 17 s for no measurable gain.
//!
//! A method that stores its outputs in place ([`Sink`]: the Jacobian) has
//! each seed group's tangent steps in a function of their own
//! ([`Calls::seed_groups`]), which reads the values of the state from one
//! struct and stores the group's columns. There a step reads what earlier
//! steps computed in place, by reference to their output arrays ([`Refs`]),
//! not from argument arrays its caller builds: measured on the spherical
//! chains, that made the 8-, 16- and 32-link Jacobians 1.27×, 1.42× and
//! 3× faster and cut the 32-link chain's source from 309 k lines to 99 k
//! and its build from 69 s to 14 s. (Marshalling those arguments was most
//! of a call's work: the shared tangent steps are not inlined, see
//! [`inline_attribute`].)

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
    /// Parameters read in place from arrays of the state's values
    /// ([`Refs`]), the same for every step it serves.
    refs: Refs,
}

/// Where a seed group's step reads the values of earlier steps (the
/// state's and its group's): parameter k from position
/// `params[k] = Some((array, position))` of one of the arrays the function
/// takes by reference, array j the outputs `arrays[j]`, `lens[j]` long.
/// Empty outside seed groups: there every parameter is passed by value.
#[derive(Clone, Debug, Default)]
struct Refs {
    params: Vec<Option<(usize, usize)>>,
    arrays: Vec<Output>,
    lens: Vec<usize>,
}

/// One of a step's output arrays: (its index in the method's steps,
/// whether the lane values' array or the scalars').
type Output = (usize, bool);

impl Refs {
    /// The parameters of `step` (of a seed group) that earlier steps
    /// compute: `producer` gives (output array, position, its length).
    fn of(step: &Step, producer: &HashMap<Id, (Output, usize, usize)>) -> Refs {
        let mut r = Refs::default();
        for p in &step.params {
            r.params.push(producer.get(p).map(|&(k, pos, len)| {
                let j = r.arrays.iter().position(|&a| a == k).unwrap_or_else(|| {
                    r.arrays.push(k);
                    r.lens.push(len);
                    r.arrays.len() - 1
                });
                (j, pos)
            }));
        }
        r
    }

    /// Its part of a step's canonical form.
    fn key(&self) -> String {
        let mut key = String::from("|refs");
        for p in &self.params {
            let _ = match p {
                Some((j, pos)) => write!(key, "{j}.{pos},"),
                None => write!(key, "-,"),
            };
        }
        let lanes: Vec<bool> = self.arrays.iter().map(|a| a.1).collect();
        let _ = write!(key, "|{:?}{lanes:?}", self.lens);
        key
    }

    fn by_ref(&self, k: usize) -> bool {
        self.params.get(k).is_some_and(Option::is_some)
    }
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

    /// Statements writing `m` into `target`, a matrix place of the
    /// generated code, in place: zeros first where it has any, then its
    /// other entries one by one (a large block built as a value would be
    /// moved through the stack: 3 × 24 kB per call for the 16-link chain's
    /// W in the Jacobian).
    pub fn store(&self, m: &Mat, target: &str) -> String {
        let (rows, cols) = m.shape();
        let mut s = String::new();
        if m.ids().contains(&Id::ZERO) {
            let _ = writeln!(s, "{target}.data.0 = [[0.0; {rows}]; {cols}];");
        }
        for j in 0..cols {
            for i in 0..rows {
                let id = m.id(i, j);
                if id != Id::ZERO {
                    let _ = writeln!(s, "{target}.data.0[{j}][{i}] = {};", self.root(id));
                }
            }
        }
        s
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
    steps: Vec<Planned>,
}

/// A step of a method, the function that computes it and the arrays it
/// reads by reference.
struct Planned {
    step: Step,
    function: usize,
    refs: Refs,
    /// Its index in the method's steps.
    index: usize,
}

/// Lowers every method.
pub fn lower(
    g: &Graph,
    names: &Names,
    methods: &[(Method, Analysis)],
    sources: &dyn Fn(&Method) -> Sources,
    sinks: &dyn Fn(&Method) -> Option<Sink>,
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
        // In a method stored by seed group, the groups' steps read the
        // state's steps' scalar outputs in place (see `Refs`).
        let grouped = sinks(m).is_some();
        let mut producer: HashMap<Id, (Output, usize, usize)> = HashMap::new();
        for (k, s) in steps(g, a, &roots, m.passes).into_iter().enumerate() {
            let seed = g.regions[s.region].seed.filter(|_| grouped);
            let refs = match seed {
                Some(_) => Refs::of(&s, &producer),
                None => Refs::default(),
            };
            // The state's scalar outputs, and all of a group's.
            let kinds: &[bool] = match (grouped, seed) {
                (false, _) => &[],
                (true, None) => &[false],
                (true, Some(_)) => &[false, true],
            };
            for &want in kinds {
                let values: Vec<Id> = s
                    .outputs
                    .iter()
                    .copied()
                    .filter(|o| lane[o.index()] == want)
                    .collect();
                for (pos, o) in values.iter().enumerate() {
                    producer.insert(*o, ((k, want), pos, values.len()));
                }
            }
            let key = s.key(g, &lane) + &refs.key();
            let f = *by_key.entry(key).or_insert_with(|| {
                functions.push(Function {
                    name: String::new(),
                    instances: Vec::new(),
                    step: s.clone(),
                    fallible: false,
                    refs: refs.clone(),
                });
                functions.len() - 1
            });
            functions[f].instances.push((m.name, s.region));
            list.push(Planned {
                step: s,
                function: f,
                refs,
                index: k,
            });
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
        let body = render(g, &lane, &f.step, &mut local, &f.refs.params);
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
        let params = signature(&f.step.params, &lane, &f.refs);
        // One parameter per array a seed group's step reads (`Refs`).
        let many = if params.matches(": ").count() > 7 {
            "#[allow(clippy::too_many_arguments)]\n"
        } else {
            ""
        };
        let _ = writeln!(
            text,
            "/// {}: {}. For {what}.\n{many}{}fn {}({params}) -> {ret} {{\n{}{ok}\n}}\n",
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
        let sink = sinks(m);
        if let Some(sink) = &sink {
            // The seed groups' functions' parameters.
            local.unique(Some(sink.place.to_string()));
            local.unique(Some(PRIMAL.to_string()));
        }
        let mut out = String::new();
        let mut bound: HashMap<Id, String> = HashMap::new();
        let mut calls = Calls {
            g,
            names,
            lane: &lane,
            functions: &functions,
            unnamed_exports: &mut unnamed_exports,
            lazy_units: sink.is_some(),
        };
        if sink.is_none() {
            // The unit lane values: lane input i is unit k = i mod LANES
            // (of seed group i / LANES).
            for id in g.ids().filter(|id| a.live[id.index()]) {
                if let Op::Input(Field::Lane, _) = g.op(id) {
                    calls.unit(&mut out, id, &mut local, &mut bound);
                }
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
        let seed_of = |s: &Step| sink.as_ref().and(g.regions[s.region].seed);
        for p in list.iter().filter(|p| seed_of(&p.step).is_none()) {
            calls.emit(&mut out, p, &mut HashMap::new(), None, &mut local, &mut bound);
        }
        if let Some(sink) = &sink {
            let groups = grouped(&list, seed_of);
            out.push_str(&calls.seed_groups(&mut text, m, sink, &list, &groups, &mut local, &bound));
        }
        let roots: HashMap<Id, String> = m
            .outputs
            .iter()
            .flat_map(|(_, x)| x.ids().iter().copied())
            .filter_map(|id| {
                let e = match bound.get(&id) {
                    Some(n) => n.clone(),
                    // Stored by its seed group's function.
                    None if lane[id.index()] => return None,
                    None => literal(
                        g.any_constant(id)
                            .expect("a root computed by no step is a constant"),
                    ),
                };
                Some((id, e))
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

/// Where a method stores its outputs in place, one seed group's columns
/// at a time (the Jacobian, [`crate::analyse::Method::column_lanes`]): its
/// parameter as the seed groups' functions declare it, and the place
/// (`out`, whose fields are the outputs' names).
pub struct Sink {
    pub param: &'static str,
    pub place: &'static str,
}

/// The name of the struct that carries a grouped method's values from its
/// state's steps to its seed groups' functions, and of its parameter.
const PRIMAL: &str = "primal";

fn struct_name(method: &str) -> String {
    let mut name = String::new();
    for part in method.split('_') {
        let mut c = part.chars();
        if let Some(first) = c.next() {
            name.extend(first.to_uppercase());
            name.extend(c);
        }
    }
    name + "Primal"
}

/// The steps of each seed group, in order of the groups' first steps.
fn grouped(list: &[Planned], seed_of: impl Fn(&Step) -> Option<u32>) -> Vec<(u32, Vec<&Planned>)> {
    let mut groups: Vec<(u32, Vec<&Planned>)> = Vec::new();
    for x in list {
        if let Some(k) = seed_of(&x.step) {
            match groups.iter_mut().find(|(j, _)| *j == k) {
                Some((_, v)) => v.push(x),
                None => groups.push((k, vec![x])),
            }
        }
    }
    groups
}

/// What rendering a method's step calls needs.
struct Calls<'a> {
    g: &'a Graph,
    names: &'a Names,
    lane: &'a [bool],
    functions: &'a [Function],
    unnamed_exports: &'a mut usize,
    /// Whether unit lane values are bound where first read (in their seed
    /// group's function) rather than all up front.
    lazy_units: bool,
}

impl Calls<'_> {
    /// `let v = Lanes::unit(k);` for lane input `id` (lane input i is unit
    /// i mod LANES of seed group i / LANES).
    fn unit(&self, out: &mut String, id: Id, local: &mut Local, bound: &mut HashMap<Id, String>) {
        let Op::Input(Field::Lane, i) = self.g.op(id) else {
            return;
        };
        let n = local.bind(id);
        bound.insert(id, n.clone());
        let _ = writeln!(
            out,
            "let {n} = ::flexloop_runtime::lanes::Lanes::unit({});",
            *i as usize % LANES
        );
    }

    /// `let outputs = step(arguments);` for a step, the arrays it reads by
    /// reference found in `arrays`. With `kept` (a seed group's step), its
    /// output arrays that later steps read by reference (`kept.0`) are kept
    /// whole and put in `arrays`, and only the outputs `kept.1` names are
    /// bound by name.
    fn emit(
        &mut self,
        out: &mut String,
        planned: &Planned,
        arrays: &mut HashMap<Output, String>,
        kept: Option<(&HashSet<Output>, &HashSet<Id>)>,
        local: &mut Local,
        bound: &mut HashMap<Id, String>,
    ) {
        let (s, refs) = (&planned.step, &planned.refs);
        let fun = &self.functions[planned.function];
        let r = &self.g.regions[s.region];
        let what = if r.label.is_empty() {
            String::new()
        } else {
            format!(" `{}`", r.label)
        };
        comment(out, &format!("{}{what}", r.pass.name()));
        if self.lazy_units {
            for &p in &s.params {
                if !bound.contains_key(&p) {
                    self.unit(out, p, local, bound);
                }
            }
        }
        let by_value: Vec<Id> = (0..s.params.len())
            .filter(|&k| !refs.by_ref(k))
            .map(|k| s.params[k])
            .collect();
        let args: Vec<String> = by_value.iter().map(|p| bound[p].clone()).collect();
        let arg_lanes: Vec<bool> = by_value.iter().map(|p| self.lane[p.index()]).collect();
        let mut args = split(&args, &arg_lanes, false);
        args.extend(refs.arrays.iter().map(|k| arrays[k].clone()));
        let q = if fun.fallible { "?" } else { "" };
        let call = format!("{}({}){q}", fun.name, args.join(", "));
        let mut name = |o: Id, local: &mut Local| {
            *self.unnamed_exports += usize::from(self.names.get(o).is_none() && self.names.term(o).is_none());
            let n = local.bind_export(o);
            bound.insert(o, n.clone());
            n
        };
        let Some((referenced, named)) = kept else {
            let outs: Vec<String> = s.outputs.iter().map(|&o| name(o, local)).collect();
            let out_lanes: Vec<bool> = s.outputs.iter().map(|o| self.lane[o.index()]).collect();
            let outs = split(&outs, &out_lanes, true);
            let outs = if outs.len() == 1 {
                outs[0].clone()
            } else {
                format!("({})", outs.join(", "))
            };
            let _ = writeln!(out, "let {outs} = {call};");
            return;
        };
        // The scalars' array then the lanes', as `typed` returns them.
        let mut parts = Vec::new();
        let mut unpack = String::new();
        for want in [false, true] {
            let values: Vec<Id> = s
                .outputs
                .iter()
                .copied()
                .filter(|o| self.lane[o.index()] == want)
                .collect();
            if values.is_empty() && (want || s.outputs.iter().any(|o| self.lane[o.index()])) {
                continue;
            }
            let used: Vec<(usize, Id)> = values
                .iter()
                .copied()
                .enumerate()
                .filter(|(_, o)| named.contains(o))
                .collect();
            let key = (planned.index, want);
            if !referenced.contains(&key) && used.is_empty() {
                parts.push("_".to_string());
                continue;
            }
            let suffix = if want { "lanes" } else { "scalars" };
            let array = local.unique(Some(names::sanitize(&format!(
                "{}_{}_{suffix}",
                r.pass.name(),
                r.label
            ))));
            if !used.is_empty() {
                let names: Vec<(usize, String)> = used.iter().map(|&(i, o)| (i, name(o, local))).collect();
                let refs: Vec<(usize, &str)> = names.iter().map(|(i, n)| (*i, n.as_str())).collect();
                let _ = writeln!(unpack, "let [{}] = {array};", body::array_pattern(&refs));
            }
            if referenced.contains(&key) {
                arrays.insert(key, format!("&{array}"));
            }
            parts.push(array);
        }
        let pattern = if parts.len() == 1 {
            parts[0].clone()
        } else {
            format!("({})", parts.join(", "))
        };
        let _ = writeln!(out, "let {pattern} = {call};\n{unpack}");
    }

    /// The seed groups of a method stored in place: one function per group
    /// (appended to `functions`) that reads the values of the state's steps
    /// from one struct, computes the group's tangents and stores its
    /// columns; and the method's statements that build the struct, zero the
    /// outputs and store their entries of no group, then call each group's
    /// function. Functions of their own, not inlined, keep each body the
    /// optimizer sees to one group's steps (one body of all of them made
    /// LLVM's memcpy optimization quadratic: over 8 minutes for the 32-link
    /// chain).
    #[allow(clippy::too_many_arguments)]
    fn seed_groups(
        &mut self,
        functions: &mut String,
        m: &Method,
        sink: &Sink,
        list: &[Planned],
        groups: &[(u32, Vec<&Planned>)],
        local: &mut Local,
        bound: &HashMap<Id, String>,
    ) -> String {
        let struct_name = struct_name(m.name);
        // The state's values the groups read: by value (`fields`), or as
        // the arrays of their steps' scalar outputs (`arrays`, by step).
        let mut fields: Vec<Id> = Vec::new();
        let mut arrays: Vec<usize> = Vec::new();
        for planned in groups.iter().flat_map(|(_, steps)| steps.iter()) {
            for (k, p) in planned.step.params.iter().enumerate() {
                if planned.refs.by_ref(k) || !bound.contains_key(p) || fields.contains(p) {
                    continue;
                }
                fields.push(*p);
            }
            for &(a, lanes) in &planned.refs.arrays {
                if !lanes && !arrays.contains(&a) && self.g.regions[list[a].step.region].seed.is_none() {
                    arrays.push(a);
                }
            }
        }
        let array_names: HashMap<usize, String> = arrays
            .iter()
            .map(|&a| {
                let r = &self.g.regions[list[a].step.region];
                (
                    a,
                    local.unique(Some(names::sanitize(&format!("{}_{}", r.pass.name(), r.label)))),
                )
            })
            .collect();
        let in_place: HashMap<Output, String> = array_names
            .iter()
            .map(|(&a, n)| ((a, false), format!("&{PRIMAL}.{n}")))
            .collect();
        // The groups' output arrays read by reference, and the outputs read
        // by name (by value, or stored).
        let referenced: HashSet<Output> = groups
            .iter()
            .flat_map(|(_, steps)| steps.iter().flat_map(|p| p.refs.arrays.iter().copied()))
            .collect();
        let mut named: HashSet<Id> = m
            .outputs
            .iter()
            .flat_map(|(_, x)| x.ids().iter().copied())
            .collect();
        for planned in groups.iter().flat_map(|(_, steps)| steps.iter()) {
            let by_value = (0..planned.step.params.len()).filter(|&k| !planned.refs.by_ref(k));
            named.extend(by_value.map(|k| planned.step.params[k]));
        }
        let mut group_calls = String::new();
        for (k, steps) in groups {
            let mut body = String::new();
            // The state's values are read in place, as `primal.name`.
            let mut bound_k: HashMap<Id, String> = bound
                .iter()
                .map(|(&id, n)| (id, format!("{PRIMAL}.{n}")))
                .collect();
            let mut arrays_k = in_place.clone();
            for planned in steps.iter().copied() {
                self.emit(
                    &mut body,
                    planned,
                    &mut arrays_k,
                    Some((&referenced, &named)),
                    local,
                    &mut bound_k,
                );
            }
            let stores = self.stores(m, sink, true, |id| {
                (!bound.contains_key(&id)).then(|| bound_k.get(&id)).flatten()
            });
            let name = format!("{}_seeds_{k}", m.name);
            let _ = writeln!(
                functions,
                "/// {}: the tangents of seed group {k} and the columns they make.\n#[inline(never)]\n\
                 fn {name}({PRIMAL}: &{struct_name}, {}) -> Result<(), SolverError> {{\n{body}{stores}Ok(())\n}}\n",
                m.name, sink.param,
            );
            let _ = writeln!(group_calls, "{name}(&{PRIMAL}, {})?;", sink.place);
        }
        let scalar_outputs = |a: usize| -> Vec<&str> {
            list[a]
                .step
                .outputs
                .iter()
                .filter(|o| !self.lane[o.index()])
                .map(|o| bound[o].as_str())
                .collect()
        };
        let mut declared: Vec<String> = fields.iter().map(|f| format!("{}: f64", bound[f])).collect();
        let mut given: Vec<String> = fields.iter().map(|f| bound[f].clone()).collect();
        for a in &arrays {
            let values = scalar_outputs(*a);
            declared.push(format!("{}: [f64; {}]", array_names[a], values.len()));
            given.push(format!("{}: [{}]", array_names[a], values.join(", ")));
        }
        let _ = writeln!(
            functions,
            "/// `{}`'s values of the state that its seed groups' tangents read.\nstruct {struct_name} {{ {} }}\n",
            m.name,
            declared.join(", ")
        );
        let mut out = format!("let {PRIMAL} = {struct_name} {{ {} }};\n", given.join(", "));
        // Zeros where no group or constant stores an entry (a dense block,
        // such as a chain's ∂U̇/∂θ, has none: every entry is stored).
        for (name, mat) in m
            .outputs
            .iter()
            .filter(|(n, _)| m.column_lanes.iter().any(|(c, _)| c == n))
            .filter(|(_, mat)| mat.ids().contains(&Id::ZERO))
        {
            let (rows, cols) = mat.shape();
            let _ = writeln!(out, "{}.{name}.data.0 = [[0.0; {rows}]; {cols}];", sink.place);
        }
        let constants: HashMap<Id, String> = m
            .outputs
            .iter()
            .flat_map(|(_, x)| x.ids().iter().copied())
            .filter(|&id| id != Id::ZERO && !self.lane[id.index()])
            .map(|id| {
                let e = bound.get(&id).cloned().unwrap_or_else(|| {
                    literal(
                        self.g
                            .any_constant(id)
                            .expect("a root computed by no step is a constant"),
                    )
                });
                (id, e)
            })
            .collect();
        out.push_str(&self.stores(m, sink, false, |id| constants.get(&id)));
        out.push_str(&group_calls);
        out
    }

    /// Statements storing the entries of `m`'s outputs that `value` gives
    /// (column j of an output from lane `column_lanes[j]` of lane values),
    /// and when `check`, returning `NonFiniteResult` unless every value
    /// stored is finite (zeros and the generator's constants are).
    fn stores<'v>(
        &self,
        m: &Method,
        sink: &Sink,
        check: bool,
        value: impl Fn(Id) -> Option<&'v String>,
    ) -> String {
        let mut s = String::new();
        let (mut lane_values, mut scalars) = (Vec::new(), Vec::new());
        for (name, mat) in &m.outputs {
            let Some((_, lanes)) = m.column_lanes.iter().find(|(n, _)| n == name) else {
                continue;
            };
            let mut entries = String::new();
            for (j, lane_j) in lanes.iter().enumerate().take(mat.cols()) {
                for i in 0..mat.rows() {
                    let id = mat.id(i, j);
                    let Some(e) = value(id) else { continue };
                    if self.lane[id.index()] {
                        let _ = write!(entries, " dst[{j}][{i}] = {e}.lane({lane_j});");
                        lane_values.push(e.as_str());
                    } else {
                        let _ = write!(entries, " dst[{j}][{i}] = {e};");
                        scalars.push(e.as_str());
                    }
                }
            }
            if !entries.is_empty() {
                let _ = writeln!(s, "{{ let dst = &mut {}.{name}.data.0;{entries} }}", sink.place);
            }
        }
        if check {
            lane_values.sort_unstable();
            lane_values.dedup();
            scalars.sort_unstable();
            scalars.dedup();
            let mut tests = Vec::new();
            if !lane_values.is_empty() {
                tests.push(format!(
                    "::flexloop_runtime::lanes::all_finite(&[{}])",
                    lane_values.join(", ")
                ));
            }
            if !scalars.is_empty() {
                tests.push(format!(
                    "::flexloop_runtime::all_finite(&[{}])",
                    scalars.join(", ")
                ));
            }
            if !tests.is_empty() {
                let _ = writeln!(
                    s,
                    "if !({}) {{ return Err(SolverError::NonFiniteResult); }}",
                    tests.join(" && ")
                );
            }
        }
        s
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

/// A step function's parameters: `x` the scalars, `y` the lane values,
/// `r0, r1, …` the arrays it reads by reference.
fn signature(params: &[Id], lane: &[bool], refs: &Refs) -> String {
    let by_value: Vec<&Id> = (0..params.len())
        .filter(|&k| !refs.by_ref(k))
        .map(|k| &params[k])
        .collect();
    let lanes = by_value.iter().filter(|p| lane[p.index()]).count();
    let scalars = by_value.len() - lanes;
    let mut list = Vec::new();
    if scalars > 0 {
        list.push(format!("x: [f64; {scalars}]"));
    }
    if lanes > 0 {
        list.push(format!("y: [::flexloop_runtime::lanes::Lanes; {lanes}]"));
    }
    for (j, (len, (_, lanes))) in refs.lens.iter().zip(&refs.arrays).enumerate() {
        let ty = if *lanes {
            "::flexloop_runtime::lanes::Lanes"
        } else {
            "f64"
        };
        list.push(format!("r{j}: &[{ty}; {len}]"));
    }
    list.join(", ")
}

/// Steps of at most this many nodes are `#[inline(always)]` (see the
/// module doc for the measurements behind the number).
const INLINE_LIMIT: usize = 500;

/// `#[inline(always)]` for steps small enough that passing their values
/// through memory would cost more than their arithmetic; larger ones are
/// left to the optimizer (forcing them inline multiplies the code of a
/// step shared by many bodies and the optimizer's time on it). Tangent
/// steps shared between bodies or seed groups are `#[inline(never)]`: left
/// to it, the optimizer inlined them into each seed group's function,
/// 1.4 MB of code that made the 16-link chain's Jacobian twice as slow.
/// Debug builds (`debug_assertions`) inline nothing by force: unoptimized,
/// every temporary of an inlined step keeps a stack slot of its own in
/// its caller, and the unrolled Jacobians needed over 1 MB of stack there
/// (loop_components_flexible; a test thread has 2 MB), under 512 kB with
/// their steps as calls.
fn inline_attribute(step: &Step, shared_tangents: bool) -> &'static str {
    if shared_tangents {
        "#[inline(never)]\n"
    } else if step.nodes.len() <= INLINE_LIMIT {
        "#[cfg_attr(not(debug_assertions), inline(always))]\n"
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
