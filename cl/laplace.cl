// laplaceEdges (host/preprocess/laplace_edges.cpp) as a kernel: |4-neighbour Laplacian| of an
// 8-bit image, replicated border, one work-item per pixel. Integer arithmetic only, so the result
// equals the reference bit for bit.
__kernel void laplace(__global const uchar* src, int width, int height, __global ushort* dst) {
  const int x = get_global_id(0), y = get_global_id(1);
  // The global size is rounded up to whole work-groups; the extra work-items do nothing.
  if (x >= width || y >= height) return;
  const int xl = max(x - 1, 0), xr = min(x + 1, width - 1);
  const int yu = max(y - 1, 0), yd = min(y + 1, height - 1);
  const int v = (int)src[yu * width + x] + (int)src[yd * width + x] + (int)src[y * width + xl] +
                (int)src[y * width + xr] - 4 * (int)src[y * width + x];
  dst[y * width + x] = (ushort)abs(v);
}
