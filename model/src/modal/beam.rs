//! A straight 3-D Euler–Bernoulli beam clamped at the body origin: finite
//! elements, the generalized eigen-solve, and the discrete mass model from
//! which every modal integral is taken.
//!
//! Local axes: x along the beam from O, y and z the section's principal
//! axes; [`Direction`] rotates them into body axes. Each FE node has six
//! dofs (u_x, u_y, u_z, θ_x, θ_y, θ_z); axial and torsion fields are
//! linear, bending fields cubic Hermite, with θ_z = v′ and θ_y = −w′ so that
//! sections stay plane and normal to the axis. The kinetic energy includes
//! the sections' rotary inertia (ρ I_yy, ρ I_zz, ρ(I_yy + I_zz) per length):
//! it is what makes the mass model's rigid inertia that of the real prism,
//! and it shifts bending frequencies of a slender beam by O((r_g/L)²).

use super::correction::residual_shapes;
use super::{MassModel, ModalData, Section, Slice, eigen};
use crate::mechanism::MassProperties;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Matrix3xX, Matrix4, Vector3};
use serde::Deserialize;

/// The body axis a beam runs along from O. The table gives the body axes
/// of the local (x, y, z) axes: the section's `width`/`izz` refer to local y
/// and its `height`/`iyy` to local z.
///
/// | direction | local x | local y | local z |
/// |---|---|---|---|
/// | `+x` | +x | +y | +z |
/// | `+y` | +y | +z | +x |
/// | `+z` | +z | +x | +y |
/// | `-x` | −x | −y | +z |
/// | `-y` | −y | −z | +x |
/// | `-z` | −z | −x | +y |
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum Direction {
    #[serde(rename = "+x")]
    PlusX,
    #[serde(rename = "-x")]
    MinusX,
    #[serde(rename = "+y")]
    PlusY,
    #[serde(rename = "-y")]
    MinusY,
    #[serde(rename = "+z")]
    PlusZ,
    #[serde(rename = "-z")]
    MinusZ,
}

impl Direction {
    /// Proper rotation whose columns are the local axes in body axes.
    pub fn rotation(self) -> Matrix3<f64> {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        let cols = match self {
            Direction::PlusX => [x, y, z],
            Direction::PlusY => [y, z, x],
            Direction::PlusZ => [z, x, y],
            Direction::MinusX => [-x, -y, z],
            Direction::MinusY => [-y, -z, x],
            Direction::MinusZ => [-z, -x, y],
        };
        Matrix3::from_columns(&cols)
    }
}

/// Consistent (exact integration of the element fields) or lumped (nodal
/// masses and rotary inertias, trapezoidal) mass model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MassModelKind {
    Consistent,
    Lumped,
}

/// A validated beam description (`[body.beam]`).
#[derive(Debug, Clone, PartialEq)]
pub struct BeamSpec {
    pub length: f64,
    pub direction: Direction,
    pub elements: usize,
    /// Modes kept (the lowest ones).
    pub modes: usize,
    pub mass_model: MassModelKind,
    /// ρ (kg/m³).
    pub density: f64,
    /// E (Pa).
    pub youngs_modulus: f64,
    /// G (Pa).
    pub shear_modulus: f64,
    pub section: Section,
    /// Modal damping ratio ζ of every kept mode.
    pub damping_ratio: f64,
    /// Append to the kept modes the residual static shapes of the root's
    /// six rigid-body accelerations (modal truncation augmentation).
    pub static_correction: bool,
}

/// A node position that is not on the beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeyondTip {
    /// Station of the node along the beam axis (m).
    pub station: f64,
    /// The beam's length (m).
    pub length: f64,
}

/// The solved beam: kept modes and the mass model they live on.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamModes {
    spec: BeamSpec,
    /// Natural frequencies of the kept modes (rad/s), ascending.
    pub frequencies: Vec<f64>,
    pub labels: Vec<String>,
    /// Mass-normalized shapes at the free dofs (6 per node 1..=N, local axes), 6N × n.
    pub shapes: DMatrix<f64>,
    pub mass_model: MassModel,
}

/// Dof component indices within a node.
const UX: usize = 0;
const UY: usize = 1;
const UZ: usize = 2;
const TX: usize = 3;
const TY: usize = 4;
const TZ: usize = 5;

/// 4-point Gauss–Legendre rule on [0, 1]: exact to degree 7, which covers
/// the degree-6 products of cubic Hermite fields in the consistent mass.
const GAUSS: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

