//! A catalogue of bad inputs, each as a new user would type it: physical parameters out of
//! range, NaN and infinities, wrong types, typos, empty lists, duplicate and misplaced receivers,
//! grids that would exhaust memory or time, malformed files of every kind and bad flags. Each
//! must exit 2 within a second, name the field (or the file and line), say what is allowed, and
//! write nothing to the store. `scripts/reliability` counts them.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// One bad input: the arguments (`{dir}` is the case's folder), files to write there, and what
/// the message must contain: the field or file:line, and what is allowed.
struct Case {
    args: &'static [&'static str],
    files: &'static [(&'static str, &'static str)],
    names: &'static str,
    allowed: &'static str,
}

const fn set(arg: &'static [&'static str], names: &'static str, allowed: &'static str) -> Case {
    Case {
        args: arg,
        files: &[],
        names,
        allowed,
    }
}

const fn file(
    args: &'static [&'static str],
    files: &'static [(&'static str, &'static str)],
    names: &'static str,
    allowed: &'static str,
) -> Case {
    Case {
        args,
        files,
        names,
        allowed,
    }
}

const RANGE: &str = "must lie in";

const ROUGH: &str = "wavelength_m,rail_db,wheel_db\n0.003,-10,-12\n0.1,0,-3\n10,5,0\n";

