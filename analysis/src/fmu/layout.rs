//! The variables of an exported FMU: one table, built from a set-up model, that both the
//! exporter (`modelDescription.xml`) and the FMU's shared library (get/set by value reference)
//! read, so the two cannot disagree.

use railcurve_runtime::{InputSlot, Model};

/// What a variable is bound to inside the instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    /// The independent variable, time (s).
    Time,
    /// Model parameter `i` (index into `ModelInfo::params`).
    Param(usize),
    /// A friction coefficient of the wheel/rail contact.
    Friction(FrictionKind),
    /// Entry `i` of the model's input vector `u`.
    Input(usize),
    /// Position `q_i` (a continuous state).
    Position(usize),
    /// Rate `q̇_i` (a continuous state, the derivative of `q_i`).
    Rate(usize),
    /// Acceleration `q̈_i = (M⁻¹ f)_i` (the derivative of `q̇_i`).
    Acceleration(usize),
    /// A quantity of wheel `w` (index into [`Layout::wheels`]).
    Wheel(usize, WheelQuantity),
    /// A quantity of the flanging (leading outer) wheel.
    Flanging(WheelQuantity),
}

/// The tread or the flange friction coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionKind {
    /// `mu`, the tread coefficient (also the flange's unless `flange_mu` is set).
    Tread,
    /// `flange_mu`.
    Flange,
}

/// Per-wheel outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WheelQuantity {
    /// Lateral force of the wheel on its rail, N, positive outward (field side).
    LateralForce,
    /// Vertical load, N.
    VerticalLoad,
    /// Normal force of the tread patch, N (0 when unloaded).
    TreadNormalForce,
    /// Normal force of the flange patch of two-point contact, N (0 in single-point contact).
    FlangeNormalForce,
    /// Longitudinal creepage of the most loaded patch.
    CreepageX,
    /// Lateral creepage of the most loaded patch (in its contact plane).
    CreepageY,
    /// Spin creepage of the most loaded patch, 1/m.
    Spin,
    /// Contact work summed over the wheel's patches, N (J/m).
    Work,
    /// Lateral force over vertical load (0 when the wheel carries no load).
    LOverV,
    /// Largest contact angle of the loaded patches, rad.
    ContactAngle,
}

impl WheelQuantity {
    /// Every per-wheel quantity, in output order.
    pub const ALL: [WheelQuantity; 10] = [
        WheelQuantity::LateralForce,
        WheelQuantity::VerticalLoad,
        WheelQuantity::TreadNormalForce,
        WheelQuantity::FlangeNormalForce,
        WheelQuantity::CreepageX,
        WheelQuantity::CreepageY,
        WheelQuantity::Spin,
        WheelQuantity::Work,
        WheelQuantity::LOverV,
        WheelQuantity::ContactAngle,
    ];
    /// The flanging-wheel outputs.
    pub const FLANGING: [WheelQuantity; 5] = [
        WheelQuantity::LateralForce,
        WheelQuantity::VerticalLoad,
        WheelQuantity::FlangeNormalForce,
        WheelQuantity::Work,
        WheelQuantity::LOverV,
    ];

    /// Variable-name suffix.
    pub fn name(self) -> &'static str {
        match self {
            WheelQuantity::LateralForce => "lateral_force",
            WheelQuantity::VerticalLoad => "vertical_load",
            WheelQuantity::TreadNormalForce => "tread_normal_force",
            WheelQuantity::FlangeNormalForce => "flange_normal_force",
            WheelQuantity::CreepageX => "creepage_x",
            WheelQuantity::CreepageY => "creepage_y",
            WheelQuantity::Spin => "spin_creepage",
            WheelQuantity::Work => "work",
            WheelQuantity::LOverV => "l_over_v",
            WheelQuantity::ContactAngle => "contact_angle",
        }
    }

    /// SI unit (`None`: dimensionless).
    pub fn unit(self) -> Option<&'static str> {
        match self {
            WheelQuantity::LateralForce
            | WheelQuantity::VerticalLoad
            | WheelQuantity::TreadNormalForce
            | WheelQuantity::FlangeNormalForce
            | WheelQuantity::Work => Some("N"),
            WheelQuantity::Spin => Some("1/m"),
            WheelQuantity::ContactAngle => Some("rad"),
            WheelQuantity::CreepageX | WheelQuantity::CreepageY | WheelQuantity::LOverV => None,
        }
    }

    /// What it means.
    pub fn meaning(self) -> &'static str {
        match self {
            WheelQuantity::LateralForce => {
                "lateral force of the wheel on its rail, positive outward (toward the field side)"
            }
            WheelQuantity::VerticalLoad => "vertical load of the wheel on its rail",
            WheelQuantity::TreadNormalForce => "normal force of the tread patch",
            WheelQuantity::FlangeNormalForce => {
                "normal force of the flange patch of two-point contact (0 in single-point contact)"
            }
            WheelQuantity::CreepageX => "longitudinal creepage of the wheel's most loaded patch",
            WheelQuantity::CreepageY => {
                "lateral creepage (in the contact plane) of the wheel's most loaded patch"
            }
            WheelQuantity::Spin => "spin creepage of the wheel's most loaded patch",
            WheelQuantity::Work => {
                "contact work (creep force times creepage) summed over the wheel's patches, J/m"
            }
            WheelQuantity::LOverV => {
                "L/V: lateral force on the rail (outward) over vertical load; 0 when unloaded"
            }
            WheelQuantity::ContactAngle => "largest contact angle of the wheel's loaded patches",
        }
    }
}

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// `independent` (time).
    Independent,
    /// `parameter`.
    Parameter,
    /// `input`.
    Input,
    /// `output`.
    Output,
}

