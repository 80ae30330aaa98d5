// medianFilter (host/preprocess/enhance_image.cpp) as a kernel: one work-item per byte of a row
// of an 8-bit image with `channels` interleaved channels; border pixels replicated. The median
// is found bit by bit from the top, as the largest m with fewer than half of the window below
// it: eight branch-free counting passes instead of a sort, exact for 8-bit values.
__kernel void median(__global const uchar* src, int width, int height, int channels, int ksize,
                     __global uchar* dst) {
  const int i = get_global_id(0);
  const int y = get_global_id(1);
  if (i >= width * channels) return;
  const int x = i / channels, c = i - x * channels;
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
