"""One sample: :func:`run`, :func:`load` and the :class:`Run` they give."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from functools import cached_property
from typing import Any

import numpy as np

from . import _beamfrac
from ._words import flag, real, whole

_CRITERIA = ("hhr", "hhr-vector", "linear-tension", "principal", "mises")


class Run:
    """A finished run: the sample broke until the cube split in two.

    Attributes mirror the run's files (``summary.json``, ``events.jsonl``,
    ``thresholds.json``), with their field names:

    - ``summary``: the whole ``summary.json`` as a dict;
    - ``size`` (L), ``disorder`` (D), ``seed``, ``broken`` (beams broken), ``criterion``;
    - ``w``, ``w_x``, ``w_y``: the crack's roughness W and its X and Y parts (lattice units);
    - ``peak_force`` and ``lambda_at_peak``: the largest force on the top plane over the run
      and the λ_c of that break (units: the beams' stiffness times lattice spacing);
    - ``statistics``: the fracture statistics (bursts, damage, the peak) as a dict, or None;
    - ``heights``: the crack surface, a (L, L) float64 array, ``heights[x, y]`` as
      ``summary.json``'s ``heights[x][y]``;
    - ``events``: a dict of numpy arrays, one per field of an ``events.jsonl`` line;
    - ``thresholds``: a dict of float64 arrays ``t_A``, ``t_M`` (and ``t_V``, ``t_T`` when the
      set has them) per beam slot ``3n + axis``, NaN where the lattice has no beam.
    """

    def __init__(self, record: _beamfrac.RunRecord) -> None:
        self._record = record
        self.summary: dict[str, Any] = json.loads(record.summary_json())

    @property
    def size(self) -> int:
        """Lattice size L (nodes per edge)."""
        return int(self.summary["L"])

    @property
    def disorder(self) -> float:
        """Disorder exponent D (thresholds t = r^D)."""
        return float(self.summary["D"])

    @property
    def seed(self) -> int:
        """Seed of the thresholds."""
        return int(self.summary["seed"])

    @property
    def broken(self) -> int:
        """Beams broken before the cube split."""
        return int(self.summary["broken"])

    @property
    def criterion(self) -> str:
        """Name of the failure criterion."""
        return str(self.summary["criterion"])

    @property
    def w(self) -> float:
        """Crack roughness W = √((W_x² + W_y²)/2)."""
        return float(self.summary["w"])

    @property
    def w_x(self) -> float:
        """Roughness of the X traces h(·, y)."""
        return float(self.summary["w_x"])

    @property
    def w_y(self) -> float:
        """Roughness of the Y traces h(x, ·)."""
        return float(self.summary["w_y"])

    @property
    def peak_force(self) -> float:
        """Largest force on the top plane over the run."""
        return float(self.summary["peak_force"])

    @property
    def lambda_at_peak(self) -> float:
        """λ_c of the break at the peak force."""
        return float(self.summary["lambda_at_peak"])

    @property
    def statistics(self) -> dict[str, Any] | None:
        """Fracture statistics (bursts, damage profiles, the peak), as in ``summary.json``."""
        return self.summary.get("statistics")

    @property
    def morphology(self) -> dict[str, Any] | None:
        """The crack's morphology (docs/model.md "Crack morphology"), recorded for a cylinder:
        ``fit_radius``, ``inclination_deg``, ``helix_angle_deg``, ``w_normal`` and
        ``broken_by`` (the fraction of breaks by ``axial``, ``bending`` and
        ``shear_torsion``); ``None`` for the cube."""
        return self.summary.get("morphology")

    @cached_property
    def heights(self) -> np.ndarray:
        """The crack surface, shape (L, L), ``heights[x, y]``."""
        return np.asarray(self.summary["heights"], dtype=np.float64)

    @cached_property
    def events(self) -> dict[str, np.ndarray]:
        """One array per field of an ``events.jsonl`` line (``step``, ``beam``, ``x``, ``y``,
        ``z``, ``axis`` as int64; ``lambda``, ``force``, ``a``, ``m`` as float64; for CG runs
        ``iterations`` (int64) and ``residual`` (float64); ``recovery``, a list of str or None,
        when some solve was recovered)."""
        return self._record.events()

    @cached_property
    def thresholds(self) -> dict[str, np.ndarray]:
        """Thresholds per beam slot ``3n + axis``: ``t_A``, ``t_M`` (and ``t_V``, ``t_T``)."""
        return self._record.thresholds()

    def __len__(self) -> int:
        return len(self._record)

    def __repr__(self) -> str:
        return (
            f"Run(L={self.size}, D={self.disorder}, seed={self.seed}, "
            f"criterion={self.criterion!r}, broken={self.broken}, w={self.w:.6g})"
        )

    def save(self, dir: str | os.PathLike[str], *, force: bool = False) -> None:
        """Write ``thresholds.json``, ``events.jsonl`` and ``summary.json`` into ``dir``, the
        bytes ``beamfrac run`` writes (so ``beamfrac render DIR`` and ``beamfrac export DIR``
        work on it). Each file is written whole under a temporary name, then renamed, the
        summary last. A directory that holds another run is refused unless ``force``.

        Raises ``OSError`` if a file cannot be written, ``ValueError`` if ``dir`` holds a run.
        """
        self._record.save(os.fspath(dir), force)


def run(
    size: int | None = None,
    disorder: float | None = None,
    seed: int | None = None,
    *,
    criterion: str = "hhr",
    sides: str = "open",
    geometry: str | None = None,
    notch: int = 0,
    solver: str = "cg",
    preconditioner: str = "amg",
    tol: float | None = None,
    lambda_tol: float | str = 1e-6,
    max_iter: int = 50_000,
    threads: int = 1,
    thresholds: str | os.PathLike[str] | None = None,
    progress: Callable[[int, float], Any] | None = None,
) -> Run:
    """Break one sample until the cube splits, as ``beamfrac run`` does, and return the
    :class:`Run` (nothing is written: call :meth:`Run.save`).

    Parameters (the options of ``beamfrac run``, same defaults):

    - ``size``: lattice size L, nodes per edge (≥ 3) [8];
    - ``disorder``: disorder exponent D of the thresholds t = r^D [2.0];
    - ``seed``: seed of the threshold stream (≥ 0) [1];
    - ``criterion``: ``"hhr"`` (the paper's), ``"hhr-vector"``, ``"linear-tension"``,
      ``"principal"`` or ``"mises"``;
    - ``sides``: ``"open"`` or ``"periodic"`` side faces;
    - ``geometry``: ``"cube"`` (pulled along z) or ``"cylinder"`` (radius L/2 about the vertical
      centre line, the top plane twisted: λ is then the twist angle in radians and the force
      the torque) [``"cube"``, or the thresholds file's];
    - ``notch``: depth N of an edge notch (0 = none);
    - ``solver``: ``"cg"`` (conjugate gradients) or ``"direct"`` (sparse Cholesky);
    - ``preconditioner``: ``"amg"``, ``"block-jacobi"`` or ``"jacobi"`` (CG only);
    - ``tol``: CG relative residual tolerance [by size: 1e-8 up to L = 16, then
      1e-8·(16/L)^2.5];
    - ``lambda_tol``: relative tolerance of the λ_c decision check, or ``"off"``;
    - ``max_iter``: CG iteration cap per solve;
    - ``threads``: worker threads (results do not depend on it);
    - ``thresholds``: path of a ``thresholds.json`` to replay (then size, disorder and seed
      come from it, and must agree if given);
    - ``progress``: called as ``progress(breaks, lambda_c)`` now and then (from the calling
      thread) and once at the end; an exception it raises stops the run and propagates.

    The GIL is released while the lattice breaks. Ctrl-C stops the run at its next break and
    raises ``KeyboardInterrupt``; the breaks done are lost (a run in memory saves no state).
    For samples of hours (L ≥ 32), run a campaign (:func:`beamfrac.campaign.run`) or
    ``beamfrac run``: both save their state every ten minutes and resume from it. Bad input
    raises ``ValueError`` with the command line's message, an unreadable thresholds file
    ``OSError``.
    """
    words: list[str] = []
    if size is not None:
        words += ["--size", whole("size", size)]
    if disorder is not None:
        words += ["--disorder", real("disorder", disorder)]
    if seed is not None:
        words += ["--seed", whole("seed", seed)]
    if thresholds is not None:
        words += ["--thresholds", os.fspath(thresholds)]
    if tol is not None:
        words += ["--tol", real("tol", tol)]
    if geometry is not None:
        words += ["--geometry", flag("geometry", geometry)]
    lam = "off" if lambda_tol == "off" else real("lambda_tol", lambda_tol)
    words += [
        "--criterion", flag("criterion", criterion),
        "--sides", flag("sides", sides),
        "--notch", whole("notch", notch),
        "--solver", flag("solver", solver),
        "--preconditioner", flag("preconditioner", preconditioner),
        "--lambda-tol", lam,
        "--max-iter", whole("max_iter", max_iter),
        "--threads", whole("threads", threads),
    ]  # fmt: skip
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be callable, not {progress!r}")
    return Run(_beamfrac.run(words, progress))


def load(dir: str | os.PathLike[str]) -> Run:
    """Read a finished run's directory (``beamfrac run --out DIR``, or :meth:`Run.save`) back,
    with the checks of ``beamfrac export``: the three files must be there and agree.

    Raises ``OSError`` if a file cannot be read, ``ValueError`` if the files are not a
    finished run or disagree.
    """
    return Run(_beamfrac.load(os.fspath(dir)))
