//! Profile readers: plain two-column text and SIMPACK `.prw` / `.prr`.
//!
//! # Plain text
//!
//! One point per line, `y z` in **millimetres**, separated by whitespace, commas or semicolons.
//! Everything after `#` or `!` is a comment; blank lines are skipped; a leading byte-order mark
//! is skipped and `\r\n` line ends are read as `\n`. The numbers are taken in
//! this module's conventions (see [`super`]) unless [`ImportOptions`] asks to mirror `y` or flip
//! `z` first.
//!
//! # SIMPACK `.prw` (wheel) / `.prr` (rail)
//!
//! The header field `type` (0 = rail, 1 = wheel) gives the kind. Points are read between
//! `point.begin` and `point.end` (2 or 3 columns: `y z [weight]`; lines starting with `!` are
//! comments). The `spline.begin` block's fields are honoured as follows, in this order:
//! `shift.y`, `shift.z` are added to the raw numbers (file units); `mirror.y = 1` negates `y`;
//! `mirror.z = 1` negates `z`; `inversion = 1` reverses the point order; `units.len.f` (file
//! units per metre) converts to metres. The result is in SIMPACK's profile frame, where — as the
//! two benchmark files show — `y` is positive toward the **field side** for both bodies and `z`
//! positive **downward** (for a wheel: the radius increment, for a rail: depth). It is converted
//! to railcurve's frame by `y → −y` for both and, for rails, `z → −z`.
//!
//! Checked against the two Manchester benchmark v3 files: the wheel file (`mirror.y = 1`,
//! `inversion = 1`) comes out with the flange at `y ≈ +30…+70 mm` and `z(0) = 0`; the rail file
//! with its gauge face at positive `y` and its top at `z = 0`. Both files have zero shifts, so
//! the shift-before-mirror order is not verified against SIMPACK itself. Fields this reader
//! cannot honour (`rotate ≠ 0`, active `bound.*`, `point.dist.min > 0`, `approx.smooth > 0`)
//! are rejected with [`ProfileError::Unsupported`] rather than ignored.

use super::{Profile, ProfileError, ProfileKind};
use std::path::Path;

/// Options for reading plain-text profiles whose conventions differ from railcurve's.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(default)]
pub struct ImportOptions {
    /// Negate `y` of every point before use.
    pub mirror_y: bool,
    /// Negate `z` of every point before use.
    pub flip_z: bool,
}

fn parse_number(file: &str, line: usize, token: &str) -> Result<f64, ProfileError> {
    token.parse::<f64>().map_err(|_| ProfileError::Unparsable {
        file: file.to_string(),
        line,
        token: token.to_string(),
    })
}

/// `text` without a leading UTF-8 byte-order mark (spreadsheet exports write one).
fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

fn strip_comment(line: &str) -> &str {
    match line.find(['#', '!']) {
        Some(i) => &line[..i],
        None => line,
    }
}

fn tokens(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| c.is_whitespace() || c == ',' || c == ';')
        .filter(|t| !t.is_empty())
}

/// Read a plain two-column text profile (`y z` in mm) of the given kind. `label` names the
/// source in error messages.
pub fn read_text(
    text: &str,
    label: &str,
    kind: ProfileKind,
    options: ImportOptions,
) -> Result<Profile, ProfileError> {
    let text = strip_bom(text);
    let mut points = Vec::new();
    let mut lines = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let body = strip_comment(raw);
        let toks: Vec<&str> = tokens(body).collect();
        if toks.is_empty() {
            continue;
        }
        if toks.len() != 2 {
            return Err(ProfileError::Columns {
                file: label.to_string(),
                line: line_no,
                expected: "2 (y z)",
                found: toks.len(),
            });
        }
        let mut y = parse_number(label, line_no, toks[0])? * 1e-3;
        let mut z = parse_number(label, line_no, toks[1])? * 1e-3;
        if options.mirror_y {
            y = -y;
        }
        if options.flip_z {
            z = -z;
        }
        points.push((y, z));
        lines.push(line_no);
    }
    Profile::from_points(label, kind, &points, Some(&lines))
}

#[derive(Debug, Clone, Copy)]
struct SimpackHeader {
    kind: Option<ProfileKind>,
    mirror_y: bool,
    mirror_z: bool,
    inversion: bool,
    unit_factor: f64,
    shift_y: f64,
    shift_z: f64,
}

