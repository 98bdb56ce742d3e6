//! Hertzian wheel/rail contact (Johnson, *Contact Mechanics*, §3.7 and §4.2) and its
//! linearisation about the static load (Eq. 9): the approach `δ = C P^{2/3}`, the contact
//! receptance `dδ/dP = (2/3) C P₀^{-1/3}` and the semi-axis a of the patch in the running
//! direction (the `a` of the contact filter, Eq. 32).
//!
//! Geometry: relative curvatures `A = 1/(2 R_w)` along the track (wheel rolling radius; the rail
//! is straight) and `B = ½(1/R_r + 1/R_wt)` across it (rail head crown radius R_r, wheel
//! transverse tread radius R_wt, `∞` for a conical tread). With the ellipse semi-axes `a` along
//! A and `b` along B and eccentricity e of the longer one, the surface displacements of the
//! Hertz pressure `p₀ √(1 − x²/a² − y²/b²)` match `δ − A x² − B y²` when (a > b, e² = 1 − b²/a²)
//! `A = p₀ b (K − E)/(E* e² a²)`, `B = p₀ b ((a/b)² E − K)/(E* e² a²)`, `δ = p₀ b K / E*`, with
//! `P = (2/3) π a b p₀` and K, E the complete elliptic integrals of modulus e; for a < b the
//! roles of the axes swap.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Inputs of the Hertz contact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactGeometry {
    /// Wheel rolling radius (m).
    pub wheel_radius_m: f64,
    /// Wheel transverse (tread profile) radius (m); `None` for a conical tread.
    pub wheel_transverse_radius_m: Option<f64>,
    /// Rail head crown radius (m).
    pub rail_crown_radius_m: f64,
    /// Wheel Young's modulus (Pa) and Poisson's ratio.
    pub wheel_modulus_pa: f64,
    /// Wheel Poisson's ratio.
    pub wheel_poisson: f64,
    /// Rail Young's modulus (Pa).
    pub rail_modulus_pa: f64,
    /// Rail Poisson's ratio.
    pub rail_poisson: f64,
}

/// The contact at a given normal load.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Semi-axis along the track (m).
    pub a_m: f64,
    /// Semi-axis across the track (m).
    pub b_m: f64,
    /// Approach δ (m).
    pub approach_m: f64,
    /// C of Eq. 9: `δ = C P^{2/3}` (m N^{-2/3}).
    pub c: f64,
    /// Linearised contact receptance `(2/3) C P₀^{-1/3}` (m/N).
    pub receptance_m_per_n: f64,
}

impl Contact {
    /// The contact with a given constant C of Eq. 9 (a measured or published stiffness) under
    /// the load `p` (N): `δ = C p^{2/3}` and the linearised receptance `(2/3) C p^{−1/3}`; the
    /// patch semi-axes (which set the contact filter) stay Hertz's.
    pub fn with_constant(self, c: f64, p: f64) -> Contact {
        Contact {
            approach_m: c * p.powf(2.0 / 3.0),
            c,
            receptance_m_per_n: 2.0 / 3.0 * c * p.powf(-1.0 / 3.0),
            ..self
        }
    }
}

/// Complete elliptic integrals K(m) and E(m) of parameter m = e² by the arithmetic–geometric
/// mean (quadratically convergent, to machine precision).
pub fn elliptic_ke(m: f64) -> (f64, f64) {
    let (mut a, mut b) = (1.0f64, (1.0 - m).sqrt());
    let mut c = m.sqrt();
    let mut sum = 0.5 * c * c;
    let mut pow = 0.5;
    for _ in 0..40 {
        if c.abs() < 1e-16 {
            break;
        }
        let an = 0.5 * (a + b);
        c = 0.5 * (a - b);
        b = (a * b).sqrt();
        a = an;
        pow *= 2.0;
        sum += pow * c * c;
    }
    let k = PI / (2.0 * a);
    (k, k * (1.0 - sum))
}

