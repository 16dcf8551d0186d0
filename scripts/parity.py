"""The parity test of data/campaigns/parity-d1.toml and parity-d-4.toml (the rule is fixed in
those files): r(L) = W(L)/sqrt(W(L-1) W(L+1)) for odd L with both neighbours, for <W^2>^(1/2)
and the median of W, with errors over 2000 bootstrap resamplings; and the even-only and
odd-only least-squares slopes with their bootstrap errors.

    python3 scripts/parity.py data/results/parity-d1 1      (needs numpy)
"""
import json, glob, sys, numpy as np
root, D = sys.argv[1], sys.argv[2]
B = 2000
rng = np.random.default_rng(2037)
W = {}
for d in sorted(glob.glob(f"{root}/D{D}/L*")):
    L = int(d.split("L")[-1])
    w = [json.load(open(f))["summary"]["w"] for f in sorted(glob.glob(d + "/sample*.json"))]
    if len(w) >= 2: W[L] = np.array(w)
est = {"rms": lambda a: np.sqrt(np.mean(a**2, axis=-1)), "median": lambda a: np.median(a, axis=-1)}
for name, f in est.items():
    val = {L: f(w) for L, w in W.items()}
    rep = {L: f(w[rng.integers(0, len(w), (B, len(w)))]) for L, w in W.items()}
    print(f"[{name}] " + " ".join(f"L={L}:{val[L]:.3f}±{rep[L].std(ddof=1):.3f}(n={len(W[L])})" for L in sorted(W)))
    for L in sorted(W):
        if L % 2 == 1 and L - 1 in W and L + 1 in W:
            r = val[L] / np.sqrt(val[L-1] * val[L+1]); rb = rep[L] / np.sqrt(rep[L-1] * rep[L+1])
            e = rb.std(ddof=1)
            print(f"   r({L}) = {r:.3f} ± {e:.3f}  ({(r-1)/e:+.1f} σ)")
    def fit(sizes, vals):
        x = np.log(sizes); y = np.log(vals); return np.polyfit(x, y, 1)[0]
    for par, sel in (("even", 0), ("odd", 1)):
        Ls = [L for L in sorted(W) if L % 2 == sel and L >= 9]
        if len(Ls) < 2: continue
        z = fit(Ls, [val[L] for L in Ls]); zb = [fit(Ls, [rep[L][b] for L in Ls]) for b in range(B)]
        print(f"   ζ_{par} over {Ls} = {z:.3f} ± {np.std(zb, ddof=1):.3f}")
