//! The report's "Differences from the paper": the physical hypotheses for the gaps between the
//! study's Table 2 and the paper's, each a study of its own (`--set` changes on this one, built
//! by `rnpipe sweep --differences`), and the section that compares their slopes.
//!
//! A hypothesis changes what the paper leaves open or what a model choice fixes; none moves a
//! default. The section reads the studies' artifacts from the store and says which are missing.

use super::config::StudyConfig;
use super::noise::export::noise_levels;
use super::noise::fit::{fit_slopes, fit_sweep, paper_slopes, Sweep};
use super::noise::ranking;
use super::table::ExportOptions;
use crate::runner::Graph;
use crate::store::Store;
use crate::study::loaded::LoadedStudy;
use std::fmt::Write as _;
use std::path::Path;

/// One documented hypothesis: what it changes and on what physical ground.
#[derive(Clone, Copy, Debug)]
pub struct Hypothesis {
    /// Short name (the row of the table).
    pub id: &'static str,
    /// The overrides.
    pub change: Change,
    /// The question it answers and why the change is physical.
    pub basis: &'static str,
}

/// What a hypothesis overrides.
#[derive(Clone, Copy, Debug)]
pub enum Change {
    /// Fixed overrides (`KEY=VALUE` in TOML syntax).
    Sets(&'static [&'static str]),
}

impl Hypothesis {
    /// Its overrides.
    pub fn sets(&self) -> Vec<String> {
        match self.change {
            Change::Sets(s) => s.iter().map(|x| x.to_string()).collect(),
        }
    }
}

/// The id of the diagnostic with a roughness of one level at every wavelength.
pub const FLAT_ROUGHNESS: &str = "roughness of one level (diagnostic)";

