//! Stage 6's figures: the pass-by levels (Figs. 15-18).

use crate::runner::Graph;
use crate::store::Store;
use crate::study::chart::{both, both_x, linear_panels, Curve};
use crate::study::{speed_label, LoadedStudy};
use std::path::{Path, PathBuf};

/// Stage 6: Figs. 15–18. A-weighted 1/3-octave levels over the train's passing time at the plot
/// speeds (Fig. 15) and the overall level against speed with the fit (Fig. 16), per receiver;
/// the four-wheelset group's overall levels of the total, wheel, rail and slab against speed
/// (Fig. 17) and their band spectra at each plot speed (Fig. 18).
pub(crate) fn noise_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    use crate::study::noise::nodes::{levels, ReceiverLevels, LEVEL_SOURCES};
    let c = &study.config;
    let read = |v: f64, set: usize| -> Option<Vec<ReceiverLevels>> {
        let key = graph.key(&crate::study::ids::PerSpeed::Noise.at(v)).ok()?;
        levels(&store.read(key).ok()?.payload, set).ok()
    };
    let mut files = vec![];
    let speeds: Vec<(f64, [Option<Vec<ReceiverLevels>>; 2])> = c
        .study
        .speeds_kmh
        .iter()
        .map(|v| (*v, [read(*v, 0), read(*v, 1)]))
        .collect();
    let built: Vec<f64> = speeds
        .iter()
        .filter(|s| s.1[0].is_some())
        .map(|s| s.0)
        .collect();
    if built.is_empty() {
        return Ok(files);
    }
    let nr = c.receivers.len();
    let at = |v: f64, set: usize| {
        speeds
            .iter()
            .find(|s| s.0 == v)
            .and_then(|s| s.1[set].as_ref())
    };
    let plot_speeds: Vec<f64> = c
        .noise
        .plot_speeds_kmh
        .iter()
        .copied()
        .filter(|v| built.contains(v))
        .collect();
    let band_curve = |l: &ReceiverLevels, q: usize| -> Vec<(f64, f64)> {
        l.bands_hz
            .iter()
            .zip(&l.bands_dba[q])
            .map(|(f, x)| (*f, *x))
            .collect()
    };
    // Fig. 15: train, total, per receiver.
    let panels: Vec<(String, Vec<Curve>)> = (0..nr)
        .map(|r| {
            let curves = plot_speeds
                .iter()
                .filter_map(|v| at(*v, 0).map(|l| (format!("{v} km/h"), band_curve(&l[r], 0))))
                .collect();
            (format!("{} dB(A)", c.receivers[r].name), curves)
        })
        .collect();
    let refs = linear_panels(&panels);
    files.extend(both(
        out,
        "noise_train_bands",
        "A-weighted 1/3-octave L_Aeq over the train's passing time (Fig. 15)",
        &refs,
        (900, 320 * nr as u32 + 60),
    )?);
    // Fig. 16 and 17: overall levels against speed.
    let overall = |set: usize, r: usize, q: usize| -> Vec<(f64, f64)> {
        built
            .iter()
            .filter_map(|v| at(*v, set).map(|l| (*v, l[r].overall_dba[q])))
            .collect()
    };
    let fit_label = |name: &str, pts: &[(f64, f64)]| -> String {
        if pts.len() < 2 {
            return name.to_string();
        }
        let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
        let (a, _) = rnpipe_noise::levels::fit_log_speed(&x, &y);
        format!("{name} (a = {a:.1})")
    };
    let panels: Vec<(String, Vec<Curve>)> = (0..nr)
        .map(|r| {
            let pts = overall(0, r, 0);
            (
                format!("{} dB(A)", c.receivers[r].name),
                vec![(fit_label("total", &pts), pts)],
            )
        })
        .collect();
    let refs = linear_panels(&panels);
    files.extend(both_x(
        out,
        "noise_train_overall",
        "Overall L_Aeq over the train's passing time against speed, L = a lg V + b (Fig. 16)",
        ("train speed (km/h)", true),
        &refs,
        (900, 300 * nr as u32 + 60),
    )?);
    let panels: Vec<(String, Vec<Curve>)> = (0..nr)
        .map(|r| {
            let curves = (0..4)
                .map(|q| {
                    let pts = overall(1, r, q);
                    (fit_label(LEVEL_SOURCES[q], &pts), pts)
                })
                .collect();
            (format!("{} dB(A)", c.receivers[r].name), curves)
        })
        .collect();
    let refs = linear_panels(&panels);
    files.extend(both_x(
        out,
        "noise_group_overall",
        "Overall L_Aeq over the four-wheelset group's passing time: total, wheel, rail, slab (Fig. 17, Table 2)",
        ("train speed (km/h)", true),
        &refs,
        (900, 320 * nr as u32 + 60),
    )?);
    // Fig. 18 at each plot speed.
    for v in &plot_speeds {
        let Some(l) = at(*v, 1) else { continue };
        let panels: Vec<(String, Vec<Curve>)> = (0..nr)
            .map(|r| {
                let curves = (0..4)
                    .map(|q| (LEVEL_SOURCES[q].to_string(), band_curve(&l[r], q)))
                    .collect();
                (format!("{} dB(A)", c.receivers[r].name), curves)
            })
            .collect();
        let refs = linear_panels(&panels);
        files.extend(both(
            out,
            &format!("noise_group_bands_{}", speed_label(*v)),
            &format!("A-weighted 1/3-octave L_Aeq of the four-wheelset group by source, {v} km/h (Fig. 18)"),
            &refs,
            (900, 320 * nr as u32 + 60),
        )?);
    }
    files.extend(slope_figure(study, &speeds, out)?);
    Ok(files)
}

