//! `beamfrac run --vtk` and `beamfrac export`: the VTK files read back with `vtkio`, an
//! independent reader, and checked against the run's JSON files and a search of our own.

use std::collections::{HashMap, VecDeque};
use std::path::Path;

use vtkio::model::{
    Attribute, CellType, DataSet, IOBuffer, Piece, UnstructuredGridPiece, VertexNumbers,
};

use crate::{assert_clean_error, beamfrac, beamfrac_ok, events, json, scratch};

fn unstructured(path: &Path) -> UnstructuredGridPiece {
    let vtk = vtkio::Vtk::import(path).unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("not an unstructured grid")
    };
    assert_eq!(pieces.len(), 1);
    let Piece::Inline(p) = pieces.into_iter().next().unwrap() else {
        panic!("piece not inline")
    };
    *p
}

/// The values of a named data array as f64.
fn values(attributes: &[Attribute], name: &str) -> Vec<f64> {
    let a = attributes
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(d),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no array {name}"));
    buffer(&a.data)
}

fn buffer(b: &IOBuffer) -> Vec<f64> {
    match b {
        IOBuffer::F64(v) => v.clone(),
        IOBuffer::F32(v) => v.iter().map(|&x| x as f64).collect(),
        IOBuffer::I32(v) => v.iter().map(|&x| x as f64).collect(),
        IOBuffer::I64(v) => v.iter().map(|&x| x as f64).collect(),
        IOBuffer::U8(v) => v.iter().map(|&x| x as f64).collect(),
        other => panic!("unexpected buffer {other:?}"),
    }
}

