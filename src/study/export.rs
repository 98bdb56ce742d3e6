//! Public tables (`rnpipe export`): the node names and columns each stage issue makes public.
//!
//! - `track.receptance`: `frequency_hz,re,im` (m/N), with `--speed-kmh` (0 = stationary),
//!   `--loading sym|anti|single`, `--at joint|midspan|fastener|<metres>` (load position at
//!   t = 0) and `--x-prime` (transfer receptance at x' ahead of the load).
//! - `track.decay`: `band_hz,decay_db_per_m`.
//! - `track.slab_modes`: `mode,frequency_free_hz,frequency_on_ca_hz`.
//! - `forces`: `frequency_hz,wheelset,re,im,abs` (N; dynamic compressive contact force at
//!   `(σ + n/N) f_sp`, f ≥ 0; the negative frequencies are the conjugates), with `--speed-kmh`,
//!   `--loading sym|anti` and `--group single|group|lead|block|train|extraN`; `wheelset` is the
//!   position (m) at t = 0.
//! - `track.rstf`, `track.sstf`: `frequency_hz,beta_per_m,receiver,re,im` (Pa per m/s of the
//!   travelling wave's vertical velocity amplitude, Eqs. 22 and 24), `receiver` the index in
//!   `[[receivers]]`; the rail with `--rail right|left` (right: the near rail, the paper's), the
//!   slab's lateral function Φ_j with `--order j` (default 0). On the 1/3-octave centres and
//!   β from 0 to √(k₀² + κ_max²) in 0.25 rad/m steps, or with `--frequency-hz` one frequency on
//!   the receiver tables' β step. Both are even in β.
//! - `wheel.power`: `frequency_hz,power_w,radiation_efficiency` (W per N² of contact force: one
//!   wheel, half the wheelset), with `--speed-kmh` (a study speed), `--loading sym|anti` and
//!   `--order n` (signed; the contact-frame order n alone, whose efficiency column is then the
//!   total's).
//! - `wheelset.receptance`: `frequency_hz,a11_re,a11_im,a21_re,a21_im,sym_re,sym_im,anti_re,
//!   anti_im` (m/N; right-wheel force, vertical at the contacts; sym = a11 + a21, anti = a11 −
//!   a21), with `--speed-kmh` (0 = not rotating).
//! - `wheelset.modes`: `speed_kmh,order,index,f0_hz,f_minus_hz,f_plus_hz,peak_low_hz,
//!   peak_high_hz,energy_r,energy_y,energy_theta`: non-rotating natural frequency per order n ≥ 0,
//!   the rotating-frame pair ω⁻ (order +n) and ω⁺ (order −n), and the contact-frame peaks
//!   ω⁻ + nΩ and ω⁺ − nΩ (Section III.B); kinetic-energy fractions give the mode type. Rigid-body
//!   modes are left out. Every study speed (and 0), or `--speed-kmh`.
//! - `wheelset.surface_velocity`: `order,node,r_m,y_m,normal_r,normal_y,sym_re,sym_im,anti_re,
//!   anti_im`: outward normal velocity (m/s per N) on the boundary of the cross-section, order by
//!   order (`v(θ) = Σ_n v_n e^{in(θ − θ_c)}`), for unit symmetric or antisymmetric contact
//!   forces, with `--speed-kmh`, `--frequency-hz` and optionally `--order`.
//! - `noise.bands`: `receiver,speed_kmh,band_hz,total_dba,wheel_dba,rail_dba,slab_dba`: the
//!   A-weighted 1/3-octave band levels L_Aeq,T at each receiver (index in `[[receivers]]`) and
//!   study speed (or `--speed-kmh`), over the passing time of `--group train|group` (default
//!   `noise.passby`); total = wheel + track (rail and slab coherently).
//! - `noise.overall`: `receiver,speed_kmh,total_dba,wheel_dba,rail_dba,slab_dba`.
//! - `noise.fit`: `receiver,source,a,b`: `L = a lg V + b` (V in km/h) over the study speeds by
//!   least squares (Table 2); source 0 total, 1 wheel, 2 rail, 3 slab.

