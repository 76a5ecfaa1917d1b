//! The FMU's inputs along a railcurve route: the table an importer feeds the FMU to drive the
//! route that [`crate::simulate::drive`] runs (smooth track, constant speed).
//!
//! Every input is linear in time between the instants at which some body crosses a section
//! end (the curvature and cant of a spiral are linear in distance, so in time at constant
//! speed, and their rates constant). The table has a row at each such instant and at the ends
//! of the run; an instant inside the run appears twice, first with the rates of the interval
//! before it, then with those after it — the convention of FMI importers (FMPy among them) for
//! a discontinuity, at which they place a communication point, so a co-simulation step never
//! straddles a section end and the FMU's linear extrapolation with the rates is exact.

use crate::simulate::{prepare_route, Drive, SimulateError};
use railcurve_runtime::track::fill_inputs;
use railcurve_runtime::{InputSlot, Model};

/// Input values along a route.
#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    /// FMU input names, in the model's input order.
    pub names: Vec<String>,
    /// Time of each row, s (non-decreasing; a repeated time marks a jump of the rates).
    pub times: Vec<f64>,
    /// Input values of each row, SI.
    pub rows: Vec<Vec<f64>>,
}

/// The inputs of `model` along `drive` (module docs). Irregularity and user inputs are zero.
pub fn route_inputs(model: &dyn Model, drive: &Drive) -> Result<InputTable, SimulateError> {
    let info = model.info();
    let x_body = model.body_positions();
    let x_max = x_body.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let route = prepare_route(drive, x_max)?;
    let v = drive.speed;
    let t_end = drive.distance_m / v;
    let mut times = vec![0.0, t_end];
    for i in 0..=route.sections().len() {
        let s = route.section_start(i).unwrap_or_else(|| route.end());
        for &x in &x_body {
            let t = (s - x) / v;
            if t > 0.0 && t < t_end {
                times.push(t);
            }
        }
    }
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * t_end.max(1.0));
    let is_rate: Vec<bool> = info
        .inputs
        .iter()
        .map(|s| {
            matches!(
                s,
                InputSlot::Acceleration
                    | InputSlot::CurvatureRate { .. }
                    | InputSlot::CantRate { .. }
            ) || matches!(s, InputSlot::User { name, .. } if name.ends_with("_rate"))
        })
        .collect();
    let at = |t: f64| -> Result<Vec<f64>, SimulateError> {
        let mut u = vec![0.0; info.n_inputs()];
        fill_inputs(&route, info, &x_body, v * t, v, 0.0, &|_| Some(0.0), &mut u)?;
        Ok(u)
    };
    let mut out_t = Vec::new();
    let mut rows = Vec::new();
    for w in times.windows(2) {
        let (ta, tb) = (w[0], w[1]);
        let mid = at(0.5 * (ta + tb))?;
        for t in [ta, tb] {
            let mut u = at(t)?;
            for (k, r) in is_rate.iter().enumerate() {
                if *r {
                    u[k] = mid[k];
                }
            }
            out_t.push(t);
            rows.push(u);
        }
    }
    Ok(InputTable {
        names: info
            .inputs
            .iter()
            .map(|s| super::layout::input_name(info, s))
            .collect(),
        times: out_t,
        rows,
    })
}
