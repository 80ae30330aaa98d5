#!/usr/bin/env bash
# The simulator's thin obstacles, scored the way the matcher's changes are judged (README,
# "Matcher v2"): every built-in scene with a thin object, at two seeds, rendered by `msstereo
# synth`, matched by `msstereo process --calib` with default settings (plus any extra process
# arguments) and scored by `msstereo eval --thin-mask`: non-occluded bad-2, density, and the share
# of the thin object's pixels within 2 px. Prints one line per scene and seed, then the means.
#   bash tools/rod_suite.sh build/msstereo [OUT_DIR] [-- extra process args]
# Environment: SEEDS (default "1 7"), SCENES (default: the eight below). About a minute on the
# 2-core development VM. The scenes are rendered anew on every run (2 s each), into OUT_DIR.
set -euo pipefail
M=${1:?usage: tools/rod_suite.sh MSSTEREO_BINARY [OUT_DIR] [-- extra process args]}
shift
OUT=${1:-${TMPDIR:-/tmp}/msstereo-rod-suite}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
SEEDS=${SEEDS:-1 7}
SCENES=${SCENES:-rod-hedge rod-3m tall-grass-occlusion rods-1-4m rod-in-tall-grass slope cross-slope solar-panel}
[ -x "$M" ] || { echo "rod_suite: '$M' is not an executable msstereo binary" >&2; exit 2; }
mkdir -p "$OUT"
printf '%-24s %5s %10s %8s %8s\n' scene seed bad-2 density thin
results="$OUT/results.txt"
: > "$results"
for scene in $SCENES; do
  for seed in $SEEDS; do
    case_dir="$OUT/$scene-$seed"
    out_dir="$OUT/$scene-$seed-out"
    rm -rf "$case_dir" "$out_dir"
    if ! "$M" synth --scene "$scene" --seed "$seed" --out "$case_dir" > "$OUT/$scene-$seed.synth.log" 2>&1; then
      printf '%-24s %5s %10s\n' "$scene" "$seed" SYNTH-FAILED
      continue
    fi
    if ! "$M" process --rgb "$case_dir/rgb.png" --nir "$case_dir/nir.png" --calib "$case_dir/calib.yaml" \
        --out "$out_dir" --quiet "$@" > "$OUT/$scene-$seed.log" 2>&1; then
      printf '%-24s %5s %10s\n' "$scene" "$seed" FAILED
      continue
    fi
    if ! "$M" eval --disparity "$out_dir/disparity.pfm" --gt "$case_dir/gt.pfm" \
        --nonocc "$case_dir/nonocc.png" --thin-mask "$case_dir/thin_mask.png" --json \
        > "$OUT/$scene-$seed.json" 2> "$OUT/$scene-$seed.eval.log"; then
      printf '%-24s %5s %10s\n' "$scene" "$seed" EVAL-FAILED
      continue
    fi
    read -r bad density thin < <(python3 - "$OUT/$scene-$seed.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
part = j.get('nonocc') or j['all']
thin = j.get('thin') or {}
print('%.2f %.1f %.1f' % (part['bad2'], part['density'], thin.get('within_2px', float('nan'))))
PY
    )
    printf '%-24s %5s %10s %8s %8s\n' "$scene" "$seed" "$bad" "$density" "$thin"
    echo "$bad $thin" >> "$results"
  done
done
python3 - "$results" <<'PY'
import sys
rows = [list(map(float, line.split())) for line in open(sys.argv[1]) if line.strip()]
if not rows:
    sys.exit('rod_suite: no case was scored')
n = len(rows)
print('means over %d scene/seed pairs: non-occluded bad-2 %.2f %%, thin objects within 2 px %.1f %%'
      % (n, sum(r[0] for r in rows) / n, sum(r[1] for r in rows) / n))
PY
