//! One pass as a result struct and a function that computes it.

use crate::emit::{Pass, Stmt, StmtKind};
use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;

pub fn ident(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

/// `struct <Pass> { fields }` and `fn <pass>(inputs…) -> Result<<Pass>, SolverError>`.
pub fn pass(p: &Pass, passes: &[Pass]) -> TokenStream {
    let (sname, fname, doc) = (ident(p.struct_name), ident(p.fn_name), format!(" {}", p.doc));
    let fields = p.exports.iter().map(|(n, ty)| {
        let n = ident(n);
        quote!(#n: #ty)
    });
    let names = p.exports.keys().map(|n| ident(n));
    let mut params = Vec::new();
    if !p.inputs.is_empty() {
        params.push(quote!(x: &Input<'_>));
    }
    for &r in &p.reads {
        let (v, s) = (ident(passes[r].var), ident(passes[r].struct_name));
        params.push(quote!(#v: &#s));
    }
    let body = p.stmts.iter().map(stmt);
    let unwritten = p.outputs.iter().filter_map(|(name, _)| {
        let declared = p
            .stmts
            .iter()
            .any(|st| st.defines.as_deref() == Some(name.as_str()));
        let (n, ty) = (ident(name), &p.exports[name]);
        (!declared).then(|| quote!(let #n: #ty = SMatrix::zeros();))
    });
    quote! {
        #[doc = #doc]
        struct #sname { #(#fields,)* }

        #[doc = #doc]
        fn #fname(#(#params),*) -> Result<#sname, SolverError> {
            #(#body)*
            #(#unwritten)*
            Ok(#sname { #(#names),* })
        }
    }
}

fn stmt(s: &Stmt) -> TokenStream {
    match &s.kind {
        StmtKind::Let { ty, expr } => {
            let n = ident(s.defines.as_deref().unwrap_or("_"));
            quote!(let #n: #ty = #expr;)
        }
        StmtKind::Raw(t) => t.clone(),
        StmtKind::Comment(text) => quote!(__comment!(#text);),
    }
}
