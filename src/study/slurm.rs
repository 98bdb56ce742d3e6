//! `rnpipe sweep --emit slurm`: the sweep as Slurm batch jobs over a shared store.
//!
//! Slurm does the scheduling; this module only writes the scripts. Per node (the default) every
//! distinct node of the sweep that is not yet in the store is one array task running
//! `rnpipe build --only NODE --no-plots` in the study that has it; the tasks are grouped in the
//! dependency layers of [`super::sweep::layers`], one job array per layer, each submitted with
//! `--dependency=afterok:<previous layer>` so that a node starts only once all its inputs are in
//! the store. Per study, one array of whole-study builds without dependencies (a node shared by
//! studies may then be computed by several tasks at once: the store's atomic writes keep that
//! safe, but the work is repeated). A last job runs `rnpipe sweep --collect`, which writes the
//! results table and figure. The files:
//!
//! - `submit.sh`: submits the jobs with `sbatch` and records their ids in `jobs.txt`;
//! - `task.sh`: one array task: line `SLURM_ARRAY_TASK_ID + 1` of its task list;
//! - `layer-NN.tasks` (or `studies.tasks`): one line per task, the task's own arguments;
//! - `collect.sh`: the final job;
//! - `plan.json`: the studies, the layers and each task's study, node and key.

use super::sweep::{Member, Task};
use std::path::{Path, PathBuf};

/// What one array task builds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Per {
    /// One node (layers with dependencies; every node computed once).
    Node,
    /// One whole study (no dependencies).
    Study,
}

/// Everything the scripts need to know besides the plan.
#[derive(Clone, Debug)]
pub struct SlurmOptions {
    /// The `rnpipe` executable as the cluster's hosts see it.
    pub rnpipe: PathBuf,
    /// Global arguments of every task (`--store`, `--config`, `--profile`, the fixed `--set`s,
    /// `--remote`).
    pub common: Vec<String>,
    /// The arguments that define the sweep (axes and listed studies), for the collect job.
    pub sweep_args: Vec<String>,
    /// Where the collect job writes the results.
    pub out: PathBuf,
    /// CPUs per task (`--cpus-per-task`; rnpipe's `-j`).
    pub cpus_per_task: usize,
    /// Further `sbatch` arguments for every job (`--partition=…`, `--time=…`, `--account=…`).
    pub sbatch: Vec<String>,
    /// Task granularity.
    pub per: Per,
}

/// A file to write: name (inside the script directory), text, executable.
#[derive(Clone, Debug)]
pub struct ScriptFile {
    /// File name.
    pub name: String,
    /// Contents.
    pub text: String,
    /// Mode 0755.
    pub executable: bool,
}

/// Write `files` into `dir` (atomically; the executable ones mode 0755), with `dir/logs` for
/// the jobs' output.
pub fn write(dir: &Path, files: &[ScriptFile]) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::create_dir_all(dir.join("logs"))?;
    for f in files {
        let path = dir.join(&f.name);
        crate::store::write_atomic(&path, f.text.as_bytes()).map_err(std::io::Error::other)?;
        if f.executable {
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))?;
        }
    }
    Ok(())
}

