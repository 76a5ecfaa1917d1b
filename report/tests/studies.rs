//! The report folders of the main job: every file the index links exists, every CSV is
//! rectangular, and the summary states the typed findings.

mod support;

use railcurve::setup::TableCache;
use railcurve::steady::SteadyStatus;
use railcurve::studies::baseline::baseline_study;
use railcurve_report::csv::parse_record;

/// The baseline study's folder holds the CSV (26 cases: 24 plus the two soft-primary ones),
/// eight plots, the summary with one numbered line per finding and the index linking them.
#[test]
fn baseline_report_folder_is_complete() {
    let r = baseline_study(&TableCache::new()).unwrap();
    let out =
        std::env::temp_dir().join(format!("railcurve-report-baseline-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    railcurve_report::studies::baseline::write(&out, &r).unwrap();
    let csv = std::fs::read_to_string(out.join("baseline.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 26);
    for l in &lines {
        assert_eq!(parse_record(l).unwrap().len(), 15, "{l}");
    }
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    let svgs: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "svg"))
        .collect();
    assert_eq!(svgs.len(), 8);
    for s in &svgs {
        let name = s.file_name().into_string().unwrap();
        assert!(index.contains(&name), "{name} not in the index");
    }
    assert!(index.contains("summary.md") && index.contains("baseline.csv"));
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    for (k, f) in r.findings.iter().enumerate() {
        let line = railcurve_report::studies::finding_line(k + 1, f);
        assert!(summary.contains(&line), "{line}");
    }
    check_baseline_page(&out, &r);
    // A case without equilibrium (its stale figures kept in the result) shows as such in every
    // table, never as a number.
    let mut failed = r.clone();
    failed.rows[0].result.converged = false;
    failed.rows[0].result.status = SteadyStatus::ContactReportFailed {
        message: "patch | evaluation failed".into(),
    };
    assert!(failed.rows[0].result.flanging_wheel_work_n.is_some());
    let _ = std::fs::remove_dir_all(&out);
    railcurve_report::studies::baseline::write(&out, &failed).unwrap();
    check_baseline_page(&out, &failed);
    assert!(!out.read_dir().unwrap().any(|e| e
        .unwrap()
        .path()
        .extension()
        .is_some_and(|x| x == "tmp")));
    let _ = std::fs::remove_dir_all(&out);
}

/// The baseline study's index page is well-formed (strict XML parse) and links only files that
/// exist — every plot, the CSV and the summary; it shows the summary's tables with a unit in
/// every quantity header, one table cell "not converged (…)" per quantity of each case without
/// equilibrium (never a number, never NaN), and the findings as a table of verdicts, one row
/// per finding with the seed's statement and railcurve's figures.
fn check_baseline_page(out: &std::path::Path, r: &railcurve::studies::baseline::BaselineReport) {
    let (page, linked) = support::check_report(out).unwrap_or_else(|e| panic!("{e}"));
    for f in support::files_with(out, "svg")
        .into_iter()
        .chain(support::files_with(out, "csv"))
        .chain(support::files_with(out, "md"))
    {
        assert!(linked.contains(&f), "{} not linked", f.display());
    }
    assert_eq!(
        page.elements.iter().filter(|e| *e == "img").count(),
        8,
        "one <img> per plot"
    );
    assert!(!page.text.contains("NaN"), "NaN on the page");
    // Four quantity tables (design × profile rows, one column per curve), the soft-primary
    // table, the findings.
    let quantity: Vec<_> = page
        .tables
        .iter()
        .filter(|t| t.header.first().is_some_and(|h| h == "design") && t.header[1] == "profile")
        .collect();
    assert_eq!(quantity.len(), 5, "{:?}", page.tables);
    for t in &quantity {
        for h in &t.header[2..] {
            assert!(
                h.contains('(') && h.ends_with(')'),
                "header `{h}` has no unit"
            );
        }
        assert!(t.rows.iter().all(|row| row.len() == t.header.len()));
    }
    for t in &quantity[..4] {
        assert_eq!(
            t.rows.len(),
            r.designs.len() * railcurve::studies::PROFILES.len()
        );
    }
    let nc_main = r.rows.iter().filter(|x| !x.result.converged).count();
    let nc_cells: usize = quantity[..4]
        .iter()
        .flat_map(|t| t.rows.iter().flatten())
        .filter(|c| *c == "not converged")
        .count();
    assert_eq!(nc_cells, 4 * nc_main);
    for x in r.rows.iter().filter(|x| !x.result.converged) {
        let row = quantity[0]
            .rows
            .iter()
            .find(|row| row[0] == x.design && row[1] == x.profile)
            .unwrap();
        assert!(row.iter().any(|c| c == "not converged"), "{row:?}");
        assert!(
            page.text.contains(&x.result.status.to_string()),
            "status listed"
        );
    }
    // Every converged case's flanging work is a number in the first table, as summary.md has it.
    let work = quantity[0];
    for x in r.rows.iter().filter(|x| x.result.converged) {
        let row = work
            .rows
            .iter()
            .find(|row| row[0] == x.design && row[1] == x.profile)
            .unwrap();
        let col = 2 + railcurve::studies::CURVES_DEG
            .iter()
            .position(|c| *c == x.curve_deg)
            .unwrap();
        let v: f64 = row[col].trim_end_matches(" (2-pt)").parse().unwrap();
        assert!(
            (v - x.result.flanging_wheel_work_n.unwrap()).abs() <= 0.5,
            "{row:?}"
        );
    }
    let findings = page
        .tables
        .iter()
        .find(|t| t.header.iter().any(|h| h == "verdict"))
        .expect("a table of verdicts");
    assert_eq!(findings.rows.len(), r.findings.len());
    for (row, f) in findings.rows.iter().zip(&r.findings) {
        assert_eq!(row[3], f.verdict.to_string());
        assert_eq!(row[4], format!("{} of {}", f.agree, f.of));
        assert!(row[2] == f.seed && !row[1].is_empty(), "{row:?}");
        if !f.detail.is_empty() {
            assert!(!row[5].is_empty() && row[5] != "—", "{row:?}");
        }
    }
}
