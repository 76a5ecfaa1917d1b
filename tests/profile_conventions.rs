//! Profile files in other conventions, and where the gauge is measured, through the library:
//! the geometry tool (`contact_tools::geometry`) and the deck set-up with its table cache.
//!
//! * A profile file written in the EN 15302 / UIC 519 convention (wheel `y` toward the field
//!   side and `z` up, rail gauge side at `−y`) and read with that convention gives the same
//!   contact-geometry table — rolling radii, their difference, contact angles, roll — as the
//!   built-in profile it was written from, to the rounding of the file's decimal numbers.
//!   Read without it, the set-up warns and names the switch.
//! * Measuring the gauge 14 mm below the rail profile's origin rather than below the inclined
//!   rail's highest point moves each rail outward, and so delays flange contact and lowers the
//!   equivalent conicity at amplitudes just short of it, while leaving it nearly unchanged on
//!   the tread.

use railcurve::contact_tools::{self as ct, GeometryRequest};
use railcurve::runtime::contact::geometry::GaugeReference;
use railcurve::runtime::contact::profile::{shapes, PairImport, Profile, ProfileConvention};
use railcurve::setup::contact::ProfileWarningKind;
use railcurve::setup::{ContactConfig, ContactSettings, ContactSetup, TableCache};
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "railcurve-profile-conventions-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Write the knots of `p`, each mapped by `f`, as a plain-text file in mm (shortest decimal
/// that reads back to the same double, as another tool might write them).
fn write(dir: &Path, name: &str, p: &Profile, f: impl Fn((f64, f64)) -> (f64, f64)) -> String {
    let text: String = p
        .points()
        .into_iter()
        .map(f)
        .map(|(y, z)| format!("{} {}\n", y * 1e3, z * 1e3))
        .collect();
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write profile");
    path.display().to_string()
}

/// Largest differences between two tables' samples: rolling radii and their difference (m),
/// contact angles and roll (rad).
fn largest_differences(a: &ct::GeometryReport, b: &ct::GeometryReport) -> (f64, f64) {
    let (sa, sb) = (a.samples(), b.samples());
    assert_eq!(sa.len(), sb.len());
    let mut length: f64 = 0.0;
    let mut angle: f64 = 0.0;
    for (x, y) in sa.iter().zip(&sb) {
        assert_eq!(x.y_m, y.y_m);
        for (p, q) in [
            (x.delta_r_m, y.delta_r_m),
            (x.rolling_radius_left_m, y.rolling_radius_left_m),
            (x.rolling_radius_right_m, y.rolling_radius_right_m),
            (x.contact_y_left_m, y.contact_y_left_m),
        ] {
            length = length.max((p - q).abs());
        }
        for (p, q) in [
            (x.contact_angle_left_rad, y.contact_angle_left_rad),
            (x.contact_angle_right_rad, y.contact_angle_right_rad),
            (x.roll_rad, y.roll_rad),
        ] {
            angle = angle.max((p - q).abs());
        }
    }
    (length, angle)
}