/// Quote a word for the shell (POSIX single quotes unless it is plain).
pub fn sh_quote(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./=:@%+-,".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

fn words(args: &[String]) -> String {
    args.iter()
        .map(|a| sh_quote(a))
        .collect::<Vec<_>>()
        .join(" ")
}

fn set_args(sets: &[String]) -> Vec<String> {
    sets.iter().map(|s| format!("--set={s}")).collect()
}

/// Slurm's default `MaxArraySize` is 1001: array indices 0..=1000. Larger task lists are split.
pub const MAX_ARRAY_TASKS: usize = 1000;

/// A task list split into arrays of at most [`MAX_ARRAY_TASKS`]: (job name, file, lines).
fn chunks(job: String, file: String, lines: Vec<String>) -> Vec<(String, String, Vec<String>)> {
    let n = lines.len().div_ceil(MAX_ARRAY_TASKS);
    lines
        .chunks(MAX_ARRAY_TASKS)
        .enumerate()
        .map(|(i, c)| {
            let (j, f) = if n == 1 {
                (job.clone(), format!("{file}.tasks"))
            } else {
                (
                    format!("{job}.{}", i + 1),
                    format!("{file}.{}.tasks", i + 1),
                )
            };
            (j, f, c.to_vec())
        })
        .collect()
}

/// The scripts for `layers` (from [`super::sweep::layers`] through [`super::sweep::pending`]: the nodes not in
/// the store) of the sweep's `members`.
pub fn emit(members: &[Member], layers: &[Vec<Task>], o: &SlurmOptions) -> Vec<ScriptFile> {
    // Task lists per layer: (job name, file name, lines).
    let mut lists: Vec<Vec<(String, String, Vec<String>)>> = vec![];
    match o.per {
        Per::Node => {
            for (i, l) in layers.iter().enumerate() {
                let lines = l
                    .iter()
                    .map(|t| {
                        let mut a = set_args(&members[t.study].point.sets());
                        a.extend(
                            ["build", "--only", &t.node, "--no-plots", "--report", "json"]
                                .map(String::from),
                        );
                        words(&a)
                    })
                    .collect();
                lists.push(chunks(
                    format!("L{:02}", i + 1),
                    format!("layer-{:02}", i + 1),
                    lines,
                ));
            }
        }
        Per::Study => {
            let lines = members
                .iter()
                .map(|m| {
                    let mut a = set_args(&m.point.sets());
                    a.extend(["build", "--no-plots", "--report", "json"].map(String::from));
                    words(&a)
                })
                .collect();
            lists.push(chunks("S".into(), "studies".into(), lines));
        }
    }
    let ntasks: usize = lists.iter().flatten().map(|l| l.2.len()).sum();
    let narrays: usize = lists.iter().map(Vec::len).sum();
    let out = o.out.display().to_string();
    let mut sub = String::new();
    sub += "#!/usr/bin/env bash\n";
    sub += &format!(
        "# Written by `rnpipe sweep --emit slurm` (rnpipe {}): {} studies, {} tasks in {} job array(s), then the collect job.\n",
        env!("CARGO_PKG_VERSION"),
        members.len(),
        ntasks,
        narrays
    );
    sub += "# Run it on a host that can submit jobs: bash submit.sh. Every task works on the shared store\n";
    sub += "# named in task.sh; an array starts when the one before it has succeeded (afterok), and a failed\n";
    sub += "# task cancels what depends on it (--kill-on-invalid-dep). Logs: logs/<array>-<task>.json|.err.\n";
    sub += "set -euo pipefail\n";
    sub += "here=\"$(cd \"$(dirname \"${BASH_SOURCE[0]}\")\" && pwd)\"\n";
    sub += "mkdir -p \"$here/logs\"\n";
    let mut base = vec![
        "--parsable".to_string(),
        "--kill-on-invalid-dep=yes".to_string(),
    ];
    base.extend(o.sbatch.iter().cloned());
    sub += &format!("common=({})\n", words(&base));
    sub += "dep=()\n: > \"$here/jobs.txt\"\n";
    sub += "submit() { # name what sbatch-args... (sets id)\n";
    sub += "    local name=$1 what=$2; shift 2\n";
    sub += "    id=$(sbatch \"${common[@]}\" \"${dep[@]}\" --job-name=\"rnpipe-$name\" \"$@\")\n";
    sub += "    id=${id%%;*}\n";
    sub += "    echo \"$id $name\" >> \"$here/jobs.txt\"\n";
    sub += "    echo \"$name: job $id ($what)\"\n";
    sub += "}\n";
    for layer in &lists {
        sub += "ids=()\n";
        for (job, file, lines) in layer {
            sub += &format!(
                "submit {job} '{n} task(s)' --array=0-{last} --cpus-per-task={cpus} --output=\"$here/logs/{job}-%a.json\" --error=\"$here/logs/{job}-%a.err\" \"$here/task.sh\" \"$here/{file}\"; ids+=(\"$id\")\n",
                n = lines.len(),
                last = lines.len() - 1,
                cpus = o.cpus_per_task,
            );
        }
        // The next layer (or the collect job) waits for every array of this one.
        sub += "dep=(--dependency=afterok:$(IFS=:; echo \"${ids[*]}\"))\n";
    }
    sub += &format!(
        "submit collect 'results into {}' --cpus-per-task=1 --output=\"$here/logs/collect.out\" --error=\"$here/logs/collect.err\" \"$here/collect.sh\"\n",
        out.replace('\'', "")
    );
    let mut task = String::new();
    task += "#!/usr/bin/env bash\n";
    task +=
        "# One array task: runs rnpipe with line SLURM_ARRAY_TASK_ID + 1 of the task list $1.\n";
    task += "set -euo pipefail\n";
    task += &format!("rnpipe={}\n", sh_quote(&o.rnpipe.display().to_string()));
    task += &format!("common=({})\n", words(&o.common));
    task += "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$1\")\n";
    task += "[ -n \"$line\" ] || { echo \"no task $SLURM_ARRAY_TASK_ID in $1\" >&2; exit 1; }\n";
    task += "eval \"args=($line)\"\n";
    task += "echo \"task $SLURM_ARRAY_TASK_ID of $1 on $(hostname): ${args[*]}\" >&2\n";
    task += "exec \"$rnpipe\" \"${common[@]}\" -j \"${SLURM_CPUS_PER_TASK:-1}\" \"${args[@]}\"\n";
    let mut collect_args = o.common.clone();
    collect_args.extend(o.sweep_args.iter().cloned());
    collect_args.extend(["sweep".to_string(), "--collect".into(), "--out".into(), out]);
    let collect = format!(
        "#!/usr/bin/env bash\n# The last job: the sweep's results table and figure from the shared store.\nset -euo pipefail\nexec {} {}\n",
        sh_quote(&o.rnpipe.display().to_string()),
        words(&collect_args)
    );
    let plan = serde_json::json!({
        "per": match o.per { Per::Node => "node", Per::Study => "study" },
        "studies": members.iter().map(|m| serde_json::json!({
            "study": m.point.index, "sets": m.point.sets(),
        })).collect::<Vec<_>>(),
        "layers": layers.iter().map(|l| l.iter().map(|t| serde_json::json!({
            "study": t.study, "node": t.node, "key": t.key,
        })).collect::<Vec<_>>()).collect::<Vec<_>>(),
    });
    let mut files = vec![
        ScriptFile {
            name: "submit.sh".into(),
            text: sub,
            executable: true,
        },
        ScriptFile {
            name: "task.sh".into(),
            text: task,
            executable: true,
        },
        ScriptFile {
            name: "collect.sh".into(),
            text: collect,
            executable: true,
        },
        ScriptFile {
            name: "plan.json".into(),
            text: serde_json::to_string_pretty(&plan).expect("plain JSON") + "\n",
            executable: false,
        },
    ];
    for (_, file, lines) in lists.into_iter().flatten() {
        files.push(ScriptFile {
            name: file,
            text: lines.join("\n") + "\n",
            executable: false,
        });
    }
    files
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What bash makes of a quoted word list.
    fn bash_words(line: &str) -> Vec<String> {
        let o = std::process::Command::new("bash")
            .arg("-c")
            .arg("eval \"a=($LINE)\"; printf '%s\\0' \"${a[@]}\"")
            .env("LINE", line)
            .output()
            .unwrap();
        assert!(o.status.success());
        String::from_utf8(o.stdout)
            .unwrap()
            .split('\0')
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect()
    }

    /// The submit script run against a stand-in `sbatch` that records its arguments: a layer of
    /// 2500 tasks is three arrays (1000, 1000, 500), the next layer waits for all three, the
    /// collect job for the last layer.
    #[test]
    fn large_layers_are_split_and_every_array_is_waited_for() {
        let dir = tempfile::tempdir().unwrap();
        let d = super::super::sweep::Definition::default();
        let members =
            super::super::sweep::load_members(None, Some("smoke"), &[], &d.points()).unwrap();
        let task = |i: usize| Task {
            study: 0,
            node: format!("n{i}"),
            key: format!("k{i}"),
        };
        let layers = vec![(0..2500).map(task).collect::<Vec<_>>(), vec![task(2500)]];
        let o = SlurmOptions {
            rnpipe: "/opt/rnpipe".into(),
            common: vec!["--store=/shared/s".into()],
            sweep_args: vec![],
            out: dir.path().to_path_buf(),
            cpus_per_task: 4,
            sbatch: vec!["--partition=short".into()],
            per: Per::Node,
        };
        for f in emit(&members, &layers, &o) {
            std::fs::write(dir.path().join(&f.name), f.text).unwrap();
        }
        let lines = |f: &str| {
            std::fs::read_to_string(dir.path().join(f))
                .unwrap()
                .lines()
                .count()
        };
        assert_eq!(
            [
                lines("layer-01.1.tasks"),
                lines("layer-01.2.tasks"),
                lines("layer-01.3.tasks")
            ],
            [1000, 1000, 500]
        );
        assert_eq!(lines("layer-02.tasks"), 1);
        let bin = dir.path().join("bin");
        std::fs::create_dir(&bin).unwrap();
        std::fs::write(
            bin.join("sbatch"),
            "#!/bin/sh\nn=$(($(wc -l < \"$CALLS\") + 1))\necho \"$*\" >> \"$CALLS\"\necho \"$n;cluster\"\n",
        )
        .unwrap();
        let calls = dir.path().join("calls");
        std::fs::write(&calls, "").unwrap();
        let out = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!(
                "chmod +x {0}/sbatch && PATH={0}:$PATH bash {1}/submit.sh",
                bin.display(),
                dir.path().display()
            ))
            .env("CALLS", &calls)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let calls = std::fs::read_to_string(&calls).unwrap();
        let calls: Vec<&str> = calls.lines().collect();
        assert_eq!(calls.len(), 5, "{calls:?}");
        for c in &calls[..3] {
            assert!(!c.contains("--dependency"), "{c}");
            assert!(
                c.contains("--partition=short") && c.contains("--cpus-per-task=4"),
                "{c}"
            );
        }
        assert!(calls[0].contains("--array=0-999") && calls[2].contains("--array=0-499"));
        assert!(
            calls[3].contains("--dependency=afterok:1:2:3"),
            "{}",
            calls[3]
        );
        assert!(calls[4].contains("--dependency=afterok:4") && calls[4].contains("collect.sh"));
        let jobs = std::fs::read_to_string(dir.path().join("jobs.txt")).unwrap();
        assert_eq!(jobs, "1 L01.1\n2 L01.2\n3 L01.3\n4 L02\n5 collect\n");
    }

    #[test]
    fn quoting_survives_the_shell() {
        let args: Vec<String> = [
            "--set=study.speeds_kmh=[250.0, 350.0]",
            "--set=noise.passby=\"train\"",
            "it's",
            "plain-word_1.5e7",
            "$HOME `x` \\ *",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        assert_eq!(bash_words(&words(&args)), args);
        assert_eq!(
            sh_quote("track.receptance@350kmh"),
            "track.receptance@350kmh"
        );
    }
}
