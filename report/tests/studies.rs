//! The report folders of the main job: every file the index links exists, every CSV is
//! rectangular, and the summary states the typed findings.

use railcurve::setup::TableCache;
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
    assert!(!out.read_dir().unwrap().any(|e| e
        .unwrap()
        .path()
        .extension()
        .is_some_and(|x| x == "tmp")));
    let _ = std::fs::remove_dir_all(&out);
}
