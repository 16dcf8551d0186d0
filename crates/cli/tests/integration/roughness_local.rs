//! `beamfrac roughness FILE --local [--along x|y|both] [--sides …] [--json]`: the output
//! against the `roughness` crate, the meaning of `--along`, and bad input.

use std::path::Path;

use roughness::{Along, Boundary, FitWindow, LocalEnsemble, LocalOptions, Measure, parse_csv};
use serde_json::Value;

use crate::{beamfrac, beamfrac_ok, scratch};

/// A rough 12 × 40 map as CSV (line x holds h(x, 0..40)): each line a random walk.
fn profiles_csv() -> String {
    let mut state = 12345u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let mut out = String::new();
    for _ in 0..12 {
        let mut h = 0.0;
        let line: Vec<String> = (0..40)
            .map(|_| {
                h += next();
                format!("{h:?}")
            })
            .collect();
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}

fn run_json(args: &[&str]) -> Value {
    let out = beamfrac_ok(args);
    serde_json::from_slice(&out.stdout).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The `local` object equals the library's figures, bit for bit.
fn assert_local_matches(local: &Value, e: &LocalEnsemble) {
    let c = e.curves().unwrap();
    assert_eq!(floats(&local["dh"]["l"]), c.dh.l);
    assert_eq!(floats(&local["dh"]["value"]), c.dh.value);
    assert_eq!(floats(&local["w_local"]["l"]), c.w_local.l);
    assert_eq!(floats(&local["w_local"]["value"]), c.w_local.value);
    assert_eq!(floats(&local["kurtosis"]["l"]), c.kurtosis.l);
    assert_eq!(floats(&local["kurtosis"]["value"]), c.kurtosis.value);
    assert_eq!(floats(&local["spectrum"]["k"]), c.spectrum.k);
    assert_eq!(floats(&local["spectrum"]["value"]), c.spectrum.value);
    for m in Measure::ALL {
        let f = e.zeta_default(m).unwrap();
        let z = &local["zeta"][m.name()];
        assert_eq!(z["value"].as_f64().unwrap(), f.value, "{m:?}");
        assert_eq!(z["error"].as_f64(), f.error, "{m:?}");
        assert_eq!(z["l_min"].as_f64().unwrap(), f.l_min);
        assert_eq!(z["l_max"].as_f64().unwrap(), f.l_max);
        assert_eq!(z.as_object().unwrap().len(), 4, "{z}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_owned()
}

#[test]
fn local_json_holds_the_library_figures() {
    let dir = scratch("local-json");
    let text = profiles_csv();
    let file = write(&dir, "m.csv", &text);
    let map = parse_csv(&text).unwrap();
    let v = run_json(&["roughness", &file, "--local", "--json"]);
    let r = roughness::Roughness::of(&map);
    assert_eq!(v["w_x"].as_f64().unwrap(), r.w_x);
    assert_eq!(v["w_y"].as_f64().unwrap(), r.w_y);
    assert_eq!(v["w"].as_f64().unwrap(), r.w);
    assert_eq!(v["local"]["along"], "both");
    assert_eq!(v["local"]["sides"], "open");
    assert_eq!(v["local"]["traces"], 52);
    assert_eq!(v["local"]["points"], 12);
    assert_local_matches(
        &v["local"],
        &LocalEnsemble::of(&map, LocalOptions::default()).unwrap(),
    );

    // periodic traces, and a window of the user's
    let v = run_json(&[
        "roughness",
        &file,
        "--local",
        "--json",
        "--along",
        "y",
        "--sides",
        "periodic",
    ]);
    let e = LocalEnsemble::of(&map, LocalOptions::along(Along::Y).periodic()).unwrap();
    assert_local_matches(&v["local"], &e);
    let v = run_json(&[
        "roughness",
        &file,
        "--local",
        "--json",
        "--along",
        "y",
        "--window",
        "2:9",
    ]);
    let e = LocalEnsemble::of(&map, LocalOptions::along(Along::Y)).unwrap();
    let f = e.zeta(Measure::Dh, FitWindow::new(2.0, 9.0)).unwrap();
    assert_eq!(v["local"]["zeta"]["dh"]["value"].as_f64().unwrap(), f.value);
    assert_eq!(v["local"]["zeta"]["dh"]["l_max"].as_f64().unwrap(), 9.0);

    // S(k) of open traces: the end points' line by default (the convention), the
    // least-squares line on demand
    let options = |detrend| LocalOptions {
        spectrum_detrend: detrend,
        ..LocalOptions::default()
    };
    let end = LocalEnsemble::of(&map, options(roughness::SpectrumDetrend::EndPoints)).unwrap();
    let lsq = LocalEnsemble::of(&map, options(roughness::SpectrumDetrend::LeastSquares)).unwrap();
    for (word, e) in [("end-points", &end), ("least-squares", &lsq)] {
        let v = run_json(&[
            "roughness",
            &file,
            "--local",
            "--json",
            "--spectrum-detrend",
            word,
        ]);
        assert_local_matches(&v["local"], e);
    }
    let default = run_json(&["roughness", &file, "--local", "--json"]);
    assert_local_matches(&default["local"], &end);
    assert_ne!(
        end.curves().unwrap().spectrum.value,
        lsq.curves().unwrap().spectrum.value
    );

    // without --local the output is the old one: the three widths only
    let v = run_json(&["roughness", &file, "--json"]);
    assert_eq!(v.as_object().unwrap().len(), 3, "{v}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn along_y_takes_each_line_as_a_profile_and_along_x_each_column() {
    let dir = scratch("local-along");
    let text = profiles_csv();
    let lines: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let file = write(&dir, "profiles.csv", &text);
    // --along y: the twelve lines are the twelve profiles
    let v = run_json(&["roughness", &file, "--local", "--json", "--along", "y"]);
    assert_eq!(v["local"]["traces"], 12);
    assert_eq!(v["local"]["points"], 40);
    let profiles = LocalEnsemble::of_profiles(&lines, Boundary::Open).unwrap();
    assert_local_matches(&v["local"], &profiles);
    // the same profiles written as columns are read with --along x
    let columns: String = (0..40)
        .map(|y| {
            let row: Vec<String> = lines.iter().map(|p| format!("{:?}", p[y])).collect();
            row.join(",") + "\n"
        })
        .collect();
    let transposed = write(&dir, "columns.csv", &columns);
    let w = run_json(&[
        "roughness",
        &transposed,
        "--local",
        "--json",
        "--along",
        "x",
    ]);
    assert_eq!(w["local"]["along"], "x");
    for key in [
        "dh", "w_local", "kurtosis", "spectrum", "zeta", "traces", "points",
    ] {
        assert_eq!(v["local"][key], w["local"][key], "{key}");
    }
    // a JSON map's heights[x] are the CSV lines
    let json = write(
        &dir,
        "profiles.json",
        &serde_json::json!({ "heights": lines }).to_string(),
    );
    let j = run_json(&["roughness", &json, "--local", "--json", "--along", "y"]);
    assert_eq!(j["local"], v["local"]);
    // the human table
    let out = beamfrac(&["roughness", &file, "--local", "--along", "y"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(text.contains("12 × 40 height map: W_x"), "{text}");
    assert!(
        text.contains("along y (12 open traces, shortest 40 points)"),
        "{text}"
    );
    assert!(
        text.contains("ζ from Δh(ℓ)") && text.contains("ζ from S(k)"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// One line on stderr naming the file and the problem, non-zero exit, no panic.
#[track_caller]
fn assert_one_line_error(args: &[&str], file: &str, needle: &str) {
    let out = beamfrac(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "should fail: {args:?}");
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(stderr.contains(file), "names the file: {stderr}");
    assert!(stderr.contains(needle), "expected {needle:?} in {stderr}");
    assert!(
        out.stdout.is_empty(),
        "nothing half-written: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}

#[test]
fn bad_maps_are_one_line_errors_naming_the_file() {
    let dir = scratch("local-bad");
    // 3 points along y (each line): too short for --along y and both, fine along x
    let narrow_text: String = (0..24)
        .map(|x| format!("{},2,{}\n", x % 5, (x * x) % 7))
        .collect();
    let narrow = write(&dir, "narrow.csv", &narrow_text);
    for along in ["y", "both"] {
        assert_one_line_error(
            &["roughness", &narrow, "--local", "--along", along],
            "narrow.csv",
            "along y have 3 points",
        );
    }
    assert!(
        beamfrac(&["roughness", &narrow, "--local", "--along", "x"])
            .status
            .success()
    );
    let ragged = write(&dir, "ragged.csv", "1,2,3,4\n1,2,3\n");
    assert_one_line_error(
        &["roughness", &ragged, "--local"],
        "ragged.csv",
        "ragged rows",
    );
    let nan = write(&dir, "nan.csv", "1,2,3,4\n1,NaN,3,4\n1,2,3,4\n1,2,3,4\n");
    assert_one_line_error(
        &["roughness", &nan, "--local"],
        "nan.csv",
        "not a finite number",
    );
    let inf = write(&dir, "inf.csv", "1,2,3,4\n1,2,inf,4\n1,2,3,4\n1,2,3,4\n");
    assert_one_line_error(
        &["roughness", &inf, "--local"],
        "inf.csv",
        "not a finite number",
    );
    let huge = write(
        &dir,
        "huge.json",
        "[[1,2,3,4],[1,2,1e999,4],[1,2,3,4],[1,2,3,4]]",
    );
    assert_one_line_error(
        &["roughness", &huge, "--local", "--json"],
        "huge.json",
        "JSON",
    );
    let empty = write(&dir, "empty.csv", "");
    assert_one_line_error(
        &["roughness", &empty, "--local"],
        "empty.csv",
        "no height data",
    );
    assert_one_line_error(&["roughness", &empty], "empty.csv", "no height data");
    // 3 × 3: too short for any local measure
    let tiny = write(&dir, "tiny.csv", "0,1,0\n1,0,2\n0,2,1\n");
    assert_one_line_error(&["roughness", &tiny, "--local"], "tiny.csv", "at least 4");
    // 1 × 1 and 2 × 2: W = 0 whatever the heights, refused (issue #38)
    for (name, text) in [("one.csv", "5\n"), ("two.csv", "0,1\n3,2\n")] {
        let f = write(&dir, name, text);
        assert_one_line_error(&["roughness", &f], name, "W is not defined");
        assert_one_line_error(&["roughness", &f, "--json"], name, "zero width");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The ζ of each measure in the JSON and text outputs: the fit, or `null` with the reason in
/// `zeta_notes` (text: "not fitted" and the reason).
fn zeta_outcomes(v: &Value) -> Vec<(&'static str, Option<String>)> {
    ["dh", "w_local", "spectrum"]
        .into_iter()
        .map(|m| {
            let z = &v["local"]["zeta"][m];
            let note = &v["local"]["zeta_notes"][m];
            if z.is_null() {
                assert!(note.is_string(), "{m}: null without a note in {v}");
                (m, Some(note.as_str().unwrap().to_owned()))
            } else {
                assert!(z["value"].as_f64().unwrap().is_finite(), "{m}: {z}");
                assert!(note.is_null(), "{m}: a note beside a fit: {note}");
                (m, None)
            }
        })
        .collect()
}

/// Issue #38: the crack surface of an L = 8 run has too few modes for a fit of S(k) but fits
/// Δh and w; `--local` gives those, the spectrum's ζ as null with the reason, and exit 0.
#[test]
fn small_maps_give_every_measure_they_allow() {
    let dir = scratch("local-small");
    let run = dir.join("run");
    let o = beamfrac(&[
        "run",
        "--size",
        "8",
        "--disorder",
        "2",
        "--seed",
        "1",
        "--out",
        run.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = run.join("summary.json");
    let summary = summary.to_str().unwrap();
    let v = run_json(&["roughness", summary, "--local", "--json"]);
    let outcomes = zeta_outcomes(&v);
    assert_eq!(outcomes[0], ("dh", None));
    assert_eq!(outcomes[1], ("w_local", None));
    let (_, note) = &outcomes[2];
    assert!(
        note.as_deref().unwrap().contains("lag(s) of spectrum"),
        "{v}"
    );
    // the figures that are there are the library's
    let heights: Vec<Vec<f64>> =
        serde_json::from_value(v_summary(summary)["heights"].clone()).unwrap();
    let map = roughness::HeightMap::from_nested(&heights).unwrap();
    let e = LocalEnsemble::of(&map, LocalOptions::default()).unwrap();
    assert_eq!(
        v["local"]["zeta"]["dh"]["value"].as_f64().unwrap(),
        e.zeta_default(Measure::Dh).unwrap().value
    );
    assert_eq!(v["w"], v_summary(summary)["w"]);
    // the text says so too
    let out = beamfrac_ok(&["roughness", summary, "--local"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("ζ from Δh(ℓ) = "), "{text}");
    assert!(
        text.contains("ζ from S(k)  not fitted: only 1 lag(s) of spectrum"),
        "{text}"
    );
    // 5 × 5: no default window of any measure holds three lags
    let small = write(
        &dir,
        "small.csv",
        "0,1,0,2,1\n1,0,2,0,1\n0,1,0,2,1\n1,0,2,0,1\n3,1,2,0,0\n",
    );
    let v = run_json(&["roughness", &small, "--local", "--json"]);
    for (m, note) in zeta_outcomes(&v) {
        let note = note.unwrap_or_else(|| panic!("{m} fitted on 5 points"));
        assert!(note.contains("a ζ fit needs at least 3"), "{m}: {note}");
    }
    assert_eq!(v["local"]["points"], 5);
    assert!(!floats(&v["local"]["dh"]["value"]).is_empty());
    // flat traces: curves of zeros, no ζ, said why
    let flat = write(&dir, "flat.csv", &"1,1,1,1,1,1,1,1,1,1,1,1\n".repeat(12));
    let v = run_json(&["roughness", &flat, "--local", "--json"]);
    for (m, note) in zeta_outcomes(&v) {
        assert!(note.unwrap().contains("values > 0"), "{m}");
    }
    // one window for all three: those with lags in it are fitted
    let rough = write(&dir, "rough.csv", &profiles_csv());
    let v = run_json(&[
        "roughness",
        &rough,
        "--local",
        "--json",
        "--along",
        "y",
        "--window",
        "30:39",
    ]);
    let outcomes = zeta_outcomes(&v);
    assert!(
        outcomes[0]
            .1
            .as_deref()
            .unwrap()
            .contains("only 0 lag(s) of dh")
    );
    assert_eq!(outcomes[1], ("w_local", None));
    // a map with every ζ fitted has no zeta_notes (the output of before)
    let v = run_json(&["roughness", &rough, "--local", "--json"]);
    assert!(v["local"].get("zeta_notes").is_none(), "{v}");
    assert!(v.get("widths_note").is_none());
    // one measured profile (1 × 40) along y: the local measures, but no W (X traces of 1 point)
    let first: String = profiles_csv().lines().next().unwrap().to_owned() + "\n";
    let profile = write(&dir, "profile.csv", &first);
    let v = run_json(&["roughness", &profile, "--local", "--json", "--along", "y"]);
    assert!(
        v["w"].is_null() && v["w_x"].is_null() && v["w_y"].is_null(),
        "{v}"
    );
    assert!(
        v["widths_note"]
            .as_str()
            .unwrap()
            .contains("along x have 1 point"),
        "{v}"
    );
    assert_eq!(zeta_outcomes(&v)[0], ("dh", None));
    let out = beamfrac(&["roughness", &profile, "--local", "--along", "y"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("1 × 40 height map: W not defined"));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn v_summary(path: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}
