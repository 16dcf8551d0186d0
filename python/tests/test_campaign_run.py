"""``beamfrac.campaign.run``: a campaign file's samples run from Python with the runner of
``cargo xtask campaign``, each sample the run ``beamfrac.run`` gives for its seed, whatever the
threads; finished samples skipped, a stop saving the samples in progress and a rerun resuming
them to the same records."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import pytest

import beamfrac

SOLVER = """
[solver]
kind = "cg"
preconditioner = "block-jacobi"
rel_tol = 1e-8
lambda_tol = 1e-8
max_iter = 50000
"""


def write_campaign(tmp_path: pathlib.Path, name: str, body: str) -> pathlib.Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(f'name = "{name}"\n{body}{SOLVER}')
    return path


def records(out: pathlib.Path) -> dict[str, dict]:
    """Each sample file's record without its provenance (where and how long it ran)."""
    found = {}
    for f in sorted(out.glob("D*/L*/sample*.json")):
        record = json.loads(f.read_text())
        record.pop("provenance")
        found[str(f.relative_to(out))] = record
    return found


@pytest.fixture
def tiny(tmp_path):
    body = "disorders = [2.0, -4.0]\nsizes = [4, 6]\nsamples = 2\nbase_seed = 7\n"
    return write_campaign(tmp_path, "tiny", body + "[fit]\nmin_l = 4\nmax_l = 6\n")


def test_samples_are_the_single_runs_of_their_seeds(tiny, tmp_path):
    events = []
    out = beamfrac.campaign.run(tiny, tmp_path / "out", threads=2, progress=events.append)
    assert (out["selected"], out["already"], out["finished"]) == (8, 0, 8)
    assert out["failed"] == [] and out["stopped"] == [] and not out["interrupted"]
    finished = [e for e in events if e["event"] == "finished"]
    assert len(finished) == 8
    found = records(tmp_path / "out")
    assert len(found) == 8
    for record in found.values():
        r = beamfrac.run(
            record["L"], record["D"], record["seed"],
            preconditioner="block-jacobi", tol=1e-8, lambda_tol=1e-8,
        )  # fmt: skip
        assert record["summary"] == r.summary
        key = (record["D"], record["L"], record["index"])
        e = next(e for e in finished if (e["D"], e["L"], e["index"]) == key)
        assert (e["seed"], e["broken"], e["w"]) == (record["seed"], len(r), r.w)
    # the directory reads back as the campaign's
    c = beamfrac.campaign.load(tmp_path / "out")
    assert c.name == "tiny" and sorted(c.samples) == [(-4.0, 4), (-4.0, 6), (2.0, 4), (2.0, 6)]


def test_threads_do_not_change_the_files_and_a_rerun_runs_nothing(tiny, tmp_path):
    beamfrac.campaign.run(tiny, tmp_path / "one", threads=1)
    beamfrac.campaign.run(tiny, tmp_path / "two", threads=2)
    assert records(tmp_path / "one") == records(tmp_path / "two")
    again = beamfrac.campaign.run(tiny, tmp_path / "one")
    assert (again["already"], again["finished"]) == (8, 0)


def test_shards_and_sizes_select_samples(tiny, tmp_path):
    a = beamfrac.campaign.run(tiny, tmp_path / "s", shard=(0, 2), max_size=4)
    b = beamfrac.campaign.run(tiny, tmp_path / "s", shard=(1, 2), max_size=4)
    assert a["selected"] + b["selected"] == 4 and a["finished"] + b["finished"] == 4
    assert {k.split("/")[1] for k in records(tmp_path / "s")} == {"L4"}


def test_a_stop_saves_the_sample_and_a_rerun_resumes_it(tmp_path):
    body = "disorders = [2.0]\nsizes = [8]\nsamples = 1\nbase_seed = 3\n"
    body += "[fit]\nmin_l = 8\nmax_l = 8\n"
    file = write_campaign(tmp_path, "long", body)

    def stop_at_first_tick(event):
        if event["event"] == "tick":
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        beamfrac.campaign.run(file, tmp_path / "out", progress=stop_at_first_tick)
    states = list((tmp_path / "out").glob("D2/L8/*.state"))
    assert len(states) == 1, "no state saved at the stop"
    assert records(tmp_path / "out") == {}
    [saved] = beamfrac.campaign.survey(file, tmp_path / "out")
    assert (saved["state"], saved["L"], saved["index"], saved["claimed_by"]) == ("saved", 8, 0, None)
    assert saved["breaks"] > 0 and saved["cpu_time_s"] >= 0

    events = []
    out = beamfrac.campaign.run(file, tmp_path / "out", progress=events.append)
    assert out["finished"] == 1 and not list((tmp_path / "out").glob("D2/L8/*.state"))
    resumed = [e for e in events if e["event"] == "resumed"]
    assert len(resumed) == 1 and resumed[0]["breaks"] == saved["breaks"]
    beamfrac.campaign.run(file, tmp_path / "clean")
    assert records(tmp_path / "out") == records(tmp_path / "clean")


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"shard": (2, 2)}, ValueError, "shard 2/2"),
        ({"threads": 0}, ValueError, "threads"),
        ({"min_size": 6, "max_size": 4}, ValueError, "no size would run"),
    ],
)
def test_bad_input_raises(tiny, tmp_path, kwargs, error, message):
    with pytest.raises(error, match=message):
        beamfrac.campaign.run(tiny, tmp_path / "out", **kwargs)