/// Which bands carry the group's slopes (`noise.slope_bands`): per receiver, each source's
/// band contributions `w̄_b a_b` over the fit speeds, labelled with their sum and the slope.
fn slope_figure(
    study: &LoadedStudy,
    speeds: &[(
        f64,
        [Option<Vec<crate::study::noise::nodes::ReceiverLevels>>; 2],
    )],
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    use crate::study::noise::nodes::LEVEL_SOURCES;
    use rnpipe_noise::levels::{fit_log_speed, slope_contributions};
    let c = &study.config;
    let all: Vec<f64> = speeds.iter().map(|s| s.0).collect();
    let Ok(chosen) = crate::study::noise::export::fit_selection(c).select(&all) else {
        return Ok(vec![]);
    };
    let fit: Vec<(f64, &Vec<_>)> = speeds
        .iter()
        .filter(|s| chosen.contains(&s.0))
        .filter_map(|s| s.1[1].as_ref().map(|l| (s.0, l)))
        .collect();
    if fit.len() < 2 {
        return Ok(vec![]);
    }
    let v: Vec<f64> = fit.iter().map(|x| x.0).collect();
    let bands_hz = &fit[0].1[0].bands_hz;
    let panels: Vec<(String, Vec<Curve>)> = (0..c.receivers.len())
        .map(|r| {
            let curves = (1..4)
                .map(|q| {
                    let bands: Vec<Vec<f64>> = (0..bands_hz.len())
                        .map(|b| fit.iter().map(|x| x.1[r].bands_dba[q][b]).collect())
                        .collect();
                    let parts = slope_contributions(&v, &bands);
                    let sum: f64 = parts.iter().map(|p| p.contribution).sum();
                    let overall: Vec<f64> = fit.iter().map(|x| x.1[r].overall_dba[q]).collect();
                    let a = fit_log_speed(&v, &overall).0;
                    let pts = bands_hz
                        .iter()
                        .zip(&parts)
                        .map(|(f, p)| (*f, p.contribution))
                        .collect();
                    (
                        format!("{} (sum {sum:.1}, a = {a:.1})", LEVEL_SOURCES[q]),
                        pts,
                    )
                })
                .collect();
            (format!("{} dB/decade", c.receivers[r].name), curves)
        })
        .collect();
    let refs = linear_panels(&panels);
    let [lo, hi] = c.noise.fit_range_kmh;
    both(
        out,
        "noise_slope_bands",
        &format!("Which bands carry the group's slopes a ({lo}-{hi} km/h): energy share times band slope"),
        &refs,
        (900, 320 * c.receivers.len() as u32 + 60),
    )
}
