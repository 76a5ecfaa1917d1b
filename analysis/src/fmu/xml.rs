//! `modelDescription.xml` (FMI 3.0) from a [`Layout`] and the compiler's [`Structure`].

use super::layout::{unit_dim, Causality, Initial, Layout, VarKind, Variability};
use super::structure::{Known, Structure};
use super::FmuKind;
use crate::setup::Assembly;
use std::collections::BTreeSet;
use std::fmt::Write;

pub(super) struct Description<'a> {
    pub assembly: &'a Assembly,
    pub layout: &'a Layout,
    pub structure: &'a Structure,
    pub kind: FmuKind,
    pub model_identifier: &'a str,
    pub tolerance: f64,
    pub fingerprint: &'a str,
    pub flexible_rails: bool,
}

/// XML attribute escaping.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\n' | '\r' | '\t' => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// The instantiation token of a set-up fingerprint (a GUID-shaped string).
pub(crate) fn token(fingerprint: &str) -> String {
    let f = format!("{fingerprint:0>32}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &f[0..8],
        &f[8..12],
        &f[12..16],
        &f[16..20],
        &f[20..32]
    )
}

fn known_vrs(layout: &Layout, deps: &BTreeSet<Known>) -> Vec<u32> {
    let mut out: Vec<u32> = layout
        .vars
        .iter()
        .filter(|v| match v.kind {
            VarKind::Position(j) => deps.contains(&Known::Q(j)),
            VarKind::Rate(j) => deps.contains(&Known::Qd(j)),
            VarKind::Input(k) => deps.contains(&Known::U(k)),
            _ => false,
        })
        .map(|v| v.vr)
        .collect();
    out.sort_unstable();
    out
}

fn deps_attr(vrs: &[u32], kind: &str) -> String {
    let list: Vec<String> = vrs.iter().map(u32::to_string).collect();
    let kinds: Vec<&str> = vrs.iter().map(|_| kind).collect();
    format!(
        " dependencies=\"{}\" dependenciesKind=\"{}\"",
        list.join(" "),
        kinds.join(" ")
    )
}

