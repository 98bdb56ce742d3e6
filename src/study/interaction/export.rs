//! Stage 3's public table: `forces`.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::loaded::LoadedStudy;
use crate::study::table::usage_error;
use crate::study::table::{
    artifact, loading_index, st, study_speed, ExportError, ExportOptions, Table,
};

pub(crate) fn forces_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let c = &study.config;
    let speed = study_speed(study, opts, "forces are")?;
    let li = loading_index(opts)?;
    let g = opts.group.clone().unwrap_or_else(|| "single".into());
    let n_groups = crate::study::interaction::graph::force_groups(c).len();
    let known =
        g == "train" || (0..n_groups).any(|i| crate::study::interaction::nodes::group_name(i) == g);
    if !known {
        return Err(ExportError::Usage(usage_error(
            "--group",
            &g,
            "must be single, group (the four wheelsets of two bogies), lead (the leading bogie), block (wheelsets 3-6), train (every wheelset) or extraN",
        )));
    }
    let a = artifact(graph, store, &crate::study::ids::PerSpeed::Forces.at(speed))?;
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
        labels: Default::default(),
    })
}
