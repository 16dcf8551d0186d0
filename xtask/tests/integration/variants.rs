//! `xtask variants`: two criteria on the same seeds, side by side; `xtask report` refuses to
//! merge them; campaign samples record their CPU time.

use serde_json::Value;

use super::common::*;

fn json(path: &std::path::Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn report(dir: &std::path::Path, out: &std::path::Path) -> Value {
    let o = xtask()
        .arg("report")
        .arg(dir)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    json(&out.join("report.json"))
}

#[test]
fn criteria_side_by_side_and_never_merged() {
    let (_, hhr) = reference();
    let dir = tmp("variants");
    let file = write_campaign(
        &dir,
        "principal.toml",
        &tiny_text(11, 3, "criterion = \"principal\"\n"),
    );
    let principal = dir.join("principal");
    campaign_ok(&file, &principal, &["--threads", "2"]);
    for path in sample_files(&principal).values() {
        let p = &json(path)["provenance"];
        let (cpu, wall) = (
            p["cpu_time_s"].as_f64().unwrap(),
            p["wall_time_s"].as_f64().unwrap(),
        );
        assert!(
            cpu > 0.0 && cpu <= wall * 1.05 + 0.01,
            "cpu {cpu} wall {wall}"
        );
    }

    // One report holds one model per disorder.
    let o = xtask()
        .arg("report")
        .arg(hhr)
        .arg(&principal)
        .arg("--out")
        .arg(dir.join("mixed"))
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("different physics") && err.contains("xtask variants"),
        "{err}"
    );
    assert!(!dir.join("mixed/report.json").exists());

    // Side by side: the paper's model first whatever the order given, each ζ the one of
    // its own report (same window), Δζ their difference.
    let out = dir.join("side");
    let o = xtask()
        .arg("variants")
        .arg(&principal)
        .arg(hhr)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = json(&out.join("variants.json"))["rows"]
        .as_array()
        .unwrap()
        .clone();
    assert_eq!(rows.len(), 4);
    let own = [
        report(hhr, &dir.join("r_hhr")),
        report(&principal, &dir.join("r_principal")),
    ];
    for (i, d) in [-4.0, 2.0].into_iter().enumerate() {
        let (h, p) = (&rows[2 * i], &rows[2 * i + 1]);
        assert_eq!(
            (h["disorder"].as_f64(), p["disorder"].as_f64()),
            (Some(d), Some(d))
        );
        assert_eq!(
            (&h["model"], &p["model"]),
            (&"hhr".into(), &"principal".into())
        );
        assert_eq!(h["paper_model"], true);
        assert!(h["delta_zeta"].is_null());
        for (row, rep) in [(h, &own[0]), (p, &own[1])] {
            let r = &rep["disorders"][i];
            assert_eq!(r["disorder"].as_f64(), Some(d));
            assert_eq!(row["zeta"], r["zeta"]);
            assert_eq!(row["zeta_err"], r["zeta_err_quoted"]);
            assert_eq!(row["window"], serde_json::json!([4, 5]));
        }
        let (zh, zp) = (h["zeta"].as_f64().unwrap(), p["zeta"].as_f64().unwrap());
        assert_eq!(p["delta_zeta"].as_f64(), Some(zp - zh));
        let (eh, ep) = (
            h["zeta_err"].as_f64().unwrap(),
            p["zeta_err"].as_f64().unwrap(),
        );
        let e = p["delta_zeta_err"].as_f64().unwrap();
        assert!((e - eh.hypot(ep)).abs() < 1e-12 * e);
        assert_eq!(
            &std::fs::read(out.join(format!("W_L_variants_D{d}.png"))).unwrap()[1..4],
            b"PNG"
        );
    }
    let md = std::fs::read_to_string(out.join("variants.md")).unwrap();
    assert!(md.contains("| 2 | principal | 4, 5 |"), "{md}");
}
