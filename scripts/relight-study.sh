#!/usr/bin/env bash
# Re-lit CWFID study of docs/benchmarks.md "## vegetation — re-lit CWFID (sylva relight)": the real
# CWFID images re-lit into every lighting group of Table 6.1 (good = the originals, under-exposure,
# over-exposure, shadow, shining) with `sylva relight`, once per seed, then every method scored side
# by side per group with `sylva eval vegetation --methods`; prints the Table 6.1 confusion (per
# superpixel, §6.5) and a per-group mean pixel IoU table per seed.
#
# Usage: scripts/relight-study.sh [OUT]       (default OUT = relight-out)
# Environment: SYLVA (binary, default build/bin/sylva), DATA (default ../shared/data/cwfid),
#              SEEDS ("1 2"), EFFECTS (all), STRENGTH ("" = defaults; e.g. "under=0.2,over=3"),
#              LIMIT (0 = all 40 images),
#              METHODS (index:ndvi@0.3,spreading@params=data/params/spreading_cwfid.json),
#              PROTOCOLS ("superpixel pixel").
# Writes OUT/seed<S>/ (the re-lit datasets, ~45 MB per seed for 40 images x 5 groups),
# OUT/seed<S>/<protocol>.json (eval reports) and OUT/seed<S>/<protocol>.txt (printed tables).
set -euo pipefail

SYLVA=${SYLVA:-build/bin/sylva}
OUT=${1:-relight-out}
DATA=${DATA:-../shared/data/cwfid}
SEEDS=${SEEDS:-1 2}
EFFECTS=${EFFECTS:-all}
STRENGTH=${STRENGTH:-}
LIMIT=${LIMIT:-0}
METHODS=${METHODS:-index:ndvi@0.3,spreading@params=data/params/spreading_cwfid.json}
PROTOCOLS=${PROTOCOLS:-superpixel pixel}

strength=()
[[ -n $STRENGTH ]] && strength=(--strength "$STRENGTH")

for seed in $SEEDS; do
  dir="$OUT/seed$seed"
  "$SYLVA" relight --dataset "cwfid:$DATA" --effects "$EFFECTS" "${strength[@]}" --seed "$seed" \
    --limit "$LIMIT" --out "$dir" --quiet
  for protocol in $PROTOCOLS; do
    echo "== seed $seed, protocol $protocol"
    "$SYLVA" eval vegetation --dataset "csv:$dir/manifest.csv" --methods "$METHODS" --protocol "$protocol" \
      --out "$dir/$protocol.json" --quiet | tee "$dir/$protocol.txt"
  done
  # Mean pixel IoU per group (mean over the group's images) from the pixel protocol's report.
  if [[ -f "$dir/pixel.json" ]]; then
    echo "== seed $seed, mean pixel IoU per group"
    jq -r '
      (.methods[0].metrics.per_group) as $g
      | (["good", "under-exposure", "over-exposure", "shadow", "shining"] | map(select($g[.] != null))) as $groups
      | (["method"] + $groups | @tsv),
        (.methods[] | [.name] + [ .metrics.per_group[$groups[]].mean.iou
                                  | if . == null then "-" else (. * 1000 | round / 1000 | tostring) end ] | @tsv)
    ' "$dir/pixel.json" | column -t -s $'\t'
  fi
done
