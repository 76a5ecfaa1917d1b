//! Events of a run, located in time and distance on the event grid of the integration's dense
//! output ([`super::EventSettings::resolution_m`], 5 cm of travel by default).
//!
//! * **Flange contact onset / loss** per wheel ([`super::WheelSample::flange`]) and
//!   **single/two-point transitions** ([`super::WheelSample::two_point`]): a change of contact
//!   regime, reported at the first grid point in the new regime (located to within one grid
//!   spacing; the contact geometry is tabulated, so the regime is piecewise constant in the
//!   state).
//! * **Wheel unloading** below a fraction of the static load (the mean wheel load of the
//!   wheelset at the start, which lateral load transfer leaves unchanged) and its recovery;
//!   **L/V above Nadal's limit** `(tan δ − μ)/(1 + μ tan δ)` of the wheel's contact angle `δ` at
//!   that moment and the flange friction coefficient `μ` (Nadal 1908), checked while the wheel is
//!   in flange contact: threshold crossings, located by linear interpolation between grid
//!   points.
//!
//! * **Breakaway and re-stick** of each memoryless friction element (the secondary yaw
//!   friction `T0`): `|k δ|` crossing its limit, located by linear interpolation
//!   ([`breakaways`]).

use super::{EventSettings, Sample, WheelSample};
use serde::Serialize;

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The wheel came into flange contact.
    FlangeContactOnset,
    /// The wheel left flange contact.
    FlangeContactLoss,
    /// Tread and flange patches both loaded (from single-point contact).
    TwoPointOnset,
    /// Back to single-point contact.
    TwoPointLoss,
    /// The vertical load fell below the unloading threshold.
    WheelUnloading,
    /// The vertical load rose above the unloading threshold again.
    WheelReloading,
    /// L/V rose above Nadal's limit.
    NadalExceeded,
    /// L/V fell below Nadal's limit (or flange contact ended).
    NadalRecovered,
    /// A friction element's demand reached its limit: it slips.
    Breakaway,
    /// It sticks again.
    Restick,
}

impl std::fmt::Display for EventKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            EventKind::FlangeContactOnset => "flange contact begins",
            EventKind::FlangeContactLoss => "flange contact ends",
            EventKind::TwoPointOnset => "two-point contact begins",
            EventKind::TwoPointLoss => "two-point contact ends",
            EventKind::WheelUnloading => "wheel unloads below the threshold",
            EventKind::WheelReloading => "wheel load recovers above the threshold",
            EventKind::NadalExceeded => "L/V exceeds Nadal's limit",
            EventKind::NadalRecovered => "L/V back below Nadal's limit",
            EventKind::Breakaway => "breaks away (slips)",
            EventKind::Restick => "sticks again",
        })
    }
}

/// One event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// Time, s.
    pub t_s: f64,
    /// Distance of the vehicle reference point, m.
    pub s_m: f64,
    /// Track position of the wheel's wheelset, m (`s_m` plus its offset in the vehicle).
    pub wheel_s_m: f64,
    /// What happened.
    pub kind: EventKind,
    /// Which wheel (`ws[lead] left`), or which element for breakaway events.
    pub wheel: String,
    /// The threshold crossed, where there is one: the load threshold (N) or Nadal's limit.
    pub threshold: Option<f64>,
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if matches!(self.kind, EventKind::Breakaway | EventKind::Restick) {
            write!(
                f,
                "t = {:.4} s, s = {:.2} m: {} {}",
                self.t_s, self.s_m, self.wheel, self.kind
            )?;
        } else {
            write!(
                f,
                "t = {:.4} s, s = {:.2} m (wheel at {:.2} m): {}, {}",
                self.t_s, self.s_m, self.wheel_s_m, self.wheel, self.kind
            )?;
        }
        match (self.kind, self.threshold) {
            (EventKind::WheelUnloading | EventKind::WheelReloading, Some(v)) => {
                write!(f, " ({:.1} kN)", v * 1e-3)
            }
            (EventKind::NadalExceeded | EventKind::NadalRecovered, Some(v)) => {
                write!(f, " (limit {v:.3})")
            }
            _ => Ok(()),
        }
    }
}

