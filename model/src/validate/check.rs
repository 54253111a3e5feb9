//! Numeric and structural checks that record a diagnostic on failure.

use crate::diagnostic::{Diagnostic, Source};
use crate::modal::symmetric_eigen;
use crate::schema::{Mat3, Vec3};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::ops::Range;
use toml::Spanned;

/// Tolerance on unit length and orthogonality of given axes. A value this
/// close is rounded to exact (what ten significant digits can express);
/// anything further off is an error, never silently normalized.
pub const AXIS_TOL: f64 = 1e-9;

/// Largest magnitude of a mass property (kg, m, kg·m²), and the smallest
/// nonzero one: the solvers form products of three or four of them, which
/// must stay finite.
pub const MASS_PROPERTY_RANGE: (f64, f64) = (1e-100, 1e100);

/// Relative tolerance on the symmetry of given matrices.
pub const SYMMETRY_TOL: f64 = 1e-9;

/// Collects the diagnostics of one source file.
pub struct Checker<'s> {
    pub src: &'s Source,
    pub errors: Vec<Diagnostic>,
}

/// `[1, 0, 2]`: numbers as the file would write them.
pub fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
    format!("[{}]", items.join(", "))
}

impl<'s> Checker<'s> {
    pub fn new(src: &'s Source) -> Self {
        Checker {
            src,
            errors: Vec::new(),
        }
    }

    /// Records an error: what is wrong (`message`) and how to fix it (`help`).
    pub fn error(&mut self, span: Range<usize>, message: impl Into<String>, help: impl Into<String>) {
        self.errors.push(self.src.error(span, message).with_help(help));
    }

    pub fn finite(&mut self, v: &Spanned<f64>, what: &str) -> Option<f64> {
        let x = *v.get_ref();
        if x.is_finite() {
            return Some(x);
        }
        self.error(
            v.span(),
            format!("{what} must be a finite number, found {x}"),
            "write a finite number (TOML's `inf` and `nan` are not accepted here)",
        );
        None
    }

    pub fn positive(&mut self, v: &Spanned<f64>, what: &str) -> Option<f64> {
        let x = self.finite(v, what)?;
        if x > 0.0 {
            return Some(x);
        }
        self.error(
            v.span(),
            format!("{what} must be positive, found {x}"),
            "give a value above zero",
        );
        None
    }

    pub fn non_negative(&mut self, v: &Spanned<f64>, what: &str) -> Option<f64> {
        let x = self.finite(v, what)?;
        if x >= 0.0 {
            return Some(x);
        }
        self.error(
            v.span(),
            format!("{what} must not be negative, found {x}"),
            "give zero or a positive value",
        );
        None
    }

    /// An integer count in `min..=max`.
    pub fn count(&mut self, v: &Spanned<i64>, what: &str, min: usize, max: usize) -> Option<usize> {
        let x = *v.get_ref();
        match usize::try_from(x) {
            Ok(n) if (min..=max).contains(&n) => Some(n),
            _ => {
                self.error(
                    v.span(),
                    format!("{what} must be between {min} and {max}, found {x}"),
                    format!("give a whole number from {min} to {max}"),
                );
                None
            }
        }
    }

    fn all_finite(&mut self, span: Range<usize>, values: &[f64], what: &str) -> bool {
        if values.iter().all(|x| x.is_finite()) {
            return true;
        }
        self.error(
            span,
            format!("{what} must contain finite numbers, found {}", fmt_list(values)),
            "replace the `inf`/`nan` entries by finite numbers",
        );
        false
    }

    /// Mass-property numbers (entries of a mass, center of mass or inertia)
    /// within [`MASS_PROPERTY_RANGE`], zero allowed.
    pub fn mass_property(&mut self, span: Range<usize>, values: &[f64], what: &str) -> bool {
        let (lo, hi) = MASS_PROPERTY_RANGE;
        let Some(x) = values
            .iter()
            .find(|x| !(x.abs() <= hi && (**x == 0.0 || x.abs() >= lo)))
        else {
            return true;
        };
        self.error(
            span,
            format!("{what} has the entry {x:e}, out of the range of mass properties ({lo:e} to {hi:e} in magnitude, or 0)"),
            "write the value in SI units (kg, m, kg·m²); the solvers multiply mass properties, which must stay finite",
        );
        false
    }

