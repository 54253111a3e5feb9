//! The `Solver` type of a generated module: the runtime's `Solver` trait
//! implemented by calling the passes, plus the input struct the passes read.

use super::pass::ident;
use crate::algorithm::Run;
use crate::emit::{Kind, Pass, Val};
use proc_macro2::TokenStream;
use quote::quote;
use std::collections::BTreeSet;

/// What the methods need: the passes each calls (with everything they
/// read), and the passes rendered at all.
pub struct Plan<'a> {
    passes: &'a [Pass],
    derivatives: BTreeSet<usize>,
    /// W(q), column by column.
    kinematics: BTreeSet<usize>,
    /// p(q), and A_c(q) column by column.
    closure: BTreeSet<usize>,
    energy: BTreeSet<usize>,
    /// The fields of `Input` the rendered passes read.
    inputs: BTreeSet<&'static str>,
}

/// The targets and every pass they read, directly or not.
fn needed(passes: &[Pass], targets: &[Option<usize>]) -> BTreeSet<usize> {
    let mut need: BTreeSet<usize> = targets.iter().flatten().copied().collect();
    for i in (0..passes.len()).rev() {
        if need.contains(&i) {
            need.extend(passes[i].reads.iter().copied());
        }
    }
    need
}

/// The pass a root value lives in (`None` for a constant).
fn pass_of(v: &Val) -> Option<usize> {
    match &v.kind {
        Kind::Var { pass, .. } => Some(*pass),
        _ => None,
    }
}

impl<'a> Plan<'a> {
    pub fn new(run: &'a Run) -> Self {
        let passes = &run.em.passes[..];
        let idx = |name: &str| passes.iter().position(|p| p.fn_name == name);
        let lambda = run.lambda.as_ref().and_then(pass_of);
        let derivatives = needed(passes, &[idx("kinematics"), lambda, idx("accelerations")]);
        let kinematics = needed(passes, &[idx("kinematics")]);
        let closure = needed(passes, &[idx("closure")]);
        let energy = needed(passes, &[pass_of(&run.energy)]);
        let used: BTreeSet<usize> = [&derivatives, &kinematics, &closure, &energy]
            .into_iter()
            .flatten()
            .copied()
            .collect();
        let inputs = used
            .iter()
            .flat_map(|&i| passes[i].inputs.iter().copied())
            .collect();
        Plan {
            passes,
            derivatives,
            kinematics,
            closure,
            energy,
            inputs,
        }
    }

    /// Every pass some method calls: the ones to render.
    pub fn used(&self) -> BTreeSet<usize> {
        [&self.derivatives, &self.kinematics, &self.closure, &self.energy]
            .into_iter()
            .flatten()
            .copied()
            .collect()
    }