def test_a_missing_file_or_another_campaigns_directory_raises(tiny, tmp_path):
    with pytest.raises(OSError):
        beamfrac.campaign.run(tmp_path / "missing.toml", tmp_path / "out")
    beamfrac.campaign.run(tiny, tmp_path / "out", max_size=4)
    other = write_campaign(
        tmp_path, "tiny2",
        "disorders = [2.0]\nsizes = [4]\nsamples = 1\nbase_seed = 8\n[fit]\nmin_l = 4\nmax_l = 4\n",
    )  # fmt: skip
    with pytest.raises(ValueError, match="campaign"):
        beamfrac.campaign.run(other, tmp_path / "out")


def test_status_counts_what_the_directory_holds(tiny, tmp_path):
    out = tmp_path / "out"
    beamfrac.campaign.run(tiny, out, max_size=4)
    text = beamfrac.campaign.status(tiny, out)
    first = text.splitlines()[0]
    assert first.startswith(f"campaign tiny in {out}: 4 of 8 samples done"), text
    rows = [line.split() for line in text.splitlines()[2:6]]
    done = {(float(r[0]), int(r[1])): (int(r[2]), int(r[3])) for r in rows}
    assert done == {(-4.0, 4): (2, 2), (-4.0, 6): (0, 2), (2.0, 4): (2, 2), (2.0, 6): (0, 2)}
    only_six = beamfrac.campaign.status(tiny, out, min_size=6)
    assert only_six.splitlines()[0].startswith(f"campaign tiny in {out}: 0 of 4 samples done")
    assert records(out) and not list(out.glob("**/*.state"))  # it wrote nothing
    per_sample = beamfrac.campaign.survey(tiny, out)
    assert [(s["D"], s["L"], s["state"]) for s in per_sample if s["state"] == "done"] == [
        (d, 4, "done") for d in (2.0, 2.0, -4.0, -4.0)
    ]
    files = {(r["D"], r["L"], r["index"]): r for r in records(out).values()}
    for s in per_sample:
        if s["state"] == "done":
            r = files[(s["D"], s["L"], s["index"])]
            assert (s["broken"], s["w"], s["seed"]) == (r["summary"]["broken"], r["summary"]["w"], r["seed"])
        else:
            assert (s["L"], s["state"], s["claimed_by"]) == (6, "not started", None)
    (out / "D2" / "L6").mkdir(parents=True, exist_ok=True)
    (out / "D2" / "L6" / "sample00001.state").write_text("not a state")
    broken = next(s for s in beamfrac.campaign.survey(tiny, out) if (s["D"], s["L"], s["index"]) == (2.0, 6, 1))
    assert broken["state"] == "not started" and "header" in broken["unusable_state"]
    (out / "D2" / "L6" / "sample00001.state").unlink()
    other = write_campaign(
        tmp_path, "tiny3",
        "disorders = [2.0]\nsizes = [4]\nsamples = 1\nbase_seed = 9\n[fit]\nmin_l = 4\nmax_l = 4\n",
    )  # fmt: skip
    with pytest.raises(ValueError, match="campaign"):
        beamfrac.campaign.status(other, out)


def test_the_campaign_example_runs(repo, tmp_path):
    """python/examples/campaign.py on the smoke campaign: runs it, then a second time skips it."""
    example = repo / "python" / "examples" / "campaign.py"
    smoke = repo / "data" / "campaigns" / "smoke.toml"
    out = tmp_path / "smoke"
    for expected in ("14 samples run, 0 were done already", "0 samples run, 14 were done"):
        done = subprocess.run(
            [sys.executable, str(example), str(smoke), str(out)],
            capture_output=True, text=True, check=False,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        assert expected in done.stdout, done.stdout
        assert "14 of 14 samples done" in done.stdout
        assert done.stdout.rstrip().splitlines()[-1].startswith("D = 2.0: ζ = ")