impl BeamSpec {
    /// Number of free FE dofs: an upper bound on `modes`.
    pub fn dofs(&self) -> usize {
        6 * self.elements
    }

    fn h(&self) -> f64 {
        self.length / self.elements as f64
    }

    /// Global index of dof `comp` at FE node `node`; node 0 is clamped.
    fn dof(node: usize, comp: usize) -> Option<usize> {
        (node > 0).then(|| 6 * (node - 1) + comp)
    }

    /// Stiffness and mass matrices of the clamped beam.
    pub fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let (k, m) = self.unconstrained_matrices();
        let n = self.dofs();
        (
            k.view((6, 6), (n, n)).into_owned(),
            m.view((6, 6), (n, n)).into_owned(),
        )
    }

    /// Stiffness and mass matrices of the free beam, root node included
    /// (dof 6·node + component).
    fn unconstrained_matrices(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.dofs() + 6;
        let (mut k, mut m) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let (h, s, rho) = (self.h(), &self.section, self.density);
        let (e, g) = (self.youngs_modulus, self.shear_modulus);
        for el in 0..self.elements {
            let (a, b) = (el, el + 1);
            let bar = |c| [(a, c, 1.0), (b, c, 1.0)];
            let bend_y = [(a, UY, 1.0), (a, TZ, 1.0), (b, UY, 1.0), (b, TZ, 1.0)];
            let bend_z = [(a, UZ, 1.0), (a, TY, -1.0), (b, UZ, 1.0), (b, TY, -1.0)];
            add(&mut k, &bar(UX), &bar_matrix(e * s.area / h));
            add(&mut k, &bar(TX), &bar_matrix(g * s.torsion_constant / h));
            add(&mut k, &bend_y, &hermite_stiffness(e * s.izz, h));
            add(&mut k, &bend_z, &hermite_stiffness(e * s.iyy, h));
            if self.mass_model == MassModelKind::Consistent {
                let lin = Matrix2::new(2.0, 1.0, 1.0, 2.0) / 6.0 * h * rho;
                add(&mut m, &bar(UX), &(lin * s.area));
                add(&mut m, &bar(TX), &(lin * s.polar()));
                add(&mut m, &bend_y, &hermite_mass(rho * s.area, rho * s.izz, h));
                add(&mut m, &bend_z, &hermite_mass(rho * s.area, rho * s.iyy, h));
            }
        }
        if self.mass_model == MassModelKind::Lumped {
            for node in 0..=self.elements {
                let w = self.lumped_length(node) * rho;
                let diag = [s.area, s.area, s.area, s.polar(), s.iyy, s.izz];
                for (c, d) in diag.iter().enumerate() {
                    let i = 6 * node + c;
                    m[(i, i)] += w * d;
                }
            }
        }
        (k, m)
    }

    /// Beam length lumped at FE node `node` (half an element at the ends).
    fn lumped_length(&self, node: usize) -> f64 {
        if node == 0 || node == self.elements {
            0.5 * self.h()
        } else {
            self.h()
        }
    }

    /// Solves the clamped beam and keeps the lowest `modes` modes, followed
    /// with `static_correction` by the corrections, all in ascending
    /// frequency.
    ///
    /// Fails only when the stiffness is not positive definite, which valid
    /// (finite, positive) properties exclude short of overflow.
    pub fn solve(&self) -> Result<BeamModes, String> {
        let (k, m) = self.matrices();
        let singular =
            "the stiffness or mass matrix is not positive definite or not finite (check the magnitudes)";
        let (eigenvalues, vectors) = eigen::lowest_modes(&k, &m, self.modes).ok_or(singular)?;
        // (eigenvalue, label, shape) of each basis vector.
        let entries = |values: Vec<f64>, shapes: &DMatrix<f64>, prefix: &str| {
            let labels = self.labels(&m, shapes, prefix);
            values
                .into_iter()
                .zip(labels)
                .zip(shapes.column_iter())
                .map(|((l, label), x)| (l, label, x.into_owned()))
                .collect::<Vec<(f64, String, DVector<f64>)>>()
        };
        let mut basis = entries(eigenvalues, &vectors, "");
        if self.static_correction {
            let loads = self.rigid_loads();
            let (values, shapes) = residual_shapes(&k, &m, &vectors, &loads).ok_or(singular)?;
            basis.extend(entries(values, &shapes, "static "));
            basis.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let shapes = eigen::columns(
            self.dofs(),
            &basis.iter().map(|b| b.2.clone()).collect::<Vec<_>>(),
        );
        let mut beam = BeamModes {
            spec: self.clone(),
            frequencies: basis.iter().map(|b| b.0.sqrt()).collect(),
            labels: basis.into_iter().map(|b| b.1).collect(),
            mass_model: MassModel {
                modes: shapes.ncols(),
                slices: Vec::new(),
            },
            shapes,
        };
        beam.mass_model.slices = beam.slices();
        Ok(beam)
    }

    /// The inertia loads on the free dofs of the root's six unit
    /// accelerations, 6N × 6: translations along local x, y, z, then
    /// rotations about them, M r for the rigid motion r (u = a × x e_x,
    /// θ = a) of every node, the clamped root's included (its mass couples
    /// into the first element's free node).
    fn rigid_loads(&self) -> DMatrix<f64> {
        let (_, m) = self.unconstrained_matrices();
        let mut r = DMatrix::zeros(self.dofs() + 6, 6);
        for node in 0..=self.elements {
            let x = node as f64 * self.h();
            for c in 0..3 {
                r[(6 * node + c, c)] = 1.0;
                r[(6 * node + TX + c, 3 + c)] = 1.0;
            }
            r[(6 * node + UZ, 4)] = -x;
            r[(6 * node + UY, 5)] = x;
        }
        (m * r).rows(6, self.dofs()).into_owned()
    }

    /// Names each mode by the field holding most of its kinetic energy,
    /// numbering within each family: "axial 1", "torsion 1", "bending-y 2"
    /// (deflection along body y).
    fn labels(&self, m: &DMatrix<f64>, vectors: &DMatrix<f64>, prefix: &str) -> Vec<String> {
        let r = self.direction.rotation();
        let axis_name = |c: usize| ["x", "y", "z"][r.column(c).iamax()];
        let families = [
            ("axial".to_string(), vec![UX]),
            ("torsion".to_string(), vec![TX]),
            (format!("bending-{}", axis_name(1)), vec![UY, TZ]),
            (format!("bending-{}", axis_name(2)), vec![UZ, TY]),
        ];
        let mut counts = [0usize; 4];
        vectors
            .column_iter()
            .map(|x| {
                let mx = m * x;
                let share = |comps: &[usize]| -> f64 {
                    (0..x.len())
                        .filter(|i| comps.contains(&(i % 6)))
                        .map(|i| x[i] * mx[i])
                        .sum()
                };
                let f = (0..4)
                    .max_by(|&a, &b| share(&families[a].1).total_cmp(&share(&families[b].1)))
                    .unwrap_or(0);
                counts[f] += 1;
                format!("{prefix}{} {}", families[f].0, counts[f])
            })
            .collect()
    }
}