    /// `struct Input<'a> { q: &'a SVector<f64, NQ>, … }` with the fields read.
    pub fn input_struct(&self) -> TokenStream {
        if self.inputs.is_empty() {
            return TokenStream::new();
        }
        let fields = self.inputs.iter().map(|f| {
            let (n, size) = (ident(f), ident(size_of(f)));
            quote!(#n: &'a SVector<f64, #size>)
        });
        quote! {
            /// What the passes read: the state and the inputs of one evaluation.
            struct Input<'a> { #(#fields,)* }
        }
    }

    fn reads(&self, called: &BTreeSet<usize>, field: &str) -> bool {
        called.iter().any(|&i| self.passes[i].inputs.contains(field))
    }

    /// `let x = Input { … };` (when the passes read it) from the source of
    /// each field `[q, u, inputs, prescribed]`, then the calls in order.
    fn invoke(&self, called: &BTreeSet<usize>, sources: [TokenStream; 4]) -> TokenStream {
        let x = called
            .iter()
            .any(|&i| !self.passes[i].inputs.is_empty())
            .then(|| {
                let fields = self.inputs.iter().map(|f| {
                    let v = &sources[["q", "u", "inputs", "prescribed"]
                        .iter()
                        .position(|n| n == f)
                        .unwrap_or(3)];
                    let n = ident(f);
                    if v.to_string() == *f {
                        quote!(#n)
                    } else {
                        quote!(#n: #v)
                    }
                });
                quote!(let x = Input { #(#fields),* };)
            });
        let calls = called.iter().map(|&i| {
            let p = &self.passes[i];
            let (v, f) = (ident(p.var), ident(p.fn_name));
            let mut args = Vec::new();
            if !p.inputs.is_empty() {
                args.push(quote!(&x));
            }
            args.extend(p.reads.iter().map(|&r| {
                let a = ident(self.passes[r].var);
                quote!(&#a)
            }));
            quote!(let #v = #f(#(#args),*)?;)
        });
        quote!(#x #(#calls)*)
    }

    /// A linear map of U assembled column by column, at U = e_k: `m` gets
    /// `column` after the `called` passes. Zero (and immutable) when they
    /// do not read U.
    fn columns(
        &self,
        called: &BTreeSet<usize>,
        m: TokenStream,
        ty: TokenStream,
        column: TokenStream,
    ) -> TokenStream {
        if !self.reads(called, "u") {
            return quote!(let #m = #ty::zeros(););
        }
        let invoke = self.invoke(called, [quote!(q), quote!(&u), zero("NI"), zero("NP")]);
        quote! {
            let mut #m = #ty::zeros();
            for k in 0..NU {
                let mut u = SVector::<f64, NU>::zeros();
                u[k] = 1.0;
                #invoke
                #m.set_column(k, &#column);
            }
        }
    }
}

fn size_of(field: &str) -> &'static str {
    match field {
        "q" => "NQ",
        "u" => "NU",
        "inputs" => "NI",
        _ => "NP",
    }
}

fn zero(size: &str) -> TokenStream {
    let n = ident(size);
    quote!(&SVector::<f64, #n>::zeros())
}

/// A root value as read from its pass's result.
fn value(run: &Run, v: &Val) -> TokenStream {
    match &v.kind {
        Kind::Var { name, pass } => {
            let (p, n) = (ident(run.em.passes[*pass].var), ident(name));
            quote!(#p.#n)
        }
        _ if v.is_scalar() => crate::emit::number(v.num[(0, 0)]),
        _ => quote!(SVector::zeros()),
    }
}

/// `impl flexloop_runtime::Solver<NQ, NU, NC, NI, NP> for Solver`.
pub fn solver_impl(run: &Run, plan: &Plan) -> TokenStream {
    let derivatives = plan.invoke(
        &plan.derivatives,
        [
            quote!(&state.q),
            quote!(&state.u),
            quote!(&inputs.loads),
            quote!(&inputs.prescribed),
        ],
    );
    let energy_calls = plan.invoke(
        &plan.energy,
        [quote!(&state.q), quote!(&state.u), zero("NI"), zero("NP")],
    );
    let w = plan.columns(
        &plan.kinematics,
        quote!(w),
        quote!(SMatrix::<f64, NQ, NU>),
        quote!(kin.qdot),
    );
    let lambda = match &run.lambda {
        // One constraint row: λ is a scalar in the passes.
        Some(l) if l.is_scalar() => {
            let v = value(run, l);
            quote!(SVector::from_element(#v))
        }
        Some(l) => value(run, l),
        None => quote!(SVector::zeros()),
    };
    let energy = value(run, &run.energy);
    let rates = if plan.reads(&plan.kinematics, "u") {
        let pass = plan.invoke(&plan.kinematics, [quote!(q), quote!(u), zero("NI"), zero("NP")]);
        quote! {
            #pass
            Ok(kin.qdot)
        }
    } else {
        quote!(Ok(SVector::zeros()))
    };
    let residual = if plan.closure.is_empty() {
        quote!(Ok(SVector::zeros()))
    } else {
        let still = plan.invoke(&plan.closure, [quote!(q), zero("NU"), zero("NI"), zero("NP")]);
        quote! {
            #still
            Ok(clo.residual)
        }
    };
    let velocity_residual = if plan.closure.is_empty() {
        quote!(Ok(SVector::zeros()))
    } else {
        let pass = plan.invoke(&plan.closure, [quote!(q), quote!(u), zero("NI"), zero("NP")]);
        quote! {
            #pass
            Ok(clo.velocity)
        }
    };
    let constraints = if plan.closure.is_empty() {
        quote!(Ok(Constraints {
            residual: SVector::zeros(),
            jacobian: SMatrix::zeros(),
        }))
    } else {
        let still = plan.invoke(&plan.closure, [quote!(q), zero("NU"), zero("NI"), zero("NP")]);
        let a = plan.columns(
            &plan.closure,
            quote!(jacobian),
            quote!(SMatrix::<f64, NC, NU>),
            quote!(clo.velocity),
        );
        quote! {
            let residual = {
                #still
                clo.residual
            };
            #a
            Ok(Constraints { residual, jacobian })
        }
    };
    quote! {
        fn finite<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> bool {
            m.iter().all(|v| v.is_finite())
        }

        impl ::flexloop_runtime::Solver<NQ, NU, NC, NI, NP> for Solver {
            fn quaternions(&self) -> &[usize] {
                &QUATERNIONS
            }

            fn derivatives(
                &self,
                state: &State<NQ, NU>,
                inputs: &Inputs<NI, NP>,
            ) -> Result<Derivatives<NQ, NU, NC, NP>, SolverError> {
                if !(state.is_finite() && finite(&inputs.loads) && finite(&inputs.prescribed)) {
                    return Err(SolverError::NonFiniteState);
                }
                #derivatives
                let d = Derivatives {
                    rate: State { q: kin.qdot, u: acc.udot },
                    lambda: #lambda,
                    prescribed_loads: acc.prescribed_loads,
                };
                if d.rate.is_finite() && finite(&d.lambda) && finite(&d.prescribed_loads) {
                    Ok(d)
                } else {
                    Err(SolverError::NonFiniteResult)
                }
            }

            fn rate_matrix(&self, q: &SVector<f64, NQ>) -> Result<SMatrix<f64, NQ, NU>, SolverError> {
                if !finite(q) {
                    return Err(SolverError::NonFiniteState);
                }
                #w
                Ok(w)
            }

            fn coordinate_rates(&self, q: &SVector<f64, NQ>, u: &SVector<f64, NU>) -> Result<SVector<f64, NQ>, SolverError> {
                if !finite(q) || !finite(u) {
                    return Err(SolverError::NonFiniteState);
                }
                #rates
            }

            fn constraints(&self, q: &SVector<f64, NQ>) -> Result<Constraints<NC, NU>, SolverError> {
                if !finite(q) {
                    return Err(SolverError::NonFiniteState);
                }
                #constraints
            }

            fn residual(&self, q: &SVector<f64, NQ>) -> Result<SVector<f64, NC>, SolverError> {
                if !finite(q) {
                    return Err(SolverError::NonFiniteState);
                }
                #residual
            }

            fn velocity_residual(&self, q: &SVector<f64, NQ>, u: &SVector<f64, NU>) -> Result<SVector<f64, NC>, SolverError> {
                if !finite(q) || !finite(u) {
                    return Err(SolverError::NonFiniteState);
                }
                #velocity_residual
            }

            fn energy(&self, state: &State<NQ, NU>) -> Result<f64, SolverError> {
                if !state.is_finite() {
                    return Err(SolverError::NonFiniteState);
                }
                #energy_calls
                Ok(#energy)
            }
        }
    }
}
