//! Stage 5's public tables: `track.rstf`, `track.sstf`.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::loaded::LoadedStudy;
use crate::study::table::usage_error;
use crate::study::table::{artifact, st, ExportError, ExportOptions, RailChoice, Table};

pub(crate) fn transfer_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    name: &str,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    use crate::study::track_radiation::nodes::{Tables, RSTF};
    let c = &study.config;
    let function = if name == RSTF {
        if opts.order.is_some() {
            return Err(ExportError::Usage(usage_error("--order", &format!("{:?}", opts.order), "track.rstf has one shape function per rail: choose the rail with --rail right|left")));
        }
        match opts.rail.unwrap_or(RailChoice::Right) {
            RailChoice::Right => 0,
            RailChoice::Left => 1,
        }
    } else {
        if let Some(r) = opts.rail {
            return Err(ExportError::Usage(usage_error(
                "--rail",
                &format!("{r:?}").to_lowercase(),
                "only for track.rstf",
            )));
        }
        let n = c.track.numerics.ritz_across as i32;
        match opts.order.unwrap_or(0) {
            j if (0..n).contains(&j) => j as usize,
            j => {
                return Err(ExportError::Usage(usage_error(
                    "--order",
                    &j.to_string(),
                    &format!(
                        "the slab's lateral functions are 0..{} (track.numerics.ritz_across = {n})",
                        n - 1
                    ),
                )))
            }
        }
    };
    let a = artifact(graph, store, name)?;
    let t = Tables::read(&a).map_err(st)?;
    let (rho0, c0) = (c.air.density_kg_per_m3, c.air.sound_speed_m_per_s);
    let (freqs, dbeta): (Vec<f64>, f64) = match opts.frequency_hz {
        Some(f) => {
            let top =
                crate::study::track_radiation::graph::k0_max(c) * c0 / (2.0 * std::f64::consts::PI);
            if !(f > 0.0 && f <= top) {
                return Err(ExportError::Usage(usage_error(
                    "--frequency-hz",
                    &f.to_string(),
                    &format!("must lie in (0, {top:.0}] Hz (the tables' range)"),
                )));
            }
            (vec![f], c.radiation.receiver_step_per_m)
        }
        None => (
            rnpipe_numerics::bands::bands_between(
                c.study.frequency_min_hz,
                c.study.frequency_max_hz,
            )
            .iter()
            .map(|b| b.nominal_hz)
            .collect(),
            0.25,
        ),
    };
    let kmax = c.radiation.evanescent_kappa_max_per_m;
    let mut rows = vec![];
    for f in &freqs {
        let k0 = 2.0 * std::f64::consts::PI * f / c0;
        let bmax = (k0 * k0 + kmax * kmax).sqrt();
        let nb = (bmax / dbeta).floor() as usize;
        for i in 0..=nb {
            let beta = i as f64 * dbeta;
            for (r, tables) in t.tables.iter().enumerate() {
                let p = tables[function]
                    .pressure(*f, beta, c0, rho0)
                    .map_err(|e| st(format!("{e:?}")))?;
                rows.push(vec![*f, beta, r as f64, p.re, p.im]);
            }
        }
    }
    let names = t.receivers.iter().map(|r| r.name.clone()).collect();
    Ok(Table {
        columns: ["frequency_hz", "beta_per_m", "receiver", "re", "im"]
            .map(String::from)
            .to_vec(),
        rows,
        labels: Default::default(),
    }
    .with_labels("receiver", names))
}