const CASES: &[Case] = &[
    // Physical parameters out of range, NaN and infinities.
    set(&["--set=track.rail_area_m2=1e300"], "track.rail_area_m2", RANGE),
    set(&["--set=track.rail_youngs_modulus_pa=2.1e5"], "track.rail_youngs_modulus_pa", RANGE),
    set(&["--set=track.rail_density_kg_per_m3=-7850.0"], "track.rail_density_kg_per_m3", RANGE),
    set(&["--set=track.rail_second_moment_m4=30.55"], "track.rail_second_moment_m4", RANGE),
    set(&["--set=track.pad_stiffness_n_per_m=-5.0e7"], "track.pad_stiffness_n_per_m", RANGE),
    set(&["--set=track.pad_loss_factor=1.5"], "track.pad_loss_factor", "[0, 1]"),
    set(&["--set=track.fastener_spacing_m=0.0"], "track.fastener_spacing_m", RANGE),
    set(&["--set=track.slab_thickness_m=20.0"], "track.slab_thickness_m", "thin plate"),
    set(&["--set=track.ca_stiffness_n_per_m3=nan"], "track.ca_stiffness_n_per_m3", RANGE),
    set(&["--set=track.slab_youngs_modulus_pa=inf"], "track.slab_youngs_modulus_pa", RANGE),
    set(&["--set=track.rail_poisson_ratio=0.5"], "track.rail_poisson_ratio", "0.499"),
    set(&["--set=track.rail_centre_distance_m=15.0"], "track.rail_centre_distance_m", "on the slab"),
    set(&["--set=wheelset.running_radius_m=4300.0"], "wheelset.running_radius_m", RANGE),
    set(&["--set=wheelset.static_wheel_load_n=1e12"], "wheelset.static_wheel_load_n", RANGE),
    set(&["--set=wheelset.loss_factor_other=-0.1"], "wheelset.loss_factor_other", "[0, 1]"),
    set(&["--set=wheelset.poisson_ratio=0.7"], "wheelset.poisson_ratio", "0.499"),
    set(&["--set=wheelset.density_kg_per_m3=-inf"], "wheelset.density_kg_per_m3", RANGE),
    set(&["--set=train.length_m=1e300"], "train.length_m", RANGE),
    set(&["--set=train.wheelset_positions_m=[]"], "train.wheelset_positions_m", "at least one"),
    set(&["--set=wheelset.contact_spacing_m=0.0"], "wheelset.contact_spacing_m", "(0, 10] m"),
    set(&["--set=wheelset.contact_spacing_m=-1.5"], "wheelset.contact_spacing_m", "(0, 10] m"),
    set(&["--set=wheelset.contact_spacing_m=nan"], "wheelset.contact_spacing_m", "(0, 10] m"),
    set(&["--set=wheelset.contact_spacing_m=15.0"], "wheelset.contact_spacing_m", "(0, 10] m"),
    set(
        &["--set=train.wheelset_positions_m=[500.0, 497.5, -497.5, -500.0]"],
        "train.wheelset_positions_m",
        "must fit on the train",
    ),
    set(&["--set=train.length_m=20.0"], "train.wheelset_positions_m", "train.length_m = 20 m"),
    set(
        &["--set=train.wheelset_positions_m=[1e300]"],
        "train.wheelset_positions_m[0]",
        "within ±train.length_m",
    ),
    set(&["--set=contact.rail_crown_radius_m=0.0"], "contact.rail_crown_radius_m", "positive"),
    set(&["--set=study.frequency_max_hz=20000.0"], "study.frequency_max_hz", "must"),
    set(&["--set=study.frequency_min_hz=-20.0"], "study.frequency_min_hz", "must"),
    set(&["--set=study.speeds_kmh=[1e9]"], "study.speeds_kmh", "must"),
    set(&["--set=study.comb_refinement=100"], "study.comb_refinement", "16"),
    // Physics the model cannot represent: a supersonic train, air that is not air.
    set(&["--set=air.sound_speed_m_per_s=90.0"], "study.speeds_kmh[4]", "M < 1"),
    set(&["--set=air.sound_speed_m_per_s=1e12"], "air.sound_speed_m_per_s", RANGE),
    set(&["--set=air.density_kg_per_m3=1e9"], "air.density_kg_per_m3", RANGE),
    // Two speeds that would be one node (350.0000000001 km/h is labelled 350kmh).
    set(
        &["--set=study.speeds_kmh=[350.0, 350.0000000001]", "--set=study.bays_per_roughness_period=[4, 4]"],
        "study.speeds_kmh[1]",
        "must differ",
    ),
    // A speed too slow for the roughness data: the speed is named, with the frequency it meets.
    set(
        &["--set=study.speeds_kmh=[0.001]", "--set=study.bays_per_roughness_period=[4]"],
        "study.speeds_kmh[0]",
        "study.frequency_max_hz",
    ),
    // Grids that would exhaust memory or time.
    set(&["--set=track.numerics.plot_points=1000000000"], "track.numerics.plot_points", "must"),
    set(
        &["--set=track.numerics.decay_points_per_band=1000000000"],
        "track.numerics.decay_points_per_band",
        "must",
    ),
    set(&["--set=noise.beta_step_per_m=1e-9"], "noise.beta_step_per_m", "must"),
    set(
        &["--set=track.numerics.beta_core_panel_per_m=1e-12"],
        "track.numerics.beta_core_panel_per_m",
        "must",
    ),
    set(&["--set=radiation.receiver_step_per_m=1e-12"], "radiation.receiver_step_per_m", "must"),
    set(
        &["--set=radiation.evanescent_kappa_max_per_m=1e12"],
        "radiation.evanescent_kappa_max_per_m",
        "must",
    ),
    set(&["--set=wheel_radiation.max_panel_m=1e-9"], "wheel_radiation.max_panel_m", "must"),
    set(&["--set=track.numerics.beta_max_per_m=1e12"], "track.numerics.beta_max_per_m", "must"),
    set(&["--set=track.numerics.beta_rel_tol=1e-300"], "track.numerics.beta_rel_tol", "must"),
    set(&["--set=wheelset.mesh_size_m=1e-6"], "wheelset.mesh_size_m", "[0.002, 0.1]"),
    set(&["--set=noise.history_step_s=1e-9"], "noise.history_step_s", "must"),
    set(&["--set=noise.history_train_lengths=1000.0"], "noise.history_train_lengths", "must"),
    set(&["-j", "100000"], "--jobs", "1024"),
    // Wrong types, typos, out-of-range numbers, bad choices.
    set(&["--set=track.pad_stiffness_n_per_m=\"stiff\""], "track.pad_stiffness_n_per_m", "expected f64"),
    set(&["--set=track.no_such_key=1"], "no_such_key", "expected"),
    set(&["--set=trak.pad_stiffness_n_per_m=1"], "trak", "expected"),
    set(&["--set=study.speeds_kmh=350.0"], "study.speeds_kmh", "sequence"),
    set(&["--set=study.speeds_kmh=[1e400]"], "study.speeds_kmh", "not a TOML value"),
    set(&["--set=study.speeds_kmh=[350.0"], "study.speeds_kmh", "not a TOML value"),
    set(&["--set=roughness.seed=99999999999999999999"], "roughness.seed", "out of range"),
    set(&["--set=noise.passby=\"everything\""], "noise.passby", "group"),
    set(&["--set=roughness.join=\"lg\""], "roughness.join", "log_wavelength"),
    set(&["--set=noise.wheel_source=\"dipole\""], "noise.wheel_source", "monopole_dipole"),
    set(
        &["--set=roughness.join=\"log_wavelength\"", "--set=roughness.table=\"inline\"", "--set=roughness.wavelengths_m=[0.001, 100.0]", "--set=roughness.rail_db=[0.0, 0.0]", "--set=roughness.wheel_db=[0.0, 0.0]"],
        "roughness.join",
        "default synthesis and named spectra only",
    ),
    set(&["--set=roughness.table=\"named\"", "--set=roughness.rail=\"cnossos_x\"", "--set=roughness.wheel=\"none\""], "roughness.rail", "cnossos_m"),
    set(&["--set=roughness.table=\"named\"", "--set=roughness.wheel=\"cnossos_disc\""], "roughness.rail", "iso3095_limit"),
    set(&["--set=roughness.wheel=\"cnossos_disc\""], "roughness.wheel", "table = \"named\""),
    set(
        &["--set=roughness.table=\"named\"", "--set=roughness.rail=\"cnossos_m\"", "--set=roughness.wheel=\"none\"", "--set=roughness.long_wavelength=\"none\""],
        "study.speeds_kmh",
        "which end at 1.99",
    ),
    set(&["--set=wheel_radiation.model=\"magic\""], "wheel_radiation.model", "bem"),
    set(&["--set=track.foundation=\"sand\""], "track.foundation", "slab"),
    set(&["--set=study.speeds_kmh"], "--set", "="),
    set(&["--profile=fast"], "--profile", "smoke"),
    // Receivers.
    set(
        &["--set=receivers=[{name = \"a\", distance_m = 7.5, height_above_rail_m = 1.0}, {name = \"a\", distance_m = 25.0, height_above_rail_m = 1.0}]"],
        "receivers[1].name",
        "unique",
    ),
    set(
        &["--set=receivers=[{name = \"in\", distance_m = 0.5, height_above_rail_m = 1.0}]"],
        "receivers[0].distance_m",
        "inside the track",
    ),
    set(
        &["--set=receivers=[{name = \"a/b\", distance_m = 12.0, height_above_rail_m = 1.0}]"],
        "receivers[0].name",
        "letters",
    ),
    set(&["--set=receivers=[]"], "receivers", "at least one"),
    // Names that the store would write to one file, and names too long for a file name.
    set(
        &["--set=receivers=[{name = \"r+1\", distance_m = 7.5, height_above_rail_m = 1.0}, {name = \"r_1\", distance_m = 25.0, height_above_rail_m = 1.0}]"],
        "receivers[1].name",
        "file name of receivers[0].name",
    ),
    set(
        &["--set=receivers=[{name = \"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\", distance_m = 7.5, height_above_rail_m = 1.0}]"],
        "receivers[0].name",
        "at most 64 characters",
    ),
    set(
        &["--set=receivers=[{name = \"low\", distance_m = 12.0, height_above_rail_m = -5.0}]"],
        "receivers[0].height_above_rail_m",
        "above",
    ),
    // Plot settings that name none of the study's speeds.
    set(&["--set=noise.plot_speeds_kmh=[123.0]"], "noise.plot_speeds_kmh", "study speeds"),
    set(
        &["--set=wheel_radiation.plot_speeds_kmh=[123.0]"],
        "wheel_radiation.plot_speeds_kmh",
        "study speeds",
    ),
    set(&["--set=radiation.panel_size_m=1e-9"], "radiation.panel_size_m", "must"),
    // Malformed user files of every kind.
    file(
        &["--set=roughness.table=\"missing.csv\""],
        &[],
        "missing.csv",
        "No such file",
    ),
    file(
        &["--set=roughness.table=\"r.csv\""],
        &[("r.csv", "wavelength_m,rail_db,wheel_db\n0.01,-10,-12\n0.02,abc,-3\n")],
        "r.csv:3",
        "wavelength_m,rail_db,wheel_db",
    ),
    file(
        &["--set=roughness.table=\"r.csv\""],
        &[("r.csv", "wavelength_m,rail_db,wheel_db\n0.01,-10,-12\n0.01,-9,-3\n")],
        "r.csv:3",
        "one row per wavelength",
    ),
    file(
        &["--set=roughness.table=\"r.csv\""],
        &[("r.csv", "wavelength_m,rail_db,wheel_db\n0.003,-10,-12\n10,500,-3\n")],
        "r.csv:3",
        "[-400, 60] dB",
    ),
    file(
        &["--set=roughness.table=\"r.csv\""],
        &[("r.csv", "wavelength_m,rail_db,wheel_db\n0.003,-10\n")],
        "r.csv:2",
        "wavelength_m,rail_db,wheel_db",
    ),
    file(
        &["--set=roughness.table=\"r.csv\"", "--set=study.frequency_min_hz=1.0"],
        &[("r.csv", ROUGH)],
        "study.frequency_min_hz",
        "the roughness data of \"r.csv\"",
    ),
    set(
        &["--set=receivers=[{name=\"..\",distance_m=7.5,height_above_rail_m=1.2}]"],
        "receivers[0].name",
        "not beginning with a dot",
    ),
    // A typo in a profile that is not applied is said all the same.
    file(
        &["--config", "{dir}/c.toml"],
        &[(
            "c.toml",
            concat!(
                include_str!("../pipeline.toml"),
                "\n[profile.fast.study]\nfrequncy_max_hz = 100.0\n"
            ),
        )],
        "study.frequncy_max_hz",
        "in profile `fast`",
    ),
    // A device for a file: refused before it is read (reading /dev/zero never ends).
    set(
        &["--set=wheelset.mesh=\"/dev/zero\""],
        "wheelset.mesh",
        "not a regular file",
    ),
    set(
        &["--config", "/dev/zero"],
        "/dev/zero",
        "not a regular file",
    ),
    set(
        &["--set=roughness.table=\"/dev/urandom\""],
        "roughness.table",
        "not a regular file",
    ),
    file(
        &["--set=roughness.contact_filter=\"f.csv\""],
        &[("f.csv", "wavelength_m,filter_db\n0.01,-500\n1.0,0\n")],
        "f.csv:2",
        "[-100, 3] dB",
    ),
    file(
        &["--set=roughness.contact_filter=\"f.csv\""],
        &[("f.csv", "wavelength_m,filter_db\n0.01,-5<FF>\n1.0,0\n")],
        "f.csv:2",
        "UTF-8",
    ),
    file(
        &["--set=radiation.rail_outline=\"rail.csv\""],
        &[("rail.csv", "y_m,z_m\n0,0\n0.1,0.1\n0.1,0\n0,0.1\n")],
        "rail.csv:",
        "crosses itself",
    ),
    file(
        &["--set=radiation.rail_outline=\"rail.csv\""],
        &[("rail.csv", "y_m,z_m\n0,0\n0.07,0\n")],
        "rail.csv:2-3",
        "at least three corners",
    ),
    file(
        &["--set=radiation.rail_outline=\"rail.msh\""],
        &[("rail.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n2 1 0 -1\n$EndNodes\n")],
        "rail.msh",
        "line",
    ),
    file(
        &["--set=wheelset.mesh=\"wheel.msh\""],
        &[("wheel.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1 1 1\n2 1 0 100000000000\n$EndNodes\n")],
        "wheel.msh: line 6",
        "lines left",
    ),
    file(
        &["--set=wheelset.mesh=\"wheel.msh\""],
        &[("wheel.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n")],
        "wheel.msh: line 2",
        "version 4 ASCII",
    ),
    file(
        &["--config", "{dir}/study.toml"],
        &[("study.toml", "[study]\nname = \"x\"\nspeeds_kmh = [350.0\n")],
        "study.toml:",
        "",
    ),
    file(
        &["--config", "{dir}/study.toml"],
        &[("study.toml", "[study]\nname = \"<FF>\"\n")],
        "study.toml:2",
        "UTF-8",
    ),
    file(&["--config", "{dir}/none.toml"], &[], "none.toml", "No such file"),
];

