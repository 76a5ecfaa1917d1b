//! The contracts between models and analyses, declared in one place.
//!
//! A DSL model is free in its topology, but some analyses need to find particular quantities
//! in it: the nominal rolling radius that the wheel/rail block and the model must share, the
//! track-irregularity inputs at each axle, the stiffnesses from which a truck's shear and
//! bending stiffness follow, the wheelset misalignments of the studies. They are looked up by
//! the names declared here, nowhere else; a model that lacks a name gets a clear error or the
//! documented fallback, never a silent zero.

use railcurve_runtime::{InputSlot, Model, ModelInfo};

/// Parameter holding the nominal rolling radius `r0` (m). When a model has it, the contact
/// table and block use it as their nominal radius, so that the spin reference `V/r0` is the
/// same in the model and the block.
pub const NOMINAL_RADIUS: &str = "r0";

/// Parameters of the steering elements of the radial trucks: interaxle shear `k_s2` and
/// bending `k_b2` stiffness, the forced-steering linkage `k_fs` with its gain `g_fs` (FSR I)
/// and the steered-bending gain `g_b` (FSR II). A model that has some of them, all zero,
/// behaves as a conventional truck.
pub const STEERING_PARAMS: &[&str] = &["k_s2", "k_b2", "k_fs", "g_fs", "g_b"];

/// Wheelset misalignment parameters of the two-axle trucks (seed Appendix C, fig. C.12): yaw
/// of the leading and trailing axle in the truck (rad), lateral offset of each (m).
pub const MISALIGNMENT_PARAMS: [&str; 4] =
    ["yaw_mis_lead", "yaw_mis_trail", "y_mis_lead", "y_mis_trail"];

/// Drive (traction) torque parameters of the leading and trailing axle of the truck models, N·m.
pub const DRIVE_TORQUE_PARAMS: [&str; 2] = ["t_lead", "t_trail"];

/// The parameters from which the shear and bending stiffness of a two-axle truck follow
/// ([`shear_bending`]): primary longitudinal stiffness per axlebox `k_px` at lateral semi-spacing
/// `d_p`, primary lateral stiffness per axlebox `k_py`, half wheelbase `a`, and (when the model
/// has them) the forced-steering linkage `k_fs` and the interaxle `k_b2`, `k_s2`.
pub mod truck {
    /// Primary longitudinal stiffness per axlebox, N/m.
    pub const K_PX: &str = "k_px";
    /// Lateral semi-spacing of the primary longitudinal springs, m.
    pub const D_P: &str = "d_p";
    /// Primary lateral stiffness per axlebox, N/m.
    pub const K_PY: &str = "k_py";
    /// Half wheelbase, m.
    pub const A: &str = "a";
    /// Forced-steering linkage stiffness, N·m/rad.
    pub const K_FS: &str = "k_fs";
    /// Interaxle bending stiffness, N·m/rad.
    pub const K_B2: &str = "k_b2";
    /// Interaxle shear stiffness, N/m.
    pub const K_S2: &str = "k_s2";
}

/// Body of the left rail in the models with laterally flexible rails (`rail_left`, or
/// `rail_left[TAGS]` under the wheelset `ws[TAGS]` of a flexible-rail variant); a model without
/// it runs on rigid rails (flange-force peaks over short irregularities are then upper bounds).
pub const FLEXIBLE_RAIL_BODY: &str = "rail_left";

/// Whether `model` runs on laterally flexible rails ([`FLEXIBLE_RAIL_BODY`], indexed or not).
pub fn has_flexible_rails(model: &dyn Model) -> bool {
    model.info().bodies.iter().any(|b| {
        b.name == FLEXIBLE_RAIL_BODY
            || b.name
                .strip_prefix(FLEXIBLE_RAIL_BODY)
                .is_some_and(|rest| rest.starts_with('['))
    })
}

/// The value of parameter `name` of `model`, if it has one.
pub fn param(model: &dyn Model, name: &str) -> Option<f64> {
    model
        .info()
        .param_index(name)
        .and_then(|i| model.param_values().get(i).copied())
}

/// The steering parameters `model` has, if all of them are zero (the model then behaves as a
/// conventional truck); `None` if it has none or any is non-zero.
pub fn idle_steering(model: &dyn Model) -> Option<Vec<&'static str>> {
    let present: Vec<(&'static str, f64)> = STEERING_PARAMS
        .iter()
        .filter_map(|&k| param(model, k).map(|v| (k, v)))
        .collect();
    if !present.is_empty() && present.iter().all(|(_, v)| *v == 0.0) {
        Some(present.into_iter().map(|(k, _)| k).collect())
    } else {
        None
    }
}