use super::table::{artifact, st};
pub use super::table::{ExportError, ExportOptions, LoadingCase, RailChoice, Table};
use super::{track_stages, usage_error, LoadedStudy};
use crate::runner::Graph;
use crate::store::Store;
use num_complex::Complex64 as C64;
use rnpipe_track::moving::receptance_from_coefficients;

/// Names of the public tables.
pub const PUBLIC: [&str; 13] = [
    "noise.bands",
    "noise.overall",
    "noise.fit",
    "forces",
    "wheel.power",
    "track.rstf",
    "track.sstf",
    "track.receptance",
    "track.decay",
    "track.slab_modes",
    "wheelset.receptance",
    "wheelset.modes",
    "wheelset.surface_velocity",
];

/// Build the public table `name`.
pub fn table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    name: &str,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    match name {
        "track.decay" => {
            let a = artifact(graph, store, track_stages::DECAY)?;
            let (_, b) = a.payload.f64s("band_hz").map_err(st)?;
            let (_, d) = a.payload.f64s("decay_db_per_m").map_err(st)?;
            Ok(Table { columns: vec!["band_hz".into(), "decay_db_per_m".into()], rows: b.iter().zip(&d).map(|(x, y)| vec![*x, *y]).collect() })
        }
        "track.slab_modes" => {
            let a = artifact(graph, store, track_stages::SLAB_MODES)?;
            let (_, f0) = a.payload.f64s("frequency_free_hz").map_err(st)?;
            let (_, f1) = a.payload.f64s("frequency_on_ca_hz").map_err(st)?;
            Ok(Table {
                columns: vec!["mode".into(), "frequency_free_hz".into(), "frequency_on_ca_hz".into()],
                rows: f0.iter().zip(&f1).enumerate().map(|(i, (a, b))| vec![i as f64, *a, *b]).collect(),
            })
        }
        "track.receptance" => receptance_table(study, graph, store, opts),
        "wheelset.receptance" => wheelset_receptance_table(study, graph, store, opts),
        "forces" => forces_table(study, graph, store, opts),
        "track.rstf" | "track.sstf" => transfer_table(study, graph, store, name, opts),
        "wheel.power" => wheel_power_table(study, graph, store, opts),
        "noise.bands" | "noise.overall" | "noise.fit" => noise_table(study, graph, store, name, opts),
        "wheelset.modes" => wheelset_modes_table(study, graph, store, opts),
        "wheelset.surface_velocity" => surface_velocity_table(study, graph, store, opts),
        other => Err(ExportError::Usage(usage_error("NODE", other, &format!("no public table of that name; public tables: {}; any node's raw arrays: --array NAME", PUBLIC.join(", "))))),
    }
}

fn receptance_table(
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
            &super::ids::PerSpeed::PointReceptance.at(speed),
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
        &super::ids::PerSpeed::TrackReceptance.at(speed),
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
    })
}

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
    let a = artifact(graph, store, super::wheelset_stages::MODEL)?;
    Ok((
        a.payload.bincode("model").map_err(st)?,
        a.payload.bincode("mesh").map_err(st)?,
    ))
}

fn speed_arg(opts: &ExportOptions) -> Result<f64, ExportError> {
    let v = opts.speed_kmh.unwrap_or(0.0);
    if !(v.is_finite() && (0.0..=600.0).contains(&v)) {
        return Err(ExportError::Usage(usage_error(
            "--speed-kmh",
            &v.to_string(),
            "must lie in [0, 600] km/h",
        )));
    }
    Ok(v)
}

fn wheelset_receptance_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let c = &study.config;
    let speed = speed_arg(opts)?;
    let id = super::ids::PerSpeed::WheelsetReceptance.at(speed);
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
        let r = super::wheelset_stages::receptances(&model, &f, spin)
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

fn wheelset_modes_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let (model, _) = wheelset_model(graph, store)?;
    let speeds = match opts.speed_kmh {
        Some(_) => vec![speed_arg(opts)?],
        None => super::wheelset_speeds(&study.config),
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
    })
}