    pub fn vector(&mut self, v: &Spanned<Vec3>, what: &str) -> Option<Vector3<f64>> {
        let a = v.get_ref();
        self.all_finite(v.span(), &a.0, what).then(|| Vector3::from(*a))
    }

    /// A unit vector, rounded to exact unit length.
    pub fn unit(&mut self, v: &Spanned<Vec3>, what: &str) -> Option<Vector3<f64>> {
        let a = self.vector(v, what)?;
        let len = a.norm();
        if (len - 1.0).abs() <= AXIS_TOL {
            return Some(a / len);
        }
        let help = if len > 0.0 {
            format!("write the unit vector {}", fmt_list((a / len).as_slice()))
        } else {
            "an axis needs a direction".to_string()
        };
        self.error(
            v.span(),
            format!(
                "{what} {} is not a unit vector (length {len})",
                fmt_list(a.as_slice())
            ),
            help,
        );
        None
    }

    /// Unit vectors that are mutually orthogonal, each rounded to exact.
    pub fn orthonormal(&mut self, list: &[Spanned<Vec3>], what: &str) -> Option<Vec<Vector3<f64>>> {
        let units: Vec<Option<Vector3<f64>>> = list.iter().map(|v| self.unit(v, what)).collect();
        let mut out: Vec<Vector3<f64>> = Vec::with_capacity(list.len());
        for (v, u) in list.iter().zip(units) {
            let mut u = u?;
            for prev in &out {
                let d = prev.dot(&u);
                if d.abs() > AXIS_TOL {
                    self.error(
                        v.span(),
                        format!(
                            "{what} {} is not orthogonal to {} (dot product {d})",
                            fmt_list(u.as_slice()),
                            fmt_list(prev.as_slice())
                        ),
                        "the axes must be mutually perpendicular",
                    );
                    return None;
                }
                u = (u - prev * d).normalize();
            }
            out.push(u);
        }
        Some(out)
    }

    pub fn matrix(&mut self, v: &Spanned<Mat3>, what: &str) -> Option<Matrix3<f64>> {
        let rows = v.get_ref();
        let flat: Vec<f64> = rows.iter().flatten().copied().collect();
        self.all_finite(v.span(), &flat, what)
            .then(|| Matrix3::from_row_slice(&flat))
    }

    /// A list of exactly `len` finite numbers.
    pub fn list(&mut self, v: &Spanned<Vec<f64>>, what: &str, len: usize) -> Option<DVector<f64>> {
        let a = v.get_ref();
        if a.len() != len {
            let values = if len == 1 { "value" } else { "values" };
            self.error(
                v.span(),
                format!("{what} needs {len} {values}, found {}", a.len()),
                format!("give exactly {len} {values}"),
            );
            return None;
        }
        self.all_finite(v.span(), a, what)
            .then(|| DVector::from_column_slice(a))
    }

    /// A matrix given as `rows` rows of `cols` finite numbers.
    pub fn rows(
        &mut self,
        v: &Spanned<Vec<Vec<f64>>>,
        what: &str,
        rows: usize,
        cols: usize,
    ) -> Option<DMatrix<f64>> {
        let a = v.get_ref();
        if a.len() != rows {
            self.error(
                v.span(),
                format!("{what} must have {rows} rows of {cols}, found {} rows", a.len()),
                format!("give {rows} rows of {cols} numbers each"),
            );
            return None;
        }
        if let Some((i, row)) = a.iter().enumerate().find(|(_, r)| r.len() != cols) {
            self.error(
                v.span(),
                format!(
                    "{what} must have {rows} rows of {cols}, but row {} has {} entries",
                    i + 1,
                    row.len()
                ),
                format!("give {rows} rows of {cols} numbers each"),
            );
            return None;
        }
        let flat: Vec<f64> = a.iter().flatten().copied().collect();
        self.all_finite(v.span(), &flat, what)
            .then(|| DMatrix::from_row_slice(rows, cols, &flat))
    }

    /// Reports a field that the context does not use.
    pub fn forbid<T>(&mut self, field: &Option<Spanned<T>>, key: &str, context: &str) {
        if let Some(f) = field {
            self.error(
                f.span(),
                format!("`{key}` is not used by {context}"),
                format!("remove `{key}`"),
            );
        }
    }

