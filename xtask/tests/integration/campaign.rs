//! `xtask campaign`: determinism, resume, corruption, refusal, shards, threads.

use super::common::*;

#[test]
fn threads_do_not_change_results() {
    let (file, reference) = reference();
    let dir = tmp("threads1");
    let out = dir.join("results");
    campaign_ok(file, &out, &["--threads", "1"]);
    assert_eq!(results(&out), results(reference));
}

#[test]
fn shards_together_equal_the_unsharded_run() {
    let (file, reference) = reference();
    let dir = tmp("shards");
    let (a, b) = (dir.join("shard0"), dir.join("shard1"));
    campaign_ok(file, &a, &["--shard", "0/2", "--threads", "1"]);
    campaign_ok(file, &b, &["--shard", "1/2", "--threads", "1"]);
    let (ra, rb) = (results(&a), results(&b));
    assert_eq!(ra.len() + rb.len(), 12);
    assert!(ra.keys().all(|k| !rb.contains_key(k)), "shards overlap");
    let mut joined = ra;
    joined.extend(rb);
    assert_eq!(joined, results(reference));
    // A bad shard is refused.
    let o = campaign(file, &a, &["--shard", "2/2"]);
    assert!(!o.status.success());
}

#[test]
fn resume_after_kill_redoes_nothing_finished() {
    let dir = tmp("resume");
    let text = "name = \"resume\"\ndisorders = [2.0]\nsizes = [4, 5]\nsamples = 16\nbase_seed = 5\n\
                [samples_per_size]\n\"4\" = 1\n[fit]\nmin_l = 4\nmax_l = 5\n";
    let file = write_campaign(&dir, "resume.toml", text);
    let total = 17;
    let out = dir.join("killed");
    // One worker, aborted (no cleanup, as by a kill) right after its second sample file:
    // the same two samples every time, the largest first.
    let o = campaign_with_env(
        &file,
        &out,
        &["--threads", "1"],
        &[("XTASK_CAMPAIGN_ABORT_AFTER", "2")],
    );
    assert!(!o.status.success(), "the campaign was not aborted");
    let before = snapshot(&out);
    let names: Vec<&String> = before.keys().collect();
    assert_eq!(
        names,
        ["D2/L5/sample00000.json", "D2/L5/sample00001.json"],
        "the two samples written before the abort"
    );
    // Whatever was left under a final name is a complete record.
    results(&out);

    campaign_ok(&file, &out, &["--threads", "2"]);
    let after = snapshot(&out);
    assert_eq!(after.len(), total);
    for (rel, old) in &before {
        assert_eq!(&after[rel], old, "{rel} was redone or changed");
    }
    // No temporary leftovers remain.
    let leftovers = walk(&out)
        .into_iter()
        .filter(|p| p.ends_with(".tmp"))
        .count();
    assert_eq!(leftovers, 0);
    // Equal to an uninterrupted run, bit for bit.
    let clean = dir.join("clean");
    campaign_ok(&file, &clean, &["--threads", "2"]);
    assert_eq!(results(&out), results(&clean));
}

