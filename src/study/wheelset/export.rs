//! Stage 1's public tables: `wheelset.receptance`, `wheelset.modes`, `wheelset.surface_velocity`, and the model behind `wheelset.mesh`.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::table::{artifact, speed_arg, st, ExportError, ExportOptions, Table};
use crate::study::{usage_error, LoadedStudy};

/// The reduced wheelset model from the store.
pub fn wheelset_model(
    graph: &Graph,
    store: &Store,
) -> Result<
    (
        rnpipe_wheelset::model::WheelsetModel,
        rnpipe_wheelset::mesh::Mesh,
    ),
    ExportError,
> {
    let a = artifact(graph, store, crate::study::wheelset::nodes::MODEL)?;
    Ok((
        a.payload.bincode("model").map_err(st)?,
        a.payload.bincode("mesh").map_err(st)?,
    ))
}

pub(crate) fn wheelset_receptance_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let c = &study.config;
    let speed = speed_arg(opts)?;
    let id = crate::study::ids::PerSpeed::WheelsetReceptance.at(speed);
    let (f, a11, a21) = if graph.key(&id).is_ok() {
        let a = artifact(graph, store, &id)?;
        let (_, f) = a.payload.f64s("frequency_hz").map_err(st)?;
        let (_, a11) = a.payload.c128s("a11").map_err(st)?;
        let (_, a21) = a.payload.c128s("a21").map_err(st)?;
        (f, a11, a21)
    } else {
        // Any other speed: evaluate the stored model on the same grid (cheap).
        let (model, _) = wheelset_model(graph, store)?;
        let f = rnpipe_numerics::grid::log_grid(
            c.study.frequency_min_hz,
            c.study.frequency_max_hz,
            c.wheelset.receptance_points,
        );
        let spin = speed / 3.6 / c.wheelset.running_radius_m;
        let r = crate::study::wheelset::nodes::receptances(&model, &f, spin)
            .map_err(|e| ExportError::Compute(e.to_string()))?;
        (
            f,
            r.iter().map(|x| x.0).collect(),
            r.iter().map(|x| x.1).collect(),
        )
    };
    let cols = [
        "frequency_hz",
        "a11_re",
        "a11_im",
        "a21_re",
        "a21_im",
        "sym_re",
        "sym_im",
        "anti_re",
        "anti_im",
    ];
    Ok(Table {
        columns: cols.iter().map(|s| s.to_string()).collect(),
        rows: (0..f.len())
            .map(|i| {
                let (s, a) = (a11[i] + a21[i], a11[i] - a21[i]);
                vec![
                    f[i], a11[i].re, a11[i].im, a21[i].re, a21[i].im, s.re, s.im, a.re, a.im,
                ]
            })
            .collect(),
        labels: Default::default(),
    })
}

/// Rows of `wheelset.modes` for one speed (km/h).
pub fn mode_rows(
    model: &rnpipe_wheelset::model::WheelsetModel,
    speed_kmh: f64,
    running_radius_m: f64,
) -> Vec<Vec<f64>> {
    use std::f64::consts::PI;
    let spin = speed_kmh / 3.6 / running_radius_m;
    let mut rows = vec![];
    for o in &model.orders {
        let n = o.order as i32;
        let (lower, upper) = if spin == 0.0 {
            (vec![], vec![])
        } else {
            (
                model.rotating_frequencies(n, spin),
                model.rotating_frequencies(-n, spin),
            )
        };
        let nearest = |list: &[f64], w0: f64| {
            list.iter()
                .copied()
                .min_by(|a, b| (a - w0).abs().total_cmp(&(b - w0).abs()))
                .unwrap_or(w0)
        };
        for (j, l) in o.lambda.iter().enumerate() {
            let w0 = l.sqrt();
            if w0 < 2.0 * PI {
                continue; // rigid-body mode
            }
            let (wm, wp) = if spin == 0.0 {
                (w0, w0)
            } else {
                (nearest(&lower, w0), nearest(&upper, w0))
            };
            let nf = n as f64;
            let e = o.energy_fractions[j];
            rows.push(vec![
                speed_kmh,
                nf,
                j as f64,
                w0 / (2.0 * PI),
                wm / (2.0 * PI),
                wp / (2.0 * PI),
                (wm + nf * spin) / (2.0 * PI),
                (wp - nf * spin) / (2.0 * PI),
                e[0],
                e[1],
                e[2],
            ]);
        }
    }
    rows
}

pub(crate) fn wheelset_modes_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let (model, _) = wheelset_model(graph, store)?;
    let speeds = match opts.speed_kmh {
        Some(_) => vec![speed_arg(opts)?],
        None => crate::study::wheelset::wheelset_speeds(&study.config),
    };
    let cols = [
        "speed_kmh",
        "order",
        "index",
        "f0_hz",
        "f_minus_hz",
        "f_plus_hz",
        "peak_low_hz",
        "peak_high_hz",
        "energy_r",
        "energy_y",
        "energy_theta",
    ];
    Ok(Table {
        columns: cols.iter().map(|s| s.to_string()).collect(),
        rows: speeds
            .iter()
            .flat_map(|v| mode_rows(&model, *v, study.config.wheelset.running_radius_m))
            .collect(),
        labels: Default::default(),
    })
}

pub(crate) fn surface_velocity_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    use std::f64::consts::PI;
    let speed = speed_arg(opts)?;
    let f = opts.frequency_hz.ok_or_else(|| {
        ExportError::Usage(usage_error(
            "--frequency-hz",
            "(missing)",
            "wheelset.surface_velocity needs the frequency, e.g. --frequency-hz 2000",
        ))
    })?;
    if !(f.is_finite() && f > 0.0) {
        return Err(ExportError::Usage(usage_error(
            "--frequency-hz",
            &f.to_string(),
            "must be a positive frequency in Hz",
        )));
    }
    let (model, _) = wheelset_model(graph, store)?;
    let nmax = model.max_order() as i32;
    let orders: Vec<i32> = match opts.order {
        Some(n) if n.abs() <= nmax => vec![n],
        Some(n) => {
            return Err(ExportError::Usage(usage_error(
                "--order",
                &n.to_string(),
                &format!("the model has orders −{nmax}..{nmax}"),
            )))
        }
        None => (-nmax..=nmax).collect(),
    };
    let spin = speed / 3.6 / study.config.wheelset.running_radius_m;
    let two = model.contacts.len() > 1;
    let (ws, wa): (Vec<f64>, Vec<f64>) = if two {
        (vec![1.0, 1.0], vec![1.0, -1.0])
    } else {
        (vec![1.0], vec![1.0])
    };
    let mut rows = vec![];
    for n in orders {
        let velocity = |w: &[f64]| {
            model
                .surface_normal_velocity(n, 2.0 * PI * f, spin, w)
                .map_err(|e| ExportError::Compute(format!("{e} at {f} Hz")))
        };
        let (vs, va) = (velocity(&ws)?, velocity(&wa)?);
        for (i, b) in model.boundary.iter().enumerate() {
            rows.push(vec![
                n as f64,
                b.node as f64,
                b.r,
                b.y,
                b.nr,
                b.ny,
                vs[i].re,
                vs[i].im,
                va[i].re,
                va[i].im,
            ]);
        }
    }
    let cols = [
        "order", "node", "r_m", "y_m", "normal_r", "normal_y", "sym_re", "sym_im", "anti_re",
        "anti_im",
    ];
    Ok(Table {
        columns: cols.iter().map(|s| s.to_string()).collect(),
        rows,
        labels: Default::default(),
    })
}
