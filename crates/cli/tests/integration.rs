//! End-to-end tests of the `beamfrac` binary: output files, replay, and bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

fn beamfrac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_beamfrac"))
        .args(args)
        .output()
        .expect("binary runs")
}

/// Runs `beamfrac` and asserts that it succeeded (its stderr is the failure's message).
fn beamfrac_ok(args: &[&str]) -> Output {
    let out = beamfrac(args);
    assert!(
        out.status.success(),
        "beamfrac {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A fresh, empty scratch directory.
fn scratch(name: &str) -> PathBuf {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "beamfrac-cli-{}-{}-{name}",
        std::process::id(),
        COUNT.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn events(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("events.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The names of the files in `dir`, sorted.
fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// The number that follows the first `before` in `text` (a break count in a message).
fn number_after(text: &str, before: &str) -> usize {
    text.split(before)
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no number after {before:?} in {text}"))
}

/// Asserts a clean failure: non-zero exit, one `error:` line, no panic.
fn assert_clean_error(out: &Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "should fail: {stderr}");
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    assert!(stderr.starts_with("error"), "{stderr}");
    assert!(
        stderr.trim().lines().count() <= 3,
        "short message: {stderr}"
    );
    assert!(stderr.contains(needle), "expected {needle:?} in {stderr}");
}

#[test]
fn run_writes_consistent_files_and_replays() {
    let dir = scratch("run");
    let out_dir = dir.join("a");
    let o = out_dir.to_str().unwrap();
    let out = beamfrac_ok(&["run", "-L", "4", "-D", "2", "-s", "3", "--out", o]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("beams broke") && stdout.contains("W ="),
        "{stdout}"
    );

    let summary = json(&out_dir.join("summary.json"));
    let evs = events(&out_dir);
    assert_eq!(summary["broken"].as_u64().unwrap() as usize, evs.len());
    assert_eq!(summary["L"], 4);
    assert_eq!(summary["seed"], 3);
    // the default first-pass tolerance of this size is recorded
    assert_eq!(summary["solver"]["rel_tol"], fracture::default_rel_tol(4));
    let peak = evs
        .iter()
        .map(|e| e["force"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert_eq!(summary["peak_force"].as_f64().unwrap(), peak);
    // W from the heights written, recomputed by the roughness crate
    let heights: Vec<Vec<f64>> = serde_json::from_value(summary["heights"].clone()).unwrap();
    let r = roughness::Roughness::of(&roughness::HeightMap::from_nested(&heights).unwrap());
    assert_eq!(summary["w"].as_f64().unwrap(), r.w);
    let thresholds = json(&out_dir.join("thresholds.json"));
    assert_eq!(thresholds["t_A"].as_array().unwrap().len(), 3 * 64);
    // nothing temporary is left behind
    let leftovers: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // the directory holds a run now: refused without --force
    let again = beamfrac(&["run", "-L", "4", "-D", "2", "-s", "3", "--out", o, "-q"]);
    assert_clean_error(&again, "already holds a run");
    assert_eq!(events(&out_dir), evs, "refusal leaves the old run intact");

    // replaying the thresholds gives the same events, bit for bit, also with 1 thread
    let replay = dir.join("b");
    let th = out_dir.join("thresholds.json");
    let out = beamfrac_ok(&[
        "run",
        "--thresholds",
        th.to_str().unwrap(),
        "--out",
        replay.to_str().unwrap(),
        "-q",
        "--threads",
        "1",
    ]);
    assert!(out.stdout.is_empty(), "--quiet prints nothing");
    assert_eq!(
        std::fs::read(replay.join("events.jsonl")).unwrap(),
        std::fs::read(out_dir.join("events.jsonl")).unwrap()
    );

    // --force overwrites
    let out = beamfrac(&[
        "run", "-L", "4", "-D", "-4", "-s", "1", "--out", o, "-q", "--force",
    ]);
    assert!(out.status.success());
    assert_eq!(json(&out_dir.join("summary.json"))["D"], -4.0);

    // the direct solver gives the same break sequence
    let direct = dir.join("c");
    let out = beamfrac(&[
        "run",
        "-L",
        "4",
        "-D",
        "-4",
        "-s",
        "1",
        "--solver",
        "direct",
        "-q",
        "--out",
        direct.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let (a, b) = (events(&out_dir), events(&direct));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x["beam"], y["beam"]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = scratch("bad");
    let o = dir.join("out");
    let o = o.to_str().unwrap();
    assert_clean_error(&beamfrac(&["run", "-L", "2", "--out", o]), "too small");
    assert_clean_error(
        &beamfrac(&["run", "-L", "4", "-D", "NaN", "--out", o]),
        "finite",
    );
    assert_clean_error(
        &beamfrac(&["run", "-L", "4", "-D", "inf", "--out", o]),
        "finite",
    );
    assert_clean_error(
        &beamfrac(&["run", "-L", "4", "--tol", "2", "--out", o]),
        "tolerance",
    );
    assert_clean_error(
        &beamfrac(&["run", "--thresholds", "/nonexistent/t.json", "--out", o]),
        "cannot read",
    );

    // a thresholds file of the wrong size, and one with a non-positive value
    let good = dir.join("good");
    assert!(
        beamfrac(&["run", "-L", "3", "--out", good.to_str().unwrap(), "-q"])
            .status
            .success()
    );
    let mut t = json(&good.join("thresholds.json"));
    t["t_A"].as_array_mut().unwrap().pop();
    let short = dir.join("short.json");
    std::fs::write(&short, t.to_string()).unwrap();
    assert_clean_error(
        &beamfrac(&["run", "--thresholds", short.to_str().unwrap(), "--out", o]),
        "entries",
    );
    let mut t = json(&good.join("thresholds.json"));
    t["t_M"][0] = serde_json::json!(-0.5);
    let negative = dir.join("negative.json");
    std::fs::write(&negative, t.to_string()).unwrap();
    assert_clean_error(
        &beamfrac(&[
            "run",
            "--thresholds",
            negative.to_str().unwrap(),
            "--out",
            o,
        ]),
        "positive",
    );
    let garbage = dir.join("garbage.json");
    std::fs::write(&garbage, "{\"L\": 3").unwrap();
    assert_clean_error(
        &beamfrac(&["run", "--thresholds", garbage.to_str().unwrap(), "--out", o]),
        "thresholds",
    );
    // a size that contradicts the file
    let th = good.join("thresholds.json");
    assert_clean_error(
        &beamfrac(&[
            "run",
            "--thresholds",
            th.to_str().unwrap(),
            "-L",
            "5",
            "--out",
            o,
        ]),
        "contradicts",
    );
    // nothing was written for the failed runs
    assert!(!Path::new(o).join("summary.json").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn roughness_of_height_map_files() {
    let dir = scratch("rough");
    let csv = dir.join("h.csv");
    // h(x, y) = x: flat along Y, a pure tilt along X → zero after drift removal
    std::fs::write(&csv, "0,0,0\n1,1,1\n2,2,2\n").unwrap();
    let out = beamfrac_ok(&["roughness", csv.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["w"].as_f64().unwrap().abs() < 1e-12);
    // a step along X: W_x² = mean variance of the detrended trace [0, 0, 1, 1]
    // (three points per Y trace: two would lie on their own line, W_y = 0 by construction)
    std::fs::write(&csv, "0,0,0\n0,0,0\n1,1,1\n1,1,1\n").unwrap();
    let out = beamfrac(&["roughness", csv.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // residuals of [0,0,1,1] about its least-squares line: 0.1, -0.3, 0.3, -0.1 → variance 0.05
    assert!(
        (v["w_x"].as_f64().unwrap() - 0.05f64.sqrt()).abs() < 1e-12,
        "{v}"
    );
    assert_eq!(v["w_y"].as_f64().unwrap(), 0.0);
    // a summary.json is a height map file too
    let run = dir.join("run");
    assert!(
        beamfrac(&["run", "-L", "4", "--out", run.to_str().unwrap(), "-q"])
            .status
            .success()
    );
    let out = beamfrac(&[
        "roughness",
        run.join("summary.json").to_str().unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["w"], json(&run.join("summary.json"))["w"]);
    assert_clean_error(&beamfrac(&["roughness", "/nonexistent.csv"]), "cannot read");
    std::fs::write(&csv, "1,2\n3\n").unwrap();
    assert_clean_error(&beamfrac(&["roughness", csv.to_str().unwrap()]), "error");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--criterion` and `--notch` (docs/model.md "Model variants"): recorded in summary.json, left out of
/// it at their defaults, and bad values refused with nothing written.
#[test]
fn model_variants_are_recorded_and_bad_ones_refused() {
    let dir = scratch("variants");
    let run_in = |name: &str, extra: &[&str]| {
        let out_dir = dir.join(name);
        let mut args = vec![
            "run", "-L", "5", "-D", "2", "-s", "4", "-q", "--solver", "direct",
        ];
        args.extend_from_slice(&["--out", out_dir.to_str().unwrap()]);
        args.extend_from_slice(extra);
        let out = beamfrac(&args);
        (out, out_dir)
    };
    let (out, plain) = run_in("plain", &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (out, named) = run_in("named", &["--criterion", "hhr", "--notch", "0"]);
    assert!(out.status.success());
    // the defaults spelled out write the same summary, with no `notch` key
    let text = std::fs::read_to_string(plain.join("summary.json")).unwrap();
    assert!(!text.contains("notch"));
    let summary = json(&plain.join("summary.json"));
    assert_eq!(
        summary["criterion"],
        "axial-bending (Skjetne et al. 2014, Eq. 23)"
    );
    let mut other = json(&named.join("summary.json"));
    other["version"] = summary["version"].clone();
    assert_eq!(other, summary);
    assert_eq!(events(&plain), events(&named));
    // thresholds.json holds the four arrays
    let t = json(&plain.join("thresholds.json"));
    for key in ["t_A", "t_M", "t_V", "t_T"] {
        assert_eq!(t[key].as_array().unwrap().len(), 3 * 125, "{key}");
    }

    let (out, mises) = run_in("mises", &["--criterion", "mises", "--notch", "2"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = json(&mises.join("summary.json"));
    assert_eq!(
        (s["criterion"].as_str(), s["notch"].as_u64()),
        (Some("mises"), Some(2))
    );
    // c = ⌊5/2⌋ − 1 = 1: no break is a Z beam (x < 2, y, 1)
    let ev = events(&mises);
    assert_eq!(ev[0]["step"], 1);
    for e in &ev {
        let notch = e["axis"] == 2 && e["z"] == 1 && e["x"].as_u64().unwrap() < 2;
        assert!(!notch, "{e}");
    }

    let o = dir.join("bad");
    let o = o.to_str().unwrap();
    let out = beamfrac(&["run", "-L", "4", "--criterion", "tresca", "--out", o]);
    assert_clean_error(&out, "hhr, hhr-vector, linear-tension, principal, mises");
    assert_clean_error(
        &beamfrac(&["run", "-L", "4", "--notch", "4", "--out", o]),
        "notch 4 must be less than L = 4",
    );
    // an old two-array file replays with hhr, but not with a criterion that needs t_V, t_T
    let old = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/regression/L5_D2_seed42/thresholds.json"
    );
    for name in ["principal", "mises"] {
        assert_clean_error(
            &beamfrac(&["run", "--thresholds", old, "--criterion", name, "--out", o]),
            "t_V and t_T",
        );
    }
    assert!(!Path::new(o).exists());
    let replay = dir.join("replay");
    beamfrac_ok(&[
        "run",
        "--thresholds",
        old,
        "--solver",
        "direct",
        "-q",
        "--out",
        replay.to_str().unwrap(),
    ]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--sides periodic` (docs/model.md "Model variants"): recorded in summary.json and thresholds.json
/// (left out when open), replayed from the file, and refused where it does not fit, with
/// nothing written.
#[test]
fn periodic_sides_are_recorded_replayed_and_refused_where_they_do_not_fit() {
    let dir = scratch("periodic");
    let first = dir.join("first");
    let args = |out: &Path, extra: &[&str]| {
        let mut a = vec!["run", "-q", "--solver", "direct", "--out"];
        a.push(out.to_str().unwrap());
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let run = |a: Vec<String>| beamfrac(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let out = run(args(
        &first,
        &["-L", "5", "-D", "2", "-s", "6", "--sides", "periodic"],
    ));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = json(&first.join("summary.json"));
    assert_eq!(s["sides"], "periodic");
    let t = json(&first.join("thresholds.json"));
    assert_eq!(t["sides"], "periodic");
    // every X and Y slot holds a beam: only the Z slots of the top plane are null
    let nulls = t["t_A"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|v| v.is_null())
        .count();
    assert_eq!(nulls, 25);
    // `beamfrac roughness --sides periodic` gives the summary's widths (mean removed)
    let summary = first.join("summary.json");
    let summary = summary.to_str().unwrap();
    let out = beamfrac_ok(&["roughness", summary, "--sides", "periodic", "--json"]);
    let w: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (&w["w_x"], &w["w_y"], &w["w"]),
        (&s["w_x"], &s["w_y"], &s["w"])
    );
    // the broken beams draw, wrap beams left out
    let png = dir.join("broken.png");
    beamfrac_ok(&[
        "render",
        first.to_str().unwrap(),
        "--broken",
        "--out",
        png.to_str().unwrap(),
    ]);
    let file = first.join("thresholds.json");
    let file = file.to_str().unwrap();
    // the replay takes the sides from the file
    let replay = dir.join("replay");
    let out = run(args(&replay, &["--thresholds", file]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(events(&first), events(&replay));
    let again = dir.join("again");
    let out = run(args(&again, &["--thresholds", file, "--sides", "periodic"]));
    assert!(out.status.success());
    let bad = dir.join("bad");
    assert_clean_error(
        &run(args(&bad, &["--thresholds", file, "--sides", "open"])),
        "--sides open contradicts",
    );
    assert_clean_error(
        &run(args(&bad, &["-L", "4", "--sides", "twisted"])),
        "valid names are open, periodic",
    );
    assert_clean_error(
        &run(args(&bad, &["-L", "2", "--sides", "periodic"])),
        "need L ≥ 3",
    );
    assert!(!bad.exists(), "nothing written");
    // open runs have no `sides` anywhere
    let open = dir.join("open");
    let out = run(args(&open, &["-L", "4", "--sides", "open"]));
    assert!(out.status.success());
    for f in ["summary.json", "thresholds.json"] {
        let text = std::fs::read_to_string(open.join(f)).unwrap();
        assert!(!text.contains("sides"), "{f}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

mod integration {
    mod arguments;
    mod corrupt;
    mod dir_claim;
    mod export;
    mod full_disk;
    mod geometry;
    mod readme;
    mod render;
    mod resume;
    mod roughness_local;
    mod signals;
}