/// Nadal's limit L/V for contact angle `delta` (rad) and friction `mu`.
pub fn nadal_limit(delta: f64, mu: f64) -> f64 {
    let t = delta.tan();
    (t - mu) / (1.0 + mu * t)
}

/// Breakaway and re-stick events of the elements `names` (demand ratios in
/// [`Sample::breakaway_ratio`]); their `wheel_s_m` is the reference point's distance.
pub fn breakaways(grid: &[Sample], names: &[String]) -> Vec<Event> {
    let mut d = BreakawayEvents::new(names);
    for s in grid {
        d.push(s);
    }
    d.finish()
}

/// Linear interpolation of the crossing of `g` (from `g0` at `(t0, s0)` to `g1` at
/// `(t1, s1)`) between two samples.
fn crossing((t0, s0): (f64, f64), (t1, s1): (f64, f64), g0: f64, g1: f64) -> (f64, f64) {
    let f = if (g0 - g1).abs() > 0.0 {
        (g0 / (g0 - g1)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    (t0 + f * (t1 - t0), s0 + f * (s1 - s0))
}

/// The events of a grid of samples; `names` names the wheels in the order of
/// [`Sample::wheels`] and `offsets` gives their wheelsets' positions in the vehicle (m, forward
/// positive), `mu` is the flange friction coefficient.
pub fn detect(
    grid: &[Sample],
    names: &[String],
    offsets: &[f64],
    settings: &EventSettings,
    mu: f64,
) -> Vec<Event> {
    let mut d = ContactEvents::new(names, offsets, settings, mu);
    for s in grid {
        d.push(s);
    }
    d.finish()
}

/// [`breakaways`] one grid point at a time: each point is compared with the last valid one
/// (a copy of its demand ratios, in a buffer reused from point to point), so that a caller
/// need not keep the grid. The same events, in the same order, as [`breakaways`] of the grid
/// pushed.
pub(crate) struct BreakawayEvents<'a> {
    names: &'a [String],
    prev: Option<(f64, f64)>,
    prev_ratio: Vec<f64>,
    out: Vec<Event>,
}

impl<'a> BreakawayEvents<'a> {
    /// Detection for the elements `names`.
    pub(crate) fn new(names: &'a [String]) -> Self {
        Self {
            names,
            prev: None,
            prev_ratio: Vec::with_capacity(names.len()),
            out: Vec::new(),
        }
    }

    /// The next grid point (a point without every element's ratio is skipped).
    pub(crate) fn push(&mut self, b: &Sample) {
        if b.breakaway_ratio.len() != self.names.len() {
            return;
        }
        if let Some(at0) = self.prev {
            for (k, name) in self.names.iter().enumerate() {
                let (g0, g1) = (self.prev_ratio[k] - 1.0, b.breakaway_ratio[k] - 1.0);
                if (g0 >= 0.0) != (g1 >= 0.0) {
                    let (t, s) = crossing(at0, (b.t, b.s), g0, g1);
                    self.out.push(Event {
                        t_s: t,
                        s_m: s,
                        wheel_s_m: s,
                        kind: if g1 >= 0.0 {
                            EventKind::Breakaway
                        } else {
                            EventKind::Restick
                        },
                        wheel: name.clone(),
                        threshold: None,
                    });
                }
            }
        }
        self.prev = Some((b.t, b.s));
        self.prev_ratio.clear();
        self.prev_ratio.extend_from_slice(&b.breakaway_ratio);
    }

    /// The events, in the order found.
    pub(crate) fn finish(self) -> Vec<Event> {
        self.out
    }
}

/// [`detect`] one grid point at a time: each point with every wheel is compared with the last
/// such point (a copy of its wheels, in a buffer reused from point to point), so that a caller
/// need not keep the grid. The same events, in the same order, as [`detect`] of the grid
/// pushed.
pub(crate) struct ContactEvents<'a> {
    names: &'a [String],
    offsets: &'a [f64],
    settings: &'a EventSettings,
    mu: f64,
    /// Static wheel loads (from the first point with every wheel; empty before).
    stat: Vec<f64>,
    prev: Option<(f64, f64)>,
    prev_wheels: Vec<WheelSample>,
    out: Vec<Event>,
}

