//! The interpreter: a graph evaluated at one point, node by node, with the
//! same operations (and the same runtime helpers) as the generated code, so
//! both give the same bits.

use super::graph::{Bin, Field, Func, Graph, Id, LANES, Op, Un};
use flexloop_runtime::{SolverError, linalg, spatial};
use std::collections::HashMap;

/// The vectors an evaluation reads, by [`Field`].
#[derive(Clone, Copy, Debug)]
pub struct Point<'a> {
    pub q: &'a [f64],
    pub u: &'a [f64],
    pub inputs: &'a [f64],
    pub prescribed: &'a [f64],
    pub lambda: &'a [f64],
    /// (δq, δU, δinputs) of a directional derivative.
    pub direction: [&'a [f64]; 3],
    /// The lane a lane-wise Jacobian is evaluated in: lane input i is 1
    /// in lane i mod LANES, else 0.
    pub lane: usize,
}

impl Point<'_> {
    fn get(&self, field: Field, i: usize) -> f64 {
        let v = match field {
            Field::Q => self.q,
            Field::U => self.u,
            Field::Inputs => self.inputs,
            Field::Prescribed => self.prescribed,
            Field::Lambda => self.lambda,
            Field::DirectionQ => self.direction[0],
            Field::DirectionU => self.direction[1],
            Field::DirectionInputs => self.direction[2],
            Field::Lane => return f64::from(u8::from(i % LANES == self.lane)),
        };
        v.get(i).copied().unwrap_or(f64::NAN)
    }
}

/// Every node's value at a point, and the nodes whose guard or call failed.
#[derive(Clone, Debug)]
pub struct Values {
    pub values: Vec<f64>,
    /// (node, failure), in node order.
    pub failures: Vec<(Id, SolverError)>,
}

impl Values {
    pub fn get(&self, id: Id) -> f64 {
        self.values[id.index()]
    }
}

/// Evaluates every node of `g` at `x`.
pub fn evaluate(g: &Graph, x: &Point) -> Values {
    let mut v = vec![0.0; g.len()];
    let mut failures = Vec::new();
    let mut outputs: HashMap<Id, Vec<f64>> = HashMap::new();
    for id in g.ids() {
        let val = match g.op(id) {
            Op::Const(b) | Op::Opaque(b) => f64::from_bits(*b),
            Op::Input(f, i) => x.get(*f, *i as usize),
            Op::Bin(op, [a, b]) => {
                let (a, b) = (v[a.index()], v[b.index()]);
                match op {
                    Bin::Add => a + b,
                    Bin::Sub => a - b,
                    Bin::Mul => a * b,
                    Bin::Div => a / b,
                }
            }
            Op::Un(Un::Neg, [a]) => -v[a.index()],
            Op::Un(Un::Sqrt, [a]) => spatial::sqrt(v[a.index()]),
            Op::Un(Un::Hold, [a]) => v[a.index()],
            Op::Call(f, args) => {
                let a: Vec<f64> = args.iter().map(|a| v[a.index()]).collect();
                let out = call(*f, &a).unwrap_or_else(|e| {
                    failures.push((id, e));
                    vec![f64::NAN; f.outputs()]
                });
                outputs.insert(id, out);
                f64::NAN
            }
            Op::Out([c], k) => outputs.get(c).map_or(f64::NAN, |o| o[*k as usize]),
        };
        v[id.index()] = val;
        if let Some(guard) = g.guards.get(&id)
            && !guard.test.passes(val)
        {
            failures.push((id, guard.failure));
        }
    }
    Values { values: v, failures }
}

/// One call of a runtime helper (the interpreter's and the constant
/// folder's); the outputs of a call follow it directly in the graph.
pub fn call(f: Func, a: &[f64]) -> Result<Vec<f64>, SolverError> {
    match f {
        Func::SinCos => Ok(spatial::sin_cos(a[0]).to_vec()),
        Func::Rodrigues => Ok(spatial::rodrigues(a[0]).to_vec()),
        Func::RodriguesRates => Ok(spatial::rodrigues_rates(a[0]).to_vec()),
        Func::Solve { n, m } => {
            let (n, m) = (n as usize, m as usize);
            let (mut lhs, mut rhs) = (a[..n * n].to_vec(), a[n * n..].to_vec());
            let rank = linalg::rank_revealing_solve_in_place(&mut lhs, n, &mut rhs, m, &mut vec![0; n])
                .ok_or(SolverError::NonFiniteResult)?;
            rhs.push(rank as f64);
            Ok(rhs)
        }
        Func::DenseFactor { n } => {
            let n = n as usize;
            let mut out = vec![0.0; n * n + n];
            let (l, d) = out.split_at_mut(n * n);
            linalg::dense::ldl_factor(a, n, l, d)
                .then_some(out)
                .ok_or(SolverError::SingularMassMatrix)
        }
        Func::DenseSolveLower { n, m } => {
            let (n, m) = (n as usize, m as usize);
            let mut b = a[n * n..].to_vec();
            linalg::dense::forward(&a[..n * n], n, &mut b, m);
            Ok(b)
        }
        Func::DenseProduct { n, r, c } => {
            let (n, r, c) = (n as usize, r as usize, c as usize);
            let mut out = vec![0.0; r * c];
            let (y, rest) = a.split_at(n * r);
            let (d, p) = rest.split_at(n);
            linalg::dense::scaled_t_product(y, d, p, (n, r, c), &mut out);
            Ok(out)
        }
        Func::DenseBack { n, k, c } => {
            let (n, k, c) = (n as usize, k as usize, c as usize);
            let (l, rest) = a.split_at(n * n);
            let (d, rest) = rest.split_at(n);
            let (p, rest) = rest.split_at(n * c);
            let (y, v) = rest.split_at(n * k);
            let mut x = p.to_vec();
            linalg::dense::back_substitute(l, d, &mut x, y, v, (n, k, c));
            Ok(x)
        }
        Func::Inverse { n } => {
            let n = n as usize;
            let mut lhs = a.to_vec();
            let mut rhs: Vec<f64> = (0..n * n)
                .map(|k| if k / n == k % n { 1.0 } else { 0.0 })
                .collect();
            linalg::lu_solve_in_place(&mut lhs, n, &mut rhs, n)
                .then_some(rhs)
                .ok_or(SolverError::SingularMassMatrix)
        }
    }
}
