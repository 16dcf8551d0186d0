"""Cliffs in the committed crack surfaces (docs/results.md, "The D = 1 anomaly").

A cliff is a step of three planes or more between neighbouring columns of a sample's height
map. For each size: the fraction of samples with a cliff, the share of sum W^2 they carry,
<W^2>^(1/2) of the samples without one, and the median of W.

    python3 scripts/cliffs.py data/results/d1 1 10 16 20 25 32      (needs numpy)
"""
import glob
import json
import sys

import numpy as np

root, disorder, sizes = sys.argv[1], sys.argv[2], [int(x) for x in sys.argv[3:]]
for l in sizes:
    w, cliff = [], []
    for f in sorted(glob.glob(f"{root}/D{disorder}/L{l}/sample*.json")):
        s = json.load(open(f))["summary"]
        h = np.array(s["heights"])
        step = max(np.abs(np.diff(h, axis=0)).max(), np.abs(np.diff(h, axis=1)).max())
        w.append(s["w"])
        cliff.append(step >= 3)
    if not w:
        continue
    w, cliff = np.array(w), np.array(cliff)
    rest = np.sqrt(np.mean(w[~cliff] ** 2)) if (~cliff).any() else float("nan")
    print(
        f"L = {l:3d}: {len(w):4d} samples, with a cliff {cliff.mean():4.0%}, "
        f"share of sum W^2 {np.sum(w[cliff] ** 2) / np.sum(w ** 2):4.0%}, "
        f"<W^2>^1/2 without {rest:.3f}, median W {np.median(w):.3f}"
    )
