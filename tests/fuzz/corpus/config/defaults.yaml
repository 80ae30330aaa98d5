# msstereo pipeline configuration (msstereo process --config FILE)
max_disparity: 100  # disparities 0..max are searched (paper: 100) [1 .. 4096]
backend: cpu  # compute backend: cpu | opencl | vulkan | auto
device: 0  # backend device: index (0 = first) or part of the name
threads: 0  # worker threads for CPU stages, 0 = all cores [0 .. 1024]

sky:  # sky mask (Algorithm 1)
  enabled: true  # compute the sky mask
  downscale: 4  # shrink factor before blur and HSV [1 .. 16]
  blur_sigma: 1.5  # Gaussian sigma on the small image, 0 = off [0.0 .. 20.0]
  blue_hue_min: 85  # OpenCV hue (0..179) range of bluish sky [0 .. 179]
  blue_hue_max: 135  # [0 .. 179]
  blue_saturation_max: 170  # more saturated blue is an object [0 .. 255]
  grey_saturation_max: 35  # grey or white (overcast) sky [0 .. 255]
  value_min: 130  # minimum HSV value of sky [0 .. 255]
  never_sky_below: 0.45  # fraction of height below which nothing is sky [0.0 .. 1.0]
  connected_to_top: true  # keep only sky regions touching the top
  edge_max: 40  # no sky within 2 px of an edge stronger than this, 0 = off [0 .. 255]

enhance:  # enhanceImage: CLAHE and median filter
  clahe_clip: 2.0  # CLAHE clip limit [0.01 .. 256.0]
  clahe_tiles: 8  # CLAHE tiles per side [1 .. 64]
  median_kernel: 0  # median filter size, 0/1 = off [0 .. 7]

descriptor:  # binary descriptors (64 bit)
  local_radius: 4  # local (Laplace) window radius [1 .. 31]
  local_sigma: 1.8  # spread of the local pattern [0.25 .. 64.0]
  area_radius: 7  # area (Robinson) window radius [1 .. 31]
  area_sigma: 3.5  # spread of the area pattern [0.25 .. 64.0]
  local_weight: 0.4  # weight of the local distance, area gets 1-w [0.0 .. 1.0]

aggregation:  # cost aggregation (not in the paper)
  method: sgm  # none (paper) | box | sgm (box, then semi-global)
  box_radius: 4  # box window radius (cross: arm length), 0 = off [0 .. 7]
  box_edge: 24  # > 0: cross window whose arms stop at RGB steps >= this, 0 = square box [0 .. 255]
  sgm_p1: 60  # penalty for a disparity change of 1 (0..255 scale) [0 .. 4096]
  sgm_p2: 300  # penalty for larger changes, >= sgm_p1 [0 .. 4096]

segmentation:  # mean-shift superpixels
  downsample: 2  # shrink factor before mean shift [1 .. 16]
  spatial_radius: 5.0  # mean-shift spatial window [0.5 .. 64.0]
  color_radius: 10.0  # mean-shift colour window [0.5 .. 255.0]
  merge_color_distance: 8.0  # join neighbours closer than this [0.0 .. 442.0]
  min_region_pixels: 6  # smaller regions are merged [0 .. 1000000]

exclusion:  # exclusion zones
  gray_card_rows: 0  # rows covered by the gray card at the top, below the image height [0 .. 4096]
  no_overlap_columns: -1  # -1 = max disparity, 0 = none [-1 .. 4096]

superpixel:  # superpixel disparity from histograms
  minima_tolerance: 0.08  # near minima kept, fraction of cost scale [0.0 .. 1.0]
  max_minima_per_pixel: 3  # minima kept per pixel [1 .. 64]
  cost_tolerance: 0.1  # mean-cost window above the minimum [0.0 .. 1.0]
  histogram_bins: 16  # bins over the disparity range [1 .. 4096]
  min_support: 0.15  # share of pixels the winning bin needs [0.0 .. 1.0]

refine_vote:  # first refinement: voting among similar neighbours
  iterations: 2  # [0 .. 100]
  hue_tolerance: 12.0  # degrees [0.0 .. 180.0]
  variance_ratio: 3.0  # [1.0 .. 1000000.0]
  color_tolerance: 25.0  # mean BGR distance [0.0 .. 442.0]
  disparity_tolerance: 1.5  # votes this close agree [0.0 .. 4096.0]
  min_agreement: 0.5  # own value kept above this support share [0.0 .. 1.0]

refine_cluster:  # second refinement: discontinuity clusters
  enabled: true
  gradient_threshold: 3.0  # disparity step = cluster border [0.01 .. 4096.0]
  max_cluster_fraction: 0.004  # smaller clusters are suspects [0.0 .. 1.0]
  keep_confident_thin: true  # keep well-matching small clusters
  confident_cost: 0.25  # well-matching: mean cost below this share [0.0 .. 1.0]

subpixel:  # subpixel disparity
  search_radius: 2  # per-pixel search around the superpixel value [0 .. 64]

ndvi:  # NDVI classification
  threshold: 0.2  # NDVI above this is vegetation [-1.0 .. 1.0]
  min_signal: 0.02  # NIR+RED below this (0..1) gives no NDVI [0.0 .. 2.0]
