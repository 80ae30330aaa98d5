// medianFilter (host/preprocess/enhance_image.cpp) as a kernel: one work-item per byte of a row
// of an 8-bit image with `channels` interleaved channels; border pixels replicated. The median
// is found bit by bit from the top, as the largest m with fewer than half of the window below
// it: eight branch-free counting passes instead of a sort, exact for 8-bit values. The 3x3
// window, the common one, takes a 19-exchange selection network instead (no private array).

#define MSSTEREO_SORT2(a, b) \
  {                          \
    const uchar lo = min(a, b); \
    b = max(a, b);           \
    a = lo;                  \
  }

uchar median9(uchar p0, uchar p1, uchar p2, uchar p3, uchar p4, uchar p5, uchar p6, uchar p7,
              uchar p8) {
  MSSTEREO_SORT2(p1, p2) MSSTEREO_SORT2(p4, p5) MSSTEREO_SORT2(p7, p8)
  MSSTEREO_SORT2(p0, p1) MSSTEREO_SORT2(p3, p4) MSSTEREO_SORT2(p6, p7)
  MSSTEREO_SORT2(p1, p2) MSSTEREO_SORT2(p4, p5) MSSTEREO_SORT2(p7, p8)
  MSSTEREO_SORT2(p0, p3) MSSTEREO_SORT2(p5, p8) MSSTEREO_SORT2(p4, p7)
  MSSTEREO_SORT2(p3, p6) MSSTEREO_SORT2(p1, p4) MSSTEREO_SORT2(p2, p5)
  MSSTEREO_SORT2(p4, p7) MSSTEREO_SORT2(p4, p2) MSSTEREO_SORT2(p6, p4)
  MSSTEREO_SORT2(p4, p2)
  return p4;
}

__kernel void median(__global const uchar* src, int width, int height, int channels, int ksize,
                     __global uchar* dst) {
  const int i = get_global_id(0);
  const int y = get_global_id(1);
  if (i >= width * channels) return;
  const int x = i / channels, c = i - x * channels;
  if (ksize == 3) {
    const size_t row = (size_t)width * channels;
    const size_t a = (size_t)max(y - 1, 0) * row, b = (size_t)y * row,
                 d = (size_t)min(y + 1, height - 1) * row;
    const size_t l = (size_t)max(x - 1, 0) * channels + c, m = (size_t)x * channels + c,
                 r = (size_t)min(x + 1, width - 1) * channels + c;
    dst[(size_t)y * row + i] = median9(src[a + l], src[a + m], src[a + r], src[b + l], src[b + m],
                                       src[b + r], src[d + l], src[d + m], src[d + r]);
    return;
  }
  const int r = ksize / 2, half_count = ksize * ksize / 2;
  uchar v[49];
  int n = 0;
  for (int dy = -r; dy <= r; ++dy) {
    const int yy = clamp(y + dy, 0, height - 1);
    for (int dx = -r; dx <= r; ++dx) {
      const int xx = clamp(x + dx, 0, width - 1);
      v[n++] = src[((size_t)yy * width + xx) * channels + c];
    }
  }
  int m = 0;
  for (int bit = 128; bit > 0; bit >>= 1) {
    const int candidate = m | bit;
    int below = 0;
    for (int k = 0; k < n; ++k) below += v[k] < candidate;
    if (below <= half_count) m = candidate;
  }
  dst[(size_t)y * width * channels + i] = (uchar)m;
}
