//! Stage 2's figures: the rail's point receptance (Fig. 9's rail curve) and the decay rate.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::chart::both;
use crate::study::chart::FigureError;
use crate::study::loaded::LoadedStudy;
use crate::study::track;
use std::path::{Path, PathBuf};

/// Stage 2: the rail's point receptance at the plot speeds (Fig. 9's rail curve) and the track
/// decay rate.
pub(crate) fn track_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut files = vec![];
    let mut mag = vec![];
    let mut phase = vec![];
    for v in &study.config.track.numerics.plot_speeds_kmh {
        let id = crate::study::ids::PerSpeed::PointReceptance.at(*v);
        let Ok(key) = graph.key(&id) else { continue };
        let Ok(a) = store.read(key) else { continue };
        let (Ok((_, f)), Ok((shape, q))) = (
            a.payload.f64s("frequency_hz"),
            a.payload.c128s("receptance"),
        ) else {
            continue;
        };
        let nf = shape[2];
        // Symmetric loading, load above the joint (position 0) at t = 0, as in Fig. 9.
        let label = if *v == 0.0 {
            "stationary load".to_string()
        } else {
            format!("load moving at {v} km/h")
        };
        mag.push((
            label.clone(),
            (0..nf)
                .map(|i| (f[i], 20.0 * (q[i].norm() / 1e-9).log10()))
                .collect(),
        ));
        phase.push((
            label,
            (0..nf).map(|i| (f[i], q[i].arg().to_degrees())).collect(),
        ));
    }
    if !mag.is_empty() {
        let panels = [
            ("receptance (dB re 1e-9 m/N)", false, mag),
            ("phase (degrees)", false, phase),
        ];
        files.extend(both(
            out,
            "track_point_receptance",
            "Rail receptance, symmetric loading, load above a slab joint at t = 0",
            &panels,
            (900, 900),
        )?);
    }
    if let Ok(key) = graph.key(track::nodes::DECAY) {
        if let Ok(a) = store.read(key) {
            if let (Ok((_, b)), Ok((_, d))) =
                (a.payload.f64s("band_hz"), a.payload.f64s("decay_db_per_m"))
            {
                let curve = vec![(
                    "EN 15461 from transfer receptances".to_string(),
                    b.iter().zip(&d).map(|(x, y)| (*x, *y)).collect(),
                )];
                files.extend(both(
                    out,
                    "track_decay",
                    "Vertical track decay rate (single rail excited)",
                    &[("decay rate (dB/m)", true, curve)],
                    (900, 500),
                )?);
            }
        }
    }
    Ok(files)
}
