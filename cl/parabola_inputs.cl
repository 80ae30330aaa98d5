// parabolaInputs (host/matching/subpixel_disparity.cpp) as a kernel: one work-item per pixel of a
// tile of cost-volume rows starting at first_row; the coarse map and the output cover the whole
// image. Output per pixel: short4 (best, c_minus, c0, c_plus), the memory layout of CV_16SC4.
// The rounding is the reference's (half away from zero via trunc, which is exact).
__kernel void parabola_inputs(__global const uchar* costs, __global const float* coarse,
                              int width, int disparities, int radius, int first_row, int rows,
                              __global short4* out) {
  const int x = get_global_id(0);
  const int row = get_global_id(1);
  if (x >= width || row >= rows) return;
  const size_t p = (size_t)(first_row + row) * width + x;
  const float v = coarse[p];
  short4 r = (short4)(-1, 255, 255, 255);  // CostVolume::kMaxCost
  if (isfinite(v)) {
    __global const uchar* c = costs + ((size_t)row * width + x) * disparities;
    const float cv = fmin(fmax(v, -1.0f), (float)disparities + 1.0f);
    const float t = trunc(cv);
    const int rounded = (int)t + (fabs(cv - t) >= 0.5f ? (cv < 0.0f ? -1 : 1) : 0);
    const int d0 = min(disparities - 1, max(0, rounded));
    const int lo = max(0, d0 - radius), hi = min(disparities - 1, d0 + radius);
    int best = lo;
    int best_cost = c[lo];
    for (int d = lo + 1; d <= hi; ++d) {
      const int cd = c[d];
      if (cd < best_cost) {
        best_cost = cd;
        best = d;
      }
    }
    r = (short4)((short)best, best > 0 ? c[best - 1] : 255, (short)best_cost,
                 best < disparities - 1 ? c[best + 1] : 255);
  }
  out[p] = r;
}