fn surface_velocity_table(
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
    })
}

fn forces_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let c = &study.config;
    let speed = study_speed(study, opts, "forces are")?;
    let li = loading_index(opts)?;
    let g = opts.group.clone().unwrap_or_else(|| "single".into());
    let n_groups = super::force_groups(c).len();
    let known = g == "train" || (0..n_groups).any(|i| super::force_stages::group_name(i) == g);
    if !known {
        return Err(ExportError::Usage(usage_error(
            "--group",
            &g,
            "must be single, group (the four wheelsets of two bogies), lead (the leading bogie), block (wheelsets 3-6), train (every wheelset) or extraN",
        )));
    }
    let a = artifact(graph, store, &super::ids::PerSpeed::Forces.at(speed))?;
    let (_, f) = a.payload.f64s("frequency_hz").map_err(st)?;
    let (shape, v) = a.payload.c128s(&format!("forces_{g}")).map_err(st)?;
    let (_, pos) = a.payload.f64s(&format!("positions_{g}")).map_err(st)?;
    let (nw, nf) = (shape[1], shape[2]);
    let mut rows = vec![];
    for w in 0..nw {
        for i in 0..nf {
            let x = v[(li * nw + w) * nf + i];
            rows.push(vec![f[i], pos[w], x.re, x.im, x.norm()]);
        }
    }
    Ok(Table {
        columns: ["frequency_hz", "wheelset", "re", "im", "abs"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows,
    })
}

fn transfer_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    name: &str,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    use super::radiation_stages::{Tables, RSTF};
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
            let top = super::k0_max(c) * c0 / (2.0 * std::f64::consts::PI);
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
    Ok(Table {
        columns: ["frequency_hz", "beta_per_m", "receiver", "re", "im"]
            .map(String::from)
            .to_vec(),
        rows,
    })
}

fn wheel_power_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let speed = study_speed(study, opts, "the wheel power is")?;
    let li = loading_index(opts)?;
    let a = artifact(graph, store, &super::ids::PerSpeed::WheelPower.at(speed))?;
    let (_, f) = a.payload.f64s("frequency_hz").map_err(st)?;
    let nf = f.len();
    let (_, sigma) = a.payload.f64s("radiation_efficiency").map_err(st)?;
    let power: Vec<f64> = match opts.order {
        None => a.payload.f64s("power_w").map_err(st)?.1[li * nf..(li + 1) * nf].to_vec(),
        Some(n) => {
            let (shape, per) = a.payload.f64s("power_order_w").map_err(st)?;
            let nord = shape[1];
            let nmax = (nord / 2) as i32;
            if n.abs() > nmax {
                return Err(ExportError::Usage(usage_error(
                    "--order",
                    &n.to_string(),
                    &format!("the wheelset model has orders -{nmax}..{nmax}"),
                )));
            }
            let k = (n + nmax) as usize;
            per[(li * nord + k) * nf..(li * nord + k + 1) * nf].to_vec()
        }
    };
    Ok(Table {
        columns: ["frequency_hz", "power_w", "radiation_efficiency"]
            .map(String::from)
            .to_vec(),
        rows: (0..nf)
            .map(|i| vec![f[i], power[i], sigma[li * nf + i]])
            .collect(),
    })
}

/// `--speed-kmh` (default: the first study speed), which must be a study speed.
fn study_speed(study: &LoadedStudy, opts: &ExportOptions, what: &str) -> Result<f64, ExportError> {
    let speeds = &study.config.study.speeds_kmh;
    let speed = opts.speed_kmh.unwrap_or(speeds[0]);
    if speeds.iter().any(|v| (v - speed).abs() < 1e-9) {
        Ok(speed)
    } else {
        Err(ExportError::Usage(usage_error(
            "--speed-kmh",
            &speed.to_string(),
            &format!("{what} computed at the study speeds: {speeds:?}"),
        )))
    }
}