/// Total shear and bending stiffness `(k_s, k_b)` (N/m, N·m/rad) of a two-axle truck (the
/// seed's §2.5.4, fig. 2.17; Wickens, *Fundamentals of Rail Vehicle Dynamics*, §4.7): the direct
/// interaxle stiffnesses plus the paths through the frame. With primary longitudinal springs
/// `k_px` at `±d_p` and lateral springs `k_py` per axlebox, each wheelset is held to the frame
/// by a yaw stiffness `k_ψ = 2 k_px d_p² (+ k_fs` of a forced-steering linkage) and a lateral
/// stiffness `2 k_py`; the two wheelsets in series through a free frame give
///
/// ```text
///   k_b = k_b2 + k_ψ / 2,      k_s = k_s2 + k_py (k_ψ/2) / (k_py a² + k_ψ/2)
/// ```
///
/// `None` if the model lacks `k_px`, `d_p`, `k_py` or `a` (the optional `k_fs`, `k_b2`, `k_s2`
/// count as zero when absent).
pub fn shear_bending(model: &dyn Model) -> Option<(f64, f64)> {
    let p = |k: &str| param(model, k);
    let opt = |k: &str| p(k).unwrap_or(0.0);
    let (k_px, d_p, k_py, a) = (
        p(truck::K_PX)?,
        p(truck::D_P)?,
        p(truck::K_PY)?,
        p(truck::A)?,
    );
    let k_psi = 2.0 * k_px * d_p.powi(2) + opt(truck::K_FS);
    let kb = opt(truck::K_B2) + 0.5 * k_psi;
    let ks = opt(truck::K_S2) + k_py * 0.5 * k_psi / (k_py * a.powi(2) + 0.5 * k_psi);
    Some((ks, kb))
}

/// Which rail an irregularity input describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rail {
    /// The left rail.
    Left,
    /// The right rail.
    Right,
}

/// A track-irregularity input of a model: `irr_{left|right}[_TAG][_rate]`, the lateral offset
/// of one rail head (m), or its time rate (m/s), at one wheelset. `TAG` names the wheelset by
/// the index tags of its body, joined by `_`: `irr_left_lead` belongs to `ws[lead]`,
/// `irr_left_front_lead` to `ws[front, lead]`; without a tag the input belongs to the model's
/// only wheelset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IrregularityInput {
    /// Index in the model's input vector.
    pub slot: usize,
    /// Which rail.
    pub rail: Rail,
    /// The wheelset body it is sampled at.
    pub body: usize,
    /// `true` for the time rate (`_rate` suffix).
    pub rate: bool,
}

/// Why a model's irregularity inputs could not be resolved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContractError {
    /// An `irr_*` input names no wheelset of the model.
    #[error("model `{model}`: input `{input}` names no wheelset (an irregularity input is `irr_left[_TAG]` or `irr_right[_TAG]`, TAG the wheelset's index tags joined by `_`; this model's wheelsets are {wheelsets})")]
    IrregularityAxle {
        /// Model name.
        model: String,
        /// Input name.
        input: String,
        /// The wheelsets and their tags.
        wheelsets: String,
    },
}

/// The index tags of a body name joined by `_`: `ws[front, lead]` → `front_lead`, `ws` → ``.
fn body_tag(name: &str) -> String {
    match (name.find('['), name.rfind(']')) {
        (Some(a), Some(b)) if b > a => name[a + 1..b]
            .split(',')
            .map(str::trim)
            .collect::<Vec<_>>()
            .join("_"),
        _ => String::new(),
    }
}