/// A sample killed in the middle resumes from its saved state: the same record as a run never
/// stopped, with the solver iterations of both parts counted once, and the state file gone.
#[test]
fn a_sample_killed_in_the_middle_resumes_from_its_state() {
    let dir = tmp("partial");
    let text = "name = \"partial\"\ndisorders = [2.0]\nsizes = [6]\nsamples = 1\nbase_seed = 3\n\
                [fit]\nmin_l = 6\nmax_l = 6\n";
    let file = write_campaign(&dir, "partial.toml", text);
    let out = dir.join("killed");
    // Saved after every 40th break, aborted (as by a kill) right after the second save.
    let o = campaign_with_env(
        &file,
        &out,
        &["--threads", "1"],
        &[
            ("XTASK_CAMPAIGN_SAVE_EVERY", "40"),
            ("XTASK_CAMPAIGN_ABORT_AFTER_SAVES", "2"),
        ],
    );
    assert!(!o.status.success(), "the campaign was not aborted");
    assert!(sample_files(&out).is_empty());
    let state = out.join("D2/L6/sample00000.state");
    let saved = campaign::store::state::decode(&std::fs::read(&state).unwrap()).unwrap();
    assert_eq!(saved.state.events.len(), 80);
    let text = String::from_utf8(campaign(&file, &out, &["--status"]).stdout).unwrap();
    assert!(
        text.contains("0 of 1 samples done; left: 1 stopped with a saved state\n"),
        "{text}"
    );
    assert!(
        text.contains("\n  D = 2 L = 6 sample 0 after 80 breaks ("),
        "{text}"
    );

    // Resumed (not --quiet, stderr not a terminal: the batch log), still saving every 40th
    // break: the log says where the sample resumed and each save on the way.
    let o = xtask()
        .arg("campaign")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--threads", "1"])
        .env("XTASK_CAMPAIGN_SAVE_EVERY", "40")
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    assert!(
        log.contains("resumed from its saved state: D = 2 L = 6 sample 0 after 80 breaks ("),
        "{log}"
    );
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("D2/L6/sample00000.json")).unwrap())
            .unwrap();
    let broken = record["summary"]["broken"].as_u64().unwrap();
    let saves: Vec<u64> = (120..broken).step_by(40).collect();
    assert!(!saves.is_empty(), "{broken} breaks");
    for n in saves {
        let line = format!("saved: D = 2 L = 6 sample 0 after {n} breaks (");
        assert!(log.contains(&line), "{line} missing: {log}");
    }
    assert!(
        !log.contains("after 40 breaks") && !log.contains("saved: D = 2 L = 6 sample 0 after 80"),
        "{log}"
    );
    assert!(!state.exists(), "the state file outlived its sample");
    let clean = dir.join("clean");
    campaign_ok(&file, &clean, &["--threads", "1"]);
    assert_eq!(results(&out), results(&clean));
    let iterations = |d: &std::path::Path| {
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join("D2/L6/sample00000.json")).unwrap())
                .unwrap();
        v["provenance"]["solver_iterations"].as_u64().unwrap()
    };
    assert_eq!(iterations(&out), iterations(&clean));

    // A state of another seed is not resumed: the sample runs from the start, the same.
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(foreign.join("D2/L6")).unwrap();
    let mut other = saved.clone();
    other.seed += 1;
    std::fs::write(
        foreign.join("D2/L6/sample00000.state"),
        campaign::store::state::encode(&other).unwrap(),
    )
    .unwrap();
    campaign_ok(&file, &foreign, &["--threads", "1"]);
    assert_eq!(results(&foreign), results(&clean));
}

fn walk(dir: &std::path::Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        if e.file_type().unwrap().is_dir() {
            out.extend(walk(&e.path()));
        } else {
            out.push(e.path().display().to_string());
        }
    }
    out
}