/// The hypotheses, in the order the report lists them.
pub const HYPOTHESES: [Hypothesis; 13] = [
    Hypothesis {
        id: "slab damping 0.02",
        change: Change::Sets(&["track.slab_loss_factor=0.02"]),
        basis: "Table 1 gives no loss factor for the slab itself (the default is 0, the CA layer's 0.1 damps it); concrete's is typically 0.01-0.03. Does the slab's own damping lower its slope?",
    },
    Hypothesis {
        id: "slab modes to 3 kHz",
        change: Change::Sets(&["track.numerics.slab_mode_max_hz=3000.0"]),
        basis: "Slab modes above 1 kHz enter quasi-statically (residual flexibility). Is the slab's level carried by that cut-off and its residual rather than by the modes?",
    },
    Hypothesis {
        id: "wheel over a rigid ground",
        change: Change::Sets(&["wheel_radiation.ground=\"image\""]),
        basis: "The paper neglects the ground image of the wheel above about 150 Hz; its interference at the monopole's height (the wheel centre) changes the low-frequency power the wheel radiates.",
    },
    Hypothesis {
        id: "wheel by radiation efficiencies",
        change: Change::Sets(&["wheel_radiation.model=\"efficiency\""]),
        basis: "The wheelset's low-frequency radiation (rigid-body and axle modes, which dominate 50-500 Hz at 25 m in the paper) by the TWINS-style per-mode efficiencies instead of the axisymmetric BEM.",
    },
    Hypothesis {
        id: "wheel as monopole and axle dipole",
        change: Change::Sets(&["noise.wheel_source=\"monopole_dipole\""]),
        basis: "The paper hears each wheel as a monopole \"for simplicity\" and names TWINS's alternative (Section II.D): the axial-type modes radiate as a dipole along the axle, whose intensity is 3 cos²θ times the monopole's, θ from the axle. In free field a pass-by hears 3/2 cos²ε of the monopole's exposure from the same power, ε the receiver's elevation seen from the axle (+1.7 dB at 25 m, +0.9 dB at 7.5 m, 3.5 m above the rail); over the slab the image's interference, weighted differently along the track (the dipole's exposure gathers nearer the closest approach), moves that band by band. Does the wheel's directivity decide the ranking at 25 m?",
    },
    Hypothesis {
        id: "no ground reflection",
        change: Change::Sets(&["radiation.ground=\"none\""]),
        basis: "The slab's reflection against free field: `radiation.ground` sets the rail's images over the rigid slab (Fig. 5) and the wheel monopole's image of Eq. 19. How much of each source's level, and of the rail's distance dependence, is the reflection?",
    },
    Hypothesis {
        id: "both rails and wheels",
        change: Change::Sets(&["noise.sides=\"both\""]),
        basis: "The paper lets the near (right) rail and wheels radiate; the far ones add at the far receiver more than at the near one.",
    },
    Hypothesis {
        id: "roughness phases, seed 2",
        change: Change::Sets(&["roughness.seed=2"]),
        basis: "The roughness phases are random (Section III.A): another draw shows how much of each level, and of each slope, is the draw's. A fit over 200-400 km/h turns a level's scatter into 4.2 times as much scatter of a.",
    },
    Hypothesis {
        id: "the paper's comb (M = 1)",
        change: Change::Sets(&["study.comb_refinement=1"]),
        basis: "The paper's force harmonics, f_sp/N apart (1.9 Hz), wider than the wheel's resonances (eta f = 0.6 Hz at 800 Hz): the comb samples them. How much of the wheel's levels, and of its slope, is that sampling?",
    },
    Hypothesis {
        id: "roughness joined in lg λ",
        change: Change::Sets(&["roughness.join=\"log_wavelength\""]),
        basis: "Between 0.5 m and 2 m the paper's roughness is \"linearly dependent on wavelength\"; read as linear in lg λ instead (the straight line of a band plot), the join lies up to 2.6 dB higher (at 1 m). It excites the bands V/λ, 28-222 Hz over 200-400 km/h: does the slab's or the wheel's low-frequency part carry any slope?",
    },
    Hypothesis {
        id: "rail of a maintained network (CNOSSOS-EU M)",
        change: Change::Sets(&[
            "roughness.table=\"named\"",
            "roughness.rail=\"cnossos_m\"",
            "roughness.wheel=\"cnossos_disc\"",
        ]),
        basis: "The paper measured the line's rail (Fig. 7); the default takes the ISO 3095:2013 limit, a reference-track roughness. CNOSSOS-EU's rail of an average, normally maintained network (Directive (EU) 2015/996 Appendix G, Table G-2, class M) lies 1-4.5 dB below the limit from 8 to 40 cm and up to 4 dB above it from 2.5 to 6 cm, as measured high-speed rails are reported to lie below the limit above about 8 cm: it rises 12 dB per decade of wavelength from 2.5 to 25 cm where the limit rises 19. With the same wheel and long-wave part, does a flatter measured-type rail explain the slab's and the rail's slopes and the ranking at 25 m?",
    },
    Hypothesis {
        id: FLAT_ROUGHNESS,
        change: Change::Sets(&[
            "roughness.table=\"inline\"",
            "roughness.wavelengths_m=[0.001, 100.0]",
            "roughness.rail_db=[5.0, 5.0]",
            "roughness.wheel_db=[-300.0, -300.0]",
        ]),
        basis: "A diagnostic, not an alternative: the roughness at one band level at every wavelength (5 dB re 1 µm, near the default's at the 2-20 cm that carry the slopes; the wheel's switched off), so that no band's excitation changes with speed. Each slope is then the model's transfer alone (response, rotation, moving loads, Doppler, parametric excitation), and this study's minus it is what the roughness brings: whether a gap lies in the roughness, which the paper measured (Fig. 7) and this study takes from ISO 3095 and CNOSSOS-EU, or in the model.",
    },
    Hypothesis {
        id: "a finer comb (M = 8)",
        change: Change::Sets(&["study.comb_refinement=8"]),
        basis: "The comb twice as fine as the default's: where M = 4 and M = 8 agree, the wheel has converged in the comb.",
    },
];

/// The `--study` list of a hypothesis on the study `c`: `KEY=VALUE;KEY=VALUE`.
pub fn study_arg(h: &Hypothesis) -> String {
    h.sets().join(";")
}

/// The `--study` lists of every hypothesis (`rnpipe sweep --differences`).
pub fn study_args() -> Vec<String> {
    HYPOTHESES.iter().map(study_arg).collect()
}

/// The hypotheses of the report's "Differences from the paper", each the study of
/// `config`, `profile` and `sets` with its own overrides after them.
pub fn variants(config: Option<&Path>, profile: Option<&str>, sets: &[String]) -> Vec<Variant> {
    HYPOTHESES
        .iter()
        .map(|h| {
            let mut sets = sets.to_vec();
            sets.extend(h.sets());
            let study = super::load(config, profile, &sets)
                .map_err(|e| e.to_string())
                .and_then(|s| {
                    let g = super::graph(&s).map_err(|e| e.to_string())?;
                    Ok((s, g))
                });
            Variant {
                hypothesis: *h,
                study,
            }
        })
        .collect()
}

/// A hypothesis as a study: this study with its overrides, or why it could not be loaded.
pub struct Variant {
    /// The hypothesis.
    pub hypothesis: Hypothesis,
    /// The study and its graph.
    pub study: Result<(LoadedStudy, Graph), String>,
}

