#!/usr/bin/env bash
# The traversability table of the README: every built-in scene x seeds through
#   msstereo synth -> msstereo process -> msstereo eval --scene --traversability
# at the rig's full size (1280x1024, 100 disparities) with default settings, added up per scene.
# Run tools/build.sh first. Environment: SEEDS (default "1 2 3 4 5"), SCENES (default: all of
# `msstereo synth --list`), WIDTH (default 1280; the focal length and max disparity scale with
# it), BUILD_DIR (default build), KEEP=DIR keeps the scene and output folders there.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BUILD_DIR:-build}/msstereo
SEEDS=${SEEDS:-"1 2 3 4 5"}
SCENES=${SCENES:-$("$BIN" synth --list | awk '{print $1}')}
WIDTH=${WIDTH:-1280}
if [ -n "${KEEP:-}" ]; then WORK=$KEEP; mkdir -p "$WORK"; else
  WORK=$(mktemp -d); trap 'rm -rf "$WORK"' EXIT; fi
MAXD=$(( (100 * WIDTH + 640) / 1280 ))
CARD=$(( (40 * WIDTH + 640) / 1280 ))  # the gray card rows scale with the size
printf 'exclusion:\n  gray_card_rows: %d\n' "$CARD" >"$WORK/config.yaml"

RECORDS=$WORK/records.txt
: >"$RECORDS"
for scene in $SCENES; do
  for seed in $SEEDS; do
    d=$WORK/$scene-$seed
    "$BIN" synth --scene "$scene" --seed "$seed" --width "$WIDTH" --out "$d/scene" >/dev/null
    "$BIN" process --rgb "$d/scene/rgb.png" --nir "$d/scene/nir.png" --calib "$d/scene/calib.yaml" \
      --max-disparity "$MAXD" --config "$WORK/config.yaml" --out "$d/out" --quiet
    ms=$(grep -oE '"traversability": [0-9.e+-]+' "$d/out/report.json" | head -1 | awk '{print $2}')
    echo "time $scene $seed $ms" >>"$RECORDS"
    "$BIN" eval --scene "$d/scene" --traversability "$d/out" |
      awk -v s="$scene" -v seed="$seed" '
        $1 == "object" { print "object", s, seed, $3, $4, $5 }
        $1 == "grass"  { print "grass", s, seed, $2, $13 }
        $1 == "free"   { print "free", s, seed, $2, $7 }' >>"$RECORDS"
    echo "done: $scene seed $seed" >&2
  done
done

# Per scene: detected / in-view solid objects within 3 m and at 3-4 m, false obstacle share,
# free-space accuracy, median traversability step time.
awk -v seeds="$SEEDS" '
  function pct(a, b) { return b > 0 ? sprintf("%.1f %%", 100 * a / b) : "-" }
  function frac(a, b) { return b > 0 ? sprintf("%s (%d/%d)", pct(a, b), a, b) : "-" }
  $1 == "time" { t[$2] = t[$2] " " $4; if (!($2 in seen)) { seen[$2] = 1; order[n++] = $2 } }
  $1 == "object" && $5 == "yes" {
    if ($4 < 3) { n3[$2]++; N3++; if ($6 == "yes") { d3[$2]++; D3++ } }
    else if ($4 <= 4) { n4[$2]++; N4++; if ($6 == "yes") { d4[$2]++; D4++ } } }
  $1 == "grass" { g[$2] += $4; gs[$2] += $5; G += $4; GS += $5 }
  $1 == "free" { f[$2] += $4; fc[$2] += $5; F += $4; FC += $5 }
  END {
    printf "| scene | detected < 3 m | detected 3-4 m | false obstacle share | free-space accuracy | step ms (median) |\n"
    printf "|---|---|---|---|---|---|\n"
    for (i = 0; i < n; i++) {
      s = order[i]; m = split(t[s], v, " "); 
      for (a = 1; a <= m; a++) for (b = a + 1; b <= m; b++) if (v[b] < v[a]) { x = v[a]; v[a] = v[b]; v[b] = x }
      med = m % 2 ? v[(m + 1) / 2] : (v[m / 2] + v[m / 2 + 1]) / 2
      printf "| %s | %s | %s | %s | %s | %.1f |\n", s, frac(d3[s], n3[s]), frac(d4[s], n4[s]),
             g[s] ? pct(gs[s], g[s]) : "-", pct(fc[s], f[s]), med
    }
    printf "| **all** (seeds %s) | %s | %s | %s | %s | |\n", seeds, frac(D3, N3), frac(D4, N4),
           pct(GS, G), pct(FC, F)
  }' "$RECORDS"