impl<'a> ContactEvents<'a> {
    /// Detection for the wheels `names` at `offsets` (as [`detect`]).
    pub(crate) fn new(
        names: &'a [String],
        offsets: &'a [f64],
        settings: &'a EventSettings,
        mu: f64,
    ) -> Self {
        Self {
            names,
            offsets,
            settings,
            mu,
            stat: Vec::new(),
            prev: None,
            prev_wheels: Vec::with_capacity(names.len()),
            out: Vec::new(),
        }
    }

    /// The next grid point (a point without every wheel is skipped).
    pub(crate) fn push(&mut self, cur: &Sample) {
        let names = self.names;
        if cur.wheels.len() != names.len() {
            return;
        }
        if self.prev.is_none() {
            // Static wheel load: the wheelset's mean wheel load at the start.
            self.stat = (0..names.len())
                .map(|w| {
                    let p = w - w % 2;
                    0.5 * (cur.wheels[p].vertical_n + cur.wheels[p + 1].vertical_n)
                })
                .collect();
        }
        if let Some(at0) = self.prev {
            let mu = self.mu;
            let nadal = |w: &WheelSample| nadal_limit(w.contact_angle_rad, mu);
            let over = |w: &WheelSample| w.flange && w.l_over_v.is_some_and(|lv| lv > nadal(w));
            let at_cur = (cur.t, cur.s);
            for (w, name) in names.iter().enumerate() {
                let (a, b) = (&self.prev_wheels[w], &cur.wheels[w]);
                let offset = self.offsets[w];
                let out = &mut self.out;
                let mut push = |(t, s): (f64, f64), kind, threshold| {
                    out.push(Event {
                        t_s: t,
                        s_m: s,
                        wheel_s_m: s + offset,
                        kind,
                        wheel: name.clone(),
                        threshold,
                    })
                };
                if a.flange != b.flange {
                    let k = if b.flange {
                        EventKind::FlangeContactOnset
                    } else {
                        EventKind::FlangeContactLoss
                    };
                    push(at_cur, k, None);
                }
                if a.two_point != b.two_point {
                    let k = if b.two_point {
                        EventKind::TwoPointOnset
                    } else {
                        EventKind::TwoPointLoss
                    };
                    push(at_cur, k, None);
                }
                let lim = self.settings.unload_fraction * self.stat[w];
                let (g0, g1) = (a.vertical_n - lim, b.vertical_n - lim);
                if (g0 >= 0.0) != (g1 >= 0.0) {
                    let k = if g1 < 0.0 {
                        EventKind::WheelUnloading
                    } else {
                        EventKind::WheelReloading
                    };
                    push(crossing(at0, at_cur, g0, g1), k, Some(lim));
                }
                let (o0, o1) = (over(a), over(b));
                if o0 != o1 {
                    let k = if o1 {
                        EventKind::NadalExceeded
                    } else {
                        EventKind::NadalRecovered
                    };
                    let at = match (a.flange && b.flange, a.l_over_v, b.l_over_v) {
                        (true, Some(l0), Some(l1)) => {
                            crossing(at0, at_cur, l0 - nadal(a), l1 - nadal(b))
                        }
                        _ => at_cur,
                    };
                    push(at, k, Some(if o1 { nadal(b) } else { nadal(a) }));
                }
            }
        }
        self.prev = Some((cur.t, cur.s));
        self.prev_wheels.clear();
        self.prev_wheels.extend_from_slice(&cur.wheels);
    }

