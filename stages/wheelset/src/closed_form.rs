//! Independent solutions the FE model is tested against.
//!
//! - the free-free Timoshenko beam (bending of a solid cylinder, orders n = ±1), from the
//!   characteristic equation of the uniform beam with the shear coefficient of Cowper (1966);
//! - Bryan's factor of a thin rotating ring (in-plane bending, order n): in the rotating frame the
//!   Coriolis force splits `ω_n` into `ω_n ∓ 2nΩ/(n² + 1)` (to first order in Ω);
//! - the rigid body: `α = −2/(ω² m)` for two unit forces on a free mass (symmetric loading).
//!
//! The Kirchhoff annular plate (Bessel functions) lives with the tests, which have the
//! `complex-bessel` crate.

use nalgebra::Matrix4;

/// Uniform Timoshenko beam.
#[derive(Clone, Copy, Debug)]
pub struct Beam {
    /// Young's modulus (Pa).
    pub e: f64,
    /// Shear modulus (Pa).
    pub g: f64,
    /// Density (kg/m³).
    pub rho: f64,
    /// Area (m²).
    pub area: f64,
    /// Second moment of area (m⁴).
    pub i: f64,
    /// Shear coefficient κ.
    pub kappa: f64,
    /// Length (m).
    pub length: f64,
}

impl Beam {
    /// Solid circular cylinder of radius a, Cowper's κ = 6(1 + ν)/(7 + 6ν).
    pub fn solid_cylinder(e: f64, nu: f64, rho: f64, radius: f64, length: f64) -> Beam {
        Beam {
            e,
            g: e / (2.0 * (1.0 + nu)),
            rho,
            area: std::f64::consts::PI * radius * radius,
            i: std::f64::consts::PI * radius.powi(4) / 4.0,
            kappa: 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu),
            length,
        }
    }

    /// Determinant of the free-free boundary conditions at ω (rad/s); zero at natural
    /// frequencies. Solutions `w = e^{kx}` satisfy
    /// `EI κGA s² + ω²(EIρA + κGAρI) s + ρAω²(ρIω² − κGA) = 0`, `s = k²`; for each root a pair of
    /// real functions (cosh/sinh or cos/sin) with the rotation ψ from `ψ' = w'' + (ρω²/κG) w`.
    pub fn free_free_determinant(&self, omega: f64) -> f64 {
        let (ei, kga) = (self.e * self.i, self.kappa * self.g * self.area);
        let w2 = omega * omega;
        let a = ei * kga;
        let b = w2 * (ei * self.rho * self.area + kga * self.rho * self.i);
        let c = self.rho * self.area * w2 * (self.rho * self.i * w2 - kga);
        let disc = (b * b - 4.0 * a * c).sqrt();
        let roots = [(-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a)];
        let cc = self.rho * w2 / (self.kappa * self.g);
        let l = self.length;
        // Columns: for each basis function, [ψ'(0), w'(0) − ψ(0), ψ'(L), w'(L) − ψ(L)].
        let mut m = Matrix4::zeros();
        let mut col = 0;
        for s in roots {
            let k = s.abs().sqrt();
            for which in 0..2 {
                let (dw0, p0, dp0) = basis(s, cc, k, which, 0.0);
                let (dwl, pl, dpl) = basis(s, cc, k, which, l);
                m[(0, col)] = dp0;
                m[(1, col)] = dw0 - p0;
                m[(2, col)] = dpl;
                m[(3, col)] = dwl - pl;
                col += 1;
            }
        }
        // Normalise columns so that the growth of cosh/sinh does not swamp the sign.
        for j in 0..4 {
            let n = m.column(j).norm();
            if n > 0.0 {
                m.column_mut(j).scale_mut(1.0 / n);
            }
        }
        m.determinant()
    }

    /// The lowest `count` elastic free-free natural frequencies (Hz), by a scan and bisection.
    pub fn free_free_frequencies(&self, count: usize, f_max: f64) -> Vec<f64> {
        let mut out = vec![];
        let steps = 20000;
        let df = f_max / steps as f64;
        let d = |f: f64| self.free_free_determinant(2.0 * std::f64::consts::PI * f);
        let mut f0 = 0.5 * df;
        let mut d0 = d(f0);
        for i in 1..steps {
            let f1 = (i as f64 + 0.5) * df;
            let d1 = d(f1);
            if d0.signum() != d1.signum() && d0.is_finite() && d1.is_finite() {
                let (mut a, mut b, mut da) = (f0, f1, d0);
                for _ in 0..100 {
                    let c = 0.5 * (a + b);
                    let dc = d(c);
                    if dc.signum() == da.signum() {
                        a = c;
                        da = dc;
                    } else {
                        b = c;
                    }
                }
                out.push(0.5 * (a + b));
                if out.len() == count {
                    break;
                }
            }
            f0 = f1;
            d0 = d1;
        }
        out
    }
}

/// Basis function `which` (0: cosh/cos, 1: sinh/sin) of root `s = k²` at x: `(w', ψ, ψ')`, with
/// `ψ' = w'' + c w` (c = ρω²/κG).
fn basis(s: f64, c: f64, k: f64, which: usize, x: f64) -> (f64, f64, f64) {
    let kx = k * x;
    if s > 0.0 {
        let r = (s + c) / k;
        match which {
            // w = cosh kx, ψ = r sinh kx.
            0 => (k * kx.sinh(), r * kx.sinh(), r * k * kx.cosh()),
            // w = sinh kx, ψ = r cosh kx.
            _ => (k * kx.cosh(), r * kx.cosh(), r * k * kx.sinh()),
        }
    } else {
        let r = (c - k * k) / k;
        match which {
            // w = cos kx, ψ = r sin kx.
            0 => (-k * kx.sin(), r * kx.sin(), r * k * kx.cos()),
            // w = sin kx, ψ = −r cos kx.
            _ => (k * kx.cos(), -r * kx.cos(), r * k * kx.sin()),
        }
    }
}

/// Bryan's factor: in the rotating frame, order n of a thin ring at spin Ω has natural
/// frequencies `ω_n ∓ g Ω` with `g = 2n/(n² + 1)` (first order in Ω, inextensional modes).
pub fn bryan_factor(n: u32) -> f64 {
    let n = n as f64;
    2.0 * n / (n * n + 1.0)
}

/// Rigid-body receptance of a free mass m under two unit forces (symmetric loading), `−2/(ω² m)`.
pub fn rigid_symmetric_receptance(omega: f64, mass: f64) -> f64 {
    -2.0 / (omega * omega * mass)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slender_timoshenko_beam_tends_to_euler_bernoulli() {
        // Free-free Euler–Bernoulli: (βL) = 4.7300, 7.8532, 10.9956.
        let b = Beam::solid_cylinder(2.1e11, 0.3, 7850.0, 0.001, 2.0);
        let f = b.free_free_frequencies(3, 100.0);
        for (fi, bl) in f.iter().zip([4.730_040_7, 7.853_204_6, 10.995_607_8]) {
            let eb = bl * bl / (2.0 * std::f64::consts::PI * b.length * b.length)
                * (b.e * b.i / (b.rho * b.area)).sqrt();
            assert!((fi / eb - 1.0).abs() < 2e-4, "{fi} vs {eb}");
        }
    }
}