/// Checks the VTK files in `vtk_dir` against the JSON files of the run in `run_dir`.
/// Returns the number of nodes of each part (floating, lower, upper).
fn check_vtk_files(run_dir: &Path, vtk_dir: &Path) -> [usize; 3] {
    let summary = json(&run_dir.join("summary.json"));
    let thresholds = json(&run_dir.join("thresholds.json"));
    let evs = events(run_dir);
    let l = summary["L"].as_u64().unwrap() as usize;
    let n_nodes = l * l * l;

    let grid = unstructured(&vtk_dir.join("lattice.vtu"));
    // points: node n = x + L(y + Lz) at (x, y, z)
    let points = buffer(&grid.points);
    assert_eq!(points.len(), 3 * n_nodes);
    for n in 0..n_nodes {
        let expect = [n % l, n / l % l, n / (l * l)].map(|c| c as f64);
        assert_eq!(points[3 * n..3 * n + 3], expect, "node {n}");
    }
    // one line per beam of an open-sided cube: 3L³ − 3L²
    assert!(grid.cells.types.iter().all(|t| *t == CellType::Line));
    let VertexNumbers::XML {
        connectivity,
        offsets,
    } = &grid.cells.cell_verts
    else {
        panic!("XML cells expected")
    };
    assert_eq!(grid.cells.types.len(), 3 * l * l * l - 3 * l * l);
    assert_eq!(offsets.len(), grid.cells.types.len());
    let cells: Vec<(usize, usize)> = offsets
        .iter()
        .map(|&o| {
            (
                connectivity[o as usize - 2] as usize,
                connectivity[o as usize - 1] as usize,
            )
        })
        .collect();
    // every cell joins nearest neighbours, no beam twice
    let stride = [1, l, l * l];
    let mut slots = Vec::new();
    for &(a, b) in &cells {
        let axis = (0..3)
            .find(|&k| b == a + stride[k])
            .unwrap_or_else(|| panic!("cell {a}-{b} is not a beam"));
        let (x, y, z) = (a % l, a / l % l, a / (l * l));
        assert!([x, y, z][axis] + 1 < l);
        slots.push(3 * a + axis);
    }
    let mut sorted = slots.clone();
    sorted.dedup();
    assert_eq!(sorted.len(), slots.len());
    let cell_data = &grid.data.cell;
    let as_usize = |v: Vec<f64>| v.into_iter().map(|x| x as usize).collect::<Vec<_>>();
    assert_eq!(as_usize(values(cell_data, "beam")), slots);
    let axis = as_usize(values(cell_data, "axis"));
    assert_eq!(axis, slots.iter().map(|s| s % 3).collect::<Vec<_>>());

    // broken beams and their steps, as in events.jsonl
    let step_of: HashMap<usize, usize> = evs
        .iter()
        .map(|e| {
            (
                e["beam"].as_u64().unwrap() as usize,
                e["step"].as_u64().unwrap() as usize,
            )
        })
        .collect();
    assert_eq!(step_of.len(), evs.len());
    let steps = as_usize(values(cell_data, "broken_step"));
    for (k, &s) in slots.iter().enumerate() {
        assert_eq!(steps[k], step_of.get(&s).copied().unwrap_or(0), "beam {s}");
    }
    assert_eq!(steps.iter().filter(|&&s| s > 0).count(), evs.len());
    // thresholds, exactly
    for (name, field) in [("t_A", "t_A"), ("t_M", "t_M")] {
        let t = values(cell_data, name);
        for (k, &s) in slots.iter().enumerate() {
            assert_eq!(
                t[k],
                thresholds[field][s].as_f64().unwrap(),
                "{name} of {s}"
            );
        }
    }

    // parts: our own search over the intact cells from each plane
    let mut neighbours = vec![Vec::new(); n_nodes];
    for (k, &(a, b)) in cells.iter().enumerate() {
        if steps[k] == 0 {
            neighbours[a].push(b);
            neighbours[b].push(a);
        }
    }
    let reach = |z: usize| {
        let mut seen = vec![false; n_nodes];
        let mut queue: VecDeque<usize> = (0..l * l).map(|i| i + z * l * l).collect();
        for &n in &queue {
            seen[n] = true;
        }
        while let Some(n) = queue.pop_front() {
            for &m in &neighbours[n] {
                if !seen[m] {
                    seen[m] = true;
                    queue.push_back(m);
                }
            }
        }
        seen
    };
    let (lower, upper) = (reach(0), reach(l - 1));
    let part = as_usize(values(&grid.data.point, "part"));
    let mut counts = [0; 3];
    for n in 0..n_nodes {
        assert!(
            !(lower[n] && upper[n]),
            "the cube split: node {n} in both parts"
        );
        let expect = if lower[n] {
            1
        } else if upper[n] {
            2
        } else {
            0
        };
        assert_eq!(part[n], expect, "part of node {n}");
        counts[expect] += 1;
    }
    // the crack surface is the top of the lower part, as summary.json says
    let heights = &summary["heights"];
    for x in 0..l {
        for y in 0..l {
            let top = (0..l)
                .rev()
                .find(|&z| part[x + l * (y + l * z)] == 1)
                .unwrap();
            assert_eq!(heights[x][y].as_f64().unwrap(), top as f64, "h({x}, {y})");
        }
    }

    // the surface: point x + L·y at (x, y, h(x, y)), with `height`, one quad per square
    let surface = unstructured(&vtk_dir.join("crack_surface.vtu"));
    let pts = buffer(&surface.points);
    assert_eq!(surface.cells.types.len(), (l - 1) * (l - 1));
    assert!(surface.cells.types.iter().all(|t| *t == CellType::Quad));
    let VertexNumbers::XML {
        connectivity,
        offsets,
    } = &surface.cells.cell_verts
    else {
        panic!("XML cells expected")
    };
    for (k, &o) in offsets.iter().enumerate() {
        let (x, y) = (k % (l - 1), k / (l - 1));
        let corners = [
            x + l * y,
            x + 1 + l * y,
            x + 1 + l * (y + 1),
            x + l * (y + 1),
        ];
        assert_eq!(o as usize, 4 * (k + 1));
        let got: Vec<usize> = connectivity[4 * k..4 * k + 4]
            .iter()
            .map(|&c| c as usize)
            .collect();
        assert_eq!(got, corners, "quad {k}");
    }
    assert_eq!(pts.len(), 3 * l * l);
    let height = values(&surface.data.point, "height");
    for y in 0..l {
        for x in 0..l {
            let k = x + l * y;
            let h = heights[x][y].as_f64().unwrap();
            assert_eq!(pts[3 * k..3 * k + 3], [x as f64, y as f64, h]);
            assert_eq!(height[k], h);
        }
    }
    counts
}

