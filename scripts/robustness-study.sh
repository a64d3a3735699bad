#!/usr/bin/env bash
# Robustness study of docs/benchmarks.md "## vegetation — robustness study (Table 6.1 layout)":
# COUNT synthetic scenes per lighting group of Table 6.1, rendered once under sun + sky only and
# once more with the camera's active 870 nm NIR source (same layouts: scene k of every group and of
# both light set-ups uses seed SEED + k - 1), then every method scored side by side, per superpixel
# (§6.5) and per pixel.
#
# Usage: scripts/robustness-study.sh [OUT]       (default OUT = robustness-out)
# Environment: SYLVA (binary, default build/bin/sylva), COUNT (100), SIZE (320x240), SEED (1),
#              METHODS (index:ndvi,index:mndvi,index:vinorm,spreading,spreading@useMndvi=false),
#              LEARNED (data/params/spreading_synthetic; "" = none): the learned parameter files,
#              LEARNED.json for sun and LEARNED_led.json for led, appended to METHODS as
#              spreading@params=FILE (trained on seeds 1001-1100, disjoint from SEED..SEED+COUNT-1),
#              PROTOCOLS ("superpixel pixel").
# Writes OUT/{sun,led}/scenes/ (the datasets), OUT/{sun,led}/<protocol>.json (eval reports) and
# OUT/{sun,led}/<protocol>.txt (the printed tables). The scenes take ~250 KB each on disk.
set -euo pipefail

SYLVA=${SYLVA:-build/bin/sylva}
OUT=${1:-robustness-out}
COUNT=${COUNT:-100}
SIZE=${SIZE:-320x240}
SEED=${SEED:-1}
METHODS=${METHODS:-index:ndvi,index:mndvi,index:vinorm,spreading,spreading@useMndvi=false}
LEARNED=${LEARNED-data/params/spreading_synthetic}
PROTOCOLS=${PROTOCOLS:-superpixel pixel}

for light in sun led; do
  flag=()
  suffix=""
  [[ $light == led ]] && flag=(--active-nir) && suffix=_led
  methods=$METHODS
  [[ -n $LEARNED ]] && methods="$methods,spreading@params=$LEARNED$suffix.json"
  dir="$OUT/$light"
  if [[ ! -f "$dir/scenes/manifest.csv" ]]; then
    "$SYLVA" synth --out "$dir/scenes" --lighting all --count "$COUNT" --size "$SIZE" --seed "$SEED" \
      "${flag[@]}" --quiet
  fi
  for protocol in $PROTOCOLS; do
    echo "== $light ($([[ $light == led ]] && echo 'active NIR on' || echo 'sun + sky only')), protocol $protocol"
    "$SYLVA" eval vegetation --dataset "synthetic:$dir/scenes" --methods "$methods" --protocol "$protocol" \
      --out "$dir/$protocol.json" --quiet | tee "$dir/$protocol.txt"
  done
done
