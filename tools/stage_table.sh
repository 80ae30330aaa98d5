#!/usr/bin/env bash
# The per-stage speed table of the README (issue 13): every stage of `msstereo process` on one
# rectified pair, wall and process CPU time (median of --repeat), for each build and backend
# given, with OpenCV StereoSGBM and census SGBM (msstereo_compare) timed in the same run.
#
# Usage: tools/stage_table.sh RGB NIR GT MAX_DISPARITY
#   GT: a ground-truth disparity of the pair (msstereo_compare scores the peers; only their time
#       goes into the table).
# Environment:
#   BINS      "label=path/to/msstereo ..." (default "this=build/msstereo"); e.g.
#             BINS="before=/tmp/base/build/msstereo after=build/msstereo"
#   BACKENDS  default "cpu opencl"
#   REPEAT    frames per run (default 5; the median is taken)
#   ROUNDS    runs of the whole set, one after the other (default 1); each round is one column
#   COMPARE   msstereo_compare binary (default: beside the first of BINS that has one, else
#             build/msstereo_compare)
# Prints the Markdown table on stdout; progress on stderr.
set -euo pipefail
RGB=${1:?usage: stage_table.sh RGB NIR GT MAX_DISPARITY}
NIR=${2:?nir image}
GT=${3:?ground-truth disparity}
MAXD=${4:?max disparity}
cd "$(dirname "$0")/.."
BINS=${BINS:-"this=build/msstereo"}
BACKENDS=${BACKENDS:-"cpu opencl"}
REPEAT=${REPEAT:-5}
ROUNDS=${ROUNDS:-1}
# msstereo_compare beside the first of BINS that has one (a baseline built with
# -DMSSTEREO_BUILD_COMPARE=OFF has none), else this checkout's build/.
if [ -z "${COMPARE:-}" ]; then
  COMPARE=build/msstereo_compare
  for spec in $BINS; do
    beside=$(dirname "${spec#*=}")/msstereo_compare
    if [ -x "$beside" ]; then COMPARE=$beside; break; fi
  done
fi
for f in "$RGB" "$NIR" "$GT"; do [ -f "$f" ] || { echo "stage_table: no file '$f'" >&2; exit 2; }; done
[ -x "$COMPARE" ] || { echo "stage_table: no msstereo_compare at '$COMPARE'" >&2; exit 2; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

for round in $(seq 1 "$ROUNDS"); do
  echo "round $round: OpenCV SGBM and census" >&2
  "$COMPARE" --no-default-cases --case "pair,$RGB,$NIR,$GT,1,$MAXD" --methods sgbm,census \
    --runs "$REPEAT" --json "$WORK/peers-$round.json" >/dev/null
  for spec in $BINS; do
    label=${spec%%=*}
    bin=${spec#*=}
    [ -x "$bin" ] || { echo "stage_table: no msstereo at '$bin'" >&2; exit 2; }
    for backend in $BACKENDS; do
      echo "round $round: $label $backend" >&2
      out=$WORK/$label-$backend-$round
      "$bin" process --rgb "$RGB" --nir "$NIR" --rectified --focal 1100 --baseline 0.048 \
        --max-disparity "$MAXD" --repeat "$REPEAT" --backend "$backend" --out "$out" --quiet
      cp "$out/report.json" "$WORK/report-$label-$backend-$round.json"
      rm -rf "$out"
    done
  done
done

python3 - "$WORK" "$BINS" "$BACKENDS" "$ROUNDS" "$REPEAT" <<'PY'
import json, os, sys
work, bins, backends, rounds, repeat = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), int(sys.argv[4]), sys.argv[5]
labels = [b.split('=', 1)[0] for b in bins]
cols, reports = [], {}
for r in range(1, rounds + 1):
    for l in labels:
        for b in backends:
            rep = json.load(open(os.path.join(work, f'report-{l}-{b}-{r}.json')))
            cols.append((l, b, r))
            reports[(l, b, r)] = rep
# In the order the pipeline runs them (report.json "stages"; an older build's report has no such
# list), then any stage only an older build has, by name.
stages = []
for c in sorted(cols, key=lambda c: 'stages' not in reports[c]):
    for s in reports[c].get('stages', sorted(reports[c]['timings_ms_median'])):
        if s not in stages:
            stages.append(s)
def head(c):
    l, b, r = c
    return f'{l} {b}' + (f' (round {r})' if rounds > 1 else '')
print('| stage, ms: wall / CPU | ' + ' | '.join(head(c) for c in cols) + ' |')
print('|---|' + '---|' * len(cols))
def cell(c, s):
    rep = reports[c]
    w = rep['timings_ms_median'].get(s)
    u = rep.get('cpu_ms_median', {}).get(s)
    if w is None:
        return '-'
    return f'{w:.1f} / {u:.1f}' if u is not None else f'{w:.1f}'
for s in stages:
    print(f'| {s} | ' + ' | '.join(cell(c, s) for c in cols) + ' |')
def total(c):
    rep = reports[c]
    u = rep.get('total_cpu_ms_median')
    return f"**{rep['total_ms_median']:.0f}** / {u:.0f}" if u is not None else f"**{rep['total_ms_median']:.0f}**"
print('| **total per frame** | ' + ' | '.join(total(c) for c in cols) + ' |')
print('| first frame (wall) | ' + ' | '.join(f"{reports[c]['first_frame_ms']:.0f}" for c in cols) + ' |')
print('| prepare (wall, before the first frame) | ' + ' | '.join(f"{reports[c].get('prepare_ms', 0):.0f}" for c in cols) + ' |')
print('| peak RSS, MB | ' + ' | '.join(f"{reports[c]['peak_rss_mb']:.0f}" for c in cols) + ' |')
print()
for r in range(1, rounds + 1):
    peers = json.load(open(os.path.join(work, f'peers-{r}.json')))
    line = ', '.join(f"{p['method']} **{p['median_ms']:.0f} ms**" for p in peers)
    print(f'Same run{f" (round {r})" if rounds > 1 else ""}, median of {repeat} frames: {line}.')
PY