/// Run one case; `Err` says what was wrong with the answer.
fn run(case: &Case) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in case.files {
        // `<FF>` stands for a byte that is not UTF-8.
        let bytes: Vec<u8> = text
            .split("<FF>")
            .collect::<Vec<_>>()
            .join("\u{1}")
            .bytes()
            .map(|b| if b == 1 { 0xff } else { b })
            .collect();
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let d = dir.path().display().to_string();
    let args: Vec<String> = case.args.iter().map(|a| a.replace("{dir}", &d)).collect();
    let mut sets: Vec<String> = args.clone();
    // A file named by a --set is found beside the configuration: give one in the folder.
    if case.args.iter().all(|a| !a.starts_with("--config")) && !case.files.is_empty() {
        let cfg = dir.path().join("pipeline.toml");
        std::fs::write(&cfg, rnpipe::study::EMBEDDED_PIPELINE).unwrap();
        sets.insert(0, cfg.display().to_string());
        sets.insert(0, "--config".into());
    }
    let store = dir.path().join("store");
    let t = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_rnpipe"))
        .arg("--store")
        .arg(&store)
        .env_remove("RNPIPE_REMOTE")
        .args(&sets)
        .args(["build", "--dry-run", "--no-plots"])
        .output()
        .unwrap();
    let took = t.elapsed();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    if o.status.code() != Some(2) {
        return Err(format!("exit {:?}: {err}", o.status.code()));
    }
    if !err.contains(case.names) {
        return Err(format!("does not name `{}`: {err}", case.names));
    }
    if !err.contains(case.allowed) {
        return Err(format!("does not say `{}`: {err}", case.allowed));
    }
    if err.contains("panicked") {
        return Err(format!("panicked: {err}"));
    }
    if took > Duration::from_secs(1) {
        return Err(format!("took {took:?}"));
    }
    if objects(&store) > 0 {
        return Err("wrote to the store".into());
    }
    Ok(())
}

