#!/usr/bin/env bash
# Regenerates the scene pictures of the README section "Scene simulator": the paper's four
# simulated scenes rendered by `msstereo synth` at 320x256 (f = 275 px, to keep the PNGs small;
# the README's numbers are from the full 1280x1024 renders) and processed by `msstereo process`.
# Run tools/build.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=./build/msstereo
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p docs/images

for scene in trunk-grass tall-vegetation post-hedge rod-hedge; do
  name=${scene//-/_}
  $BIN synth --scene "$scene" --width 320 --out "$TMP/$scene" >/dev/null
  # The gray card covers the top 10 rows at this size.
  printf 'exclusion:\n  gray_card_rows: 10\n' >"$TMP/$scene.yaml"
  $BIN process --rgb "$TMP/$scene/rgb.png" --nir "$TMP/$scene/nir.png" --out "$TMP/$scene/out" \
    --calib "$TMP/$scene/calib.yaml" --max-disparity 32 --config "$TMP/$scene.yaml" --quiet
  cp "$TMP/$scene/rgb.png" "docs/images/scene_${name}_rgb.png"
  cp "$TMP/$scene/nir.png" "docs/images/scene_${name}_nir.png"
  cp "$TMP/$scene/out/disparity.png" "docs/images/scene_${name}_disparity.png"
  cp "$TMP/$scene/out/overlay.png" "docs/images/scene_${name}_overlay.png"
done
echo "scene pictures written to docs/images/scene_*.png"