#[test]
fn vtk_files_read_back_with_an_independent_reader() {
    let dir = scratch("vtk");
    let with = dir.join("with");
    beamfrac_ok(&[
        "run",
        "-L",
        "6",
        "-D",
        "-4",
        "-s",
        "2",
        "-q",
        "--vtk",
        "--out",
        with.to_str().unwrap(),
    ]);
    let counts = check_vtk_files(&with, &with);
    assert!(counts[1] > 0 && counts[2] > 0, "parts {counts:?}");

    // export of the same sample run without --vtk writes the same bytes
    let without = dir.join("without");
    beamfrac_ok(&[
        "run",
        "-L",
        "6",
        "-D",
        "-4",
        "-s",
        "2",
        "-q",
        "--out",
        without.to_str().unwrap(),
    ]);
    assert!(!without.join("lattice.vtu").exists());
    let exported = dir.join("exported");
    beamfrac_ok(&[
        "export",
        without.to_str().unwrap(),
        "--out",
        exported.to_str().unwrap(),
        "-q",
    ]);
    for f in ["lattice.vtu", "crack_surface.vtu"] {
        assert_eq!(
            std::fs::read(with.join(f)).unwrap(),
            std::fs::read(exported.join(f)).unwrap(),
            "{f}"
        );
    }
    // a second sample with the default export into the run directory
    let other = dir.join("other");
    beamfrac_ok(&[
        "run",
        "-L",
        "5",
        "-D",
        "2",
        "-s",
        "3",
        "-q",
        "--out",
        other.to_str().unwrap(),
    ]);
    beamfrac_ok(&["export", other.to_str().unwrap(), "-q"]);
    check_vtk_files(&other, &other);

    // a new run into the directory (--force, no --vtk) leaves no stale VTK file behind
    beamfrac_ok(&[
        "run",
        "-L",
        "4",
        "-q",
        "--force",
        "--out",
        with.to_str().unwrap(),
    ]);
    assert!(!with.join("lattice.vtu").exists());
    assert!(!with.join("crack_surface.vtu").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A break record for `events.jsonl` (the figures other than the beam are not read back).
fn event(step: usize, l: usize, (x, y, z): (usize, usize, usize), axis: usize) -> String {
    let beam = 3 * (x + l * (y + l * z)) + axis;
    serde_json::json!({
        "step": step, "beam": beam, "x": x, "y": y, "z": z, "axis": axis,
        "lambda": 1.0, "force": 1.0, "a": 0.0, "m": 0.0
    })
    .to_string()
}

#[test]
fn floating_nodes_are_part_zero() {
    // Real small samples end without floating nodes (no cluster broke loose in the L = 4–8
    // samples tried), so this run is made by hand: node (1, 1, 1) cut loose by its six
    // beams, then every Z beam from z = 2 to the top plane, which splits the cube with h = 2.
    let dir = scratch("floating");
    let run = dir.join("run");
    beamfrac_ok(&[
        "run",
        "-L",
        "4",
        "-s",
        "1",
        "-q",
        "--out",
        run.to_str().unwrap(),
    ]);
    let l = 4;
    let mut lines = vec![
        event(1, l, (1, 1, 0), 2),
        event(2, l, (1, 1, 1), 2),
        event(3, l, (0, 1, 1), 0),
        event(4, l, (1, 1, 1), 0),
        event(5, l, (1, 0, 1), 1),
        event(6, l, (1, 1, 1), 1),
    ];
    for y in 0..l {
        for x in 0..l {
            lines.push(event(lines.len() + 1, l, (x, y, 2), 2));
        }
    }
    std::fs::write(run.join("events.jsonl"), lines.join("\n") + "\n").unwrap();
    let mut summary = json(&run.join("summary.json"));
    summary["broken"] = serde_json::json!(lines.len());
    summary["heights"] = serde_json::json!(vec![vec![2.0; l]; l]);
    std::fs::write(run.join("summary.json"), summary.to_string()).unwrap();
    beamfrac_ok(&["export", run.to_str().unwrap(), "-q"]);
    assert_eq!(check_vtk_files(&run, &run), [1, 47, 16]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_refuses_what_is_not_a_finished_run() {
    let dir = scratch("export-bad");
    let missing = dir.join("missing");
    assert_clean_error(
        &beamfrac(&["export", missing.to_str().unwrap()]),
        "is not a directory",
    );
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_clean_error(
        &beamfrac(&["export", empty.to_str().unwrap()]),
        "no summary.json",
    );

    let run = dir.join("run");
    beamfrac_ok(&[
        "run",
        "-L",
        "4",
        "-s",
        "5",
        "-q",
        "--out",
        run.to_str().unwrap(),
    ]);
    // what an interrupted run leaves: thresholds.json, no summary.json
    let unfinished = dir.join("unfinished");
    std::fs::create_dir_all(&unfinished).unwrap();
    std::fs::copy(
        run.join("thresholds.json"),
        unfinished.join("thresholds.json"),
    )
    .unwrap();
    assert_clean_error(
        &beamfrac(&["export", unfinished.to_str().unwrap()]),
        "unfinished run",
    );

    // events that do not lead to the recorded surface: drop the last break
    let cut = dir.join("cut");
    std::fs::create_dir_all(&cut).unwrap();
    for f in ["thresholds.json", "summary.json"] {
        std::fs::copy(run.join(f), cut.join(f)).unwrap();
    }
    let lines: Vec<String> = std::fs::read_to_string(run.join("events.jsonl"))
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    std::fs::write(
        cut.join("events.jsonl"),
        lines[..lines.len() - 1].join("\n"),
    )
    .unwrap();
    let mut summary = json(&run.join("summary.json"));
    summary["broken"] = serde_json::json!(lines.len() - 1);
    std::fs::write(cut.join("summary.json"), summary.to_string()).unwrap();
    assert_clean_error(&beamfrac(&["export", cut.to_str().unwrap()]), "disagree");
    // a garbled events line is named
    std::fs::write(cut.join("events.jsonl"), "{\"step\": 1\n").unwrap();
    assert_clean_error(
        &beamfrac(&["export", cut.to_str().unwrap()]),
        "events.jsonl line 1",
    );
    // the count of breaks must match summary.json
    std::fs::write(cut.join("events.jsonl"), lines.join("\n")).unwrap();
    assert_clean_error(&beamfrac(&["export", cut.to_str().unwrap()]), "breaks but");
    // nothing was written for the refusals
    for d in [&empty, &unfinished, &cut] {
        assert!(!d.join("lattice.vtu").exists(), "{}", d.display());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A notched run: the notch beams (docs/model.md "Model variants": Z beams (x < N, y, ⌊L/2⌋ − 1)) are
/// in the lattice file with `broken_step` −1, no break is one of them, and the replay that
/// checks the heights removes them first (it would refuse the run otherwise).
#[test]
fn notch_beams_are_marked_in_the_lattice_file() {
    let dir = scratch("vtk-notch");
    let run = dir.join("run");
    beamfrac_ok(&[
        "run",
        "-L",
        "6",
        "-D",
        "2",
        "-s",
        "3",
        "-q",
        "--notch",
        "2",
        "--vtk",
        "--out",
        run.to_str().unwrap(),
    ]);
    let piece = unstructured(&run.join("lattice.vtu"));
    let cells = &piece.data.cell;
    let beams = values(cells, "beam");
    let steps = values(cells, "broken_step");
    let l = 6usize;
    let c = l / 2 - 1;
    let mut notched = 0;
    for (&b, &s) in beams.iter().zip(&steps) {
        let b = b as usize;
        let (node, axis) = (b / 3, b % 3);
        let (x, z) = (node % l, node / (l * l));
        let in_notch = axis == 2 && z == c && x < 2;
        assert_eq!(s == -1.0, in_notch, "beam {b}: broken_step {s}");
        notched += usize::from(in_notch);
    }
    assert_eq!(notched, 2 * l);
    let broken = steps.iter().filter(|&&s| s > 0.0).count();
    assert_eq!(broken, events(&run).len());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A periodic run: every wrap beam is a cell from its node at `x = L−1` (`y = L−1`) to an
/// image point one unit further, at `x = L` (`y = L`), with the part of the node at `x = 0`
/// (`y = 0`) it joins; every cell is one unit long along its axis.
#[test]
fn wrap_beams_are_drawn_to_image_points() {
    let dir = scratch("vtk-periodic");
    let run = dir.join("run");
    let l = 4usize;
    beamfrac_ok(&[
        "run",
        "-L",
        "4",
        "-D",
        "2",
        "-s",
        "5",
        "-q",
        "--sides",
        "periodic",
        "--solver",
        "direct",
        "--vtk",
        "--out",
        run.to_str().unwrap(),
    ]);
    let grid = unstructured(&run.join("lattice.vtu"));
    let n_nodes = l * l * l;
    let points = buffer(&grid.points);
    assert_eq!(points.len(), 3 * (n_nodes + 2 * l * l));
    assert_eq!(grid.cells.types.len(), 2 * l * l * l + l * l * (l - 1));
    let VertexNumbers::XML {
        connectivity,
        offsets,
    } = &grid.cells.cell_verts
    else {
        panic!("XML cells expected")
    };
    let part = values(&grid.data.point, "part");
    let beams = values(&grid.data.cell, "beam");
    let mut images = 0;
    for (k, &o) in offsets.iter().enumerate() {
        let (a, b) = (
            connectivity[o as usize - 2] as usize,
            connectivity[o as usize - 1] as usize,
        );
        let beam = beams[k] as usize;
        let axis = beam % 3;
        assert_eq!(a, beam / 3, "cell {k} starts at its beam's node");
        let (pa, pb) = (&points[3 * a..3 * a + 3], &points[3 * b..3 * b + 3]);
        for c in 0..3 {
            let step = if c == axis { 1.0 } else { 0.0 };
            assert_eq!(pb[c] - pa[c], step, "cell {k}: one unit along its axis");
        }
        if b >= n_nodes {
            images += 1;
            assert_eq!(pb[axis], l as f64, "image point at x = L or y = L");
            let mut far = [pb[0] as usize, pb[1] as usize, pb[2] as usize];
            far[axis] = 0;
            let node = far[0] + l * (far[1] + l * far[2]);
            assert_eq!(part[b], part[node], "image of node {node}");
        }
    }
    assert_eq!(images, 2 * l * l);
    std::fs::remove_dir_all(&dir).unwrap();
}
