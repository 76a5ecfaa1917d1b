//! Shared helpers of the integration tests.
#![allow(dead_code)]

use railcurve::runtime::external::FnBlock;
use railcurve::runtime::{BlockError, Model};

/// A smooth, nonlinear stand-in for the wheel/rail block with an analytic Jacobian, so that the
/// chain rule through external blocks is exercised exactly. Layout as
/// `railcurve_runtime::contact::block` (13 inputs, 7 outputs).
pub fn test_block() -> Box<dyn railcurve::runtime::ExternalBlock> {
    Box::new(FnBlock::new(
        "test_contact",
        13,
        7,
        |x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>| {
            let (yy, yaw, yd, yawd, v, kappa, ql, qr, om) =
                (x[0], x[1], x[2], x[3], x[8], x[9], x[10], x[11], x[12]);
            let (f, l0, lam, r0) = (8e6, 0.75, 0.05, 0.46);
            if v.is_nan() || v <= 0.0 {
                return Err(BlockError::OutOfRange {
                    block: "test".into(),
                    input: "speed",
                    value: v,
                    min: 0.0,
                    max: f64::INFINITY,
                });
            }
            let s = (100.0 * yy).sin();
            y[0] = -2.0 * f * (yd / v - yaw) - 0.1 * ql * s;
            y[1] = -2.0 * f * l0 * (l0 * yawd / v + lam * yy / r0 - l0 * kappa);
            y[2] = -1e-3 * (ql + qr) * om;
            y[3] = 0.3 * y[0];
            y[4] = -0.2 * y[0];
            y[5] = 0.05 * yy;
            y[6] = 0.02 * yy * yy;
            if let Some(j) = jac {
                j.fill(0.0);
                let c = (100.0 * yy).cos();
                let row0 = [
                    -10.0 * ql * c,
                    2.0 * f,
                    -2.0 * f / v,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    2.0 * f * yd / (v * v),
                    0.0,
                    -0.1 * s,
                    0.0,
                    0.0,
                ];
                j[..13].copy_from_slice(&row0);
                j[13] = -2.0 * f * l0 * lam / r0;
                j[13 + 3] = -2.0 * f * l0 * l0 / v;
                j[13 + 8] = 2.0 * f * l0 * l0 * yawd / (v * v);
                j[13 + 9] = 2.0 * f * l0 * l0;
                j[26 + 10] = -1e-3 * om;
                j[26 + 11] = -1e-3 * om;
                j[26 + 12] = -1e-3 * (ql + qr);
                for k in 0..13 {
                    j[39 + k] = 0.3 * row0[k];
                    j[52 + k] = -0.2 * row0[k];
                }
                j[65] = 0.05;
                j[78] = 0.04 * yy;
            }
            Ok(())
        },
    ))
}

/// A block that honours [`railcurve::runtime::ExternalBlock::eval_columns`] strictly: the
/// Jacobian columns not asked for come back NaN, so generated code that read one of them would
/// produce NaN (the wheel/rail block leaves them zero, which a wrong mask would turn into a
/// silently wrong Jacobian instead).
pub struct NanOutsideColumns(pub Box<dyn railcurve::runtime::ExternalBlock>);

impl railcurve::runtime::ExternalBlock for NanOutsideColumns {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn n_inputs(&self) -> usize {
        self.0.n_inputs()
    }
    fn n_outputs(&self) -> usize {
        self.0.n_outputs()
    }
    fn eval(&self, x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>) -> Result<(), BlockError> {
        self.0.eval(x, y, jac)
    }
    fn eval_columns(
        &self,
        x: &[f64],
        y: &mut [f64],
        jac: &mut [f64],
        columns: &[bool],
    ) -> Result<(), BlockError> {
        self.0.eval(x, y, Some(&mut *jac))?;
        let n = self.0.n_inputs();
        for (k, v) in jac.iter_mut().enumerate() {
            if !columns[k % n] {
                *v = f64::NAN;
            }
        }
        Ok(())
    }
}

pub fn with_blocks<M: Model>(mut m: M) -> M {
    for s in 0..m.info().externals.len() {
        m.set_external(s, test_block()).unwrap();
    }
    m
}

/// A two-axle truck without carbody: frame (y, yaw) and two wheelsets (y, yaw) at x = ±a on
/// primary longitudinal springs k_px at ±d and lateral springs k_py. No spin DOF: the textbook
/// linear model takes the longitudinal creepages as they are.
pub mod linear_truck {
    railcurve::model! {
        model linear_truck {
            param m_w = 1500 kg;
            param i_w = 700 kg*m^2;
            param m_f = 2500 kg;
            param i_f = 2000 kg*m^2;
            param a = 1.25 m;
            param d = 1.0 m;
            param k_px = 5e6 N/m;
            param k_py = 3e6 N/m;
            param q = 55 kN;
            body frame { mass = m_f; inertia_yaw = i_f; dofs = [y, yaw]; }
            for ax in [lead = 1, trail = -1] {
                wheelset ws[ax] { x = ax * a; mass = m_w; inertia_yaw = i_w; dofs = [y, yaw]; }
                for s in [left = 1, right = -1] {
                    spring px[ax, s] between frame @ (ax * a, s * d, 0 m) and ws[ax] @ (0 m, s * d, 0 m) along x { k = k_px; }
                }
                spring py[ax] between frame @ (ax * a, 0 m, 0 m) and ws[ax] along y { k = 2 * k_py; }
                contact wr[ax] on ws[ax] { load_left = q; load_right = q; }
            }
        }
    }
}

/// The `[contact]` settings of the linear-theory checks: a cone of conicity `lambda` on
/// knife-edge rails (textbook kinematics, Δr = 2λy exactly), Kalker's linear law with fixed
/// coefficients f11 = f33 = `f` (f12 = f22 = 0), no gravitational stiffness, no spin creep.
pub fn linear_settings(f: f64, lambda: f64) -> railcurve::setup::ContactSettings {
    let (f, cone) = (format!("{f:e}"), format!("cone:{lambda}"));
    railcurve::setup::ContactSettings::from_pairs(&[
        ("wheel", cone.as_str()),
        ("rail", "knife-edge"),
        ("law", "linear"),
        ("f11_n", f.as_str()),
        ("f33_n", f.as_str()),
        ("f12_nm", "0"),
        ("f22_nm2", "0"),
        ("gravitational_stiffness", "false"),
        ("spin", "false"),
    ])
    .unwrap()
}

/// [`linear_settings`] resolved for a model of nominal radius `r0`.
pub fn linear_config(f: f64, lambda: f64, r0: f64) -> railcurve::setup::ContactConfig {
    railcurve::setup::ContactConfig::resolve(&linear_settings(f, lambda), Some(r0)).unwrap()
}

/// A built-in model on its default deck with `--set`-style overrides and contact overrides,
/// configured (contact not yet installed).
pub fn configured(
    model: &str,
    overrides: &[&str],
    contact: &[(&str, &str)],
) -> railcurve::setup::Configured {
    let mut s = railcurve::setup::SetupSpec::builtin(model)
        .set_all(&overrides.iter().map(|s| s.to_string()).collect::<Vec<_>>())
        .unwrap();
    for (k, v) in contact {
        s = s.contact(k, v);
    }
    s.configure().unwrap()
}

/// The largest difference between two solutions, relative to the largest magnitude in `a`
/// (the measure of "agree to 1e-9 of the largest unknown").
pub fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}
