"""``beamfrac.run``, ``load`` and ``Run.save`` against the command line's files."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import beamfrac

FILES = ("thresholds.json", "events.jsonl", "summary.json")


def events_of(path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(size=8, disorder=2.0, seed=1), ["--size", "8", "--disorder", "2", "--seed", "1"]),
        (
            dict(size=6, disorder=-4.0, seed=7, criterion="principal", sides="periodic", notch=2),
            ["--size", "6", "--disorder", "-4", "--seed", "7", "--criterion", "principal",
             "--sides", "periodic", "--notch", "2"],
        ),
        (
            dict(size=5, disorder=1.0, seed=3, solver="direct"),
            ["--size", "5", "--disorder", "1", "--seed", "3", "--solver", "direct"],
        ),
        (
            dict(size=6, disorder=2.0, seed=2, geometry="cylinder", criterion="mises"),
            ["--size", "6", "--disorder", "2", "--seed", "2", "--geometry", "cylinder",
             "--criterion", "mises"],
        ),
    ],
)  # fmt: skip
def test_run_equals_the_command_line(tmp_path, beamfrac_cli, kwargs, words):
    r = beamfrac.run(**kwargs)
    beamfrac_cli("run", "-q", "-o", str(tmp_path / "cli"), *words)
    r.save(tmp_path / "py")
    # the files themselves, byte for byte
    for name in FILES:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    # and the arrays, against the command line's files read independently
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert r.w == summary["w"] and r.w_x == summary["w_x"] and r.w_y == summary["w_y"]
    assert np.array_equal(r.heights, np.array(summary["heights"]))
    events = events_of(tmp_path / "cli" / "events.jsonl")
    assert len(r) == len(events) == r.broken == summary["broken"]
    for field in events[0]:
        column = [e[field] for e in events]
        assert r.events[field].tolist() == column, field
    assert set(r.events) == set().union(*events), "the same field names as events.jsonl"
    thresholds = json.loads((tmp_path / "cli" / "thresholds.json").read_text())
    for name, values in r.thresholds.items():
        expected = np.array([np.nan if v is None else v for v in thresholds[name]])
        assert np.array_equal(values, expected, equal_nan=True), name
    assert set(r.thresholds) == {k for k in thresholds if k.startswith("t_")}


def test_types_and_shapes():
    r = beamfrac.run(6, 2.0, 4)
    assert r.heights.shape == (6, 6) and r.heights.dtype == np.float64
    assert isinstance(r.w, float) and r.w > 0
    n = len(r)
    for name in ("step", "beam", "x", "y", "z", "axis", "iterations"):
        assert r.events[name].dtype == np.int64 and r.events[name].shape == (n,), name
    for name in ("lambda", "force", "a", "m", "residual"):
        assert r.events[name].dtype == np.float64 and r.events[name].shape == (n,), name
    assert r.events["step"].tolist() == list(range(1, n + 1))
    for name in ("t_A", "t_M", "t_V", "t_T"):
        assert r.thresholds[name].shape == (3 * 6**3,) and r.thresholds[name].dtype == np.float64
    # the summary's peak is the largest force of the events
    assert r.peak_force == pytest.approx(r.events["force"].max(), rel=0, abs=0)
    assert isinstance(r.statistics, dict)
    direct = beamfrac.run(4, 2.0, 1, solver="direct")
    assert "iterations" not in direct.events and "residual" not in direct.events


def test_threads_do_not_change_the_events():
    one = beamfrac.run(8, 2.0, 5, threads=1)
    two = beamfrac.run(8, 2.0, 5, threads=2)
    for name, column in one.events.items():
        assert np.array_equal(column, two.events[name]), name
    assert one.summary == two.summary


def test_thresholds_file_is_replayed(tmp_path):
    first = beamfrac.run(6, 1.0, 9)
    first.save(tmp_path / "a")
    again = beamfrac.run(thresholds=tmp_path / "a" / "thresholds.json")
    assert again.summary == first.summary
    with pytest.raises(ValueError, match="contradicts the thresholds file"):
        beamfrac.run(7, thresholds=tmp_path / "a" / "thresholds.json")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(size=2), "--size 2 is too small"),
        (dict(size=-1), "--size must be a non-negative integer, got -1"),
        (dict(size=8.5), "size must be an integer"),
        (dict(seed=-1), "--seed must be a non-negative integer, got -1"),
        (dict(disorder=float("nan")), "--disorder must be a finite number"),
        (dict(disorder="2"), "disorder must be a number"),
        (dict(tol=-1.0), "--tol must be a positive finite number"),
        (dict(lambda_tol=-1.0), "--lambda-tol must be a positive finite number"),
        (dict(lambda_tol=0.0), "to turn the decision check off, write --lambda-tol off"),
        (dict(notch=-1), "--notch must be a non-negative integer"),
        (dict(size=6, notch=6), "notch"),
        (dict(criterion="nope"), "nope"),
        (dict(sides="round"), "round"),
        (dict(solver="gauss"), "gauss"),
        (dict(geometry="sphere"), "sphere"),
        (dict(size=6, geometry="cylinder", notch=2), "notch"),
        (dict(size=5, geometry="cylinder"), "does not see torsion"),
        (dict(threads=0), "--threads must be a positive integer, got 0"),
        (dict(max_iter=-1), "--max-iter must be a positive integer, got -1"),
        (dict(progress=3), "progress must be callable"),
    ],
)
def test_bad_input_raises_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        beamfrac.run(**kwargs)


def test_missing_files_raise_os_error(tmp_path):
    with pytest.raises(OSError, match="cannot read"):
        beamfrac.run(thresholds=tmp_path / "none.json")
    with pytest.raises(OSError):
        beamfrac.load(tmp_path / "nowhere")
    r = beamfrac.run(4, 2.0, 1)
    (tmp_path / "file").write_text("x")
    with pytest.raises((OSError, ValueError), match="not a directory"):
        r.save(tmp_path / "file")


def test_save_load_round_trip(tmp_path, beamfrac_cli):
    r = beamfrac.run(6, 2.0, 2, criterion="mises")
    r.save(tmp_path / "run")
    back = beamfrac.load(tmp_path / "run")
    assert back.summary == r.summary
    for name, column in r.events.items():
        assert np.array_equal(back.events[name], column), name
    for name, values in r.thresholds.items():
        assert np.array_equal(back.thresholds[name], values, equal_nan=True), name
    # a second save refuses to overwrite unless forced, and then writes the same bytes
    with pytest.raises(ValueError, match="already holds a run"):
        back.save(tmp_path / "run")
    before = {n: (tmp_path / "run" / n).read_bytes() for n in FILES}
    back.save(tmp_path / "run", force=True)
    assert before == {n: (tmp_path / "run" / n).read_bytes() for n in FILES}
    # the command line reads what Python wrote
    beamfrac_cli("render", str(tmp_path / "run"), "-o", str(tmp_path / "crack.png"))
    assert (tmp_path / "crack.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    beamfrac_cli("export", "-q", str(tmp_path / "run"))


def test_load_refuses_damaged_runs(tmp_path):
    r = beamfrac.run(5, 2.0, 1)
    r.save(tmp_path / "run")
    events = tmp_path / "run" / "events.jsonl"
    lines = events.read_text().splitlines(keepends=True)
    events.write_text("".join(lines[:-1]))
    with pytest.raises(ValueError, match="breaks but"):
        beamfrac.load(tmp_path / "run")
    (tmp_path / "run" / "summary.json").unlink()
    with pytest.raises(ValueError, match="unfinished run"):
        beamfrac.load(tmp_path / "run")


def test_progress_is_called_and_can_stop_the_run():
    seen = []
    r = beamfrac.run(8, 2.0, 1, progress=lambda breaks, lam: seen.append((breaks, lam)))
    assert seen, "progress was called"
    assert seen[-1] == (len(r), r.events["lambda"][-1]), "the last call is the end of the run"
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:])), "breaks never go back"

    class Enough(Exception):
        pass

    def stop(breaks, lam):
        raise Enough(breaks)

    with pytest.raises(Enough):
        beamfrac.run(10, 2.0, 1, progress=stop)


def test_keyboard_interrupt_stops_the_run_within_a_second():
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    # Python turns SIGINT into KeyboardInterrupt only if the process did not start with the
    # signal ignored, as a job a shell starts in the background (a CI job, say) does: set
    # Python's own handler for this test.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        timer = threading.Timer(0.5, interrupt)
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            beamfrac.run(20, 2.0, 1)
        latency = time.monotonic() - sent[0]
        timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    print(f"KeyboardInterrupt {latency:.3f} s after SIGINT")
    assert latency < 1.0
    # and the package works after it
    assert beamfrac.run(4, 2.0, 1).w > 0


def test_help_shows_parameters_and_units():
    doc = beamfrac.run.__doc__
    for word in ("size", "disorder", "seed", "criterion", "lambda_tol", "progress", "KeyboardInterrupt"):
        assert word in doc, word
    assert "lattice units" in beamfrac.Run.__doc__


def test_a_cylinder_run_has_its_morphology():
    rod = beamfrac.run(6, 2.0, 2, geometry="cylinder", criterion="principal")
    m = rod.morphology
    assert m["fit_radius"] == 1.5
    assert 0.0 <= m["inclination_deg"] < 90.0 and m["w_normal"] >= 0.0
    assert sum(m["broken_by"].values()) == pytest.approx(1.0, abs=1e-12)
    assert beamfrac.run(4, 2.0, 1).morphology is None


def test_the_readme_s_python_example_prints_what_it_says(repo):
    """The README's "From Python" block: its first run prints the W and shape it quotes."""
    readme = (repo / "README.md").read_text()
    block = readme.split("```python", 1)[1].split("```", 1)[0]
    line = next(l for l in block.splitlines() if l.startswith("print(r.w, r.heights.shape)"))
    quoted = line.split("#", 1)[1].strip()
    assert "r = beamfrac.run(8, 2.0, 1)" in block
    r = beamfrac.run(8, 2.0, 1)
    assert f"{r.w!r} {r.heights.shape}" == quoted