/// Slopes `[receiver][total, wheel, rail, slab]` of a study's group over its fit speeds, read
/// from the store; `None` when its noise nodes are not built.
fn group_slopes(study: &LoadedStudy, graph: &Graph, store: &Store) -> Option<Vec<[f64; 4]>> {
    let sweep = noise_levels(study, graph, store, &ExportOptions::default(), 1).ok()?;
    fit_slopes(&study.config, &sweep).map(|(a, _)| a)
}

/// The receivers of the paper's Table 2 in this study: (index, paper's slopes).
fn paper_receivers(c: &StudyConfig) -> Vec<(usize, [f64; 4])> {
    c.receivers
        .iter()
        .enumerate()
        .filter_map(|(i, r)| paper_slopes(r).map(|p| (i, p)))
        .collect()
}

fn row(md: &mut String, name: &str, what: &str, a: &[[f64; 4]], recs: &[(usize, [f64; 4])]) {
    let _ = write!(md, "| {name} | {what} |");
    for (i, _) in recs {
        for x in &a[*i] {
            let _ = write!(md, " {x:.1} |");
        }
    }
    md.push('\n');
}

/// The section: the slope table of the paper, this study and each hypothesis, the entries
/// outside ±3 of the paper, and which bands carry them (`noise.slope_bands`).
pub fn section(study: &LoadedStudy, graph: &Graph, store: &Store, variants: &[Variant]) -> String {
    let c = &study.config;
    let mut md = String::new();
    let _ = writeln!(md, "\n## Differences from the paper\n");
    let recs = paper_receivers(c);
    let Some(base) = group_slopes(study, graph, store) else {
        let _ = writeln!(
            md,
            "Not available: the noise nodes of the fit speeds are not built."
        );
        return md;
    };
    if recs.is_empty() {
        let _ = writeln!(
            md,
            "No receiver of this study is one of the paper's Table 2."
        );
        return md;
    }
    let [lo, hi] = c.noise.fit_range_kmh;
    let _ = writeln!(
        md,
        "Slopes a of Table 2 (group, {lo}-{hi} km/h) for each documented hypothesis, a study of its own (`rnpipe sweep --differences` builds them all on this store). None changes a default.\n"
    );
    let _ = write!(md, "| study | change |");
    for (i, _) in &recs {
        for s in ["total", "wheel", "rail", "slab"] {
            let _ = write!(md, " {s} {} |", c.receivers[*i].name);
        }
    }
    let _ = write!(md, "\n|---|---|");
    md.push_str(&"---|".repeat(4 * recs.len()));
    md.push('\n');
    let paper: Vec<[f64; 4]> = (0..c.receivers.len())
        .map(|i| {
            recs.iter()
                .find(|r| r.0 == i)
                .map(|r| r.1)
                .unwrap_or([0.0; 4])
        })
        .collect();
    row(&mut md, "paper", "Table 2", &paper, &recs);
    row(&mut md, "this study", "", &base, &recs);
    // Each hypothesis's slopes, when its study loads and is built.
    let mut tried: Vec<(&str, Vec<[f64; 4]>)> = vec![];
    for v in variants {
        let h = &v.hypothesis;
        let change = format!("`{}`", h.sets().join("`, `"));
        match &v.study {
            Ok((s, g)) => match group_slopes(s, g, store) {
                Some(a) => {
                    row(&mut md, h.id, &change, &a, &recs);
                    tried.push((h.id, a));
                }
                None => {
                    let _ = writeln!(md, "| {} | {change} | not built |", h.id);
                }
            },
            Err(e) => {
                let _ = writeln!(md, "| {} | {change} | cannot load: {e} |", h.id);
            }
        }
    }
    if let Some((_, flat)) = tried.iter().find(|t| t.0 == FLAT_ROUGHNESS) {
        let minus = |a: &[[f64; 4]]| -> Vec<[f64; 4]> {
            a.iter()
                .zip(flat)
                .map(|(x, f)| [0, 1, 2, 3].map(|q| x[q] - f[q]))
                .collect()
        };
        for (name, what, a) in [
            (
                "the roughness's share",
                "this study minus the roughness of one level",
                &base,
            ),
            (
                "the paper's roughness share, implied",
                "the paper's a minus this model's transfer (the roughness of one level)",
                &paper,
            ),
        ] {
            row(&mut md, name, what, &minus(a), &recs);
        }
    }
    let _ = writeln!(md, "\nWhy each was tried:\n");
    for v in variants {
        let _ = writeln!(md, "- **{}**: {}", v.hypothesis.id, v.hypothesis.basis);
    }
    md.push_str(&gaps(study, graph, store, &base, &recs, &tried));
    if let Ok(group) = noise_levels(study, graph, store, &ExportOptions::default(), 1) {
        md.push_str(&ranking::section(c, &group));
        md.push_str(&variant_ranking(c, &group, store, variants));
    }
    md
}

