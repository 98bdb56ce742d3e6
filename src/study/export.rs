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
//!   travelling wave's vertical velocity amplitude, Eqs. 22 and 24), `receiver` its name in
//!   `[[receivers]]`; the rail with `--rail right|left` (right: the near rail, the paper's), the
//!   slab's lateral function Φ_j with `--order j` (default 0). On the 1/3-octave centres and
//!   β from 0 to √(k₀² + κ_max²) in 0.25 rad/m steps, or with `--frequency-hz` one frequency on
//!   the receiver tables' β step. Both are even in β.
//! - `wheel.power`: `frequency_hz,power_w,radiation_efficiency` (W per N² of contact force: one
//!   wheel, half the wheelset), with `--speed-kmh` (a study speed), `--loading sym|anti` and
//!   `--order n` (signed; the contact-frame order n alone, whose efficiency column is then the
//!   total's), at the speed's force harmonics.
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
//!   A-weighted 1/3-octave band levels L_Aeq,T at each receiver (by name) and
//!   study speed (or `--speed-kmh`), over the passing time of `--group train|group` (default
//!   `noise.passby`); total = wheel + track (rail and slab coherently).
//! - `noise.overall`: `receiver,speed_kmh,total_dba,wheel_dba,rail_dba,slab_dba` (L_Aeq over the
//!   passing time of the whole pass-by's energy, as the paper), then from the time history
//!   `<source>_lpafmax_dba`, `<source>_lpaeq_tp_dba` and `<source>_tel_dba` for each source
//!   (ISO 3095:2013: the maximum F-weighted level, the equivalent level over the pass-by time Tp
//!   from the front to the end passing the receiver, and the transit exposure level, the
//!   history's energy over Tp).
//! - `noise.history`: `time_s,total_dba,wheel_dba,rail_dba,slab_dba`: the F-weighted L_pAF(t)
//!   at `--receiver NAME` (default the first) and `--speed-kmh` (a study speed), for `--group`;
//!   t = 0 when the front passes the receiver.
//! - `noise.history_bands`: `time_s,band_hz,total_dba`: the A-weighted 1/3-octave band levels
//!   of the total (mean square over one time step, no time weighting) at every time: the band
//!   spectrum at any instant.
//! - `noise.fit`: `receiver,source,a,b`: `L = a lg V + b` (V in km/h) by least squares over the
//!   study speeds in `noise.fit_range_kmh` (Table 2: 200–400) or those of `--speeds LIST|LO..HI`;
//!   source `total`, `wheel`, `rail` or `slab`.
//! - `noise.slope_bands`: `receiver,source,band_hz,share,band_slope,contribution`: which bands
//!   carry each slope of `noise.fit` (same speeds): the band's mean energy share w̄ over the
//!   speeds, its own slope a_b and w̄ a_b, whose sum over the bands is the source's slope to
//!   first order (`rnpipe_noise::levels::slope_contributions`).

pub use super::table::{ExportError, ExportOptions, LoadingCase, RailChoice, Table};
use super::{public_tables, usage_error, LoadedStudy};
use crate::runner::Graph;
use crate::store::Store;

/// Names of the public tables, in the order of [`super::STAGES`].
pub fn public_names() -> Vec<&'static str> {
    public_tables().map(|t| t.name).collect()
}

/// The unit of each of `columns` of public table `name`, from its layout (`X_im` and `im`
/// have the unit of `X_re` and `re`); "" where the layout names none (names, or a table not
/// public).
pub fn column_units(name: &str, columns: &[String]) -> Vec<String> {
    let layout = public_tables().find(|t| t.name == name).map(|t| t.layout);
    columns
        .iter()
        .map(|c| {
            let Some(l) = layout else {
                return String::new();
            };
            let key = match c.strip_suffix("_im") {
                Some(x) => format!("{x}_re"),
                None if c == "im" => "re".to_string(),
                None => c.clone(),
            };
            l.column(&key)
                .or_else(|| l.column(c))
                .map_or(String::new(), |col| col.unit.to_string())
        })
        .collect()
}

/// Build the public table `name`.
pub fn table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    name: &str,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    match public_tables().find(|t| t.name == name) {
        Some(t) => {
            if let Some(f) = opts.given().into_iter().find(|f| !t.options.contains(f)) {
                let takes: Vec<&str> = t.options.iter().map(|f| f.flag()).collect();
                return Err(ExportError::Usage(usage_error(
                    f.flag(),
                    name,
                    &format!(
                        "is not an option of {name} (it takes {})",
                        if takes.is_empty() { "none".to_string() } else { takes.join(", ") }
                    ),
                )));
            }
            (t.build)(study, graph, store, name, opts)
        }
        None => Err(ExportError::Usage(usage_error(
            "NODE",
            name,
            &format!(
                "no public table of that name; public tables: {}; any node's raw arrays: --array NAME",
                public_names().join(", ")
            ),
        ))),
    }
}
