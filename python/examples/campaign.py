"""A campaign from Python: run a campaign file's samples, see what is done, analyse W(L).

    pip install ./python                                  # from the repository's root
    python python/examples/campaign.py [FILE] [OUT]       # seconds for the smoke campaign

Runs the samples of FILE [data/campaigns/smoke.toml] into the results directory OUT
[runs/campaigns/smoke-py] with the runner of ``cargo xtask campaign`` (run it again and it
skips what is done; Ctrl-C saves the samples in progress, and the next run resumes them),
prints the status table, then loads the samples and fits W ~ L^ζ over the campaign's sizes.
"""

import sys

import beamfrac

file = sys.argv[1] if len(sys.argv) > 1 else "data/campaigns/smoke.toml"
out = sys.argv[2] if len(sys.argv) > 2 else "runs/campaigns/smoke-py"


def show(event):
    if event["event"] == "finished":
        print(f"D = {event['D']} L = {event['L']} sample {event['index']}: W = {event['w']:.4f}")


done = beamfrac.campaign.run(file, out, progress=show)
print(f"{done['finished']} samples run, {done['already']} were done already\n")
print(beamfrac.campaign.status(file, out))

c = beamfrac.campaign.load(out)
for d in c.disorders:
    sizes = c.sizes(d)
    result = beamfrac.scaling.analyze(c.widths(d), (min(sizes), max(sizes)), disorder=d)
    fit = next(w for w in result["windows"] if w["headline"])
    print(f"D = {d}: ζ = {fit['zeta']:.3f} ± {fit['zeta_err_bootstrap']:.3f} over L = {fit['sizes']}")