fn objects(store: &Path) -> usize {
    let Ok(shards) = std::fs::read_dir(store.join("objects")) else {
        return 0;
    };
    shards
        .filter_map(|s| std::fs::read_dir(s.ok()?.path()).ok())
        .map(|f| f.count())
        .sum()
}

/// Bad flags of the commands that do not build, and outputs that cannot be written: exit 2 for
/// a bad request, 1 (no panic) for a full disk, 0 and nothing said for a reader that closed
/// its end of the pipe.
#[test]
fn bad_flags_and_unwritable_outputs_end_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let rnpipe = |args: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_rnpipe"));
        c.arg("--store")
            .arg(&store)
            .env_remove("RNPIPE_REMOTE")
            .args(args);
        c
    };
    let refused = |args: &[&str], names: &str| {
        let o = rnpipe(args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(names) && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    };
    refused(
        &["gc", "--older-than-days", "nan", "--dry-run"],
        "--older-than-days",
    );
    refused(&["gc", "--max-size-mib=-1", "--dry-run"], "--max-size-mib");
    refused(
        &["gc", "--max-size-mib", "inf", "--dry-run"],
        "--max-size-mib",
    );
    refused(&["export", "noise.overall", "--format", "npy"], "-o FILE");
    // An empty variable that stands for an option is named, not the option.
    let o = rnpipe(&["status"])
        .env("RNPIPE_STORE", "")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("RNPIPE_STORE") && !err.contains("a value is required"),
        "{err}"
    );
    // An option the table does not read is refused, not ignored.
    refused(
        &["export", "track.decay", "--loading", "anti"],
        "is not an option of track.decay",
    );
    refused(&["export", "noise.bands", "--receiver", "x"], "--receiver");
    for args in [
        &["status"][..],
        &["dag"],
        &["why", "forces@350kmh"],
        &["sweep", "--dry-run"],
    ] {
        let full = std::fs::File::create("/dev/full").unwrap();
        let o = rnpipe(args).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?} > /dev/full: {err}");
        assert!(
            err.contains("standard output") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
        let mut child = rnpipe(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{args:?} | (closed): {err}");
        assert!(
            err.trim().is_empty() || !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
}

/// A user file saved by a Windows editor (a byte-order mark, CRLF line ends) reads as the same
/// file without them: the study's keys are equal.
#[test]
fn user_files_with_a_byte_order_mark_and_crlf_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("pipeline.toml");
    std::fs::write(&cfg, rnpipe::study::EMBEDDED_PIPELINE).unwrap();
    std::fs::write(dir.path().join("plain.csv"), ROUGH).unwrap();
    let windows = format!("\u{feff}{}", ROUGH.replace('\n', "\r\n"));
    std::fs::write(dir.path().join("windows.csv"), windows).unwrap();
    let keys = |table: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_rnpipe"))
            .arg("--store")
            .arg(dir.path().join("store"))
            .arg("--config")
            .arg(&cfg)
            .arg(format!("--set=roughness.table=\"{table}\""))
            .args(["status", "--format", "json"])
            .env_remove("RNPIPE_REMOTE")
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{table}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v.as_array()
            .unwrap()
            .iter()
            .map(|n| n["key"].to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(keys("windows.csv"), keys("plain.csv"));
}

#[test]
fn every_bad_input_is_a_clear_error() {
    assert!(CASES.len() >= 60, "{}", CASES.len());
    let failures: Vec<String> = CASES
        .iter()
        .filter_map(|c| run(c).err().map(|e| format!("{:?}: {e}", c.args)))
        .collect();
    println!(
        "bad inputs tried {}, clear errors {}",
        CASES.len(),
        CASES.len() - failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// A configuration holding a hundred thousand speeds (every one the same, or all distinct) is
/// refused within two seconds with a message of a few lines: the count named, the list quoted
/// by its start.
#[test]
fn a_list_of_a_hundred_thousand_speeds_is_refused_at_once() {
    let embedded = rnpipe::study::EMBEDDED_PIPELINE;
    let default = "speeds_kmh = [160.0, 200.0, 250.0, 300.0, 350.0, 400.0]";
    assert!(embedded.contains(default));
    let same = vec!["350.0".to_string(); 100_000];
    let distinct: Vec<String> = (0..100_000)
        .map(|i| format!("{}", 200.0 + i as f64 * 1e-3))
        .collect();
    for speeds in [same, distinct] {
        let dir = tempfile::tempdir().unwrap();
        let cfg = dir.path().join("many.toml");
        let list = format!("speeds_kmh = [{}]", speeds.join(", "));
        std::fs::write(&cfg, embedded.replace(default, &list)).unwrap();
        let t = Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_rnpipe"))
            .arg("--store")
            .arg(dir.path().join("store"))
            .arg("--config")
            .arg(&cfg)
            .args(["build", "--dry-run", "--no-plots"])
            .output()
            .unwrap();
        let took = t.elapsed();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}", &err[..err.len().min(2000)]);
        assert!(
            err.contains("`study.speeds_kmh` = [100000 speeds]: at most 1000"),
            "{}",
            &err[..err.len().min(2000)]
        );
        assert!(err.len() < 20_000, "{} bytes of message", err.len());
        assert!(took < Duration::from_secs(2), "{took:?}");
    }
}
