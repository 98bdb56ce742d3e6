//! The sound power the track radiates per unit length, per travelling wave: the power form of
//! the rails (2.5D BEM, Eqs. 23–24) and the slab (Rayleigh, Eq. 22) together, from their far
//! fields.
//!
//! A wave `e^{i(ωt − βx)}` of the track moves rail 0 with vertical velocity `v₀`, rail 1 with
//! `v₁` and the slab with `Σ_m λ_m Φ_m(y)` (the lateral functions of stage 2). For |β| < k₀ its
//! field in the (y, z) plane is, far away (`κ = iγ`, `γ = √(k₀² − β²)`, r̂ = (cos θ, sin θ)),
//!
//! `p(R r̂) = −iωρ₀ √(π/2κR) e^{−κR} a·D(θ)`,  `a = (v₀, v₁, λ₀, λ₁, …)`,
//!
//! with the rails' directivities `D_0, D_1` from their boundary solutions
//! ([`crate::rail::RailPair::far_field`]) and the slab's in closed form,
//! `D_{2+m} = −Φ̃_m(γ cos θ)/π`, `Φ̃_m(k) = ∫ Φ_m(y) e^{iky} dy = (b/2) √((2m+1)/2) 2 i^m j_m(kb/2)`
//! (the strip's Fourier transform; A&S 10.1.14 with `Φ_m(y) = p̂_m(2y/b)`). The radial
//! intensity of the oblique wave is `|p|² γ / (ρ₀c₀k₀)`; integrated over the half circle above the
//! rigid slab (the full circle in free field), the power per unit length is
//!
//! `W' = ωρ₀ aᴴ M(γ) a`,  `M(γ) = (π/2) ∫ D(θ) D(θ)ᴴ dθ`,
//!
//! with the convention of `Re(p v*)` for the amplitude `a` (no ½: a spectrum's density, as the
//! pass-by energies use it). M depends on γ alone ([`PowerGram`] tabulates it). It holds the
//! rails' and the slab's own radiation and their cross terms: the receivers' model adds the two
//! fields coherently (Eq. 30), and so does the power. Waves with |β| > k₀ radiate nothing.
//!
//! Checks (tests): the rails' far-field power equals their surface power
//! `ωρ₀ Im ∫ u n_z ds` (the boundary solution conserves energy), the slab's equals the Rayleigh
//! surface power `Re ∫ p v* dy`, and a wide uniform strip radiates `ρ₀c₀ b |v|²`.

use crate::rail::RailLibrary;
use crate::transfer::OutOfRange;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_numerics::oscillatory::spherical_bessel;
use rnpipe_numerics::quadrature::gauss_legendre;
use std::f64::consts::PI;

/// The slab as a radiator: a baffled strip of width b with n lateral functions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strip {
    /// Width b_s (m).
    pub width: f64,
    /// Lateral functions `Φ_m(y) = p̂_m(2y/b)`, m = 0..functions.
    pub functions: usize,
}

impl Strip {
    /// `D_{2+m}(θ) = −Φ̃_m(γ cos θ)/π` for m = 0..functions, into `out`.
    pub fn far_field(&self, gamma: f64, theta: f64, out: &mut [C64]) {
        let h = 0.5 * self.width;
        let n = self.functions;
        if n == 0 {
            return;
        }
        let j = spherical_bessel(n - 1, gamma * theta.cos() * h);
        let mut im = C64::new(1.0, 0.0);
        for (m, o) in out.iter_mut().take(n).enumerate() {
            *o = -im * (h * ((2 * m + 1) as f64 / 2.0).sqrt() * 2.0 * j[m] / PI);
            im *= C64::i();
        }
    }
}

/// `M(γ)` of the module docs on a uniform grid `γ_i = i·step`, i = 0..len, for the sources
/// (rail 0, rail 1, slab functions 0..n).
#[derive(Clone, Debug, PartialEq)]
pub struct PowerGram {
    /// Grid step (rad/m).
    pub step: f64,
    /// Grid points.
    pub len: usize,
    /// Sources: 2 + the slab's functions.
    pub sources: usize,
    /// `M(γ_i)` row-major, `[i][a][b]`.
    pub values: Vec<C64>,
}