/// The irregularity inputs of a model, each with its rail and wheelset ([`IrregularityInput`]).
/// Inputs not starting with `irr_left` or `irr_right` are not irregularities.
pub fn irregularity_inputs(info: &ModelInfo) -> Result<Vec<IrregularityInput>, ContractError> {
    let wheelsets: Vec<(usize, String)> = info
        .bodies
        .iter()
        .enumerate()
        .filter(|(_, b)| b.wheelset)
        .map(|(i, b)| (i, body_tag(&b.name)))
        .collect();
    let mut out = Vec::new();
    for (slot, s) in info.inputs.iter().enumerate() {
        let InputSlot::User { name, .. } = s else {
            continue;
        };
        let (base, rate) = match name.strip_suffix("_rate") {
            Some(b) => (b, true),
            None => (name.as_str(), false),
        };
        let (rail, tag) = if let Some(t) = base.strip_prefix("irr_left") {
            (Rail::Left, t)
        } else if let Some(t) = base.strip_prefix("irr_right") {
            (Rail::Right, t)
        } else {
            continue;
        };
        let body = match tag.strip_prefix('_') {
            Some(tag) => wheelsets.iter().find(|(_, t)| t == tag).map(|(b, _)| *b),
            None if tag.is_empty() && wheelsets.len() == 1 => Some(wheelsets[0].0),
            None => None,
        };
        let Some(body) = body else {
            return Err(ContractError::IrregularityAxle {
                model: info.name.clone(),
                input: name.clone(),
                wheelsets: wheelsets
                    .iter()
                    .map(|(b, t)| format!("`{}` (tag `{t}`)", info.bodies[*b].name))
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        };
        out.push(IrregularityInput {
            slot,
            rail,
            body,
            rate,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each of the full vehicle's eight irregularity inputs belongs to its own wheelset (the
    /// body `ws[front, lead]` for `irr_left_front_lead`, ...), the truck's to `ws[lead]` and
    /// `ws[trail]`, the single wheelset's untagged ones to `ws`.
    #[test]
    fn irregularity_inputs_find_their_wheelsets() {
        let m = (railcurve_models::find("vehicle-conventional")
            .unwrap()
            .build)();
        let info = m.info();
        let irr = irregularity_inputs(info).unwrap();
        assert_eq!(irr.len(), 16, "8 offsets and their 8 rates");
        assert_eq!(irr.iter().filter(|i| i.rate).count(), 8);
        for i in &irr {
            let InputSlot::User { name, .. } = &info.inputs[i.slot] else {
                panic!()
            };
            let body = &info.bodies[i.body].name;
            let tag = name
                .trim_end_matches("_rate")
                .trim_start_matches("irr_left_")
                .trim_start_matches("irr_right_");
            assert_eq!(body_tag(body), tag, "{name} at {body}");
            assert_eq!(i.rail == Rail::Left, name.starts_with("irr_left"));
        }
        let bodies: std::collections::BTreeSet<usize> = irr.iter().map(|i| i.body).collect();
        assert_eq!(bodies.len(), 4, "four different axles");
        let m = (railcurve_models::find("conventional").unwrap().build)();
        let irr = irregularity_inputs(m.info()).unwrap();
        let names: Vec<&str> = irr
            .iter()
            .map(|i| m.info().bodies[i.body].name.as_str())
            .collect();
        assert_eq!(names.len(), 8, "{names:?}");
        assert_eq!(names.iter().filter(|n| **n == "ws[lead]").count(), 4);
        let m = (railcurve_models::find("wheelset").unwrap().build)();
        let irr = irregularity_inputs(m.info()).unwrap();
        assert!(irr.iter().all(|i| m.info().bodies[i.body].name == "ws"));
    }

    /// The shear/bending stiffness of a truck with rigid interaxle elements reduces to the
    /// primary path: k_b = k_px d_p², k_s = k_py k_px d_p² / (k_py a² + k_px d_p²).
    #[test]
    fn shear_bending_of_the_conventional_truck() {
        let m = (railcurve_models::find("conventional").unwrap().build)();
        let (ks, kb) = shear_bending(m.as_ref()).unwrap();
        let p = |k| param(m.as_ref(), k).unwrap();
        let kpsi2 = p("k_px") * p("d_p").powi(2);
        assert!((kb - kpsi2).abs() <= 1e-12 * kb);
        let ks0 = p("k_py") * kpsi2 / (p("k_py") * p("a").powi(2) + kpsi2);
        assert!((ks - ks0).abs() <= 1e-12 * ks);
        let osc = (railcurve_models::find("oscillator").unwrap().build)();
        assert_eq!(shear_bending(osc.as_ref()), None);
    }

    /// The flexible-rail variants run on flexible rails whether their rail bodies are indexed
    /// (`rail_left[front, lead]` in the full vehicle) or not (`rail_left` under the single
    /// wheelset); their rigid bases do not; the composed vehicle's irregularity inputs still
    /// find their wheelsets.
    #[test]
    fn flexible_rails_are_found_in_every_variant() {
        use railcurve_models::{variant, Rails, BUILTINS};
        for b in BUILTINS.iter().filter(|b| b.rails == Rails::Flexible) {
            assert!(has_flexible_rails((b.build)().as_ref()), "{}", b.name);
            let base = variant(b.name, Rails::Rigid).unwrap();
            assert!(
                !has_flexible_rails((base.build)().as_ref()),
                "{}",
                base.name
            );
        }
        let v = (variant("vehicle-conventional", Rails::Flexible)
            .unwrap()
            .build)();
        let irr = irregularity_inputs(v.info()).unwrap();
        // Two rails at four axles, each value with its rate.
        assert_eq!(irr.len(), 16);
        assert!(irr
            .iter()
            .all(|i| v.info().bodies[i.body].name.starts_with("ws[")));
    }
}
