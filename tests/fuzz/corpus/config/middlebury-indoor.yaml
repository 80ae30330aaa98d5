# Parameters for the indoor Middlebury scenes (xspectral-middlebury teddy/cones).
# Everything else stays at the defaults of `msstereo process --print-config`.
sky:
  enabled: false        # indoor: no sky, and bright grey walls would look like overcast sky
exclusion:
  no_overlap_columns: 0 # Middlebury scores every ground-truth pixel, the left band included;
                        # the superpixels there still get a value from their visible part
