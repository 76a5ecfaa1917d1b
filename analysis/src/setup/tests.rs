//! Set-up: decks layer key by key with provenance, deck keys are checked against the model
//! they are applied to, profile pairs reach the contacts that name them, and the radial
//! trucks run on their design decks.

use super::*;
use crate::steady::{solve, SteadySettings};
use crate::studies::balanced_case;

/// Two independent wheelsets restrained to the track, the second on the profile pair `worn`;
/// a parameter no built-in model has (`k_extra`).
const TWO_PAIRS: &str = r#"
model two_pairs {
    param m_w = 1500 kg "wheelset mass";
    param i_wz = 700 kg*m^2 "wheelset yaw inertia";
    param i_wy = 120 kg*m^2 "wheelset spin inertia";
    param r0 = 0.46 m "nominal rolling radius";
    param k_extra = 1.0e6 N/m "lateral restraint (a new parameter)";
    param axle_load = 25000 lbf "axle load";
    for ax in [a = 1, b = -1] {
        wheelset ws[ax] { x = ax * 1 m; mass = m_w; inertia_yaw = i_wz; inertia_pitch = i_wy; spin = V / r0; dofs = [y, yaw]; }
        spring lat[ax] between track and ws[ax] along y { k = k_extra; }
        spring yaw[ax] between track and ws[ax] about z { k = 5e6 N*m/rad; }
    }
    contact wr[a] on ws[a] { load_left = axle_load / 2; load_right = axle_load / 2; }
    contact wr[b] on ws[b] { profile = "worn"; load_left = axle_load / 2; load_right = axle_load / 2; }
}
"#;

fn model() -> ModelSource {
    ModelSource::Text {
        name: "two_pairs.rcm".into(),
        text: TWO_PAIRS.into(),
    }
}

fn deck(text: &str) -> DeckSource {
    DeckSource::Text {
        name: "user.toml".into(),
        text: text.into(),
    }
}

/// A deck for a user model may set the model's own new parameter (it was once rejected because
/// deck keys were checked against the built-in models only); a typo is still rejected, naming
/// the key and the nearest parameter; keys of other built-in models are reported as unused.
#[test]
fn deck_keys_are_checked_against_the_target_model() {
    let c = SetupSpec::new(model())
        .deck(deck(
            "[params]\nk_extra = \"2e6 N/m\"\nm_c = \"30000 kg\"\n",
        ))
        .configure()
        .unwrap();
    let p = c.params.iter().find(|p| p.name == "k_extra").unwrap();
    assert_eq!(p.value, 2e6);
    assert_eq!(
        p.origin,
        Origin::Deck {
            deck: "user.toml".into(),
            source: None
        }
    );
    assert_eq!(c.unused_deck_keys, ["m_c"]);
    let e = SetupSpec::new(model())
        .deck(deck("[params]\nk_extrra = 1\n"))
        .configure()
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("k_extrra") && e.contains("did you mean `k_extra`"),
        "{e}"
    );
}

/// A contact's `profile = "worn"` selects the deck's pair `worn`: the two wheelsets get the
/// tables of their own pairs (the field was once parsed and ignored, every contact getting the
/// main pair), and on a curve the Heumann-wheeled one settles elsewhere than the AAR one. A
/// contact naming a pair the deck does not define is an error that says how to define it.
#[test]
fn profile_pairs_reach_the_contacts_that_name_them() {
    let cache = TableCache::new();
    let spec = SetupSpec::new(model()).deck(deck(
        "[contact]\nwheel = \"aar-1in20\"\nrail = \"worn-aar\"\n[contact.pairs.worn]\nwheel = \"heumann\"\n",
    ));
    let a = spec.build(&cache).unwrap();
    let main = a.contact.pair_table(MAIN_PAIR).unwrap().unwrap();
    let worn = a.contact.pair_table("worn").unwrap().unwrap();
    assert!(!Arc::ptr_eq(&main, &worn));
    assert_eq!(cache.statistics().built, 2);
    let worn_pair = &a.contact.config.pairs["worn"];
    assert_eq!(worn_pair.wheel.to_string(), "heumann");
    assert_eq!(worn_pair.rail.to_string(), "worn-aar");
    let r = solve(
        a.model.as_ref(),
        &a.contact,
        &balanced_case(10.0).unwrap(),
        None,
        &SteadySettings::default(),
    )
    .unwrap();
    assert!(r.converged, "{}", r.status);
    let y = |n: &str| r.wheelsets.iter().find(|w| w.name == n).unwrap().lateral_m;
    assert!(
        (y("ws[a]") - y("ws[b]")).abs() > 1e-4,
        "{} vs {}",
        y("ws[a]"),
        y("ws[b]")
    );
    let e = SetupSpec::new(model())
        .build(&cache)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("`wr[b]`") && e.contains("`worn`") && e.contains("[contact.pairs.worn]"),
        "{e}"
    );
}