/// Each hypothesis's overall wheel − rail of the group at Fig. 18's speed, at the receivers of
/// Fig. 17: which of them changes the ranking.
fn variant_ranking(c: &StudyConfig, group: &Sweep, store: &Store, variants: &[Variant]) -> String {
    use ranking::{FIG17, FIG18_SPEED_KMH};
    let (recs, dominant): (Vec<usize>, Vec<ranking::Dominant>) = FIG17
        .iter()
        .filter_map(|(d, dom, _)| {
            c.receivers
                .iter()
                .position(|r| {
                    (r.distance_m - d).abs() < 1e-6 && (r.height_above_rail_m - 3.5).abs() < 1e-6
                })
                .map(|r| (r, *dom))
        })
        .unzip();
    let mut md = String::new();
    if recs.is_empty() {
        return md;
    }
    let names: Vec<&str> = recs.iter().map(|r| c.receivers[*r].name.as_str()).collect();
    let _ = writeln!(
        md,
        "\nThe overall wheel − rail of the group at {FIG18_SPEED_KMH} km/h (dB) under each hypothesis (the paper: rail on top at 7.5 m, the wheels at 25 m):\n"
    );
    let _ = writeln!(md, "| study | {} |", names.join(" | "));
    let _ = writeln!(md, "|---|{}", "---|".repeat(recs.len()));
    let row = |md: &mut String, name: &str, sweep: &Sweep| {
        let Some((_, l)) = sweep.iter().find(|x| x.0 == FIG18_SPEED_KMH) else {
            return;
        };
        let cells: Vec<String> = recs
            .iter()
            .map(|r| format!("{:+.1}", l[*r].overall_dba[1] - l[*r].overall_dba[2]))
            .collect();
        let _ = writeln!(md, "| {name} | {} |", cells.join(" | "));
    };
    row(&mut md, "this study", group);
    // Which studies have Fig. 17's ranking at each receiver.
    let holds = |sweep: &Sweep| -> Option<Vec<bool>> {
        let (_, l) = sweep.iter().find(|x| x.0 == FIG18_SPEED_KMH)?;
        Some(
            recs.iter()
                .zip(&dominant)
                .map(|(r, dom)| dom.margin(&l[*r]).1)
                .collect(),
        )
    };
    let mut with: Vec<Vec<&str>> = vec![vec![]; recs.len()];
    for v in variants {
        let Ok((s, g)) = &v.study else { continue };
        if let Ok(sweep) = noise_levels(s, g, store, &ExportOptions::default(), 1) {
            row(&mut md, v.hypothesis.id, &sweep);
            for (i, ok) in holds(&sweep).unwrap_or_default().iter().enumerate() {
                if *ok {
                    with[i].push(v.hypothesis.id);
                }
            }
        }
    }
    if let Some(base) = holds(group) {
        let _ = writeln!(md);
        for (i, r) in recs.iter().enumerate() {
            let state = if base[i] { "holds" } else { "fails" };
            let others = if with[i].is_empty() {
                "no hypothesis".to_string()
            } else {
                with[i].join("; ")
            };
            let _ = writeln!(
                md,
                "- {}: the paper's ranking {state} in this study; it holds under: {others}.",
                c.receivers[*r].name
            );
        }
    }
    md
}

