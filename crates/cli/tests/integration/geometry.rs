//! `--geometry` (docs/model.md "Torsion of a cylinder"): a cylinder run with its files, the
//! replay, the VTK files and the picture; the cube's files never name a geometry; clashes
//! refused with nothing written.

use crate::{assert_clean_error, beamfrac, beamfrac_ok, events, json, scratch};

#[test]
fn a_cylinder_runs_records_its_geometry_and_replays() {
    let dir = scratch("cylinder");
    let a = dir.join("a");
    let args = |out: &str| {
        vec![
            "run",
            "-L",
            "6",
            "-D",
            "2",
            "-s",
            "9",
            "-q",
            "--geometry",
            "cylinder",
            "--criterion",
            "mises",
            "--vtk",
            "--out",
        ]
        .into_iter()
        .chain([out])
        .map(String::from)
        .collect::<Vec<_>>()
    };
    let run = |v: Vec<String>| beamfrac(&v.iter().map(String::as_str).collect::<Vec<_>>());
    let out = run(args(a.to_str().unwrap()));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = json(&a.join("summary.json"));
    assert_eq!(summary["geometry"], "cylinder");
    assert_eq!(json(&a.join("thresholds.json"))["geometry"], "cylinder");
    // the corner column (0, 0) is outside the rod: its slots hold no thresholds, and no
    // break lies there
    let t = json(&a.join("thresholds.json"));
    for slot in 0..3 {
        assert!(t["t_A"][slot].is_null(), "slot {slot}");
    }
    let evs = events(&a);
    assert_eq!(evs.len() as u64, summary["broken"].as_u64().unwrap());
    assert!(evs.iter().all(|e| !(e["x"] == 0 && e["y"] == 0)));
    assert!(a.join("lattice.vtu").exists() && a.join("crack_surface.vtu").exists());
    // the replay from the file gives the same breaks, and needs no --geometry
    let b = dir.join("b");
    let thresholds = a.join("thresholds.json");
    beamfrac_ok(&[
        "run",
        "--thresholds",
        thresholds.to_str().unwrap(),
        "--criterion",
        "mises",
        "-q",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert_eq!(
        std::fs::read(a.join("events.jsonl")).unwrap(),
        std::fs::read(b.join("events.jsonl")).unwrap()
    );
    let png = dir.join("broken.png");
    beamfrac_ok(&[
        "render",
        a.to_str().unwrap(),
        "--broken",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(std::fs::metadata(&png).unwrap().len() > 0);
    // a cube run names no geometry
    let c = dir.join("c");
    let out = beamfrac(&[
        "run",
        "-L",
        "4",
        "-q",
        "--geometry",
        "cube",
        "--out",
        c.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    for file in ["summary.json", "thresholds.json"] {
        let text = std::fs::read_to_string(c.join(file)).unwrap();
        assert!(!text.contains("geometry"), "{file}");
    }
    // clashes: the file's geometry, periodic sides, a notch
    let d = dir.join("d");
    let d = d.to_str().unwrap();
    assert_clean_error(
        &beamfrac(&[
            "run",
            "--thresholds",
            thresholds.to_str().unwrap(),
            "--geometry",
            "cube",
            "--out",
            d,
        ]),
        "contradicts",
    );
    assert_clean_error(
        &beamfrac(&[
            "run",
            "-L",
            "5",
            "--geometry",
            "cylinder",
            "--sides",
            "periodic",
            "--out",
            d,
        ]),
        "open sides",
    );
    assert_clean_error(
        &beamfrac(&[
            "run",
            "-L",
            "5",
            "--geometry",
            "cylinder",
            "--notch",
            "1",
            "--out",
            d,
        ]),
        "notch",
    );
    assert_clean_error(
        &beamfrac(&["run", "--geometry", "sphere", "--out", d]),
        "sphere",
    );
    // an odd L with a criterion blind to torsion (the axis column would never break)
    assert_clean_error(
        &beamfrac(&["run", "-L", "5", "--geometry", "cylinder", "--out", d]),
        "does not see torsion",
    );
    assert!(!std::path::Path::new(d).exists(), "a refused run wrote {d}");
}
