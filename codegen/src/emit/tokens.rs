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

/// `SVector<f64, N>`, also for N = 1 (state and output vectors).
pub fn vector_type(len: usize) -> TokenStream {
    let n = Literal::usize_unsuffixed(len);
    quote!(SVector<f64, #n>)
}

/// The type as a path in expressions, `SMatrix::<f64, R, C>` (`SVector`
/// for columns, also of length 1).
pub fn matrix_path(rows: usize, cols: usize) -> TokenStream {
    let (r, c) = (Literal::usize_unsuffixed(rows), Literal::usize_unsuffixed(cols));
    if cols == 1 {
        quote!(SVector::<f64, #r>)
    } else {
        quote!(SMatrix::<f64, #r, #c>)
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
        quote!(-#pos)
    } else {
        quote!(#lit)
    }
}

/// A fixed-size matrix from its entries in row-major order, built in
/// column-major `ArrayStorage` (usable in `const` items, cannot panic); its
/// type comes from the binding.
pub fn matrix_literal(rows: usize, cols: usize, cells: &[TokenStream]) -> TokenStream {
    let columns = (0..cols).map(|j| {
        let col = (0..rows).map(|i| &cells[i * cols + j]);
        quote!([#(#col),*])
    });
    quote!(SMatrix::from_array_storage(ArrayStorage([#(#columns),*])))
}
