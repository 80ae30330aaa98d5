#!/usr/bin/env bash
# Regenerates the pictures in docs/images/ that the README shows: the demo scene, a
# PittsStereo-RGBNIR pair, the SANet lab pair and xspectral-middlebury teddy, each processed by
# the built CLI (run tools/build.sh first). Real data is read from ../shared/data by path.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=./build/msstereo
DATA=${MSSTEREO_DATA_DIR:-../shared/data}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p docs/images

$BIN demo --out "$TMP/demo" >/dev/null
cp "$TMP/demo/input/rgb.png" docs/images/demo_rgb.png
cp "$TMP/demo/input/nir.png" docs/images/demo_nir.png
cp "$TMP/demo/output/overlay.png" docs/images/demo_overlay.png
cp "$TMP/demo/output/disparity.png" docs/images/demo_disparity.png

P=$DATA/rgbnir-stereo/pittsstereo/220951_000457
$BIN process --rgb "$P/left.png" --nir "$P/right.png" --out "$TMP/pitts" --rectified \
  --focal 500 --baseline 0.1 --max-disparity 16 --quiet
cp "$TMP/pitts/overlay.png" docs/images/pitts_overlay.png
cp "$TMP/pitts/disparity.png" docs/images/pitts_disparity.png

S=$DATA/rgbnir-stereo/sanet-lab
$BIN process --rgb "$S/01_target.png" --nir "$S/01_guidance.png" --out "$TMP/sanet" --rectified \
  --focal 500 --baseline 0.1 --max-disparity 96 --config tools/configs/middlebury-indoor.yaml --quiet
cp "$TMP/sanet/overlay.png" docs/images/sanet_overlay.png
cp "$TMP/sanet/disparity.png" docs/images/sanet_disparity.png

T=$DATA/xspectral-middlebury/teddy
$BIN process --rgb "$T/rgb.png" --nir "$T/nir.png" --out "$TMP/teddy" --rectified --focal 1000 \
  --baseline 0.1 --max-disparity 64 --config tools/configs/middlebury-indoor.yaml --quiet
cp "$TMP/teddy/disparity.png" docs/images/teddy_disparity.png


C=$DATA/calibration/acircles-stereo
$BIN calibrate --pattern acircles --rows 11 --cols 4 --spacing 0.014 \
  --left "$C/save_image/*_left.jpg" --right "$C/save_image/*_right.jpg" --out "$TMP/calib" --quiet
cp "$TMP/calib/rectified_pair.png" docs/images/calib_rectified_pair.png
echo "pictures written to docs/images/"
