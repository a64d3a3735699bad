#!/usr/bin/env bash
# Runs one example program on small input and checks what it prints (ctest: examples.<name>).
#   run_example.sh NAME BIN_DIR DATA_DIR
set -euo pipefail
name=$1 bin=$2 data=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
need() { [ -e "$data/$1" ] || { echo "SKIPPED: dataset missing: $data/$1"; exit 0; }; }

case "$name" in
  detect_vegetation)
    need cwfid
    for method in index:ndvi@0.3 spreading@params=data/params/spreading_cwfid.json; do
      out=$("$bin/example_detect_vegetation" "$data/cwfid/images/002_image.png" cwfid "$tmp/mask.png" "$method")
      echo "$out"
      [ -s "$tmp/mask.png" ]
      # CWFID frames show crop rows and weeds on soil: a minority of the pixels is vegetation.
      pct=$(echo "$out" | sed -n 's/.* in \([0-9.]*\) % of .*/\1/p')
      awk -v p="$pct" 'BEGIN { exit !(p > 3 && p < 60) }'
      rm "$tmp/mask.png"
    done
    # Bad input: one error line, non-zero exit, no mask.
    if "$bin/example_detect_vegetation" "$tmp/missing.png" cwfid "$tmp/bad.png" 2> "$tmp/err"; then exit 1; fi
    grep -q "sylva: error: .*missing.png" "$tmp/err"
    [ ! -e "$tmp/bad.png" ]
    ;;
  classify_scan)
    need rellis3d-example
    # A small grid-window forest trained on the even azimuth sectors of the RELLIS scan.
    "$bin/sylva" train structure --dataset "rellis:$data/rellis3d-example" --grouping structure \
      --neighbourhood grid --sectors 8 --trees 8 --max-depth 10 --out "$tmp/model.json" -q
    out=$("$bin/example_classify_scan" "$tmp/model.json" "rellis:$data/rellis3d-example")
    echo "$out"
    for c in scatter linear surface; do echo "$out" | grep -q "^  $c "; done
    agree=$(echo "$out" | sed -n 's/.*agreement with the labels: \([0-9.]*\) %.*/\1/p')
    awk -v a="$agree" 'BEGIN { exit !(a > 70) }'
    if "$bin/example_classify_scan" "$tmp/model.json" "rellis:$data/rellis3d-example" nosuchid 2> "$tmp/err"; then exit 1; fi
    grep -q "sylva: error: nosuchid: no such item" "$tmp/err"
    ;;
  sim_frame)
    "$bin/sylva" synth scene --quiet --sensors camera,lidar,multicam --frames 1 --size 160x120 --lidar lms221 \
      --seed 2 --out "$tmp/run"
    out=$("$bin/example_sim_frame" "sim:$tmp/run")
    echo "$out"
    echo "$out" | grep -q "holds camera,lidar,pmd,truth,calibration"
    iou=$(echo "$out" | sed -n 's/.*vegetation IoU \([0-9.]*\).*/\1/p')
    awk -v v="$iou" 'BEGIN { exit !(v > 0.7) }'
    err=$(echo "$out" | sed -n 's/.*median |distance - truth| \([0-9.]*\) m.*/\1/p')
    awk -v e="$err" 'BEGIN { exit !(e < 0.3) }'
    ;;
  *) echo "unknown example $name"; exit 1 ;;
esac