use std::sync::Arc;

/// `[params]` and `[contact]` layer the same way: a user deck over the built-in one changes the
/// keys it sets and keeps the rest of both tables (a `--params` file once replaced the whole
/// `[contact]` table while its `[params]` stacked); later layers win, each value with its
/// origin; `--set` comes last.
#[test]
fn params_and_contact_layer_key_by_key() {
    let c = SetupSpec::builtin("conventional")
        .extra_deck(deck(
            "[params]\nk_py = \"1e5 lbf/ft\"\n[contact]\nmu = 0.3\n",
        ))
        .set("k_px", "2e5 lbf/ft")
        .configure()
        .unwrap();
    let s = &c.contact_settings;
    assert_eq!(s.get("mu"), Some("0.3"));
    assert_eq!(s.entries["mu"].origin, "deck `user.toml`");
    assert_eq!(
        s.get("wheel"),
        Some("aar-1in20"),
        "kept from transit-baseline"
    );
    assert_eq!(s.entries["wheel"].origin, "deck `transit-baseline`");
    let p = |k: &str| c.params.iter().find(|p| p.name == k).unwrap();
    assert_eq!(p("k_px").origin, Origin::Set);
    assert!(matches!(&p("k_py").origin, Origin::Deck { deck, .. } if deck == "user.toml"));
    assert!(matches!(&p("m_w").origin, Origin::Deck { deck, .. } if deck == "transit-baseline"));
    let config = c.contact_config().unwrap();
    assert_eq!(config.options.friction, 0.3);
    assert_eq!(config.main().wheel.to_string(), "aar-1in20");
}

/// A deck refines its `base`: the design decks of the radial trucks sit on the transit
/// baseline; a cycle of bases is an error naming the chain.
#[test]
fn decks_refine_their_base() {
    let s = DeckStack::resolve(&[DeckSource::Builtin("transit-forced-steered-i".into())]).unwrap();
    let names: Vec<&str> = s.layers.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["transit-baseline", "transit-forced-steered-i"]);
    assert_eq!(s.name(), "transit-forced-steered-i (on transit-baseline)");
    let e = DeckStack::resolve(&[deck("name = \"a\"\nbase = \"nosuch\"\n")])
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("unknown deck `nosuch`"), "{e}");
    let e = DeckStack::resolve(&[deck(
        "name = \"transit-baseline\"\nbase = \"transit-baseline\"\n",
    )])
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("returns to itself"), "{e}");
}

/// The radial trucks run on their representative designs by default (once they ran on the
/// transit baseline with their steering elements at zero, i.e. as a conventional truck,
/// silently); on the transit-baseline deck they still can, but the set-up says so.
#[test]
fn radial_trucks_default_to_their_design_decks() {
    for (model, key) in [
        ("self-steered", "k_s2"),
        ("forced-steered-i", "k_fs"),
        ("forced-steered-ii", "k_b2"),
        ("vehicle-forced-steered", "k_fs"),
    ] {
        let c = SetupSpec::builtin(model).configure().unwrap();
        let p = c.params.iter().find(|p| p.name == key).unwrap();
        assert!(p.value > 0.0, "{model}: {key} = {}", p.value);
        assert!(c.notes.is_empty(), "{model}: {:?}", c.notes);
        let c = SetupSpec::builtin(model)
            .deck(DeckSource::Builtin("transit-baseline".into()))
            .configure()
            .unwrap();
        assert_eq!(c.notes.len(), 1, "{model}");
        assert!(
            c.notes[0].contains("behaves as a conventional truck"),
            "{}",
            c.notes[0]
        );
    }
}

/// A renamed contact key is rejected with its new name; an unknown one with a suggestion.
#[test]
fn contact_keys_are_checked_with_hints() {
    let e = deck::Deck::parse("[contact]\nf12_n = 1\n", "d.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("renamed `f12_nm`"), "{e}");
    let e = deck::Deck::parse("[contact]\nwhel = \"s1002\"\n", "d.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("contact.whel") && e.contains("did you mean `wheel`"),
        "{e}"
    );
    let e = SetupSpec::builtin("conventional")
        .contact("table_y_max_mm", "500")
        .build(&TableCache::new())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("table_y_max_mm") && e.contains("100 mm"), "{e}");
}