/// FMI variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// `tunable`: may change between steps / in event mode.
    Tunable,
    /// `continuous`.
    Continuous,
}

/// FMI `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// `exact`: the start value is the initial value.
    Exact,
    /// `calculated`: computed from others.
    Calculated,
}

/// One FMU variable (all are `Float64`).
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Value reference.
    pub vr: u32,
    /// Name (flat naming convention).
    pub name: String,
    /// Binding.
    pub kind: VarKind,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial`, when the attribute is written.
    pub initial: Option<Initial>,
    /// Start value, SI.
    pub start: Option<f64>,
    /// SI unit (a unit definition of the model description), `None` when dimensionless.
    pub unit: Option<String>,
    /// Description.
    pub description: String,
    /// For a state derivative: the value reference of the state.
    pub derivative: Option<u32>,
}

/// A wheel of the model: the contact slot it belongs to and its side.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelRef {
    /// Index of the external-block slot (`ModelInfo::externals`).
    pub slot: usize,
    /// Body of the wheelset.
    pub body: usize,
    /// `true` for the left wheel.
    pub left: bool,
    /// Name prefix, e.g. `ws[lead].left`.
    pub name: String,
}

/// The variable table of an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Variables in value-reference order (`vars[k].vr == k`).
    pub vars: Vec<Variable>,
    /// Number of DOFs `n` (the FMU has `2n` continuous states: positions, then rates).
    pub n_dof: usize,
    /// Wheels, leading wheelset first, left before right.
    pub wheels: Vec<WheelRef>,
    /// For each input slot, the slot of its time rate (curvature → curvature rate, cant →
    /// cant rate, speed → acceleration, a user input → `NAME_rate`), used to extrapolate the
    /// input linearly inside a co-simulation step.
    pub rate_of: Vec<Option<usize>>,
    /// The curvature input at the leading wheelset (decides the outer side).
    pub lead_curvature: Option<usize>,
}

/// The name of the SI unit of dimension `[M, L, T]` (`None` for dimensionless), as written
/// in the unit definitions.
pub fn unit_name(dim: [i8; 3]) -> Option<String> {
    let known = match dim {
        [0, 0, 0] => return None,
        [1, 0, 0] => "kg",
        [0, 1, 0] => "m",
        [0, 0, 1] => "s",
        [0, 1, -1] => "m/s",
        [0, 1, -2] => "m/s2",
        [0, -1, 0] => "1/m",
        [0, 0, -1] => "1/s",
        [0, -1, -1] => "1/(m.s)",
        [1, 1, -2] => "N",
        [1, 0, -2] => "N/m",
        [1, 0, -1] => "N.s/m",
        [1, 2, -2] => "N.m",
        [1, 2, -1] => "N.m.s",
        [1, 2, 0] => "kg.m2",
        [1, -1, -2] => "Pa",
        _ => "",
    };
    if !known.is_empty() {
        return Some(known.to_string());
    }
    let part = |sym: &str, e: i8| match e {
        0 => String::new(),
        1 => sym.to_string(),
        e => format!("{sym}{e}"),
    };
    let parts: Vec<String> = [part("kg", dim[0]), part("m", dim[1]), part("s", dim[2])]
        .into_iter()
        .filter(|p| !p.is_empty())
        .collect();
    Some(parts.join("."))
}

/// `[M, L, T]` of a unit name this module writes (inverse of [`unit_name`] for the named ones;
/// angles are dimensionless with the unit `rad`).
pub fn unit_dim(name: &str) -> [i8; 3] {
    match name {
        "kg" => [1, 0, 0],
        "m" => [0, 1, 0],
        "s" => [0, 0, 1],
        "m/s" => [0, 1, -1],
        "m/s2" => [0, 1, -2],
        "1/m" => [0, -1, 0],
        "1/s" | "rad/s" => [0, 0, -1],
        "rad/s2" => [0, 0, -2],
        "1/(m.s)" => [0, -1, -1],
        "N" => [1, 1, -2],
        "N/m" => [1, 0, -2],
        "N.s/m" => [1, 0, -1],
        "N.m" => [1, 2, -2],
        "N.m.s" => [1, 2, -1],
        "kg.m2" => [1, 2, 0],
        "Pa" => [1, -1, -2],
        "rad" => [0, 0, 0],
        other => {
            // The generic form kg{a}.m{b}.s{c}.
            let mut d = [0i8; 3];
            for p in other.split('.') {
                let (sym, k) = if let Some(e) = p.strip_prefix("kg") {
                    (e, 0)
                } else if let Some(e) = p.strip_prefix('m') {
                    (e, 1)
                } else if let Some(e) = p.strip_prefix('s') {
                    (e, 2)
                } else {
                    continue;
                };
                d[k] = if sym.is_empty() {
                    1
                } else {
                    sym.parse().unwrap_or(0)
                };
            }
            d
        }
    }
}

fn rate_unit(position_unit: &str) -> &'static str {
    if position_unit == "m" {
        "m/s"
    } else {
        "rad/s"
    }
}

fn accel_unit(position_unit: &str) -> &'static str {
    if position_unit == "m" {
        "m/s2"
    } else {
        "rad/s2"
    }
}

/// The start values a layout gives its parameters, inputs and states.
#[derive(Debug, Clone, PartialEq)]
pub struct Starts {
    /// Parameter values, SI (the set-up's, in `ModelInfo::params` order).
    pub params: Vec<f64>,
    /// Tread friction coefficient.
    pub mu: f64,
    /// Flange friction coefficient.
    pub flange_mu: f64,
    /// Speed input, m/s.
    pub speed_mps: f64,
    /// Parameter descriptions (DSL doc with the value's origin).
    pub param_docs: Vec<String>,
}

impl Layout {
    /// The variables of `model` (parameters set, contact installed) with start values
    /// `starts`.
    pub fn new(model: &dyn Model, starts: &Starts) -> Self {
        let info = model.info();
        let x_body = model.body_positions();
        let n = info.n_dof();
        let mut vars: Vec<Variable> = Vec::new();
        push(
            &mut vars,
            "time".into(),
            VarKind::Time,
            Causality::Independent,
            Variability::Continuous,
            None,
            None,
            Some("s".into()),
            "simulation time".into(),
            None,
        );
        for (i, p) in info.params.iter().enumerate() {
            push(
                &mut vars,
                p.name.clone(),
                VarKind::Param(i),
                Causality::Parameter,
                Variability::Tunable,
                Some(Initial::Exact),
                Some(starts.params[i]),
                unit_name(p.dim),
                starts
                    .param_docs
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| p.doc.clone()),
                None,
            );
        }
        if info.externals.iter().any(|e| e.kind == "wheel_rail") {
            push(
                &mut vars,
                "contact.mu".into(),
                VarKind::Friction(FrictionKind::Tread),
                Causality::Parameter,
                Variability::Tunable,
                Some(Initial::Exact),
                Some(starts.mu),
                None,
                "tread coefficient of friction of every wheel/rail contact (also the flange's until contact.flange_mu is set)".into(),
                None,
            );
            push(
                &mut vars,
                "contact.flange_mu".into(),
                VarKind::Friction(FrictionKind::Flange),
                Causality::Parameter,
                Variability::Tunable,
                Some(Initial::Exact),
                Some(starts.flange_mu),
                None,
                "flange coefficient of friction of every wheel/rail contact".into(),
                None,
            );
        }
        let body = |b: usize| info.bodies[b].name.clone();
        let at = |b: usize| {
            format!(
                "at body `{}` ({:+.4} m ahead of the vehicle reference point)",
                body(b),
                x_body[b]
            )
        };
        for (k, slot) in info.inputs.iter().enumerate() {
            let name = input_name(info, slot);
            let (unit, description, start) = match slot {
                InputSlot::Speed => (
                    Some("m/s".to_string()),
                    "vehicle speed V along the track (constant within a co-simulation step unless acceleration is set)".to_string(),
                    starts.speed_mps,
                ),
                InputSlot::Acceleration => (
                    Some("m/s2".to_string()),
                    "vehicle acceleration dV/dt".to_string(),
                    0.0,
                ),
                InputSlot::Curvature { body: b } => (
                    Some("1/m".into()),
                    format!("track curvature 1/R {} (positive for a curve turning right)", at(*b)),
                    0.0,
                ),
                InputSlot::CurvatureRate { body: b } => (
                    Some("1/(m.s)".into()),
                    format!("time rate of the track curvature {}, V dkappa/ds", at(*b)),
                    0.0,
                ),
                InputSlot::Cant { body: b } => (
                    Some("rad".into()),
                    format!("superelevation (cant) angle {}", at(*b)),
                    0.0,
                ),
                InputSlot::CantRate { body: b } => (
                    Some("rad/s".into()),
                    format!("time rate of the cant angle {}", at(*b)),
                    0.0,
                ),
                InputSlot::User { name, dim } => (
                    unit_name(*dim),
                    if name.starts_with("irr_") {
                        if name.ends_with("_rate") {
                            format!("time rate of the lateral rail irregularity `{}` (V times its slope)", name.trim_end_matches("_rate"))
                        } else {
                            format!("lateral irregularity (alignment) of a rail at an axle, `{name}`: left or right rail, positive left")
                        }
                    } else {
                        format!("user input `{name}` of the model")
                    },
                    0.0,
                ),
            };
            push(
                &mut vars,
                name,
                VarKind::Input(k),
                Causality::Input,
                Variability::Continuous,
                None,
                Some(start),
                unit,
                description,
                None,
            );
        }
        let q0 = vars.len() as u32;
        for (i, d) in info.dofs.iter().enumerate() {
            push(
                &mut vars,
                d.name.clone(),
                VarKind::Position(i),
                Causality::Output,
                Variability::Continuous,
                Some(Initial::Exact),
                Some(0.0),
                Some(d.kind.unit().to_string()),
                format!(
                    "{} of body `{}` relative to its track frame (state)",
                    dof_words(d.kind),
                    info.bodies[d.body].name
                ),
                None,
            );
        }
        let v0 = vars.len() as u32;
        for (i, d) in info.dofs.iter().enumerate() {
            push(
                &mut vars,
                format!("der({})", d.name),
                VarKind::Rate(i),
                Causality::Output,
                Variability::Continuous,
                Some(Initial::Exact),
                Some(0.0),
                Some(rate_unit(d.kind.unit()).to_string()),
                format!("rate of {} (state)", d.name),
                Some(q0 + i as u32),
            );
        }
        for (i, d) in info.dofs.iter().enumerate() {
            push(
                &mut vars,
                format!("der(der({}))", d.name),
                VarKind::Acceleration(i),
                Causality::Output,
                Variability::Continuous,
                Some(Initial::Calculated),
                None,
                Some(accel_unit(d.kind.unit()).to_string()),
                format!("acceleration of {}: (M^-1 f)_i", d.name),
                Some(v0 + i as u32),
            );
        }
        // Wheels, leading wheelset first.
        let mut ws: Vec<usize> = (0..info.bodies.len())
            .filter(|&b| info.bodies[b].wheelset)
            .collect();
        ws.sort_by(|a, b| x_body[*b].total_cmp(&x_body[*a]));
        let mut wheels = Vec::new();
        for &b in &ws {
            if let Some(slot) = info
                .externals
                .iter()
                .position(|e| e.body == Some(b) && e.kind == "wheel_rail")
            {
                for left in [true, false] {
                    wheels.push(WheelRef {
                        slot,
                        body: b,
                        left,
                        name: format!("{}.{}", body(b), if left { "left" } else { "right" }),
                    });
                }
            }
        }
        for (w, wheel) in wheels.iter().enumerate() {
            for q in WheelQuantity::ALL {
                push(
                    &mut vars,
                    format!("{}.{}", wheel.name, q.name()),
                    VarKind::Wheel(w, q),
                    Causality::Output,
                    Variability::Continuous,
                    Some(Initial::Calculated),
                    None,
                    q.unit().map(str::to_string),
                    format!(
                        "{} wheel of `{}`: {}",
                        if wheel.left { "left" } else { "right" },
                        body(wheel.body),
                        q.meaning()
                    ),
                    None,
                );
            }
        }
        if !wheels.is_empty() {
            for q in WheelQuantity::FLANGING {
                push(
                &mut vars,
                    format!("flanging_wheel.{}", q.name()),
                    VarKind::Flanging(q),
                    Causality::Output,
                    Variability::Continuous,
                    Some(Initial::Calculated),
                    None,
                    q.unit().map(str::to_string),
                    format!("flanging wheel (the leading wheelset's outer wheel: left when its track.curvature input is >= 0, else right): {}", q.meaning()),
                    None,
                );
            }
        }
        let slot_of = |want: &InputSlot| info.inputs.iter().position(|s| s == want);
        let rate_of = info
            .inputs
            .iter()
            .map(|s| match s {
                InputSlot::Speed => slot_of(&InputSlot::Acceleration),
                InputSlot::Curvature { body } => slot_of(&InputSlot::CurvatureRate { body: *body }),
                InputSlot::Cant { body } => slot_of(&InputSlot::CantRate { body: *body }),
                InputSlot::User { name, .. } if !name.ends_with("_rate") => info
                    .inputs
                    .iter()
                    .position(|o| matches!(o, InputSlot::User { name: r, .. } if *r == format!("{name}_rate"))),
                _ => None,
            })
            .collect();
        let lead_curvature = wheels
            .first()
            .and_then(|w| slot_of(&InputSlot::Curvature { body: w.body }));
        Layout {
            vars,
            n_dof: n,
            wheels,
            rate_of,
            lead_curvature,
        }
    }

    /// The variable of value reference `vr`.
    pub fn var(&self, vr: u32) -> Option<&Variable> {
        self.vars.get(vr as usize)
    }

    /// The value reference of the variable named `name`.
    pub fn vr_of(&self, name: &str) -> Option<u32> {
        self.vars.iter().find(|v| v.name == name).map(|v| v.vr)
    }

    /// Value reference of position `q_0` (states are `q_0..q_{n-1}`, then the rates).
    pub fn first_state(&self) -> u32 {
        self.vars
            .iter()
            .find(|v| matches!(v.kind, VarKind::Position(0)))
            .map_or(0, |v| v.vr)
    }
}

/// The FMU name of input slot `slot`: `speed`, `acceleration`, `track.curvature[BODY]`,
/// `track.curvature_rate[BODY]`, `track.cant[BODY]`, `track.cant_rate[BODY]`, or a user
/// input's own name.
pub fn input_name(info: &railcurve_runtime::ModelInfo, slot: &InputSlot) -> String {
    let body = |b: &usize| info.bodies[*b].name.clone();
    match slot {
        InputSlot::Speed => "speed".into(),
        InputSlot::Acceleration => "acceleration".into(),
        InputSlot::Curvature { body: b } => format!("track.curvature[{}]", body(b)),
        InputSlot::CurvatureRate { body: b } => format!("track.curvature_rate[{}]", body(b)),
        InputSlot::Cant { body: b } => format!("track.cant[{}]", body(b)),
        InputSlot::CantRate { body: b } => format!("track.cant_rate[{}]", body(b)),
        InputSlot::User { name, .. } => name.clone(),
    }
}

#[allow(clippy::too_many_arguments)]
fn push(
    vars: &mut Vec<Variable>,
    name: String,
    kind: VarKind,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    start: Option<f64>,
    unit: Option<String>,
    description: String,
    derivative: Option<u32>,
) -> u32 {
    let vr = vars.len() as u32;
    vars.push(Variable {
        vr,
        name,
        kind,
        causality,
        variability,
        initial,
        start,
        unit,
        description,
        derivative,
    });
    vr
}

fn dof_words(kind: railcurve_runtime::DofKind) -> &'static str {
    use railcurve_runtime::DofKind as K;
    match kind {
        K::Longitudinal => "longitudinal displacement",
        K::Lateral => "lateral displacement (positive left)",
        K::Vertical => "vertical displacement (positive up)",
        K::Roll => "roll angle",
        K::Pitch => "pitch angle",
        K::Yaw => "yaw angle",
        K::Spin => "spin perturbation angle",
    }
}