/// `--loading sym|anti` (default sym) as 0 or 1.
fn loading_index(opts: &ExportOptions) -> Result<usize, ExportError> {
    match opts.loading.unwrap_or(LoadingCase::Sym) {
        LoadingCase::Sym => Ok(0),
        LoadingCase::Anti => Ok(1),
        LoadingCase::Single => Err(ExportError::Usage(usage_error(
            "--loading",
            "single",
            "must be sym or anti (single is for track.receptance)",
        ))),
    }
}

/// `--group train|group` of the noise tables (default `noise.passby`) as the set index.
pub fn passby_set(study: &LoadedStudy, opts: &ExportOptions) -> Result<usize, ExportError> {
    let g = opts
        .group
        .clone()
        .unwrap_or_else(|| study.config.noise.passby.name().to_string());
    super::noise_stages::SETS
        .iter()
        .position(|s| *s == g)
        .ok_or_else(|| {
            ExportError::Usage(usage_error(
                "--group",
                &g,
                "the noise tables' pass-by is train (the whole train, train.length_m / V) or group (the four wheelsets of train.group_positions_m)",
            ))
        })
}

/// Levels at every study speed (or `--speed-kmh`): `(speed_kmh, levels per receiver)`.
pub fn noise_levels(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
    set: usize,
) -> Result<Vec<(f64, Vec<super::noise_stages::ReceiverLevels>)>, ExportError> {
    let speeds = match opts.speed_kmh {
        Some(_) => vec![study_speed(study, opts, "noise is")?],
        None => study.config.study.speeds_kmh.clone(),
    };
    speeds
        .iter()
        .map(|v| {
            let a = artifact(graph, store, &super::ids::PerSpeed::Noise.at(*v))?;
            Ok((
                *v,
                super::noise_stages::levels(&a.payload, set).map_err(st)?,
            ))
        })
        .collect()
}

fn noise_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    name: &str,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let set = passby_set(study, opts)?;
    let all = noise_levels(study, graph, store, opts, set)?;
    let cols = |c: &[&str]| c.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut rows = vec![];
    match name {
        "noise.bands" => {
            for (v, recs) in &all {
                for (r, l) in recs.iter().enumerate() {
                    for (b, f) in l.bands_hz.iter().enumerate() {
                        let mut row = vec![r as f64, *v, *f];
                        row.extend(l.bands_dba.iter().map(|x| x[b]));
                        rows.push(row);
                    }
                }
            }
            Ok(Table {
                columns: cols(&[
                    "receiver",
                    "speed_kmh",
                    "band_hz",
                    "total_dba",
                    "wheel_dba",
                    "rail_dba",
                    "slab_dba",
                ]),
                rows,
            })
        }
        "noise.overall" => {
            for (v, recs) in &all {
                for (r, l) in recs.iter().enumerate() {
                    let mut row = vec![r as f64, *v];
                    row.extend(l.overall_dba);
                    rows.push(row);
                }
            }
            Ok(Table {
                columns: cols(&[
                    "receiver",
                    "speed_kmh",
                    "total_dba",
                    "wheel_dba",
                    "rail_dba",
                    "slab_dba",
                ]),
                rows,
            })
        }
        _ => {
            if all.len() < 2 {
                return Err(ExportError::Usage(usage_error(
                    "study.speeds_kmh",
                    &format!("{:?}", study.config.study.speeds_kmh),
                    "noise.fit needs at least two speeds (and no --speed-kmh)",
                )));
            }
            let speeds: Vec<f64> = all.iter().map(|x| x.0).collect();
            for r in 0..all[0].1.len() {
                for q in 0..4 {
                    let l: Vec<f64> = all.iter().map(|x| x.1[r].overall_dba[q]).collect();
                    let (a, b) = rnpipe_noise::levels::fit_log_speed(&speeds, &l);
                    rows.push(vec![r as f64, q as f64, a, b]);
                }
            }
            Ok(Table {
                columns: cols(&["receiver", "source", "a", "b"]),
                rows,
            })
        }
    }
}