#[test]
fn corrupt_files_and_leftovers_are_redone() {
    let (file, reference) = reference();
    let dir = tmp("corrupt");
    let out = dir.join("results");
    copy_dir(reference, &out);
    let files = sample_files(&out);
    let paths: Vec<_> = files.values().cloned().collect();
    // truncated, garbage, another campaign's hash, and a leftover temporary file
    let text = std::fs::read(&paths[0]).unwrap();
    std::fs::write(&paths[0], &text[..text.len() / 2]).unwrap();
    std::fs::write(&paths[1], b"not json").unwrap();
    let other = String::from_utf8(std::fs::read(&paths[2]).unwrap()).unwrap();
    let hash = serde_json::from_str::<serde_json::Value>(&other).unwrap()["campaign_hash"]
        .as_str()
        .unwrap()
        .to_string();
    std::fs::write(&paths[2], other.replace(&hash, &"0".repeat(64))).unwrap();
    std::fs::remove_file(&paths[3]).unwrap();
    let leftover = paths[3].with_file_name(format!(
        ".{}.4242.tmp",
        paths[3].file_name().unwrap().to_string_lossy()
    ));
    std::fs::write(&leftover, b"{\"partial\": ").unwrap();
    // a crash's leftover: older than any write in progress (store::LEFTOVER_AGE)
    std::fs::File::options()
        .write(true)
        .open(&leftover)
        .unwrap()
        .set_modified(std::time::SystemTime::now() - std::time::Duration::from_secs(7200))
        .unwrap();
    let untouched = snapshot(&out);

    let o = xtask()
        .arg("campaign")
        .arg(file)
        .arg("--out")
        .arg(&out)
        .args(["--threads", "2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("redoing"), "{stderr}");
    assert!(
        !leftover.exists(),
        "the leftover temporary file was not removed"
    );
    assert_eq!(results(&out), results(reference));
    let after = snapshot(&out);
    for (rel, snap) in &untouched {
        let p = &files[rel];
        if paths[..4].contains(p) {
            continue;
        }
        assert_eq!(&after[rel], snap, "{rel} was redone");
    }
}

#[test]
fn incompatible_campaign_is_refused_but_growth_is_accepted() {
    let dir = tmp("refuse");
    let out = dir.join("results");
    let file = write_campaign(&dir, "tiny.toml", &tiny_text(11, 1, ""));
    campaign_ok(&file, &out, &["--threads", "2"]);
    let first = snapshot(&out);
    assert_eq!(first.len(), 4);

    for (changed, what) in [
        (tiny_text(12, 1, ""), "base_seed"),
        (tiny_text(11, 1, "[solver]\nrel_tol = 1e-6\n"), "solver"),
        (tiny_text(11, 1, "[params]\nalpha = 2.0\n"), "params"),
    ] {
        let file = write_campaign(&dir, "tiny.toml", &changed);
        let o = campaign(&file, &out, &[]);
        assert!(!o.status.success(), "a changed {what} was accepted");
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(msg.contains("incompatible") && msg.contains(what), "{msg}");
        assert_eq!(snapshot(&out), first, "a refused run touched the results");
    }

    // More samples and another size: same hash, old samples kept.
    let grown = tiny_text(11, 2, "").replace("sizes = [4, 5]", "sizes = [4, 5, 3]");
    let file = write_campaign(&dir, "tiny.toml", &grown);
    campaign_ok(&file, &out, &["--threads", "2"]);
    let after = snapshot(&out);
    assert_eq!(after.len(), 12);
    for (rel, snap) in &first {
        assert_eq!(
            &after[rel], snap,
            "{rel} was redone after growing the campaign"
        );
    }
    // The grown run's common samples equal the reference's.
    let (_, reference) = reference();
    let reference = results(reference);
    for (rel, v) in results(&out) {
        if let Some(r) = reference.get(&rel) {
            assert_eq!(&v, r, "{rel}");
        }
    }
}

#[test]
fn bad_campaign_files_are_refused() {
    let dir = tmp("badfile");
    for (text, needle) in [
        (
            tiny_text(1, 1, "").replace("fit = { min_l = 4, max_l = 5 }\n", ""),
            "fit window",
        ),
        (tiny_text(1, 1, "[solver]\nrel_tl = 1e-6\n"), "rel_tl"),
        (tiny_text(1, 1, "[samples_per_size]\n\"9\" = 3\n"), "L = 9"),
        (
            tiny_text(1, 1, "").replace("sizes = [4, 5]", "sizes = [2]"),
            "too small",
        ),
        (tiny_text(1, 1, "colour = 1\n"), "colour"),
    ] {
        let file = write_campaign(&dir, "bad.toml", &text);
        let o = campaign(&file, &dir.join("results"), &[]);
        assert!(!o.status.success(), "accepted: {text}");
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(msg.contains(needle), "{needle} not in: {msg}");
    }
}

/// A campaign with a model variant runs it, records it in every sample, and hashes it.
#[test]
fn a_variant_campaign_records_its_criterion_and_notch() {
    let (_, reference) = reference();
    let dir = tmp("variant");
    let text = tiny_text(11, 3, "criterion = \"principal\"\nnotch = 1\n");
    let file = write_campaign(&dir, "variant.toml", &text);
    let out = dir.join("results");
    campaign_ok(&file, &out, &["--threads", "1"]);
    let (got, plain) = (results(&out), results(reference));
    assert_eq!(got.len(), 12);
    for (key, v) in &got {
        assert_eq!(v["summary"]["criterion"], "principal", "{key}");
        assert_eq!(v["summary"]["notch"], 1, "{key}");
        assert_ne!(v["campaign_hash"], plain[key]["campaign_hash"]);
        assert_eq!(v["seed"], plain[key]["seed"]);
        assert_ne!(v["summary"], plain[key]["summary"], "{key}");
    }
    // the plain campaign's summaries hold no notch key
    assert!(plain.values().all(|v| v["summary"].get("notch").is_none()));
    // an unknown criterion is refused, with the valid names, and nothing is written
    let bad = write_campaign(
        &dir,
        "bad.toml",
        &tiny_text(11, 3, "criterion = \"tresca\"\n"),
    );
    let bad_out = dir.join("bad");
    let o = campaign(&bad, &bad_out, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("valid names are hhr, hhr-vector"), "{err}");
    assert!(!bad_out.exists());
}

/// `--status` counts what is done per (D, L), estimates what is left, and writes nothing.
#[test]
fn status_counts_done_samples_and_writes_nothing() {
    let dir = tmp("status");
    let out = dir.join("results");
    let file = write_campaign(&dir, "tiny.toml", &tiny_text(11, 3, ""));
    let status = |out: &std::path::Path, args: &[&str]| {
        let o = campaign(&file, out, &[&["--status"], args].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let row = |text: &str, d: &str, l: &str| -> Vec<String> {
        text.lines()
            .map(|line| {
                line.split_whitespace()
                    .map(str::to_string)
                    .collect::<Vec<_>>()
            })
            .find(|w| w.len() > 4 && w[0] == d && w[1] == l)
            .unwrap_or_else(|| panic!("no row D = {d}, L = {l} in:\n{text}"))
    };

    // Nothing run yet: nothing done, no estimate, and the directory is not created.
    let text = status(&out, &[]);
    assert!(text.contains("0 of 12 samples done"), "{text}");
    assert_eq!(row(&text, "2", "5")[2..4], ["0", "3"]);
    assert!(text.contains("no estimate"), "{text}");
    assert!(!out.exists(), "--status created the results directory");

    // The L = 4 samples done: L = 5 is estimated from them, scaled by (5/4)^7.
    campaign_ok(&file, &out, &["--max-size", "4", "--threads", "2"]);
    let before = snapshot(&out);
    let manifest = std::fs::read(out.join("campaign.json")).unwrap();
    let text = status(&out, &[]);
    assert!(text.contains("6 of 12 samples done"), "{text}");
    for d in ["2", "-4"] {
        assert_eq!(row(&text, d, "4")[2..5], ["3", "3", "0"]);
        let l5 = row(&text, d, "5");
        assert_eq!(l5[2..4], ["0", "3"]);
        assert!(l5.iter().any(|w| w.starts_with('~')), "{l5:?}");
    }
    // A shard and a size limit select as for a run.
    let text = status(&out, &["--shard", "1/2", "--max-size", "4"]);
    let first: Vec<&str> = text.lines().next().unwrap().split_whitespace().collect();
    let at = first.iter().position(|w| *w == "of").unwrap();
    assert_eq!(first[at - 1], first[at + 1], "{text}");
    assert!(first[at + 1].parse::<usize>().unwrap() < 6, "{text}");
    let sizes: Vec<&str> = text
        .lines()
        .filter_map(|line| line.split_whitespace().nth(1))
        .collect();
    assert!(!sizes.contains(&"5"), "{text}");
    // --min-size selects from the other end: only L = 5, none of it done.
    let text = status(&out, &["--min-size", "5"]);
    assert!(text.contains("0 of 6 samples done"), "{text}");
    let sizes: Vec<&str> = text
        .lines()
        .filter_map(|line| line.split_whitespace().nth(1))
        .collect();
    assert!(!sizes.contains(&"4") && sizes.contains(&"5"), "{text}");
    let o = campaign(
        &file,
        &out,
        &["--status", "--min-size", "5", "--max-size", "4"],
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no size would run"));
    // A corrupt file is counted as one a run would redo.
    let victim = sample_files(&out).into_values().next().unwrap();
    let good = std::fs::read(&victim).unwrap();
    std::fs::write(&victim, b"{").unwrap();
    let text = status(&out, &[]);
    assert!(
        text.contains("5 of 12 samples done; left: 6 to start, 1 file(s) a run would redo\n"),
        "{text}"
    );
    std::fs::write(&victim, good).unwrap();
    assert_eq!(
        snapshot(&out).keys().collect::<Vec<_>>(),
        before.keys().collect::<Vec<_>>()
    );
    assert_eq!(std::fs::read(out.join("campaign.json")).unwrap(), manifest);

    // An incompatible campaign is refused, as a run would refuse it.
    let other = write_campaign(&dir, "other.toml", &tiny_text(12, 3, ""));
    let o = campaign(&other, &out, &["--status"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("incompatible"));
}
