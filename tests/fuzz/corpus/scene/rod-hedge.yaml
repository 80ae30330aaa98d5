# msstereo scene (msstereo synth --scene FILE); ground frame: X right, Y up, Z forward,
# metres; the left (RGB) camera at (0, rig.height_m, 0), the right (NIR) one at
# (rig.baseline_m, rig.height_m, 0)
name: "rod-hedge"
description: "paper experiment 4: an 8 mm screw rod at 1 m in front of a hedge"
seed: 1
rig:
  width: 32
  height: 24
  focal_px: 27.5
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
  gray_card_rows: 1
ground: {slope: 0, cross_slope: 0, lawn_cover: 0.6, gravel_cover: 0.15}
sun: {azimuth_deg: 30, elevation_deg: 40, ambient: 0.35}
sky: {clouds: 0.5}
objects:
  - {type: cylinder, name: "screw_rod_8mm", material: galvanised_steel, x: 0.08, z: 1, radius: 0.004, height: 1.4, thin: true}
  - {type: hedge, name: "hedge", material: hedge, x0: -4, x1: 4, z0: 2.4, z1: 3.4, height: 1.1, thin: false}
grass:
  - {x0: -1.08, x1: -0.72, z0: 1.1500000000000001, z1: 1.45, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
  - {x0: 0.42, x1: 0.78, z0: 1.05, z1: 1.3499999999999999, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
  - {x0: -0.48, x1: -0.12, z0: 1.75, z1: 2.05, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
  - {x0: 0.8200000000000001, x1: 1.18, z0: 1.9500000000000002, z1: 2.25, density: 1400, height_min: 0.05, height_max: 0.2, dry_fraction: 0, blossoms: 0, lean: 0.3}
