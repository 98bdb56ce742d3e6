//! Stage 1's public tables: `wheelset.receptance`, `wheelset.modes`, `wheelset.surface_velocity`, and the model behind `wheelset.mesh`.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::loaded::LoadedStudy;
use crate::study::table::usage_error;
use crate::study::table::{artifact, speed_arg, st, ExportError, ExportOptions, Table};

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
        let wheelset = rnpipe_wheelset::spinning::SpinningWheelset::new(&model, spin);
        let r = crate::study::wheelset::nodes::receptances(&wheelset, &f)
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

/// Rows of `wheelset.modes` at each speed (km/h), speed by speed: per order n ≥ 0 and elastic
/// mode j, its frequency at rest, its rotating-frame branches of orders −n and +n followed in spin
/// ([`rnpipe_wheelset::branches::follow`]; `f_minus` is the branch of +n, lowered by the spin for
/// a forward wave) and the contact-frame peaks `ω⁻ + nΩ`, `ω⁺ − nΩ`. A mode whose branch has
/// no real root at a speed has no row there.
pub fn mode_rows(
    model: &rnpipe_wheelset::model::WheelsetModel,
    speeds_kmh: &[f64],
    running_radius_m: f64,
) -> Vec<Vec<f64>> {
    use rayon::prelude::*;
    use rnpipe_wheelset::branches::follow;
    use std::f64::consts::PI;
    let spins: Vec<f64> = speeds_kmh
        .iter()
        .map(|v| v / 3.6 / running_radius_m)
        .collect();
    // per order: (branches of +n, branches of −n), each [mode][speed].
    let branches: Vec<_> = model
        .orders
        .par_iter()
        .map(|o| {
            let n = o.order as i32;
            (follow(model, n, &spins), follow(model, -n, &spins))
        })
        .collect();
    let mut rows = vec![];
    for (i, (v, spin)) in speeds_kmh.iter().zip(&spins).enumerate() {
        for (o, (lower, upper)) in model.orders.iter().zip(&branches) {
            let nf = o.order as f64;
            for (j, l) in o.lambda.iter().enumerate() {
                let w0 = l.sqrt();
                if w0 < 2.0 * PI {
                    continue; // rigid-body mode
                }
                let (Some(wm), Some(wp)) = (lower[j][i], upper[j][i]) else {
                    continue;
                };
                let e = o.energy_fractions[j];
                rows.push(vec![
                    *v,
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
        None => crate::study::wheelset::graph::wheelset_speeds(&study.config),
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
        rows: mode_rows(&model, &speeds, study.config.wheelset.running_radius_m),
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
    // The modal basis holds the modes to the highest source frequency of the study (times the
    // cutoff factor); above it the velocity would be a truncated sum.
    let f_reach = crate::study::frequencies::source_max_all_hz(&study.config);
    if f > f_reach {
        return Err(ExportError::Usage(usage_error(
            "--frequency-hz",
            &f.to_string(),
            &format!(
                "is above the wheelset model's range: its modes reach the study's highest source frequency, {f_reach:.0} Hz (raise study.frequency_max_hz to go further)"
            ),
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

#[cfg(test)]
mod tests {
    use super::mode_rows;
    use rnpipe_wheelset::axisym::Material;
    use rnpipe_wheelset::mesh::rectangle;
    use rnpipe_wheelset::model::{build, Body, LossFactors, MaxOrder, Reduction};

    /// A ring of square section, running radius 0.51 m: its order-2 in-plane (51.0 Hz) and
    /// out-of-plane (48.5 Hz) modes swap order in the rotating frame by 72 km/h. Each keeps its
    /// own row: the lower branches of the two are distinct, the in-plane one now the lower.
    #[test]
    fn close_modes_keep_their_rows() {
        let (rm, t) = (0.5, 0.02);
        let mesh = rectangle([rm - 0.5 * t, rm + 0.5 * t], [-0.5 * t, 0.5 * t], 2, 2);
        let (contact, _) = mesh.nearest_node(rm + 0.5 * t, 0.0);
        let body = Body {
            mesh,
            material: Material {
                youngs_modulus: 2.1e11,
                poisson_ratio: 0.3,
                density: 7850.0,
            },
            contacts: vec![contact],
            clamped: vec![],
        };
        let reduction = Reduction {
            f_max_hz: 500.0,
            mode_cutoff_factor: 2.0,
            max_order: MaxOrder::Fixed(2),
            max_spin: 0.0,
            prestress: true,
            residual_flexibility: false,
            loss: LossFactors {
                order0: 0.002,
                order1: 0.02,
                other: 0.0008,
            },
        };
        let model = build(&body, &reduction).unwrap();
        let rows = mode_rows(&model, &[0.0, 72.0], rm + 0.5 * t);
        // Order 2, modes below 60 Hz: at rest the out-of-plane one is lower.
        let pick = |v: f64| -> Vec<(f64, f64)> {
            rows.iter()
                .filter(|r| r[0] == v && r[1] == 2.0 && r[3] < 60.0)
                .map(|r| (r[3], r[4]))
                .collect()
        };
        let (rest, moving) = (pick(0.0), pick(72.0));
        assert_eq!(rest.len(), 2, "{rest:?}");
        assert_eq!(moving.len(), 2, "{moving:?}");
        let (op, ip) = (moving[0], moving[1]);
        assert!(op.0 < ip.0, "rows in mode order: {moving:?}");
        assert!(
            ip.1 < op.1 - 2.0,
            "the in-plane branch has crossed below: {moving:?}"
        );
        assert!(
            (op.1 / op.0 - 1.0).abs() < 0.05 && ip.1 < ip.0 - 3.0,
            "{moving:?}"
        );
    }
}
