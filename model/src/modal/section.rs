use std::f64::consts::PI;

/// Cross-section properties of a beam in its local axes (x along the beam,
/// y and z the section's principal axes; see [`super::Direction`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// A (m²).
    pub area: f64,
    /// I_yy = ∫z² dA (m⁴): resists bending with deflection along local z.
    pub iyy: f64,
    /// I_zz = ∫y² dA (m⁴): resists bending with deflection along local y.
    pub izz: f64,
    /// Saint-Venant torsion constant J (m⁴).
    pub torsion_constant: f64,
}

impl Section {
    pub fn circle(diameter: f64) -> Self {
        let i = PI * diameter.powi(4) / 64.0;
        Section {
            area: PI * diameter * diameter / 4.0,
            iyy: i,
            izz: i,
            torsion_constant: 2.0 * i,
        }
    }

    /// Circular tube; `wall` must be below half the outer diameter.
    pub fn tube(outer_diameter: f64, wall: f64) -> Self {
        let (outer, inner) = (
            Section::circle(outer_diameter),
            Section::circle(outer_diameter - 2.0 * wall),
        );
        Section {
            area: outer.area - inner.area,
            iyy: outer.iyy - inner.iyy,
            izz: outer.izz - inner.izz,
            torsion_constant: outer.torsion_constant - inner.torsion_constant,
        }
    }

    /// Solid rectangle, `width` along local y and `height` along local z.
    /// Torsion constant by Roark's series fit, within 0.5 % of the exact
    /// Saint-Venant value for every aspect ratio.
    pub fn rectangle(width: f64, height: f64) -> Self {
        let (a, b) = (width.max(height), width.min(height));
        let r = b / a;
        Section {
            area: width * height,
            iyy: width * height.powi(3) / 12.0,
            izz: height * width.powi(3) / 12.0,
            torsion_constant: a * b.powi(3) * (1.0 / 3.0 - 0.21 * r * (1.0 - r.powi(4) / 12.0)),
        }
    }

    /// Polar second moment I_yy + I_zz: the section's rotary inertia about
    /// the beam axis per unit density and length.
    pub fn polar(&self) -> f64 {
        self.iyy + self.izz
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tube_tends_to_thin_wall_formulas() {
        // Thin-walled tube: A ≈ π D t, I ≈ π D³ t / 8, J ≈ π D³ t / 4 (to O(t/D)).
        let (d, t) = (0.1, 1e-5);
        let s = Section::tube(d, t);
        assert!((s.area / (PI * d * t) - 1.0).abs() < 1e-3);
        assert!((s.iyy / (PI * d.powi(3) * t / 8.0) - 1.0).abs() < 1e-3);
        assert!((s.torsion_constant / (PI * d.powi(3) * t / 4.0) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn square_torsion_constant_matches_saint_venant() {
        // Exact value for a square of side a: 0.140577 a⁴ (Timoshenko & Goodier).
        let s = Section::rectangle(1.0, 1.0);
        assert!(
            (s.torsion_constant / 0.140577 - 1.0).abs() < 5e-3,
            "{}",
            s.torsion_constant
        );
        // Thin strip b ≪ a: J → a b³ / 3.
        let strip = Section::rectangle(1.0, 1e-3);
        assert!((strip.torsion_constant / (1e-9 / 3.0) - 1.0).abs() < 1e-3);
    }
}