    /// The events in time order.
    pub(crate) fn finish(mut self) -> Vec<Event> {
        self.out.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nadal's limit: δ = 75°, μ = 0.5 gives (3.732 − 0.5)/(1 + 1.866) = 1.1277 (the value
    /// quoted throughout the derailment literature, e.g. Wu & Wilson in *Handbook of Railway
    /// Vehicle Dynamics*, 2006, §8.2: "about 1.13"); δ = 45°, μ = 0 gives 1.
    #[test]
    fn nadal_limit_values() {
        assert!((nadal_limit(75f64.to_radians(), 0.5) - 1.1277).abs() < 1e-4);
        assert!((nadal_limit(std::f64::consts::FRAC_PI_4, 0.0) - 1.0).abs() < 1e-12);
    }

    fn wheel(v: f64, lv: f64, flange: bool) -> WheelSample {
        WheelSample {
            lateral_n: lv * v,
            vertical_n: v,
            l_over_v: Some(lv),
            work_n: 0.0,
            contact_angle_rad: if flange { 1.2 } else { 0.05 },
            flange,
            two_point: flange,
        }
    }

    /// A synthetic history: the left wheel unloads linearly from 50 kN to 0 over 1 s while its
    /// L/V rises through Nadal's limit; the crossings are interpolated exactly (linear data),
    /// the regime changes reported at the first sample in the new regime.
    #[test]
    fn events_are_located_on_the_grid() {
        let grid: Vec<Sample> = (0..=10)
            .map(|k| {
                let f = k as f64 / 10.0;
                let flange = k >= 3;
                Sample {
                    t: f,
                    s: 10.0 * f,
                    wheelsets: vec![],
                    lead_outer_force_n: None,
                    flanging_work_n: None,
                    lead_outer_l_over_v: None,
                    wheels: vec![
                        wheel(50e3 * (1.0 - f), 2.0 * f, flange),
                        wheel(50e3, 0.0, false),
                    ],
                    breakaway_ratio: vec![2.0 * f],
                }
            })
            .collect();
        let names = vec!["ws left".to_string(), "ws right".to_string()];
        let ev = detect(&grid, &names, &[1.0, 1.0], &EventSettings::default(), 0.5);
        let find = |k: EventKind| {
            ev.iter()
                .find(|e| e.kind == k)
                .unwrap_or_else(|| panic!("{k:?} in {ev:?}"))
        };
        assert_eq!(find(EventKind::FlangeContactOnset).t_s, 0.3);
        assert_eq!(find(EventKind::TwoPointOnset).t_s, 0.3);
        // Static load 50 kN (mean of 50 and 50 at t = 0); threshold 5 kN reached at t = 0.9.
        let u = find(EventKind::WheelUnloading);
        assert!(
            (u.t_s - 0.9).abs() < 1e-12 && (u.s_m - 9.0).abs() < 1e-9,
            "{u:?}"
        );
        // L/V = 2t crosses Nadal's limit at δ = 1.2 rad, μ = 0.5.
        let lim = nadal_limit(1.2, 0.5);
        let n = find(EventKind::NadalExceeded);
        assert!((n.t_s - lim / 2.0).abs() < 1e-12, "{n:?} vs {}", lim / 2.0);
        assert!(ev.iter().all(|e| e.wheel == "ws left"));
        // The demand ratio 2t reaches 1 at t = 0.5.
        let b = breakaways(&grid, &["syaw".to_string()]);
        assert_eq!(b.len(), 1, "{b:?}");
        assert!((b[0].t_s - 0.5).abs() < 1e-12 && b[0].kind == EventKind::Breakaway);
        assert!(ev.windows(2).all(|w| w[0].t_s <= w[1].t_s));
    }
}
