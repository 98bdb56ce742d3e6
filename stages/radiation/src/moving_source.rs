//! The wheel as a moving monopole (Section II.D, Eqs. 11–19).
//!
//! A point source of volume velocity `Q e^{iΩt}` moving at speed c along +x, at `(x₀, y₀, z₀)` at
//! t = 0, satisfies `∇²p − p_tt/c₀² = −ρ₀ ∂_t[q(t) δ(x − x_s(t))]` (the amplitude convention of
//! this module: a stationary source gives `p = iΩρ₀ Q e^{−ikR}/4πR`, whose power is
//! `W = ρ₀Ω²|Q|²/8πc₀`, Eq. 11). The spectrum of the pressure at a ground-fixed receiver,
//! `ĝ(f) = ∫ p(t) e^{−i2πft} dt` (Eq. 12), is Eq. 13:
//! `ĝ = (iρ₀Q2πf/c) G̃(β, y, z; y₀, z₀) e^{iβ(x − x₀)}`, `G̃ = K₀(κr)/2π`, `β = (Ω − 2πf)/c`,
//! `κ = √(β² − k₀²)` on the radiating branch (`+i√(k₀² − β²)` for |β| < k₀); over a rigid ground
//! z = 0 the image at `−z₀` adds (Eq. 19): the wheel sound transfer function `WSTF(f, Ω, x₀)`.

use crate::bem2p5d::{k0, k0_k1, kappa};
use num_complex::Complex64 as C64;
use std::f64::consts::PI;

/// `|Q|` (m³/s) of the monopole radiating power W (W) at angular frequency Ω: Eq. 11,
/// `|Q|² = 8πc₀W/(ρ₀Ω²)`.
pub fn volume_velocity(power: f64, omega: f64, rho0: f64, c0: f64) -> f64 {
    (8.0 * PI * c0 * power.max(0.0) / (rho0 * omega * omega)).sqrt()
}

/// Free-field power (W) of a stationary monopole `Q` at Ω in this module's convention.
pub fn monopole_power(q: f64, omega: f64, rho0: f64, c0: f64) -> f64 {
    rho0 * omega * omega * q * q / (8.0 * PI * c0)
}

/// Power of a monopole at height h above a rigid plane relative to the free field:
/// `1 + sin(2kh)/2kh` (the source and its image; the optional ground correction of the wheel's
/// power, a monopole approximation of the wheel).
pub fn image_power_factor(k: f64, h: f64) -> f64 {
    let x = 2.0 * k * h;
    if x.abs() < 1e-8 {
        2.0
    } else {
        1.0 + x.sin() / x
    }
}

/// Free-field power (W) of a stationary point dipole of moment `D` (m⁴/s: the limit of
/// monopoles ±Q a distance d apart, D = Q d) at Ω: `W = ρ₀Ω²k²D²/24πc₀`, k = Ω/c₀.
pub fn dipole_power(d: f64, omega: f64, rho0: f64, c0: f64) -> f64 {
    let k = omega / c0;
    rho0 * omega * omega * k * k * d * d / (24.0 * PI * c0)
}

/// `|D|` of the dipole radiating power W at Ω (inverse of [`dipole_power`]).
pub fn dipole_moment(power: f64, omega: f64, rho0: f64, c0: f64) -> f64 {
    let k = omega / c0;
    (24.0 * PI * c0 * power.max(0.0) / (rho0 * omega * omega * k * k)).sqrt()
}

/// A moving source and a receiver.
#[derive(Clone, Copy, Debug)]
pub struct MovingSource {
    /// Speed c (m/s), along +x.
    pub speed: f64,
    /// Position at t = 0 (x₀, y₀, z₀) (m), z above the ground.
    pub start: [f64; 3],
    /// Rigid ground z = 0 (image source) or free field.
    pub ground: bool,
    /// Air density and sound speed.
    pub rho0: f64,
    /// Sound speed (m/s).
    pub c0: f64,
}

