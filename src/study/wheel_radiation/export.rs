//! Stage 4's public table: `wheel.power`.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::loaded::LoadedStudy;
use crate::study::table::usage_error;
use crate::study::table::{
    artifact, loading_index, st, study_speed, ExportError, ExportOptions, Table,
};

pub(crate) fn wheel_power_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let speed = study_speed(study, opts, "the wheel power is")?;
    let li = loading_index(opts)?;
    let a = artifact(
        graph,
        store,
        &crate::study::ids::PerSpeed::WheelPower.at(speed),
    )?;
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
        labels: Default::default(),
    })
}