/// Adds `block` at the listed (node, component, sign) dofs of the free beam.
fn add<const N: usize>(
    target: &mut DMatrix<f64>,
    dofs: &[(usize, usize, f64); N],
    block: &nalgebra::SMatrix<f64, N, N>,
) {
    for (p, &(np, cp, sp)) in dofs.iter().enumerate() {
        for (q, &(nq, cq, sq)) in dofs.iter().enumerate() {
            target[(6 * np + cp, 6 * nq + cq)] += sp * sq * block[(p, q)];
        }
    }
}

/// Axial or torsion element: k [[1, −1], [−1, 1]].
fn bar_matrix(k: f64) -> Matrix2<f64> {
    Matrix2::new(k, -k, -k, k)
}

/// Hermite bending element stiffness, dofs (v₁, θ₁, v₂, θ₂).
fn hermite_stiffness(ei: f64, h: f64) -> Matrix4<f64> {
    let c = ei / h.powi(3);
    #[rustfmt::skip]
    let k = Matrix4::new(
        12.0, 6.0 * h, -12.0, 6.0 * h,
        6.0 * h, 4.0 * h * h, -6.0 * h, 2.0 * h * h,
        -12.0, -6.0 * h, 12.0, -6.0 * h,
        6.0 * h, 2.0 * h * h, -6.0 * h, 4.0 * h * h,
    );
    k * c
}