/// Read a SIMPACK `.prw` / `.prr` profile from its text. `label` names the source in errors.
pub fn read_simpack(text: &str, label: &str) -> Result<Profile, ProfileError> {
    let text = strip_bom(text);
    let mut h = SimpackHeader {
        kind: None,
        mirror_y: false,
        mirror_z: false,
        inversion: false,
        unit_factor: 1.0,
        shift_y: 0.0,
        shift_z: 0.0,
    };
    let mut in_points = false;
    let mut raw: Vec<(f64, f64)> = Vec::new();
    let mut lines: Vec<usize> = Vec::new();
    let mut bound = [1.0_f64, 0.0, 1.0, 0.0];
    let mut bound_line = 0usize;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let trimmed = line.trim();
        if trimmed.starts_with('!') || trimmed.is_empty() {
            continue;
        }
        let body = strip_comment(trimmed).trim();
        if body == "point.begin" {
            in_points = true;
            continue;
        }
        if body == "point.end" {
            in_points = false;
            continue;
        }
        if in_points {
            let toks: Vec<&str> = tokens(body).collect();
            if toks.len() != 2 && toks.len() != 3 {
                return Err(ProfileError::Columns {
                    file: label.to_string(),
                    line: line_no,
                    expected: "2 or 3 (y z [weight])",
                    found: toks.len(),
                });
            }
            let y = parse_number(label, line_no, toks[0])?;
            let z = parse_number(label, line_no, toks[1])?;
            raw.push((y, z));
            lines.push(line_no);
            continue;
        }
        let Some((key, value)) = body.split_once('=') else {
            continue;
        };
        let key = key.trim();
        let value = value.trim().trim_matches('\'');
        let num = || parse_number(label, line_no, value);
        let flag = || -> Result<bool, ProfileError> {
            match value {
                "0" => Ok(false),
                "1" => Ok(true),
                _ => Err(ProfileError::Unsupported {
                    file: label.to_string(),
                    line: line_no,
                    field: key.to_string(),
                    value: value.to_string(),
                    reason: "expected 0 or 1",
                }),
            }
        };
        let unsupported_nonzero = |reason: &'static str| -> Result<(), ProfileError> {
            if num()? != 0.0 {
                return Err(ProfileError::Unsupported {
                    file: label.to_string(),
                    line: line_no,
                    field: key.to_string(),
                    value: value.to_string(),
                    reason,
                });
            }
            Ok(())
        };
        match key {
            "type" if h.kind.is_none() => {
                h.kind = match value {
                    "0" => Some(ProfileKind::Rail),
                    "1" => Some(ProfileKind::Wheel),
                    _ => {
                        return Err(ProfileError::Unsupported {
                            file: label.to_string(),
                            line: line_no,
                            field: key.to_string(),
                            value: value.to_string(),
                            reason: "profile type must be 0 (rail) or 1 (wheel)",
                        })
                    }
                }
            }
            "mirror.y" => h.mirror_y = flag()?,
            "mirror.z" => h.mirror_z = flag()?,
            "inversion" => h.inversion = flag()?,
            "units.len.f" => {
                let f = num()?;
                if !(f.is_finite() && f > 0.0) {
                    return Err(ProfileError::Unsupported {
                        file: label.to_string(),
                        line: line_no,
                        field: key.to_string(),
                        value: value.to_string(),
                        reason: "length unit factor must be positive",
                    });
                }
                h.unit_factor = f;
            }
            "shift.y" => h.shift_y = num()?,
            "shift.z" => h.shift_z = num()?,
            "rotate" => unsupported_nonzero("profile rotation is not implemented")?,
            "point.dist.min" => unsupported_nonzero("point thinning is not implemented")?,
            "approx.smooth" => unsupported_nonzero(
                "smoothing splines are not implemented; railcurve interpolates",
            )?,
            "bound.y.min" => {
                bound[0] = num()?;
                bound_line = line_no;
            }
            "bound.y.max" => bound[1] = num()?,
            "bound.z.min" => bound[2] = num()?,
            "bound.z.max" => bound[3] = num()?,
            _ => {}
        }
    }
    if bound[0] < bound[1] || bound[2] < bound[3] {
        return Err(ProfileError::Unsupported {
            file: label.to_string(),
            line: bound_line,
            field: "bound.*".into(),
            value: format!("{bound:?}"),
            reason: "profile clipping bounds are not implemented",
        });
    }
    let kind = h.kind.ok_or_else(|| ProfileError::Unsupported {
        file: label.to_string(),
        line: 1,
        field: "type".into(),
        value: "(missing)".into(),
        reason: "the header must give the profile type (0 = rail, 1 = wheel)",
    })?;
    if raw.is_empty() {
        return Err(ProfileError::Empty {
            file: label.to_string(),
        });
    }
    let mut pts: Vec<(f64, f64)> = raw
        .iter()
        .map(|&(y, z)| {
            let (mut y, mut z) = (y + h.shift_y, z + h.shift_z);
            if h.mirror_y {
                y = -y;
            }
            if h.mirror_z {
                z = -z;
            }
            // SIMPACK frame (y to the field side, z down) to railcurve's.
            let (y, z) = match kind {
                ProfileKind::Wheel => (-y, z),
                ProfileKind::Rail => (-y, -z),
            };
            (y / h.unit_factor, z / h.unit_factor)
        })
        .collect();
    if h.inversion {
        pts.reverse();
        lines.reverse();
    }
    Profile::from_points(label, kind, &pts, Some(&lines))
}

/// Whether `path` is read as plain text (not SIMPACK `.prw` / `.prr`): only plain text is
/// converted by [`ImportOptions`].
pub fn is_plain_text(path: &Path) -> bool {
    !matches!(
        path.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref(),
        Some("prw") | Some("prr")
    )
}

/// Read a profile file: `.prw` / `.prr` as SIMPACK (kind from the header, frame from the
/// header: `options` are not applied), anything else as plain text of kind `kind`, converted by
/// `options`. Errors name the path.
pub fn read_file(
    path: &Path,
    kind: ProfileKind,
    options: ImportOptions,
) -> Result<Profile, ProfileError> {
    let label = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ProfileError::Io {
        file: label.clone(),
        message: e.to_string(),
    })?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let profile = match ext.as_deref() {
        Some("prw") | Some("prr") => read_simpack(&text, &label)?,
        _ => read_text(&text, &label, kind, options)?,
    };
    profile.expect_kind(kind)?;
    Ok(profile)
}
