//! Cost of one `[K₀(z), K₁(z)]` (`cargo bench -p rnpipe-numerics`): on the two rays the 2.5D
//! kernels meet (real: evanescent, imaginary: radiating), off them, and the Amos routines of
//! `complex-bessel` for comparison, over |z| from 0.01 to 100.

use num_complex::Complex64 as C64;
use rnpipe_numerics::bessel_k::k0_k1;
use std::hint::black_box;
use std::time::Instant;

fn moduli() -> Vec<f64> {
    (0..2000)
        .map(|i| 0.01 * 1e4f64.powf(i as f64 / 1999.0))
        .collect()
}

fn time(label: &str, zs: &[C64], f: impl Fn(C64) -> [C64; 2]) {
    let reps = 50;
    let t = Instant::now();
    for _ in 0..reps {
        for &z in zs {
            black_box(f(black_box(z)));
        }
    }
    let ns = t.elapsed().as_secs_f64() * 1e9 / (reps * zs.len()) as f64;
    println!("{label:<44} {ns:8.1} ns per call");
}

fn amos(z: C64) -> [C64; 2] {
    let mut out = [C64::new(0.0, 0.0); 2];
    complex_bessel::besselk_seq_into(0.0, z, complex_bessel::Scaling::Unscaled, &mut out)
        .expect("Amos K");
    out
}

fn main() {
    let r = moduli();
    let real: Vec<C64> = r.iter().map(|&x| C64::new(x, 0.0)).collect();
    let imag: Vec<C64> = r.iter().map(|&y| C64::new(0.0, y)).collect();
    let off: Vec<C64> = r.iter().map(|&m| C64::from_polar(m, 0.7)).collect();
    time("k0_k1, real axis (evanescent)", &real, k0_k1);
    time("k0_k1, imaginary axis (radiating)", &imag, k0_k1);
    for (lo, hi) in [(0.01f64, 2.0f64), (2.0, 17.0), (17.0, 100.0)] {
        let zs: Vec<C64> = (0..500)
            .map(|i| C64::new(lo * (hi / lo).powf(i as f64 / 499.0), 0.0))
            .collect();
        time(&format!("  real {lo}..{hi}"), &zs, k0_k1);
        let zs: Vec<C64> = zs.iter().map(|z| C64::new(0.0, z.re)).collect();
        time(&format!("  imag {lo}..{hi}"), &zs, k0_k1);
    }
    time("k0_k1, arg z = 0.7 (series/Amos/asymptotic)", &off, k0_k1);
    time("Amos, real axis", &real, amos);
    time("Amos, imaginary axis", &imag, amos);
}