/// Hermite bending element mass: translational ρA (the classic 1/420
/// matrix) plus rotary ρI (the 1/30 matrix), dofs (v₁, θ₁, v₂, θ₂).
fn hermite_mass(rho_a: f64, rho_i: f64, h: f64) -> Matrix4<f64> {
    #[rustfmt::skip]
    let translational = Matrix4::new(
        156.0, 22.0 * h, 54.0, -13.0 * h,
        22.0 * h, 4.0 * h * h, 13.0 * h, -3.0 * h * h,
        54.0, 13.0 * h, 156.0, -22.0 * h,
        -13.0 * h, -3.0 * h * h, -22.0 * h, 4.0 * h * h,
    );
    #[rustfmt::skip]
    let rotary = Matrix4::new(
        36.0, 3.0 * h, -36.0, 3.0 * h,
        3.0 * h, 4.0 * h * h, -3.0 * h, -h * h,
        -36.0, -3.0 * h, 36.0, -3.0 * h,
        3.0 * h, -h * h, -3.0 * h, 4.0 * h * h,
    );
    translational * (rho_a * h / 420.0) + rotary * (rho_i / (30.0 * h))
}

impl BeamModes {
    pub fn spec(&self) -> &BeamSpec {
        &self.spec
    }

    /// Modal coordinates: the kept modes and their static corrections.
    pub fn count(&self) -> usize {
        self.shapes.ncols()
    }

    /// K = diag ω², C = diag 2ζω for the mass-normalized kept modes (the
    /// one-beam case of [`BeamBody`](super::BeamBody)).
    pub fn modal_data(&self) -> ModalData {
        super::BeamBody::new(vec![self.clone()], None).modal_data()
    }

    pub fn mass_properties(&self) -> MassProperties {
        self.mass_model.mass_properties()
    }

    /// Mode shapes (φ_Q, ψ_Q) of a point rigidly attached to the beam
    /// section through it, body axes. Points behind the clamp (negative
    /// station) are on the rigid root and do not move elastically.
    pub fn node_shapes(
        &self,
        position: &Vector3<f64>,
    ) -> Result<(Matrix3xX<f64>, Matrix3xX<f64>), BeyondTip> {
        let r = self.spec.direction.rotation();
        let local = r.transpose() * position;
        let (station, offset) = (local.x, Vector3::new(0.0, local.y, local.z));
        let n = self.count();
        if station > self.spec.length * (1.0 + 1e-12) {
            return Err(BeyondTip {
                station,
                length: self.spec.length,
            });
        }
        if station <= 0.0 {
            return Ok((Matrix3xX::zeros(n), Matrix3xX::zeros(n)));
        }
        let (u, theta) = self.section_motion(station);
        let phi = u + offset_cross(&theta, &offset);
        Ok((r * phi, r * theta))
    }

    /// The beam axis e, body axes.
    pub fn axis(&self) -> Vector3<f64> {
        self.spec.direction.rotation() * Vector3::x()
    }

    /// φ'ᵀφ' at `station`: the products of the transverse slopes, which
    /// for Euler–Bernoulli elements are the section rotations across the
    /// axis (w'_y = θ_z, w'_z = −θ_y), n×n.
    fn slope_products(&self, station: f64) -> DMatrix<f64> {
        let (_, t) = self.section_motion(station);
        let (ty, tz) = (t.row(1), t.row(2));
        ty.transpose() * ty + tz.transpose() * tz
    }

    /// ∫ f(x) φ'ᵀφ' dx over [0, end] by the Gauss rule per element: exact
    /// for the degree-4 slope products times f of degree ≤ 3.
    fn integrate_slopes(&self, end: f64, f: impl Fn(f64) -> f64) -> DMatrix<f64> {
        let h = self.spec.h();
        let n = self.count();
        let mut out = DMatrix::zeros(n, n);
        for el in 0..self.spec.elements {
            let a = el as f64 * h;
            let b = (a + h).min(end);
            if b <= a {
                break;
            }
            for &(xi, w) in &GAUSS {
                let x = a + xi * (b - a);
                out += self.slope_products(x) * (w * (b - a) * f(x));
            }
        }
        out
    }

    /// The shortening integrals (U, L) of [`Shortening`](super::Shortening):
    /// U = ∫ N_u φ'ᵀφ' dx with N_u = ρA(L − x), L = ∫ N_l φ'ᵀφ' dx with
    /// N_l = ρA(L² − x²)/2.
    pub fn shortening(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let (len, rho_a) = (self.spec.length, self.spec.density * self.spec.section.area);
        (
            self.integrate_slopes(len, |x| rho_a * (len - x)),
            self.integrate_slopes(len, |x| 0.5 * rho_a * (len * len - x * x)),
        )
    }

