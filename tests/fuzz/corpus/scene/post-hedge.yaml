# msstereo scene (msstereo synth --scene FILE); ground frame: X right, Y up, Z forward,
# metres; the left (RGB) camera at (0, rig.height_m, 0), the right (NIR) one at
# (rig.baseline_m, rig.height_m, 0)
name: "post-hedge"
description: "paper experiment 3: a painted wooden post at 1.6 m in front of a hedge"
seed: 1
rig:
  width: 64
  height: 48
  focal_px: 55
  baseline_m: 0.048
  height_m: 0.5
  pitch_deg: 6
  exposure_rgb: 1
  exposure_nir: 0.85
  noise_rgb: 1
  noise_nir: 1.6
  shot_noise: 0.03
  vignetting: 0
  k1: 0
  k2: 0
  nir_bits: 8
  gray_card_rows: 2
ground: {slope: 0, cross_slope: 0, lawn_cover: 0.55, gravel_cover: 0.15}
sun: {azimuth_deg: 30, elevation_deg: 40, ambient: 0.35}
sky: {clouds: 0.5}
objects:
  - {type: box, name: "post", material: painted_wood, x0: -0.15, x1: -0.07, z0: 1.6, z1: 1.68, height: 1, y0: 0, thin: false}
  - {type: hedge, name: "hedge", material: hedge, x0: -4, x1: 4, z0: 3.2, z1: 4.2, height: 1.3, thin: false}
grass:
  - {x0: -1.08, x1: -0.72, z0: 1.1500000000000001, z1: 1.45, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
  - {x0: 0.42, x1: 0.78, z0: 1.05, z1: 1.3499999999999999, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
  - {x0: -0.48, x1: -0.12, z0: 1.75, z1: 2.05, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
  - {x0: 0.8200000000000001, x1: 1.18, z0: 1.9500000000000002, z1: 2.25, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
  - {x0: -1.48, x1: -1.12, z0: 2.45, z1: 2.75, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
  - {x0: 0.020000000000000018, x1: 0.38, z0: 2.75, z1: 3.05, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