/// The entries of this study outside ±3 of the paper's, each with the bands that carry it and
/// the hypotheses (of those built) that bring it within ±3.
fn gaps(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    base: &[[f64; 4]],
    recs: &[(usize, [f64; 4])],
    tried: &[(&str, Vec<[f64; 4]>)],
) -> String {
    let c = &study.config;
    let mut md = String::new();
    let names = ["total", "wheel", "rail", "slab"];
    let carriers = band_carriers(study, graph, store);
    let _ = writeln!(md, "\nEntries of this study more than 3 from the paper's, the bands that carry them (`rnpipe export noise.slope_bands`, figure noise_slope_bands; with each band the slope of the combined roughness that excites it, its level at λ = V/f, unfiltered) and the hypotheses above that bring them within 3:\n");
    let mut any = false;
    for (i, p) in recs {
        for q in 0..4 {
            let d = base[*i][q] - p[q];
            if d.abs() <= 3.0 {
                continue;
            }
            any = true;
            let top = carriers
                .as_ref()
                .map(|cr| cr[*i][q].clone())
                .unwrap_or_default();
            let closing: Vec<String> = tried
                .iter()
                .filter(|(id, a)| *id != FLAT_ROUGHNESS && (a[*i][q] - p[q]).abs() <= 3.0)
                .map(|(id, a)| format!("{id} ({:.1})", a[*i][q]))
                .collect();
            let closing = if closing.is_empty() {
                "none of those built".to_string()
            } else {
                closing.join(", ")
            };
            let split = tried
                .iter()
                .find(|t| t.0 == FLAT_ROUGHNESS)
                .map(|(_, f)| {
                    format!(
                        "; the roughness brings {:.1} of it and the transfer {:.1}, so the paper's {} would need a roughness share of {:.1}",
                        base[*i][q] - f[*i][q],
                        f[*i][q],
                        p[q],
                        p[q] - f[*i][q]
                    )
                })
                .unwrap_or_default();
            let _ = writeln!(
                md,
                "- {} at {}: {:.1} against {} ({d:+.1}); largest band contributions: {top}; within 3 under: {closing}{split}.",
                names[q], c.receivers[*i].name, base[*i][q], p[q]
            );
        }
    }
    if !any {
        let _ = writeln!(md, "- none.");
    }
    md
}

/// The slope (dB per decade of V, over the fit speeds `v` in km/h) of the combined roughness
/// that excites band f: its level at λ = V/f. A band's slope is this plus what the speed does
/// to the response and the radiation.
fn roughness_slope(
    roughness: &rnpipe_interaction::roughness::BandSpectrum,
    v: &[f64],
    f: f64,
) -> f64 {
    let levels: Vec<f64> = v
        .iter()
        .map(|kmh| roughness.level_db(kmh / 3.6 / f))
        .collect();
    rnpipe_noise::levels::fit_log_speed(v, &levels).0
}

/// `[receiver][source]`: the three bands of largest contribution, as text (each with the
/// slope of the roughness that excites it).
fn band_carriers(study: &LoadedStudy, graph: &Graph, store: &Store) -> Option<Vec<[String; 4]>> {
    let c = &study.config;
    let sweep = noise_levels(study, graph, store, &ExportOptions::default(), 1).ok()?;
    let fit = fit_sweep(c, &sweep)?;
    let v: Vec<f64> = fit.iter().map(|s| s.0).collect();
    let first = &fit.first()?.1;
    let roughness = study.roughness.combined();
    Some(
        (0..first.len())
            .map(|r| {
                [0, 1, 2, 3].map(|q| {
                    let hz = &first[r].bands_hz;
                    let bands: Vec<Vec<f64>> = (0..hz.len())
                        .map(|b| fit.iter().map(|s| s.1[r].bands_dba[q][b]).collect())
                        .collect();
                    let parts = rnpipe_noise::levels::slope_contributions(&v, &bands);
                    let mut order: Vec<usize> = (0..hz.len()).collect();
                    order.sort_by(|a, b| parts[*b].contribution.total_cmp(&parts[*a].contribution));
                    order
                        .iter()
                        .take(3)
                        .map(|b| {
                            format!(
                                "{} Hz {:.1} (share {:.0} %, band slope {:.1}, roughness's {:.1})",
                                hz[*b],
                                parts[*b].contribution,
                                100.0 * parts[*b].share,
                                parts[*b].slope,
                                roughness_slope(&roughness, &v, hz[*b])
                            )
                        })
                        .collect::<Vec<_>>()
                        .join(", ")
                })
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rnpipe_interaction::roughness::BandSpectrum;

    #[test]
    fn a_roughness_rising_k_db_per_decade_of_wavelength_gives_a_band_slope_k() {
        // L(λ) = 12 lg(λ / 1 m) + 3: at λ = V/f the level rises 12 dB per decade of V.
        let wavelengths_m: Vec<f64> = (0..30)
            .map(|i| 0.005 * 10f64.powf(i as f64 / 10.0))
            .collect();
        let levels_db = wavelengths_m
            .iter()
            .map(|l| 12.0 * l.log10() + 3.0)
            .collect();
        let r = BandSpectrum {
            wavelengths_m,
            levels_db,
        };
        assert!((r.level_db(0.1) - (3.0 - 12.0)).abs() < 1e-9);
        let a = roughness_slope(&r, &[200.0, 250.0, 300.0, 350.0, 400.0], 800.0);
        assert!((a - 12.0).abs() < 1e-9, "{a}");
    }
}