/// `law = exact` (Kalker's exact theory, solved on a grid at every contact evaluation, its
/// derivatives by finite differences) drives a steady curving solve like any other law: a
/// single wheelset on the transit-baseline deck, 10° curve at balance speed, on a coarse 6 × 6
/// grid (the key `exact_grid`) to keep the test fast. It converges, flanging, with the
/// flanging wheel's work within 25 % of FASTSIM's (a release run on 8 × 8 gave 1085 N against
/// FASTSIM's 1211 N). The grid reaches the block's law; it is refused with any other law.
#[test]
fn steady_curving_runs_with_the_exact_law() {
    use railcurve_runtime::contact::creep::{CreepLaw, Exact};
    let cache = TableCache::new();
    let case = balanced_case(10.0).unwrap();
    let spec = |law: &str| SetupSpec::builtin("wheelset").contact("law", law);
    let exact = spec("exact").contact("exact_grid", "6,6");
    let config = exact.configure().unwrap().contact_config().unwrap();
    assert_eq!(
        config.options.creep_law,
        CreepLaw::Exact(Exact { nx: 6, ny: 6 })
    );
    let r = exact.build(&cache).unwrap().steady(&case).unwrap();
    assert!(r.converged, "{}", r.status);
    let fastsim = spec("fastsim")
        .build(&cache)
        .unwrap()
        .steady(&case)
        .unwrap();
    assert!(fastsim.converged, "{}", fastsim.status);
    let (w, w_ref) = (
        r.flanging_wheel_work_n.unwrap(),
        fastsim.flanging_wheel_work_n.unwrap(),
    );
    assert!(
        (w / w_ref - 1.0).abs() < 0.25,
        "exact {w} N vs fastsim {w_ref} N"
    );
    let e = spec("she")
        .contact("exact_grid", "6,6")
        .configure()
        .unwrap()
        .contact_config()
        .unwrap_err()
        .to_string();
    assert!(e.contains("exact_grid") && e.contains("law = exact"), "{e}");
}

/// Tables are built on first use: a model without wheel/rail contacts builds none, a pair no
/// contact uses is not built until asked for, and clones share what is built.
#[test]
fn tables_are_built_lazily() {
    let cache = TableCache::new();
    let free = SetupSpec::new(ModelSource::Text {
        name: "free.rcm".into(),
        text: "model free {\n    param m = 10 kg \"mass\";\n    body b { mass = m; dofs = [y]; }\n    spring s between track and b along y { k = 1e4 N/m; }\n}\n".into(),
    })
    .deck(deck("[contact]\nwheel = \"heumann\"\n"))
    .build(&cache)
    .unwrap();
    assert_eq!(cache.statistics().built, 0);
    assert!(!free.contact.is_built(MAIN_PAIR));

    let cache = TableCache::new();
    let a = SetupSpec::new(model())
        .deck(deck(
            "[contact.pairs.worn]\nwheel = \"heumann\"\n[contact.pairs.spare]\nwheel = \"s1002\"\nrail = \"uic60\"\n",
        ))
        .build(&cache)
        .unwrap();
    assert_eq!(
        cache.statistics().built,
        2,
        "main and worn, used by the contacts"
    );
    assert!(!a.contact.is_built("spare"));
    let copy = a.contact.clone();
    let spare = copy.pair_table("spare").unwrap().unwrap();
    assert_eq!(cache.statistics().built, 3);
    assert!(a.contact.is_built("spare"), "clones share the tables");
    assert!(Arc::ptr_eq(
        &spare,
        &a.contact.pair_table("spare").unwrap().unwrap()
    ));
    assert!(a.contact.pair_table("none").is_none());
}

/// A model file or text is compiled once: its loaded model keeps the interpreter's program and
/// hands out that same program (`railcurve check` and `expand` once compiled it twice), while a
/// built-in, whose generated code has no program, compiles its source on request.
#[test]
fn a_loaded_text_model_is_compiled_once() {
    let m = model().load().unwrap();
    let kept = m.compiled.clone().expect("a text model keeps its program");
    let p = m.program().unwrap();
    assert!(Arc::ptr_eq(&kept, &p));
    assert!(Arc::ptr_eq(&p, &m.program().unwrap()));
    let b = ModelSource::Builtin("wheelset".into()).load().unwrap();
    assert!(b.compiled.is_none());
    assert_eq!(b.program().unwrap().dofs.len(), b.model.info().n_dof());
}
