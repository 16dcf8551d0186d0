"""Finite-size scaling of the roughness: W(L), local slopes, ζ over windows, and the fit with
a correction to scaling, with bootstrap errors: the ``scaling`` crate that ``cargo xtask
report`` uses, on arrays.

Conventions (the repository's ``docs/model.md`` and the ``scaling`` crate's docs):
W(L) = √⟨W²⟩ over the samples of a size, with its delta-method error (``w_err``) and its
bootstrap error (``w_err_bootstrap``); a local slope is ln(W_{i+1}/W_i)/ln(L_{i+1}/L_i);
a window fit is the weighted least-squares line of ln W against ln L over the sizes of the
window, and its quoted error the larger of the error from the input errors and that error
scaled by √(χ²/dof); the correction fit is W = A·L^ζ·(1 + B/L).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from . import _beamfrac

#: Bootstrap resamples per size, as ``cargo xtask report``.
DEFAULT_RESAMPLES: int = _beamfrac.DEFAULT_RESAMPLES
#: Root seed of the bootstrap, as ``cargo xtask report``.
DEFAULT_SEED: int = _beamfrac.DEFAULT_SEED
#: Smallest size of the correction-to-scaling fit, as ``cargo xtask report``.
DEFAULT_CORRECTION_MIN_L: int = _beamfrac.DEFAULT_CORRECTION_MIN_L


def analyze(
    widths: Mapping[int, Iterable[float]],
    window: tuple[int, int] | None = None,
    *,
    disorder: float = 0.0,
    resamples: int = DEFAULT_RESAMPLES,
    seed: int = DEFAULT_SEED,
    correction_min_l: int = DEFAULT_CORRECTION_MIN_L,
) -> dict[str, Any]:
    """The finite-size analysis of samples' widths.

    - ``widths``: for each lattice size L, the W of each sample at that size;
    - ``window``: the headline window of sizes ``(min_l, max_l)``, inclusive [all sizes];
    - ``disorder``: names the bootstrap's random streams (as the report does: pass the
      campaign's D to reproduce its numbers); nothing else;
    - ``resamples``, ``seed``: the bootstrap;
    - ``correction_min_l``: the smallest size of the correction-to-scaling fit.

    Returns a dict with ``sizes`` (``L``, ``samples``, ``w``, ``w_err``, ``w_err_bootstrap``),
    ``local_slopes`` (``l_lo``, ``l_hi``, ``zeta``, ``err_delta``, ``err_bootstrap``),
    ``windows`` (ζ over windows dropping the smallest sizes one at a time, ``headline``
    marking the given one), ``correction`` (``fit`` with ``zeta``, ``b``… or ``refused``
    with why) and ``robust``: the median of W per size with its bootstrap error
    (``sizes``: ``L``, ``w_median``, ``w_median_err``), its ζ over the headline fit's sizes
    with at least six samples (``window``; the others in ``left_out`` as ``(L, samples)``:
    the median of so few is biased towards their mean) (``zeta``, ``zeta_err``; unweighted,
    as ``zeta_rms`` of ⟨W²⟩^½ beside it) and the paired
    bootstrap test of the two (``difference``, ``difference_err``, ``agree``: within twice the
    error), as ``cargo xtask report`` gives them. A size with one sample has no error and is left out of fits while two sizes
    have errors. Bad input (no sizes, an empty size, a negative or non-finite width) raises
    ``ValueError``.
    """
    pairs = []
    for l, w in widths.items():
        a = np.asarray(list(w) if not isinstance(w, np.ndarray) else w, dtype=np.float64)
        if a.ndim != 1:
            raise ValueError(f"L = {l}: widths must be a 1-D sequence, not {a.ndim}-D")
        if isinstance(l, bool) or int(l) != l or int(l) < 1:
            raise ValueError(f"sizes are positive integers, not {l!r}")
        pairs.append((int(l), a.tolist()))
    if not pairs:
        raise ValueError("no sizes given")
    lo, hi = window if window is not None else (min(p[0] for p in pairs), max(p[0] for p in pairs))
    out = _beamfrac.scaling_json(
        pairs, float(disorder), int(lo), int(hi), int(resamples), int(seed), int(correction_min_l)
    )
    return json.loads(out)