impl MovingSource {
    /// `ĝ(f)` (Pa·s) at `receiver` for unit volume velocity at Ω (rad/s): Eqs. 13 and 19 with
    /// `Q = 1`. Multiply by |Q| (Eq. 11) for a wheel of given power.
    pub fn spectrum(&self, f: f64, omega_src: f64, receiver: [f64; 3]) -> C64 {
        self.eq19(f, omega_src, receiver, |k, r, _| k0(k * r) / (2.0 * PI))
    }

    /// `ĝ(f)` of a unit dipole moment along y (the axle direction), the TWINS option for the
    /// wheel's axial modes: `−∂/∂y₀` of the monopole's Eq. 13/19 (monopoles +Q at y₀ + d/2 and −Q
    /// at y₀ − d/2), `∂K₀(κr)/∂y₀ = κK₁(κr)(y − y₀)/r`; the ground image of a y-dipole is a
    /// y-dipole of the same sign.
    pub fn spectrum_dipole_y(&self, f: f64, omega_src: f64, receiver: [f64; 3]) -> C64 {
        self.eq19(f, omega_src, receiver, |k, r, dy| {
            -k * k0_k1(k * r).1 * dy / (2.0 * PI * r)
        })
    }

    /// `(iρ₀2πf/c) [g(κ, r) + g(κ, r_image)] e^{iβ(x − x₀)}` for a 2D kernel `g(κ, r, y − y₀)`.
    fn eq19(
        &self,
        f: f64,
        omega_src: f64,
        receiver: [f64; 3],
        g: impl Fn(C64, f64, f64) -> C64,
    ) -> C64 {
        let c = self.speed;
        let beta = (omega_src - 2.0 * PI * f) / c;
        let k = kappa(beta, 2.0 * PI * f / self.c0);
        let [x0, y0, z0] = self.start;
        let [x, y, z] = receiver;
        let at = |zs: f64| g(k, (y - y0).hypot(z - zs).max(1e-12), y - y0);
        let gt = if self.ground {
            at(z0) + at(-z0)
        } else {
            at(z0)
        };
        let phase = C64::new(0.0, beta * (x - x0)).exp();
        C64::new(0.0, self.rho0 * 2.0 * PI * f / c) * gt * phase
    }

    /// The time signal for unit volume velocity `e^{iΩt}`, by the retarded-time solution
    /// `p = ρ₀ F'(τ)/(1 − M_R)`, `F = q(τ)/(4πR(1 − M_R))`, τ the emission time (`t = τ + R(τ)/c₀`),
    /// summed over the source and its image: an independent check of Eq. 13.
    pub fn time_signal(&self, t: f64, omega_src: f64, receiver: [f64; 3]) -> C64 {
        let images: &[f64] = if self.ground { &[1.0, -1.0] } else { &[1.0] };
        images
            .iter()
            .map(|s| {
                let src = [self.start[0], self.start[1], s * self.start[2]];
                self.retarded(t, omega_src, src, receiver)
            })
            .sum()
    }

    fn retarded(&self, t: f64, omega: f64, s0: [f64; 3], x: [f64; 3]) -> C64 {
        let (c, c0) = (self.speed, self.c0);
        let lat2 = (x[1] - s0[1]).powi(2) + (x[2] - s0[2]).powi(2);
        let dist = |tau: f64| {
            let dx = x[0] - (s0[0] + c * tau);
            (dx, (dx * dx + lat2).sqrt())
        };
        // Newton on h(τ) = τ + R(τ)/c₀ − t (monotone for M < 1).
        let mut tau = t - dist(t).1 / c0;
        for _ in 0..60 {
            let (dx, r) = dist(tau);
            let h = tau + r / c0 - t;
            let dh = 1.0 - dx * c / (r * c0);
            let step = h / dh;
            tau -= step;
            if step.abs() < 1e-15 * (1.0 + tau.abs()) {
                break;
            }
        }
        let (dx, r) = dist(tau);
        let m_r = dx * c / (r * c0);
        let d = r * (1.0 - m_r); // R(1 − M_R) = R − Δx c/c₀
        let dd = -dx * c / r + c * c / c0;
        let q = C64::new(0.0, omega * tau).exp();
        let dq = C64::new(0.0, omega) * q;
        let df = (dq * d - q * dd) / (4.0 * PI * d * d);
        self.rho0 * df / (1.0 - m_r)
    }
}