/// The Hertz contact of the geometry under normal load `p` (N).
pub fn contact(g: &ContactGeometry, p: f64) -> Contact {
    let e_star = 1.0
        / ((1.0 - g.wheel_poisson.powi(2)) / g.wheel_modulus_pa
            + (1.0 - g.rail_poisson.powi(2)) / g.rail_modulus_pa);
    let ca = 0.5 / g.wheel_radius_m;
    let cb =
        0.5 * (1.0 / g.rail_crown_radius_m + g.wheel_transverse_radius_m.map_or(0.0, |r| 1.0 / r));
    // Longer semi-axis along the smaller curvature.
    let (small, large) = if ca <= cb { (ca, cb) } else { (cb, ca) };
    let ratio = large / small;
    // Solve ((a/b)² E − K)/(K − E) = ratio for m = e², by bisection (monotone in m).
    let f = |m: f64| {
        let (k, e) = elliptic_ke(m);
        let ab2 = 1.0 / (1.0 - m);
        (ab2 * e - k) / (k - e) - ratio
    };
    let (mut lo, mut hi) = (1e-12, 1.0 - 1e-15);
    if ratio <= 1.0 + 1e-12 {
        lo = 0.0;
        hi = 0.0;
    } else {
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
    }
    let m = 0.5 * (lo + hi);
    let (long, short, delta) = if m < 1e-10 {
        // Circle of radius from P = 4 E* a³/(3R), R = 1/(2A).
        let r = 1.0 / (2.0 * small);
        let a = (3.0 * p * r / (4.0 * e_star)).cbrt();
        (a, a, a * a / r)
    } else {
        let (k, e) = elliptic_ke(m);
        // small = 3P (K − E)/(2π E* e² a³).
        let a = (3.0 * p * (k - e) / (2.0 * PI * e_star * m * small)).cbrt();
        (
            a,
            a * (1.0 - m).sqrt(),
            3.0 * p * k / (2.0 * PI * a * e_star),
        )
    };
    let (a_m, b_m) = if ca <= cb {
        (long, short)
    } else {
        (short, long)
    };
    let c = delta / p.powf(2.0 / 3.0);
    Contact {
        a_m,
        b_m,
        approach_m: delta,
        c,
        receptance_m_per_n: 2.0 / 3.0 * c * p.powf(-1.0 / 3.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_given_constant_sets_the_stiffness_and_keeps_the_patch() {
        let g = ContactGeometry {
            wheel_radius_m: 0.46,
            rail_crown_radius_m: 0.3,
            wheel_transverse_radius_m: None,
            wheel_modulus_pa: 2.1e11,
            rail_modulus_pa: 2.1e11,
            wheel_poisson: 0.3,
            rail_poisson: 0.3,
        };
        let p = 7.0e4;
        let hertz = contact(&g, p);
        // With Hertz's own C it is the same contact.
        let same = hertz.with_constant(hertz.c, p);
        assert!((same.approach_m / hertz.approach_m - 1.0).abs() < 1e-14);
        assert!((same.receptance_m_per_n / hertz.receptance_m_per_n - 1.0).abs() < 1e-14);
        // Twice C: twice the approach and the receptance (δ = C P^{2/3}, dδ/dP = (2/3) C P^{-1/3}).
        let stiffer = hertz.with_constant(0.5 * hertz.c, p);
        assert!((stiffer.receptance_m_per_n / hertz.receptance_m_per_n - 0.5).abs() < 1e-14);
        assert!((stiffer.approach_m / hertz.approach_m - 0.5).abs() < 1e-14);
        assert_eq!((stiffer.a_m, stiffer.b_m), (hertz.a_m, hertz.b_m));
    }

    #[test]
    fn elliptic_integrals_match_tabulated_values() {
        // K(0.5) = 1.854074677301372, E(0.5) = 1.350643881047675 (Abramowitz & Stegun 17).
        let (k, e) = elliptic_ke(0.5);
        assert!((k - 1.854_074_677_301_372).abs() < 1e-14);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-14);
        let (k0, e0) = elliptic_ke(0.0);
        assert!((k0 - PI / 2.0).abs() < 1e-15 && (e0 - PI / 2.0).abs() < 1e-15);
    }

    fn steel(rw: f64, rt: Option<f64>, rr: f64) -> ContactGeometry {
        ContactGeometry {
            wheel_radius_m: rw,
            wheel_transverse_radius_m: rt,
            rail_crown_radius_m: rr,
            wheel_modulus_pa: 2.1e11,
            wheel_poisson: 0.3,
            rail_modulus_pa: 2.1e11,
            rail_poisson: 0.3,
        }
    }

    #[test]
    fn equal_curvatures_give_the_circular_hertz_contact() {
        // Two crossed cylinders of equal radius: a circle, a = (3PR/4E*)^{1/3}, δ = a²/R.
        let g = steel(0.4, None, 0.4);
        let c = contact(&g, 1.0e5);
        let es: f64 = 2.1e11 / (2.0 * 0.91);
        let a = (3.0 * 1.0e5 * 0.4 / (4.0 * es)).cbrt();
        assert!((c.a_m / a - 1.0).abs() < 1e-6 && (c.b_m / a - 1.0).abs() < 1e-6);
        assert!((c.approach_m / (a * a / 0.4) - 1.0).abs() < 1e-6);
        // Slightly elliptic tends continuously to the circle.
        let c2 = contact(&steel(0.4, None, 0.400_001), 1.0e5);
        assert!((c2.a_m / c.a_m - 1.0).abs() < 1e-5);
    }

    #[test]
    fn linearisation_is_the_derivative_of_the_approach() {
        let g = steel(0.43, None, 0.3);
        let p0 = 78_400.0;
        let c = contact(&g, p0);
        let h = 1.0;
        let d = (contact(&g, p0 + h).approach_m - contact(&g, p0 - h).approach_m) / (2.0 * h);
        assert!((d / c.receptance_m_per_n - 1.0).abs() < 1e-8);
        // δ ∝ P^{2/3}: C is independent of the load.
        assert!((contact(&g, 2.0 * p0).c / c.c - 1.0).abs() < 1e-9);
        // Along the track (smaller curvature 1/2R_w) the patch is longer.
        assert!(c.a_m > c.b_m);
    }
}
