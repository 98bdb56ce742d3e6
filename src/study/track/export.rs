//! Stage 2's public tables: `track.receptance`, `track.decay`, `track.slab_modes`.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::loaded::LoadedStudy;
use crate::study::table::usage_error;
use crate::study::table::{artifact, st, ExportError, ExportOptions, LoadingCase, Table};
use crate::study::track;
use num_complex::Complex64 as C64;
use rnpipe_track::moving::receptance_from_coefficients;

/// `track.decay`: `band_hz,decay_db_per_m`.
pub(crate) fn decay_table(graph: &Graph, store: &Store) -> Result<Table, ExportError> {
    let a = artifact(graph, store, track::nodes::DECAY)?;
    let (_, b) = a.payload.f64s("band_hz").map_err(st)?;
    let (_, d) = a.payload.f64s("decay_db_per_m").map_err(st)?;
    Ok(Table {
        columns: vec!["band_hz".into(), "decay_db_per_m".into()],
        rows: b.iter().zip(&d).map(|(x, y)| vec![*x, *y]).collect(),
        labels: Default::default(),
    })
}

/// `track.slab_modes`: `mode,frequency_free_hz,frequency_on_ca_hz`.
pub(crate) fn slab_modes_table(graph: &Graph, store: &Store) -> Result<Table, ExportError> {
    let a = artifact(graph, store, track::nodes::SLAB_MODES)?;
    let (_, f0) = a.payload.f64s("frequency_free_hz").map_err(st)?;
    let (_, f1) = a.payload.f64s("frequency_on_ca_hz").map_err(st)?;
    Ok(Table {
        columns: vec![
            "mode".into(),
            "frequency_free_hz".into(),
            "frequency_on_ca_hz".into(),
        ],
        rows: f0
            .iter()
            .zip(&f1)
            .enumerate()
            .map(|(i, (a, b))| vec![i as f64, *a, *b])
            .collect(),
        labels: Default::default(),
    })
}

pub(crate) fn receptance_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let c = &study.config;
    let speed = opts.speed_kmh.unwrap_or(0.0);
    let weights: [f64; 2] = match opts.loading.unwrap_or(LoadingCase::Sym) {
        LoadingCase::Sym => [1.0, 0.0],
        LoadingCase::Anti => [0.0, 1.0],
        LoadingCase::Single => [0.5, 0.5],
    };
    let at = opts.at.clone().unwrap_or_else(|| "joint".into());
    let x_prime = opts.x_prime.unwrap_or(0.0);
    let d = c.track.fastener_spacing_m;
    let x_named = match at.as_str() {
        "joint" => Some(0.0),
        "fastener" => Some(c.track.first_fastener_m),
        "midspan" => Some(c.track.first_fastener_m + 0.5 * d),
        _ => None,
    };
    let x_load = match x_named {
        Some(x) => x,
        None => at.parse::<f64>().map_err(|_| {
            ExportError::Usage(usage_error(
                "--at",
                &at,
                "must be joint, midspan, fastener or a position in metres",
            ))
        })?,
    };
    let plot_speed = c
        .track
        .numerics
        .plot_speeds_kmh
        .iter()
        .any(|v| (v - speed).abs() < 1e-9);
    let cols = vec![
        "frequency_hz".to_string(),
        "re".to_string(),
        "im".to_string(),
    ];
    // Exact receptances where they were computed.
    if plot_speed && x_named.is_some() && x_prime == 0.0 {
        let a = artifact(
            graph,
            store,
            &crate::study::ids::PerSpeed::PointReceptance.at(speed),
        )?;
        let (_, f) = a.payload.f64s("frequency_hz").map_err(st)?;
        let (shape, q) = a.payload.c128s("receptance").map_err(st)?;
        let names: Vec<String> = a.payload.bincode("position_names").map_err(st)?;
        let p = names
            .iter()
            .position(|n| n == &at)
            .ok_or_else(|| ExportError::Store(format!("position {at} not stored")))?;
        let (np, nf) = (shape[1], shape[2]);
        let rows = (0..nf)
            .map(|i| {
                let v = q[p * nf + i] * weights[0] + q[(np + p) * nf + i] * weights[1];
                vec![f[i], v.re, v.im]
            })
            .collect();
        return Ok(Table {
            columns: cols,
            rows,
            labels: Default::default(),
        });
    }
    let study_speed = c.study.speeds_kmh.iter().any(|v| (v - speed).abs() < 1e-9);
    if !study_speed {
        let mut avail: Vec<String> = c.study.speeds_kmh.iter().map(|v| v.to_string()).collect();
        avail.extend(
            c.track
                .numerics
                .plot_speeds_kmh
                .iter()
                .map(|v| format!("{v} (joint|fastener|midspan, x' = 0)")),
        );
        return Err(ExportError::Usage(usage_error(
            "--speed-kmh",
            &speed.to_string(),
            &format!(
                "not computed in this study; available: {}",
                avail.join(", ")
            ),
        )));
    }
    let a = artifact(
        graph,
        store,
        &crate::study::ids::PerSpeed::TrackReceptance.at(speed),
    )?;
    let (_, f) = a.payload.f64s("frequency_hz").map_err(st)?;
    let (_, xs) = a.payload.f64s("x_prime_m").map_err(st)?;
    let (shape, q) = a.payload.c128s("q_tilde").map_err(st)?;
    let k = xs
        .iter()
        .position(|x| (x - x_prime).abs() < 1e-6)
        .ok_or_else(|| {
            ExportError::Usage(usage_error(
                "--x-prime",
                &x_prime.to_string(),
                &format!("not stored; available: {xs:?}"),
            ))
        })?;
    let (nf, nx, nj) = (shape[1], shape[2], shape[3]);
    let l = c.track.bay_length_m;
    let rows = (0..nf)
        .map(|i| {
            let mut v = C64::new(0.0, 0.0);
            for (li, w) in weights.iter().enumerate() {
                if *w != 0.0 {
                    let off = ((li * nf + i) * nx + k) * nj;
                    v += receptance_from_coefficients(&q[off..off + nj], x_prime, x_load, l) * *w;
                }
            }
            vec![f[i], v.re, v.im]
        })
        .collect();
    Ok(Table {
        columns: cols,
        rows,
        labels: Default::default(),
    })
}