/// The EN 15302 copies of S1002 and the worn AAR rail, read with `--profile-convention
/// en15302`, give the built-in pair's table to 1e-9 m and 1e-9 rad (the files' decimals round
/// each knot by about 1e-16 m; the tables are solved to about 1e-12). The same files read as
/// railcurve's convention raise the wheel and rail warnings that name the fix.
#[test]
fn en15302_files_read_with_the_convention_give_the_built_in_table() {
    let dir = temp_dir("en15302");
    let wheel = write(&dir, "s1002-en15302.txt", &shapes::s1002(), |(y, z)| {
        (-y, -z)
    });
    let rail = write(
        &dir,
        "worn-aar-en15302.txt",
        &shapes::worn_aar_rail(),
        |(y, z)| (-y, z),
    );
    let reference = ct::geometry(&GeometryRequest {
        wheel: "s1002".into(),
        rail: "worn-aar".into(),
        ..GeometryRequest::default()
    })
    .expect("built-in pair");
    let read = ct::geometry(&GeometryRequest {
        wheel: wheel.clone(),
        rail: rail.clone(),
        import: ProfileConvention::En15302.import(),
        ..GeometryRequest::default()
    })
    .expect("converted pair");
    let (length, angle) = largest_differences(&reference, &read);
    assert!(length < 1e-9 && angle < 1e-9, "Δ {length} m, {angle} rad");
    assert!(read.warnings.is_empty(), "{:?}", read.warnings);
    for (a, b) in reference.conicity.iter().zip(&read.conicity) {
        let (a, b) = (a.conicity.expect("conicity"), b.conicity.expect("conicity"));
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }

    // Read in railcurve's convention, the same files are flagged (the wheel's flange points to
    // -z at -y; the rail's gauge face is at -y, so it has no gauge point and the table fails).
    let unconverted = |wheel: &str, rail: &str| GeometryRequest {
        wheel: wheel.into(),
        rail: rail.into(),
        ..GeometryRequest::default()
    };
    let w_only = ct::geometry(&unconverted(&wheel, "worn-aar"));
    match w_only {
        Ok(g) => {
            let m: Vec<String> = g.warnings.iter().map(ToString::to_string).collect();
            assert!(
                m.iter()
                    .any(|m| m.contains("--wheel-mirror-y") && m.contains("--wheel-flip-z")),
                "{m:?}"
            );
        }
        Err(e) => panic!("a mirrored wheel still gives a table (a wrong one): {e}"),
    }
    let e = ct::geometry(&unconverted("s1002", &rail)).expect_err("no gauge point at +y");
    assert!(e.to_string().contains("--rail-mirror-y"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Through a deck's `[contact]` settings and the table cache: the individual switches give the
/// same table as the built-ins, the set-up's warnings are empty with them and name the switch
/// without them, and the converted and unconverted readings of one file are two cache entries.
#[test]
fn deck_switches_convert_files_and_the_setup_warns_without_them() {
    let dir = temp_dir("deck");
    let wheel = write(&dir, "s1002-mirrored.txt", &shapes::s1002(), |(y, z)| {
        (-y, z)
    });
    let cache = TableCache::new();
    let setup = |switch: Option<&str>| {
        let mut s = ContactSettings::default();
        s.set("wheel", &wheel, "test").expect("key");
        s.set("rail", "worn-aar", "test").expect("key");
        s.set("table_step_mm", "0.5", "test").expect("key");
        if let Some(k) = switch {
            s.set(k, "true", "test").expect("key");
        }
        let config = ContactConfig::resolve(&s, None).expect("valid settings");
        ContactSetup::new(config, &cache).expect("set-up")
    };
    let fixed = setup(Some("wheel_mirror_y"));
    assert!(fixed.warnings().is_empty(), "{:?}", fixed.warnings());
    assert_eq!(
        fixed.config.import,
        PairImport {
            wheel: railcurve::runtime::contact::profile::ImportOptions {
                mirror_y: true,
                flip_z: false
            },
            ..PairImport::default()
        }
    );
    let table = fixed.table().expect("table");
    let mut s = ContactSettings::default();
    s.set("wheel", "s1002", "test").expect("key");
    s.set("rail", "worn-aar", "test").expect("key");
    s.set("table_step_mm", "0.5", "test").expect("key");
    let built_in = ContactSetup::new(ContactConfig::resolve(&s, None).expect("valid"), &cache)
        .expect("set-up")
        .table()
        .expect("table");
    for (a, b) in table.samples().iter().zip(built_in.samples()) {
        let d = (a.left.tread.rolling_radius - b.left.tread.rolling_radius).abs()
            + (a.right.tread.contact_angle - b.right.tread.contact_angle).abs();
        assert!(d < 1e-9, "y = {}: {d}", a.y);
    }
    let raw = setup(None);
    assert_eq!(raw.warnings().len(), 1, "{:?}", raw.warnings());
    let w = &raw.warnings()[0];
    assert_eq!(w.key, "wheel");
    assert!(
        matches!(&w.what, ProfileWarningKind::Convention(c) if c.fix() == Some("wheel_mirror_y"))
    );
    assert!(w.to_string().contains("--wheel-mirror-y"), "{w}");
    // A switch given for a built-in profile does not apply, and says so.
    let mut s = ContactSettings::default();
    s.set("rail_flip_z", "true", "test").expect("key");
    let config = ContactConfig::resolve(&s, None).expect("valid");
    let ignored = railcurve::setup::contact::profile_warnings(&config);
    assert!(
        matches!(&ignored[..], [w] if w.key == "rail" && matches!(&w.what, ProfileWarningKind::SwitchesIgnored { switches } if switches == &["rail_flip_z"])),
        "{ignored:?}"
    );
    assert!(ContactSetup::new(config, &cache).is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad values of the new keys are typed errors naming the key and the fix.
#[test]
fn bad_convention_and_gauge_settings_name_the_key_and_the_fix() {
    for (key, value, says) in [
        ("profile_convention", "nosuch", "en15302"),
        ("gauge_reference", "middle", "origin"),
        ("gauge_point_mm", "1e300,0", "within ±100 mm"),
        ("gauge_point_mm", "32", "1 value(s) given"),
        ("gauge_point_mm", "a,b", "`a` is not a number"),
        ("gauge_point_mm", "nan,0", "out of range"),
        ("wheel_mirror_y", "yes", "true or false"),
    ] {
        let mut s = ContactSettings::default();
        s.set(key, value, "test").expect("a known key");
        let e = ContactConfig::resolve(&s, None).expect_err("bad value");
        let m = e.to_string();
        assert!(m.contains(key) && m.contains(says), "{key} = {value}: {m}");
    }
}

/// On the worn AAR rail laid at 1:40, the gauge point 14 mm below the profile's origin lies
/// lower on the gauge face than the one 14 mm below the inclined head's top (which is above the
/// origin by the crown's rise), so each rail moves outward by the lateral distance between the
/// two points on the face — the tool's two gauge points give it, and the rail positions follow
/// it exactly. The extra flangeway clearance delays two-point contact by that amount and lowers
/// the equivalent conicity near flange contact (3 mm amplitude, where the flange is first
/// reached: measured 0.0438 → 0.0390) far more than on the tread (1 mm: 0.0201 → 0.0197).
/// An explicit gauge point at the origin one's coordinates reproduces its placement.
#[test]
fn gauge_at_the_origin_moves_the_rails_out_and_lowers_conicity_near_the_flange() {
    let req = |gauge_reference| GeometryRequest {
        wheel: "s1002".into(),
        rail: "worn-aar".into(),
        gauge_reference,
        ..GeometryRequest::default()
    };
    let top = ct::geometry(&req(GaugeReference::Top)).expect("top");
    let origin = ct::geometry(&req(GaugeReference::Origin)).expect("origin");
    let (gt, go) = (
        top.gauge.expect("curve rail"),
        origin.gauge.expect("curve rail"),
    );
    assert!((go.rail_z_m + 0.014).abs() < 1e-12, "{go:?}");
    assert!(
        gt.rail_z_m > go.rail_z_m,
        "the top is above the origin on an inclined rail"
    );
    let moved = go.left_rail_reference_y_m - gt.left_rail_reference_y_m;
    assert!((moved - (go.rail_y_m - gt.rail_y_m)).abs() < 1e-12);
    assert!(
        (go.right_rail_reference_y_m + go.left_rail_reference_y_m).abs() < 1e-15,
        "the right rail mirrors the left"
    );
    assert!(moved > 0.03e-3 && moved < 0.1e-3, "moved {moved} m");
    let onset = |g: &ct::GeometryReport| {
        g.table
            .two_point_ranges(ct::TWO_POINT_TOL)
            .iter()
            .map(|r| r.0)
            .find(|&a| a > 0.0)
            .expect("two-point contact in the table")
    };
    let delay = onset(&origin) - onset(&top);
    assert!(delay > 0.0 && delay <= moved + top.table.step(), "{delay}");
    let conicity = |g: &ct::GeometryReport, a: f64| {
        g.conicity
            .iter()
            .find(|c| (c.amplitude_m - a).abs() < 1e-9)
            .and_then(|c| c.conicity)
            .expect("conicity at the amplitude")
    };
    let tread = conicity(&top, 1e-3) - conicity(&origin, 1e-3);
    let flange = conicity(&top, 3e-3) - conicity(&origin, 3e-3);
    assert!(flange > 0.003, "near the flange: {flange}");
    assert!(flange > 5.0 * tread.abs(), "tread {tread}, flange {flange}");

    let explicit = ct::geometry(&req(GaugeReference::Point {
        y: go.profile_y_m,
        z: go.profile_z_m,
    }))
    .expect("explicit point");
    let ge = explicit.gauge.expect("curve rail");
    assert!((ge.left_rail_reference_y_m - go.left_rail_reference_y_m).abs() < 1e-12);
    assert!((conicity(&explicit, 3e-3) - conicity(&origin, 3e-3)).abs() < 1e-9);
}

/// The keys work from a deck file like any `[contact]` key (TOML booleans for the switches),
/// and an explicit switch replaces the convention's value.
#[test]
fn deck_file_keys_set_the_convention_and_the_gauge_point() {
    use railcurve::setup::{DeckSource, ModelSource, SetupSpec};
    let dir = temp_dir("deck-file");
    let deck = dir.join("deck.toml");
    std::fs::write(
        &deck,
        "[contact]\nprofile_convention = \"uic519\"\nrail_mirror_y = false\ngauge_point_mm = \"32.5,-14\"\n",
    )
    .expect("write deck");
    let c = SetupSpec::new(ModelSource::Builtin("wheelset".into()))
        .extra_deck(DeckSource::File(deck))
        .configure()
        .expect("configures")
        .contact_config()
        .expect("resolves");
    assert_eq!(c.convention, ProfileConvention::En15302);
    assert!(c.import.wheel.mirror_y && c.import.wheel.flip_z);
    assert!(!c.import.rail.mirror_y && !c.import.rail.flip_z);
    assert_eq!(
        c.track.gauge_reference,
        GaugeReference::Point {
            y: 32.5e-3,
            z: -14e-3
        }
    );
    assert!(
        c.describe().contains("wheel_mirror_y, wheel_flip_z"),
        "{}",
        c.describe()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
