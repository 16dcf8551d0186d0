//! `xtask report`: the smoke campaign end to end, merging and deduplication.

use std::path::Path;

use serde_json::Value;

use super::common::*;

fn report(dirs: &[&Path], out: &Path) -> Value {
    let o = xtask()
        .arg("report")
        .args(dirs)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "report failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap()
}

#[test]
fn smoke_campaign_runs_and_reports() {
    let dir = tmp("smoke");
    let file = workspace().join("data/campaigns/smoke.toml");
    let out = dir.join("results");
    campaign_ok(&file, &out, &["--threads", "2"]);
    assert_eq!(sample_files(&out).len(), 14);
    assert!(out.join("campaign.json").is_file());
    // A second run has nothing to do.
    let before = snapshot(&out);
    campaign_ok(&file, &out, &[]);
    assert_eq!(snapshot(&out), before);

    let rep = dir.join("report");
    let json = report(&[&out], &rep);
    for f in [
        "report.md",
        "report.csv",
        "report.json",
        "W_L_D2.svg",
        "W_L_D2.png",
    ] {
        let len = std::fs::metadata(rep.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{f} missing or empty");
    }
    assert!(json["cpu_time_s"].as_f64().unwrap() > 0.0);
    assert_eq!(json["samples"], 14);
    let d = &json["disorders"][0];
    assert_eq!(d["disorder"], 2.0);
    assert!(d["zeta"].as_f64().unwrap().is_finite());
    assert!(d["zeta_err"].as_f64().unwrap() > 0.0);
    assert_eq!(d["window"], serde_json::json!([4, 5, 6]));
    assert_eq!(d["paper"]["zeta"], 0.62);
    let sizes = d["sizes"].as_array().unwrap();
    assert_eq!(sizes.len(), 3);
    for (s, (l, n)) in sizes.iter().zip([(4, 6), (5, 4), (6, 4)]) {
        assert_eq!(s["L"], l);
        assert_eq!(s["samples"], n);
        assert!(s["w"].as_f64().unwrap() > 0.0);
        assert!(s["w_err"].as_f64().unwrap() > 0.0);
        assert!(s["breaks_mean"].as_f64().unwrap() > 0.0);
    }
    let md = std::fs::read_to_string(rep.join("report.md")).unwrap();
    assert!(
        md.contains("| 2 |") && md.contains("0.62 ± 0.02") && md.contains("4 ≤ L ≤ 6"),
        "{md}"
    );
    let csv = std::fs::read_to_string(rep.join("report.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4);
    assert!(
        std::fs::read_to_string(rep.join("W_L_D2.svg"))
            .unwrap()
            .contains("<svg")
    );
    assert_eq!(
        &std::fs::read(rep.join("W_L_D2.png")).unwrap()[1..4],
        b"PNG"
    );
}

#[test]
fn report_merges_shard_dirs_and_dedupes() {
    let (file, reference) = reference();
    let dir = tmp("merge");
    let (a, b) = (dir.join("a"), dir.join("b"));
    campaign_ok(file, &a, &["--shard", "0/3", "--threads", "1"]);
    campaign_ok(file, &b, &["--shard", "1/3", "--threads", "1"]);
    campaign_ok(file, &b, &["--shard", "2/3", "--threads", "1"]);
    let whole = report(&[reference], &dir.join("whole"));
    // Shards in two directories, and the reference given twice besides: same numbers.
    let merged = report(&[&a, &b, reference], &dir.join("merged"));
    assert_eq!(merged["samples"], 12);
    assert_eq!(merged["duplicates"], 12);
    for key in ["disorder", "zeta", "zeta_err", "window"] {
        for i in 0..2 {
            assert_eq!(
                merged["disorders"][i][key], whole["disorders"][i][key],
                "{key}"
            );
        }
    }
    for i in 0..2 {
        let (m, w) = (
            &merged["disorders"][i]["sizes"],
            &whole["disorders"][i]["sizes"],
        );
        for j in 0..2 {
            for key in ["L", "samples", "w", "w_err", "breaks_mean"] {
                assert_eq!(m[j][key], w[j][key], "{key}");
            }
        }
    }
    assert_eq!(whole["disorders"][0]["disorder"], -4.0);
    assert_eq!(whole["disorders"][0]["paper"]["zeta"], 0.65);
}

#[test]
fn report_refuses_an_empty_or_foreign_dir() {
    let dir = tmp("foreign");
    let o = xtask()
        .arg("report")
        .arg(&dir)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("campaign.json"));
}
