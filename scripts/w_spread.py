"""The spread of W between samples, size by size (docs/results.md, "Why the median and
<W^2>^(1/2) differ").

For each size with two samples or more: the number of samples, the coefficient of
variation of W (sample standard deviation over mean), and the ratio <W^2>^(1/2) / median(W)
with a bootstrap standard error (1000 resamples, numpy's default generator seeded with 1).
The unweighted least-squares slope of ln(ratio) against ln L over a window is exactly the
difference zeta(<W^2>^(1/2)) - zeta(median) of the reports' unweighted fits.

    python3 scripts/w_spread.py data/results/d4 4 10 32      (needs numpy)
"""
import glob
import json
import sys

import numpy as np

root, disorder, lo, hi = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
rng = np.random.default_rng(1)
sizes, ratios = [], []
for path in sorted(glob.glob(f"{root}/D{disorder}/L*"), key=lambda p: int(p.rsplit("L", 1)[1])):
    l = int(path.rsplit("L", 1)[1])
    w = np.array([json.load(open(f))["summary"]["w"] for f in glob.glob(f"{path}/sample*.json")])
    if not lo <= l <= hi or len(w) < 2:
        continue
    ratio = lambda x: np.sqrt(np.mean(x**2)) / np.median(x)
    boot = [ratio(rng.choice(w, len(w))) for _ in range(1000)]
    print(
        f"L = {l:3d}: {len(w):4d} samples, CV(W) = {np.std(w, ddof=1) / np.mean(w):.3f}, "
        f"<W^2>^(1/2)/median = {ratio(w):.3f} +- {np.std(boot, ddof=1):.3f}"
    )
    sizes.append(l)
    ratios.append(ratio(w))
slope = np.polyfit(np.log(sizes), np.log(ratios), 1)[0]
print(f"slope of ln(ratio) against ln L over L = {sizes[0]}-{sizes[-1]}: {slope:+.3f}")
