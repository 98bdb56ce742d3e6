//! Stage 4's figures: the wheel's sound power (Fig. 10) and radiation efficiency.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::chart::FigureError;
use crate::study::chart::{both, Curve, Line};
use crate::study::loaded::LoadedStudy;
use std::path::{Path, PathBuf};

/// Stage 4: Fig. 10 (sound power level of one wheel per unit force, symmetric loading, at the
/// plot speeds, with the point receptance of the wheelset below) and the radiation efficiency.
pub(crate) fn wheel_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let c = &study.config;
    let read = |id: &str| graph.key(id).ok().and_then(|k| store.read(k).ok());
    let (mut lw, mut rec, mut sig) = (vec![], vec![], vec![]);
    let mut cmp: Vec<Curve> = vec![];
    for v in &c.wheel_radiation.plot_speeds_kmh {
        let Some(a) = read(&crate::study::ids::PerSpeed::WheelPower.at(*v)) else {
            continue;
        };
        let (Ok((_, f)), Ok((_, w)), Ok((_, s))) = (
            a.payload.f64s("frequency_hz"),
            a.payload.f64s("power_w"),
            a.payload.f64s("radiation_efficiency"),
        ) else {
            continue;
        };
        let nf = f.len();
        if cmp.is_empty() {
            if let Ok((_, e)) = a.payload.f64s("power_efficiency_model_w") {
                for (li, name) in [(0, "sym"), (1, "anti")] {
                    let lv = |x: &[f64]| -> Line {
                        (0..nf)
                            .filter(|i| x[li * nf + i] > 0.0)
                            .map(|i| (f[i], 10.0 * (x[li * nf + i] / 1e-12).log10()))
                            .collect()
                    };
                    let label = if c.wheel_radiation.model
                        == crate::study::config::WheelRadiationModel::Bem
                    {
                        "BEM"
                    } else {
                        "model"
                    };
                    cmp.push((format!("{v} km/h, {name}, {label}"), lv(&w)));
                    cmp.push((format!("{v} km/h, {name}, efficiency model"), lv(&e)));
                }
            }
        }
        lw.push((
            format!("{v} km/h"),
            (0..nf)
                .filter(|i| w[*i] > 0.0)
                .map(|i| (f[i], 10.0 * (w[i] / 1e-12).log10()))
                .collect::<Line>(),
        ));
        for (li, name) in [(0, "sym"), (1, "anti")] {
            sig.push((
                format!("{v} km/h, {name}"),
                (0..nf)
                    .filter(|i| s[li * nf + i] > 0.0)
                    .map(|i| (f[i], s[li * nf + i]))
                    .collect::<Line>(),
            ));
        }
        if let Some(r) = read(&crate::study::ids::PerSpeed::WheelsetReceptance.at(*v)) {
            if let (Ok((_, fr)), Ok((_, a11)), Ok((_, a21))) = (
                r.payload.f64s("frequency_hz"),
                r.payload.c128s("a11"),
                r.payload.c128s("a21"),
            ) {
                rec.push((
                    format!("{v} km/h"),
                    fr.iter()
                        .zip(a11.iter().zip(&a21))
                        .map(|(f, (a, b))| (*f, 20.0 * ((a + b).norm() / 1e-9).log10()))
                        .collect::<Line>(),
                ));
            }
        }
    }
    let mut files = vec![];
    if !lw.is_empty() {
        let mut panels = vec![("sound power level (dB re 1e-12 W, 1 N)", false, lw)];
        if !rec.is_empty() {
            panels.push(("receptance a11 + a21 (dB re 1e-9 m/N)", false, rec));
        }
        files.extend(both(
            out,
            "wheel_power",
            "Fig. 10: sound power of one wheel per unit symmetric contact force (axisymmetric BEM)",
            &panels,
            (900, 900),
        )?);
        if !cmp.is_empty() {
            files.extend(both(
                out,
                "wheel_power_models",
                "Sound power of one wheel per unit force: axisymmetric BEM vs the per-mode efficiency model",
                &[("sound power level (dB re 1e-12 W, 1 N)", false, cmp)],
                (900, 600),
            )?);
        }
        files.extend(both(
            out,
            "wheel_radiation_efficiency",
            "Radiation efficiency of the wheel (axisymmetric BEM)",
            &[("radiation efficiency", true, sig)],
            (900, 500),
        )?);
    }
    Ok(files)
}