/// The power form of one wave split as the pass-by energies are: the rails alone, the slab
/// alone, and the track (both, with their cross terms).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PowerParts {
    /// `aᴿᴴ M_RR aᴿ`.
    pub rail: f64,
    /// `λᴴ M_SS λ`.
    pub slab: f64,
    /// `aᴴ M a`.
    pub track: f64,
}

/// The directivities of every source at (γ, θ) into `d`: the rails' from their boundary
/// solution `b` at κ = iγ (none: silent), then the strip's (above the slab only).
fn directivities(
    lib: &RailLibrary,
    b: Option<&crate::rail::RailBoundary>,
    strip: &Strip,
    gamma: f64,
    theta: f64,
    d: &mut [C64],
) {
    let rails = match b {
        Some(b) if gamma > 0.0 => lib.rails.far_field(C64::new(0.0, gamma), b, theta),
        _ => [C64::new(0.0, 0.0); 2],
    };
    d[..2].copy_from_slice(&rails);
    if theta <= PI {
        strip.far_field(gamma, theta, &mut d[2..]);
    } else {
        d[2..].fill(C64::new(0.0, 0.0));
    }
}

/// Gauss–Legendre nodes and weights on the directions the field fills: (0, π) above the
/// rigid slab, (0, 2π) in free field; enough for `D Dᴴ`, whose phases vary as `γ Δ·r̂` with
/// |Δ| ≤ 2 `extent`.
fn directions(gamma: f64, extent: f64, ground: bool) -> Vec<(f64, f64)> {
    let halves = if ground { 1 } else { 2 };
    let n = 24 + (2.0 * gamma * extent).ceil() as usize;
    let (x, w) = gauss_legendre(n);
    (0..halves)
        .flat_map(|h| {
            let x0 = h as f64 * PI;
            x.iter()
                .zip(&w)
                .map(move |(xi, wi)| (x0 + 0.5 * PI * (xi + 1.0), 0.5 * PI * wi))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// `M(γ) = (π/2) ∫ D Dᴴ dθ` at one γ.
pub fn gram_at(lib: &RailLibrary, strip: &Strip, gamma: f64) -> Vec<C64> {
    let ns = 2 + strip.functions;
    let extent = lib
        .rails
        .panels
        .iter()
        .flat_map(|p| [p.a, p.b])
        .map(|x| x[0].hypot(x[1]))
        .fold(0.5 * strip.width, f64::max);
    let mut m = vec![C64::new(0.0, 0.0); ns * ns];
    let mut d = vec![C64::new(0.0, 0.0); ns];
    let b = lib.boundary_at(C64::new(0.0, gamma));
    for (theta, w) in directions(gamma, extent, lib.rails.ground) {
        directivities(lib, b.as_ref(), strip, gamma, theta, &mut d);
        for a in 0..ns {
            let da = d[a] * (0.5 * PI * w);
            for b in 0..ns {
                m[a * ns + b] += da * d[b].conj();
            }
        }
    }
    m
}

impl PowerGram {
    /// Tabulate M on `γ_i = i·step` up to `gamma_max` (at least one point beyond it, so that
    /// the cubic stencil of every γ ≤ gamma_max lies inside).
    pub fn new(lib: &RailLibrary, strip: &Strip, step: f64, gamma_max: f64) -> PowerGram {
        let len = (gamma_max / step).ceil() as usize + 2;
        let values = (0..len)
            .into_par_iter()
            .flat_map_iter(|i| gram_at(lib, strip, i as f64 * step))
            .collect();
        PowerGram {
            step,
            len,
            sources: 2 + strip.functions,
            values,
        }
    }

    /// The largest γ inside the table's reach (rad/m).
    pub fn gamma_max(&self) -> f64 {
        (self.len.saturating_sub(2)) as f64 * self.step
    }

    /// The four-point Lagrange stencil of γ (one-sided at the ends).
    fn stencil(&self, gamma: f64) -> Result<[(usize, f64); 4], OutOfRange> {
        if !(gamma >= 0.0 && gamma <= self.gamma_max() * (1.0 + 1e-12)) || self.len < 4 {
            return Err(OutOfRange::Radiating(gamma));
        }
        let t = gamma / self.step;
        let i0 = (t.floor() as usize).saturating_sub(1).min(self.len - 4);
        let mut out = [(0, 0.0); 4];
        for (k, o) in out.iter_mut().enumerate() {
            let xk = (i0 + k) as f64;
            let mut w = 1.0;
            for l in 0..4 {
                if l != k {
                    let xl = (i0 + l) as f64;
                    w *= (t - xl) / (xk - xl);
                }
            }
            *o = (i0 + k, w);
        }
        Ok(out)
    }

    /// The power forms of the wave of amplitudes `a = (v₀, v₁, λ…)` at γ, `M` interpolated
    /// (cubic); multiply by ωρ₀ for the power per unit length.
    pub fn forms(&self, gamma: f64, a: &[C64]) -> Result<PowerParts, OutOfRange> {
        let ns = self.sources;
        let mut out = PowerParts::default();
        for (i, w) in self.stencil(gamma)? {
            let m = &self.values[i * ns * ns..(i + 1) * ns * ns];
            let (mut rr, mut ss, mut rs) = (0.0, 0.0, 0.0);
            for (r, ar) in a.iter().enumerate().take(ns) {
                let row = &m[r * ns..(r + 1) * ns];
                for (c, ac) in a.iter().enumerate().take(ns) {
                    let v = (ar.conj() * row[c] * ac).re;
                    match (r < 2, c < 2) {
                        (true, true) => rr += v,
                        (false, false) => ss += v,
                        _ => rs += v,
                    }
                }
            }
            out.rail += w * rr;
            out.slab += w * ss;
            out.track += w * (rr + ss + rs);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rail::RailPair;
    use crate::rail_section::chn60_outline;
    use crate::rayleigh::strip_integrals;
    use crate::transfer::KappaGrid;

    fn library(step: f64, gamma_max: f64) -> RailLibrary {
        let outline = chn60_outline(0.008);
        let rails = RailPair::new(&outline, 0.75, 0.03, true);
        RailLibrary::solve(rails, KappaGrid::new(step, gamma_max, 1.0), || {})
    }

    #[test]
    fn rail_far_field_power_is_its_surface_power() {
        // Energy conservation of the boundary solution: (π/2)∫|D|² dθ = Im ∫ u n_z ds for rail
        // 0 alone (rail 1 a still scatterer), at grid points of the library (no interpolation).
        let lib = library(0.5, 20.0);
        let strip = Strip {
            width: 2.5,
            functions: 0,
        };
        for gamma in [1.0, 4.0, 9.5, 18.0] {
            let kappa = C64::new(0.0, gamma);
            let b = lib.boundary_at(kappa).unwrap();
            let surface: f64 = lib
                .rails
                .panels
                .iter()
                .enumerate()
                .map(|(i, p)| (0.5 * (b.even[i] + b.odd[i]) * p.normal[1]).im * p.len)
                .sum();
            let m = gram_at(&lib, &strip, gamma);
            let far = m[0].re;
            println!("γ {gamma}: far-field {far:e}, surface {surface:e}");
            assert!(
                (far / surface - 1.0).abs() < 0.01,
                "γ {gamma}: far field {far:e}, surface {surface:e}"
            );
            // The two rails alike (mirror images), M Hermitian.
            assert!((m[3].re / far - 1.0).abs() < 1e-9, "{} vs {far}", m[3].re);
            assert!((m[1] - m[2].conj()).norm() < 1e-12 * far);
        }
    }

    #[test]
    fn slab_power_is_the_rayleigh_surface_power() {
        // Re ∫ p v* dy on the strip with p of Eq. 22 (strip_integrals on z = 0) against the
        // far-field form, for a few functions and γ.
        let lib = library(0.5, 20.0);
        let strip = Strip {
            width: 2.4,
            functions: 3,
        };
        let (x, w) = gauss_legendre(120);
        for gamma in [0.7, 3.0, 11.0] {
            let m = gram_at(&lib, &strip, gamma);
            let kappa = C64::new(0.0, gamma);
            let h = 0.5 * strip.width;
            let mut surf = [[0.0; 3]; 3];
            for (xi, wi) in x.iter().zip(&w) {
                let y = h * xi;
                let s = strip_integrals(kappa, strip.width, 3, [y, 0.0]);
                let (phi, _, _) = rnpipe_numerics::legendre::orthonormal_with_derivatives(3, *xi);
                for a in 0..3 {
                    for bb in 0..3 {
                        // Re(p_a Φ_b) / (ωρ₀) with p_a = (iωρ₀/π) s_a.
                        surf[a][bb] += h * wi * (C64::i() * s[a] / PI).re * phi[bb];
                    }
                }
            }
            for a in 0..3 {
                for bb in 0..3 {
                    let far = m[(2 + a) * 5 + 2 + bb].re;
                    let want = 0.5 * (surf[a][bb] + surf[bb][a]);
                    let scale = m[2 * 5 + 2].re.max(m[3 * 5 + 3].re);
                    assert!(
                        (far - want).abs() < 2e-3 * scale,
                        "γ {gamma} ({a}, {bb}): far {far:e}, surface {want:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_wide_uniform_strip_radiates_rho_c_b() {
        // β = 0, kb ≫ 1: W' = ρ₀c₀ b |v|² (σ → 1); here ωρ₀ aᴴMa with a = v/p̂₀ = v√2.
        let lib = library(0.5, 2.0);
        let strip = Strip {
            width: 2.5,
            functions: 1,
        };
        let (rho0, c0) = (1.21, 343.0);
        let gamma = 80.0;
        let omega = gamma * c0;
        let m = gram_at(&lib, &strip, gamma);
        let a = std::f64::consts::SQRT_2;
        let w = omega * rho0 * m[2 * 3 + 2].re * a * a;
        println!(
            "uniform strip: {w} W/m against ρ₀c₀b = {}",
            rho0 * c0 * strip.width
        );
        let want = rho0 * c0 * strip.width;
        assert!((w / want - 1.0).abs() < 1e-3, "{w} vs {want}");
    }

    #[test]
    fn the_table_interpolates_and_the_rule_converges() {
        let lib = library(0.25, 12.0);
        let strip = Strip {
            width: 2.5,
            functions: 2,
        };
        let g = PowerGram::new(&lib, &strip, 0.05, 10.0);
        let a = [
            C64::new(1.0, 0.2),
            C64::new(-0.3, 0.5),
            C64::new(0.02, -0.01),
            C64::new(0.0, 0.03),
        ];
        for gamma in [0.13, 2.71, 7.77, 9.99] {
            let got = g.forms(gamma, &a).unwrap();
            let m = gram_at(&lib, &strip, gamma);
            let mut want = 0.0;
            for r in 0..4 {
                for c in 0..4 {
                    want += (a[r].conj() * m[r * 4 + c] * a[c]).re;
                }
            }
            assert!(
                (got.track / want - 1.0).abs() < 1e-4,
                "γ {gamma}: {} vs {want}",
                got.track
            );
            assert!(got.rail > 0.0 && got.slab > 0.0);
        }
        assert!(g.forms(10.5, &a).is_err() && g.forms(-1.0, &a).is_err());
        // The direction rule: doubling its points moves nothing.
        let gamma = 11.0;
        let extent = 1.25;
        let one = directions(gamma, extent, true);
        let b = lib.boundary_at(C64::new(0.0, gamma));
        let sum = |rule: &[(f64, f64)]| -> C64 {
            let mut d = vec![C64::new(0.0, 0.0); 4];
            rule.iter()
                .map(|(t, w)| {
                    directivities(&lib, b.as_ref(), &strip, gamma, *t, &mut d);
                    d[0] * d[3].conj() * *w
                })
                .sum()
        };
        let (x, w) = gauss_legendre(2 * one.len());
        let two: Vec<(f64, f64)> = x
            .iter()
            .zip(&w)
            .map(|(xi, wi)| (0.5 * PI * (xi + 1.0), 0.5 * PI * wi))
            .collect();
        let (s1, s2) = (sum(&one), sum(&two));
        assert!((s1 - s2).norm() < 1e-9 * s2.norm(), "{s1} vs {s2}");
    }
}
