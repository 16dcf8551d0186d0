"""Campaigns: run a campaign file's samples (:func:`run`, as ``cargo xtask campaign``), see
what is done and left (:func:`status` as text, :func:`survey` per sample) and read a results
directory back as numpy arrays (:func:`load`)."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _beamfrac


@dataclass(repr=False)
class Campaign:
    """The samples of one results directory.

    - ``name``, ``hash``: the campaign's name and the hash of its physics; ``geometry``:
      ``"cube"`` or ``"cylinder"`` (the twisted rod of docs/model.md "Torsion of a cylinder");
    - ``samples``: for each (D, L), in increasing order, a dict of arrays over the samples
      (by index): ``index``, ``seed``, ``broken`` (int), ``w``, ``w_x``, ``w_y``,
      ``wall_time_s``, ``cpu_time_s``, ``peak_force``, ``lambda_at_peak`` (float64;
      ``cpu_time_s`` NaN where not recorded); for a cylinder also the crack morphology
      (docs/model.md "Crack morphology"): ``inclination_deg``, ``helix_angle_deg``,
      ``w_normal``, ``broken_by_axial``, ``broken_by_bending``, ``broken_by_shear_torsion``;
    - ``skipped``: (path, why) of the files that are not valid samples of this campaign
      (truncated, another format or another campaign's hash), never counted as samples.
    """

    name: str
    hash: str
    samples: dict[tuple[float, int], dict[str, np.ndarray]] = field(default_factory=dict)
    skipped: list[tuple[str, str]] = field(default_factory=list)
    geometry: str = "cube"

    @property
    def disorders(self) -> list[float]:
        """The disorders with samples, increasing."""
        return sorted({d for d, _ in self.samples})

    def sizes(self, disorder: float) -> list[int]:
        """The sizes with samples at ``disorder``, increasing."""
        return [l for d, l in self.samples if d == disorder]

    def widths(self, disorder: float) -> dict[int, np.ndarray]:
        """``{L: W of each sample}`` at ``disorder``: the input of
        :func:`beamfrac.scaling.analyze`."""
        return {l: s["w"] for (d, l), s in self.samples.items() if d == disorder}

    def counts(self) -> dict[tuple[float, int], int]:
        """``{(D, L): number of samples}``, in the order of ``samples``."""
        return {key: len(s["w"]) for key, s in self.samples.items()}

    def __repr__(self) -> str:
        # the counts, not the arrays: a notebook's echo of a campaign stays a few lines
        return (
            f"Campaign(name={self.name!r}, hash={self.hash[:12] + '…'!r}, "
            f"geometry={self.geometry!r}, counts={self.counts()}, skipped={len(self.skipped)})"
        )


def load(dir: str | os.PathLike[str]) -> Campaign:
    """Read the results directory ``dir``: its ``campaign.json`` and every valid
    ``D*/L*/sample*.json``. Raises ``OSError`` if it cannot be read, ``ValueError`` if it is
    not a campaign's results directory."""
    found = _beamfrac.campaign_samples(os.fspath(dir))
    samples = {}
    for s in found["sizes"]:
        key = (float(s.pop("D")), int(s.pop("L")))
        samples[key] = s
    return Campaign(
        name=found["name"],
        hash=found["hash"],
        samples=samples,
        skipped=[tuple(x) for x in found["skipped"]],
        geometry=found["geometry"],
    )


def run(
    file: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    threads: int | None = None,
    shard: tuple[int, int] = (0, 1),
    min_size: int | None = None,
    max_size: int | None = None,
    progress: Callable[[dict[str, Any]], Any] | None = None,
) -> dict[str, Any]:
    """Run the samples of the campaign file ``file`` into the results directory ``out``, as
    ``cargo xtask campaign FILE --out OUT`` does, with the same runner: the same sample files,
    bit for bit, whatever ``threads``; finished samples skipped, saved states resumed, a
    sample claimed by another live process left to it, a directory of another campaign hash
    refused (``ValueError``).

    - ``threads``: samples run at the same time, one per thread [the available cores];
    - ``shard``: ``(I, N)``, run only the samples at positions I, I + N, … of the list;
    - ``min_size``, ``max_size``: run only the sizes in that range this time;
    - ``progress``: called with a dict per report, its ``event`` one of ``finished`` (``D``,
      ``L``, ``index``, ``seed``, ``broken``, ``w``, ``wall_time_s``), ``failed`` (``error``),
      ``elsewhere`` (``claimed_by``), ``resumed`` and ``saved`` (``breaks``, ``wall_time_s``,
      ``cpu_time_s`` so far), ``stopped`` (``breaks``, ``saved``), ``warning``
      (``message``), or ``tick`` (``breaks`` of this run; at most every 250 ms).

    Ctrl-C, or an exception raised by ``progress``, stops the run: each sample in progress
    saves its state at its next break (a later call resumes it, to the same result), no other
    starts, and the exception is raised once the run has stopped. Returns what the run did:
    ``name``, ``dir``, ``selected``, ``already`` (finished before), ``finished``, ``failed``,
    ``stopped``, ``unstarted``, ``elsewhere``, ``interrupted`` and ``redone`` (invalid files
    found, whose samples ran again). :func:`load` reads the results.
    """
    i, n = shard
    return _beamfrac.campaign_run(
        os.fspath(file),
        os.fspath(out),
        threads=threads,
        shard=(int(i), int(n)),
        min_size=min_size,
        max_size=max_size,
        progress=progress,
    )


def status(
    file: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    shard: tuple[int, int] = (0, 1),
    min_size: int | None = None,
    max_size: int | None = None,
) -> str:
    """The status table of campaign ``file`` in the results directory ``out``, as ``cargo
    xtask campaign FILE --out OUT --status`` prints it: per (D, L) of the selection, samples
    done and planned, in progress (with a saved state, or claimed by another process), to
    redo, and the CPU time spent and left. Reads only; raises ``ValueError`` for a directory
    of another campaign."""
    i, n = shard
    return _beamfrac.campaign_status(
        os.fspath(file), os.fspath(out), shard=(int(i), int(n)), min_size=min_size,
        max_size=max_size,
    )  # fmt: skip


def survey(
    file: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    shard: tuple[int, int] = (0, 1),
    min_size: int | None = None,
    max_size: int | None = None,
) -> list[dict[str, Any]]:
    """What the results directory ``out`` holds of each sample of campaign ``file`` that the
    selection picks: the survey behind :func:`status`, one dict per sample in the selection's
    order, with ``D``, ``L``, ``index``, ``seed`` and ``state``:

    - ``"done"``: with ``broken``, ``w``, ``wall_time_s``, ``cpu_time_s`` (``None`` if not
      recorded);
    - ``"saved"``: in progress with a saved state that a run resumes from, with ``breaks``,
      ``wall_time_s`` and ``cpu_time_s`` at its last save;
    - ``"not started"``: no state, or one a run would not resume from (``unusable_state``
      says why);
    - ``"redo"``: a sample file that a run would redo (``why``);

    and ``claimed_by`` (``"HOST pid PID"`` while another live process runs it, else
    ``None``). Reads only; raises ``ValueError`` for a directory of another campaign."""
    i, n = shard
    return _beamfrac.campaign_survey(
        os.fspath(file), os.fspath(out), shard=(int(i), int(n)), min_size=min_size,
        max_size=max_size,
    )  # fmt: skip
