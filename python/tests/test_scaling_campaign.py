"""``beamfrac.campaign.load`` and ``beamfrac.scaling.analyze`` against a committed campaign
and its report (written by ``cargo xtask report`` from the same samples)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from beamfrac import campaign, scaling

CAMPAIGN = "data/results/parity-d1"


def close(a, b, rel=1e-12) -> bool:
    """Equal structures whose numbers agree to ``rel`` (the report squares W_x and W_y, these
    tests square W: the last bits of W² may differ, and the correction fit, iterated to a
    tolerance, carries that to about 1e-8 and may stop after another number of iterations)."""
    if isinstance(a, dict):
        return (
            isinstance(b, dict) and a.keys() == b.keys() and all(close(a[k], b[k], rel) for k in a)
        )
    if isinstance(a, list):
        return (
            isinstance(b, list) and len(a) == len(b) and all(close(x, y, rel) for x, y in zip(a, b))
        )
    if isinstance(a, float) and isinstance(b, (int, float)):
        return a == pytest.approx(b, rel=rel)
    return a == b


@pytest.fixture(scope="module")
def committed(repo):
    path = repo / CAMPAIGN
    return campaign.load(path), json.loads((path / "report" / "report.json").read_text())


def test_load_gives_every_sample_as_arrays(committed, repo):
    c, report = committed
    assert c.name == "parity-d1" and c.skipped == []
    assert c.disorders == [1.0]
    assert c.sizes(1.0) == [row["L"] for row in report["disorders"][0]["sizes"]]
    files = sorted((repo / CAMPAIGN / "D1").glob("L*/sample*.json"))
    assert sum(len(s["w"]) for s in c.samples.values()) == len(files)
    one = json.loads(files[0].read_text())
    s = c.samples[(1.0, one["L"])]
    i = list(s["index"]).index(one["index"])
    assert s["seed"][i] == one["seed"]
    assert (s["w"][i], s["w_x"][i], s["w_y"][i]) == (
        one["summary"]["w"], one["summary"]["w_x"], one["summary"]["w_y"],
    )  # fmt: skip
    assert s["broken"][i] == one["summary"]["broken"]
    assert s["cpu_time_s"][i] == one["provenance"]["cpu_time_s"]
    for name in ("w", "w_x", "w_y", "wall_time_s", "cpu_time_s"):
        assert s[name].dtype == np.float64
    for name in ("index", "seed", "broken"):
        assert s[name].dtype.kind in "iu"


def test_a_campaign_shows_its_counts_not_its_arrays(committed):
    c, report = committed
    counts = {(1.0, row["L"]): row["samples"] for row in report["disorders"][0]["sizes"]}
    assert c.counts() == counts
    text = repr(c)
    assert text.startswith(f"Campaign(name='parity-d1', hash='{c.hash[:12]}…', geometry='cube'")
    assert f"counts={counts}" in text and text.endswith("skipped=0)")
    assert "array" not in text and len(text) < 200 + 16 * len(counts)


def test_analyze_reproduces_the_report(committed):
    c, report = committed
    d = report["disorders"][0]
    out = scaling.analyze(
        c.widths(1.0),
        (d["fit_min_l"], d["fit_max_l"]),
        disorder=1.0,
        resamples=report["bootstrap"]["resamples"],
        seed=report["bootstrap"]["seed"],
    )
    keys = ("L", "samples", "w", "w_err", "w_err_bootstrap")
    assert close(out["sizes"], [{k: row[k] for k in keys} for row in d["sizes"]])
    assert close(out["local_slopes"], d["local_slopes"])
    headline = [w for w in out["windows"] if w["headline"]]
    assert len(headline) == 1 and headline[0]["zeta"] == pytest.approx(d["zeta"], rel=1e-12)
    assert close(out["windows"], d["windows"])
    mine, theirs = out["correction"], d["correction"]
    assert mine["fit"].pop("iterations") > 0 and theirs["fit"].pop("iterations") > 0
    assert close(mine, theirs, rel=1e-6)
    # the median of W beside <W^2>^(1/2): the report's, from the same bootstrap draws
    assert out["robust"]["window"] == headline[0]["sizes"]
    assert close(out["robust"], d["robust"])


def test_analyze_recovers_a_power_law():
    rng = np.random.default_rng(7)
    widths = {l: 0.3 * l**0.6 * np.exp(rng.normal(0, 0.05, size=20)) for l in (8, 12, 16, 24, 32)}
    out = scaling.analyze(widths)
    headline = next(w for w in out["windows"] if w["headline"])
    assert abs(headline["zeta"] - 0.6) < 3 * headline["zeta_err_bootstrap"]
    assert [s["L"] for s in out["sizes"]] == [8, 12, 16, 24, 32]
    assert len(out["local_slopes"]) == 4


@pytest.mark.parametrize(
    "widths, window, message",
    [
        ({}, None, "no sizes"),
        ({8: []}, None, None),
        ({8: [1.0, -1.0]}, None, "≥ 0"),
        ({8: [1.0, float("nan")]}, None, "finite"),
        ({0: [1.0]}, None, "positive integers"),
        ({8: [1.0, 2.0], 10: [1.0, 2.0]}, (10, 8), "exceeds"),
        ({8: [[1.0]]}, None, "1-D"),
    ],
)
def test_bad_widths_raise_value_error(widths, window, message):
    with pytest.raises(ValueError, match=message):
        scaling.analyze(widths, window)


def test_a_damaged_sample_is_skipped_not_loaded(tmp_path, repo):
    copy = tmp_path / "results"
    shutil.copytree(repo / CAMPAIGN, copy, ignore=shutil.ignore_patterns("report"))
    files = sorted(copy.glob("D1/L*/sample*.json"))
    files[0].write_bytes(files[0].read_bytes()[:100])
    c = campaign.load(copy)
    assert len(c.skipped) == 1 and c.skipped[0][0] == str(files[0])
    assert sum(len(s["w"]) for s in c.samples.values()) == len(files) - 1


def test_not_a_campaign_raises(tmp_path):
    with pytest.raises(ValueError, match="not a campaign results directory"):
        campaign.load(tmp_path)


def test_a_cylinder_campaign_gives_its_morphology(committed, repo):
    c, _ = committed
    assert c.geometry == "cube"
    assert all("inclination_deg" not in s for s in c.samples.values())
    path = repo / "data/results/torsion-principal"
    rod = campaign.load(path)
    assert rod.geometry == "cylinder" and rod.skipped == []
    files = sorted(path.glob("D*/L*/sample*.json"))
    assert files and sum(len(s["w"]) for s in rod.samples.values()) == len(files)
    for f in files:
        one = json.loads(f.read_text())
        s = rod.samples[(one["D"], one["L"])]
        i = list(s["index"]).index(one["index"])
        m = one["summary"]["morphology"]
        for name in ("inclination_deg", "helix_angle_deg", "w_normal"):
            assert s[name][i] == m[name]
        for channel in ("axial", "bending", "shear_torsion"):
            assert s["broken_by_" + channel][i] == m["broken_by"][channel]
        assert s["peak_force"][i] == one["summary"]["peak_force"]
        assert s["lambda_at_peak"][i] == one["summary"]["lambda_at_peak"]


def test_the_median_comparison_leaves_out_sizes_with_few_samples():
    rng = np.random.default_rng(3)
    widths = {l: 0.3 * l**0.6 * np.exp(rng.normal(0, 0.15, size=10)) for l in (8, 12, 16, 24)}
    widths[32] = [2.0, 2.6]
    robust = scaling.analyze(widths, (8, 32))["robust"]
    assert robust["window"] == [8, 12, 16, 24]
    assert [list(p) for p in robust["left_out"]] == [[32, 2]]
    assert [s["L"] for s in robust["sizes"]] == [8, 12, 16, 24, 32]
    assert robust["sizes"][-1]["w_median"] == pytest.approx(2.3)