    /// P(x) = ∫₀ˣ φ'ᵀφ' dξ at the station of `position` (body axes; zero
    /// behind the root).
    pub fn slopes_to(&self, position: &Vector3<f64>) -> DMatrix<f64> {
        let station = (self.spec.direction.rotation().transpose() * position).x;
        self.integrate_slopes(station.min(self.spec.length), |_| 1.0)
    }

    /// Translation and rotation (local axes) of the section at `station`, 3×n each.
    fn section_motion(&self, station: f64) -> (Matrix3xX<f64>, Matrix3xX<f64>) {
        let h = self.spec.h();
        let el = ((station / h).floor() as usize).min(self.spec.elements - 1);
        let xi = (station / h - el as f64).clamp(0.0, 1.0);
        let n = self.count();
        let mut u = Matrix3xX::zeros(n);
        let mut t = Matrix3xX::zeros(n);
        let lin = [1.0 - xi, xi];
        let herm = [
            1.0 - 3.0 * xi * xi + 2.0 * xi.powi(3),
            xi - 2.0 * xi * xi + xi.powi(3),
            3.0 * xi * xi - 2.0 * xi.powi(3),
            -xi * xi + xi.powi(3),
        ];
        let dherm = [
            -6.0 * xi + 6.0 * xi * xi,
            1.0 - 4.0 * xi + 3.0 * xi * xi,
            6.0 * xi - 6.0 * xi * xi,
            -2.0 * xi + 3.0 * xi * xi,
        ];
        for k in 0..n {
            let at =
                |node: usize, comp: usize| BeamSpec::dof(node, comp).map_or(0.0, |i| self.shapes[(i, k)]);
            let (a, b) = (el, el + 1);
            let v = [at(a, UY), h * at(a, TZ), at(b, UY), h * at(b, TZ)];
            let w = [at(a, UZ), -h * at(a, TY), at(b, UZ), -h * at(b, TY)];
            let dot = |f: &[f64; 4], g: &[f64; 4]| f.iter().zip(g).map(|(x, y)| x * y).sum::<f64>();
            u[(0, k)] = lin[0] * at(a, UX) + lin[1] * at(b, UX);
            u[(1, k)] = dot(&herm, &v);
            u[(2, k)] = dot(&herm, &w);
            t[(0, k)] = lin[0] * at(a, TX) + lin[1] * at(b, TX);
            t[(1, k)] = -dot(&dherm, &w) / h;
            t[(2, k)] = dot(&dherm, &v) / h;
        }
        (u, t)
    }

    /// The discrete mass model in body axes: Gauss-point slices for the
    /// consistent model (exactly reproducing its mass matrix), nodal slices
    /// for the lumped one. The clamped root carries its share with no motion.
    fn slices(&self) -> Vec<Slice> {
        let s = &self.spec;
        let r = s.direction.rotation();
        let (h, rho) = (s.h(), s.density);
        let section_inertia =
            Matrix3::from_diagonal(&Vector3::new(s.section.polar(), s.section.iyy, s.section.izz)) * rho;
        let slice = |station: f64, length: f64, (u, t): (Matrix3xX<f64>, Matrix3xX<f64>)| Slice {
            mass: rho * s.section.area * length,
            center: r * Vector3::new(station, 0.0, 0.0),
            inertia: r * section_inertia * length * r.transpose(),
            translation: r * u,
            rotation: r * t,
        };
        match s.mass_model {
            MassModelKind::Consistent => (0..s.elements)
                .flat_map(|el| GAUSS.iter().map(move |&(xi, w)| (el, xi, w)))
                .map(|(el, xi, w)| {
                    let station = (el as f64 + xi) * h;
                    slice(station, h * w, self.section_motion(station))
                })
                .collect(),
            MassModelKind::Lumped => (0..=s.elements)
                .map(|node| {
                    let station = node as f64 * h;
                    slice(station, s.lumped_length(node), self.section_motion(station))
                })
                .collect(),
        }
    }
}

/// Columns θ_k × ρ.
fn offset_cross(theta: &Matrix3xX<f64>, offset: &Vector3<f64>) -> Matrix3xX<f64> {
    let mut out = Matrix3xX::zeros(theta.ncols());
    for (k, t) in theta.column_iter().enumerate() {
        out.set_column(k, &t.cross(offset));
    }
    out
}
