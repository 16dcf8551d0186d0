#!/usr/bin/env bash
# Regenerates every committed report from the committed samples, in the order they depend on
# nothing but the samples: each campaign's own report, the combined report of the paper's
# four disorders (the README's results table is copied from it; `cargo test -p xtask --bin
# xtask readme` checks the copy), the model variants side by side, and the torsion campaigns.
#
#   scripts/reports.sh                     # with `cargo xtask` (builds it if needed)
#   XTASK=target/release/xtask scripts/reports.sh
#
# Reads only data/results/*/D*/L*/sample*.json; writes only the report directories below.
# A report depends on its samples alone, so an unchanged campaign's report comes out byte for
# byte as committed (git diff shows what the new samples changed). A few minutes in all.
set -euo pipefail
cd "$(dirname "$0")/.."
read -r -a xtask <<<"${XTASK:-cargo xtask}"
r=data/results

for campaign in d1 d2 d4 d-4 principal mises periodic notch-periodic parity-d1 parity-d-4; do
  "${xtask[@]}" report "$r/$campaign" --out "$r/$campaign/report"
done
"${xtask[@]}" report "$r/d1" "$r/d2" "$r/d4" "$r/d-4" --out "$r/report"
"${xtask[@]}" variants "$r/d1" "$r/d2" "$r/d4" "$r/d-4" \
  "$r/principal" "$r/mises" "$r/periodic" "$r/notch-periodic" --out "$r/variants"
"${xtask[@]}" torsion "$r/torsion-hhr" "$r/torsion-principal" "$r/torsion-mises" \
  --out "$r/torsion"
