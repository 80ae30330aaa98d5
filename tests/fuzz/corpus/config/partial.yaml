max_disparity: 20
sky: {enabled: false, downscale: 2}
refine_vote:
  iterations: 3