    /// Reports a missing field that the context needs.
    pub fn require<'a, T>(
        &mut self,
        field: &'a Option<Spanned<T>>,
        key: &str,
        context: &str,
        at: Range<usize>,
    ) -> Option<&'a Spanned<T>> {
        if field.is_none() {
            self.error(
                at,
                format!("{context} needs `{key}`"),
                format!("add `{key} = ...`"),
            );
        }
        field.as_ref()
    }

    /// Symmetric within [`SYMMETRY_TOL`] and positive definite (or
    /// semidefinite); returns the exactly symmetrized matrix.
    pub fn symmetric(
        &mut self,
        span: Range<usize>,
        m: DMatrix<f64>,
        what: &str,
        definite: Definiteness,
    ) -> Option<DMatrix<f64>> {
        let scale = m.amax();
        let asym = (&m - m.transpose()).amax();
        if asym > SYMMETRY_TOL * scale {
            self.error(
                span,
                format!("{what} is not symmetric (largest |A − Aᵀ| entry {asym})"),
                "make entry [i][j] equal entry [j][i]",
            );
            return None;
        }
        // Halves first: (A + Aᵀ)/2 overflows for entries near f64::MAX.
        let sym = &m * 0.5 + m.transpose() * 0.5;
        if sym.nrows() == 0 {
            return Some(sym);
        }
        let eigenvalues = symmetric_eigen(sym.clone()).map(|e| e.eigenvalues);
        let Some(min) = eigenvalues
            .filter(|e| e.iter().all(|x| x.is_finite()))
            .map(|e| e.min())
        else {
            self.error(
                span,
                format!("{what} is too large to analyse: its eigenvalues overflow (largest entry {scale:e})"),
                "check the units: values are in SI units (kg, m, s)",
            );
            return None;
        };
        let ok = match definite {
            Definiteness::Positive => min > 1e-12 * scale,
            Definiteness::Semi => min >= -1e-12 * scale,
        };
        if !ok {
            let kind = match definite {
                Definiteness::Positive => "positive definite",
                Definiteness::Semi => "positive semidefinite",
            };
            self.error(
                span,
                format!("{what} is not {kind} (smallest eigenvalue {min})"),
                match definite {
                Definiteness::Positive => "a mass-like matrix has only positive eigenvalues: check signs, units and the reference point",
                Definiteness::Semi => "stiffness and damping matrices have no negative eigenvalues: check signs and units",
            },
            );
            return None;
        }
        Some(sym)
    }

    /// A rigid body's inertia about its center of mass: symmetric, positive
    /// definite, and satisfying the triangle inequality of real bodies.
    pub fn inertia(&mut self, span: Range<usize>, m: Matrix3<f64>, what: &str) -> Option<Matrix3<f64>> {
        let d = DMatrix::from_fn(3, 3, |i, j| m[(i, j)]);
        let sym = self.symmetric(span.clone(), d, what, Definiteness::Positive)?;
        let p = symmetric_eigen(sym.clone())?.eigenvalues;
        let (lo, hi) = (p.min(), p.max());
        if p.sum() - hi < hi * (1.0 - 1e-9) {
            self.error(
                span,
                format!("{what} has principal moments {} that break the triangle inequality", fmt_list(p.as_slice())),
                format!("no real body has a principal moment ({hi}) above the sum of the other two; check the values (smallest {lo})"),
            );
            return None;
        }
        Some(Matrix3::from_fn(|i, j| sym[(i, j)]))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Definiteness {
    Positive,
    Semi,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_matrices_near_the_float_limit() {
        let src = Source::new("m.toml", "k = 1\n");
        let mut ck = Checker::new(&src);
        // Symmetrizing as (A + Aᵀ)/2 overflowed to inf: "smallest eigenvalue NaN".
        let m = DMatrix::from_element(1, 1, 1.7e308);
        assert!(ck.symmetric(0..1, m, "stiffness", Definiteness::Semi).is_some());
        let m = DMatrix::from_element(2, 2, 1e308);
        assert!(ck.symmetric(0..1, m, "stiffness", Definiteness::Semi).is_none());
        assert_eq!(ck.errors.len(), 1);
        assert_eq!(
            ck.errors[0].message,
            "stiffness is too large to analyse: its eigenvalues overflow (largest entry 1e308)"
        );
    }
}