pub(super) fn model_description(d: &Description<'_>) -> String {
    let l = d.layout;
    let info = d.assembly.model.info();
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" description="{}" generationTool="railcurve {}" instantiationToken="{}" variableNamingConvention="flat">"#,
        esc(&info.name),
        esc(&format!(
            "railcurve model `{}` on deck `{}`: {} ({} DOFs, small rotations, {} rails); contact {}",
            info.name,
            d.assembly.decks.name(),
            info.doc.lines().next().unwrap_or(""),
            info.n_dof(),
            if d.flexible_rails {
                "laterally flexible"
            } else {
                "rigid"
            },
            d.assembly.contact.describe()
        )),
        env!("CARGO_PKG_VERSION"),
        token(d.fingerprint)
    );
    if matches!(d.kind, FmuKind::ModelExchange | FmuKind::Both) {
        let _ = writeln!(
            x,
            r#"  <ModelExchange modelIdentifier="{}" needsCompletedIntegratorStep="false" providesDirectionalDerivatives="true" canGetAndSetFMUState="false" canSerializeFMUState="false"/>"#,
            d.model_identifier
        );
    }
    if matches!(d.kind, FmuKind::CoSimulation | FmuKind::Both) {
        let _ = writeln!(
            x,
            r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" providesDirectionalDerivatives="true" canGetAndSetFMUState="false" canSerializeFMUState="false" hasEventMode="false" canReturnEarlyAfterIntermediateUpdate="false" providesIntermediateUpdate="false"/>"#,
            d.model_identifier
        );
    }
    // Units.
    let units: BTreeSet<&str> = l.vars.iter().filter_map(|v| v.unit.as_deref()).collect();
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in &units {
        let dim = unit_dim(u);
        let mut base = String::new();
        for (sym, e) in [("kg", dim[0]), ("m", dim[1]), ("s", dim[2])] {
            if e != 0 {
                let _ = write!(base, r#" {sym}="{e}""#);
            }
        }
        if u.starts_with("rad") {
            base.push_str(r#" rad="1""#);
        }
        let _ = writeln!(x, r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#, esc(u));
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(x, "  <LogCategories>");
    let _ = writeln!(
        x,
        r#"    <Category name="logStatistics" description="the Rodas3 integrator's work per co-simulation step and in total"/>"#
    );
    let _ = writeln!(
        x,
        r#"    <Category name="logStatusError" description="errors: bad values, failed evaluations and steps"/>"#
    );
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stopTime="10" tolerance="{:e}" stepSize="0.01"/>"#,
        d.tolerance
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for v in &l.vars {
        let mut a = format!(
            r#"    <Float64 name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            esc(&v.name),
            v.vr,
            esc(&v.description),
            match v.causality {
                Causality::Independent => "independent",
                Causality::Parameter => "parameter",
                Causality::Input => "input",
                Causality::Output => "output",
            },
            match v.variability {
                Variability::Tunable => "tunable",
                Variability::Continuous => "continuous",
            }
        );
        if let Some(i) = v.initial {
            let _ = write!(
                a,
                r#" initial="{}""#,
                match i {
                    Initial::Exact => "exact",
                    Initial::Calculated => "calculated",
                }
            );
        }
        if let Some(u) = &v.unit {
            let _ = write!(a, r#" unit="{}""#, esc(u));
        }
        if let Some(dv) = v.derivative {
            let _ = write!(a, r#" derivative="{dv}""#);
        }
        if let Some(s) = v.start {
            let _ = write!(a, r#" start="{s:e}""#);
        }
        a.push_str("/>");
        let _ = writeln!(x, "{a}");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let n = l.n_dof;
    let slot_deps = |slot: usize| d.structure.slot.get(slot).cloned().unwrap_or_default();
    let deps_of = |kind: VarKind| -> Option<(Vec<u32>, &'static str)> {
        match kind {
            VarKind::Position(i) => Some((
                vec![l.vars.iter().find(|v| v.kind == VarKind::Position(i))?.vr],
                "constant",
            )),
            VarKind::Rate(i) => Some((
                vec![l.vars.iter().find(|v| v.kind == VarKind::Rate(i))?.vr],
                "constant",
            )),
            VarKind::Acceleration(i) => {
                Some((known_vrs(l, d.structure.acceleration.get(i)?), "dependent"))
            }
            VarKind::Wheel(w, _) => {
                Some((known_vrs(l, &slot_deps(l.wheels.get(w)?.slot)), "dependent"))
            }
            VarKind::Flanging(_) => {
                let mut s = BTreeSet::new();
                for w in l.wheels.iter().take(2) {
                    s.extend(slot_deps(w.slot));
                }
                if let Some(k) = l.lead_curvature {
                    s.insert(Known::U(k));
                }
                Some((known_vrs(l, &s), "dependent"))
            }
            _ => None,
        }
    };
    for v in l.vars.iter().filter(|v| v.causality == Causality::Output) {
        let attr = deps_of(v.kind)
            .map(|(vrs, k)| deps_attr(&vrs, k))
            .unwrap_or_default();
        let _ = writeln!(x, r#"    <Output valueReference="{}"{attr}/>"#, v.vr);
    }
    for v in l.vars.iter().filter(|v| v.derivative.is_some()) {
        let attr = deps_of(v.kind)
            .map(|(vrs, k)| deps_attr(&vrs, k))
            .unwrap_or_default();
        let _ = writeln!(
            x,
            r#"    <ContinuousStateDerivative valueReference="{}"{attr}/>"#,
            v.vr
        );
    }
    for v in l
        .vars
        .iter()
        .filter(|v| v.causality == Causality::Output && v.initial == Some(Initial::Calculated))
    {
        let _ = writeln!(x, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
    }
    let _ = n;
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
