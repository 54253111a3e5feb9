//! Types and literals in generated code.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// `f64`, `SVector<f64, R>` or `SMatrix<f64, R, C>`.
pub fn matrix_type(rows: usize, cols: usize) -> TokenStream {
    let (r, c) = (Literal::usize_unsuffixed(rows), Literal::usize_unsuffixed(cols));
    match (rows, cols) {
        (1, 1) => quote!(f64),
        (_, 1) => quote!(SVector<f64, #r>),
        _ => quote!(SMatrix<f64, #r, #c>),
    }
}

/// A float literal that reads back to exactly `x` (shortest round trip).
pub fn number(x: f64) -> TokenStream {
    let text = format!("{x:?}");
    let lit: Literal = text.parse().unwrap_or_else(|_| Literal::f64_suffixed(x));
    if x.is_sign_negative() && x != 0.0 {
        let pos: Literal = format!("{:?}", -x)
            .parse()
            .unwrap_or_else(|_| Literal::f64_suffixed(-x));
        quote!((-#pos))
    } else {
        quote!(#lit)
    }
}
