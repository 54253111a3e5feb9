//! The `Solver` type of a generated module: the runtime's `Solver` trait
//! implemented by calling the passes, plus the input struct the passes read.

use super::pass::ident;
use crate::algorithm::Run;
use crate::emit::{Kind, Pass, Val};
use proc_macro2::TokenStream;
use quote::quote;
use std::collections::BTreeSet;

/// The fields of `Input` some pass reads.
fn used_inputs(passes: &[Pass]) -> BTreeSet<&'static str> {
    passes.iter().flat_map(|p| p.inputs.iter().copied()).collect()
}

/// `struct Input<'a> { q: &'a SVector<f64, NQ>, … }` with the used fields.
pub fn input_struct(passes: &[Pass]) -> TokenStream {
    let used = used_inputs(passes);
    if used.is_empty() {
        return TokenStream::new();
    }
    let fields = used.iter().map(|f| {
        let (n, size) = (ident(f), ident(size_of(f)));
        quote!(#n: &'a SVector<f64, #size>)
    });
    quote! {
        /// What the passes read: the state and the inputs of one evaluation.
        struct Input<'a> { #(#fields,)* }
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

/// `let x = Input { … };` from the given source expression of each field.
fn input_value(
    passes: &[Pass],
    q: TokenStream,
    u: TokenStream,
    i: TokenStream,
    p: TokenStream,
) -> TokenStream {
    let used = used_inputs(passes);
    if used.is_empty() {
        return TokenStream::new();
    }
    let fields = used.iter().map(|f| {
        let v = match *f {
            "q" => &q,
            "u" => &u,
            "inputs" => &i,
            _ => &p,
        };
        let n = ident(f);
        if v.to_string() == *f {
            quote!(#n)
        } else {
            quote!(#n: #v)
        }
    });
    quote!(let x = Input { #(#fields),* };)
}

/// Calls, in order, every pass the `targets` need.
fn calls(passes: &[Pass], targets: &[usize]) -> TokenStream {
    let mut need: BTreeSet<usize> = targets.iter().copied().collect();
    for i in (0..passes.len()).rev() {
        if need.contains(&i) {
            need.extend(passes[i].reads.iter().copied());
        }
    }
    let stmts = need.iter().map(|&i| {
        let p = &passes[i];
        let (v, f) = (ident(p.var), ident(p.fn_name));
        let mut args = Vec::new();
        if !p.inputs.is_empty() {
            args.push(quote!(&x));
        }
        args.extend(p.reads.iter().map(|&r| {
            let a = ident(passes[r].var);
            quote!(&#a)
        }));
        quote!(let #v = #f(#(#args),*)?;)
    });
    quote!(#(#stmts)*)
}

fn pass_index(passes: &[Pass], fn_name: &str) -> Option<usize> {
    passes.iter().position(|p| p.fn_name == fn_name)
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
pub fn solver_impl(run: &Run) -> TokenStream {
    let passes = &run.em.passes;
    let idx = |name: &str| pass_index(passes, name);
    let (kin, acc) = (idx("kinematics"), idx("accelerations"));
    let (clo, lam) = (idx("closure"), idx("loop_forces"));
    let all = |v: &[Option<usize>]| v.iter().flatten().copied().collect::<Vec<_>>();
    let zero_loads = quote!(&SVector::<f64, NI>::zeros());
    let zero_prescribed = quote!(&SVector::<f64, NP>::zeros());
    let full = input_value(
        passes,
        quote!(&state.q),
        quote!(&state.u),
        quote!(&inputs.loads),
        quote!(&inputs.prescribed),
    );
    let state_only = input_value(
        passes,
        quote!(&state.q),
        quote!(&state.u),
        zero_loads.clone(),
        zero_prescribed.clone(),
    );
    // Linear maps of U (W and A_c) column by column, at U = e_k.
    let unit = input_value(
        passes,
        quote!(q),
        quote!(&u),
        zero_loads.clone(),
        zero_prescribed.clone(),
    );
    let reads_u = used_inputs(passes).contains("u");
    let w_mut = if reads_u { quote!(mut) } else { TokenStream::new() };
    let columns = |calls: TokenStream, m: TokenStream, column: TokenStream| {
        if !reads_u {
            return TokenStream::new();
        }
        quote! {
            for k in 0..NU {
                let mut u = SVector::<f64, NU>::zeros();
                u[k] = 1.0;
                #unit
                #calls
                #m.set_column(k, &#column);
            }
        }
    };
    let derivative_calls = calls(passes, &all(&[kin, lam, acc]));
    let w_columns = columns(calls(passes, &all(&[kin])), quote!(w), quote!(kin.qdot));
    // Only what the energy reads (nothing when it is a constant).
    let energy_calls = match &run.energy.kind {
        Kind::Var { pass, .. } => calls(passes, &[*pass]),
        _ => TokenStream::new(),
    };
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
    let constraints = match clo {
        Some(c) => {
            let closure_calls = calls(passes, &[c]);
            let still = input_value(passes, quote!(q), zero_u(), zero_loads, zero_prescribed);
            let a_columns = columns(closure_calls.clone(), quote!(jacobian), quote!(clo.velocity));
            quote! {
                let residual = {
                    #still
                    #closure_calls
                    clo.residual
                };
                let #w_mut jacobian = SMatrix::<f64, NC, NU>::zeros();
                #a_columns
                Ok(Constraints { residual, jacobian })
            }
        }
        None => quote!(Ok(Constraints {
            residual: SVector::zeros(),
            jacobian: SMatrix::zeros(),
        })),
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
                #full
                #derivative_calls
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
                let #w_mut w = SMatrix::<f64, NQ, NU>::zeros();
                #w_columns
                Ok(w)
            }

            fn constraints(&self, q: &SVector<f64, NQ>) -> Result<Constraints<NC, NU>, SolverError> {
                if !finite(q) {
                    return Err(SolverError::NonFiniteState);
                }
                #constraints
            }

            fn energy(&self, state: &State<NQ, NU>) -> Result<f64, SolverError> {
                if !state.is_finite() {
                    return Err(SolverError::NonFiniteState);
                }
                #state_only
                #energy_calls
                Ok(#energy)
            }
        }
    }
}

fn zero_u() -> TokenStream {
    quote!(&SVector::<f64, NU>::zeros())
}
