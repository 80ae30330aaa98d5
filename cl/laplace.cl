// laplaceEdges (host/preprocess/laplace_edges.cpp) as a kernel: |4-neighbour Laplacian| of an
// 8-bit image, replicated border. Integer arithmetic only, so the result equals the reference bit
// for bit. Each work-item computes a run of 8 pixels: away from the left and right borders with
// 8-wide vector loads of the neighbours (a work-item per pixel, with its clamped reads, took
// most of the opencl backend's edge stage on PoCL); at the borders pixel by pixel.
__kernel void laplace(__global const uchar* src, int width, int height, __global ushort* dst) {
  const int x0 = get_global_id(0) * 8, y = get_global_id(1);
  // The global size is rounded up to whole work-groups; the extra work-items do nothing.
  if (x0 >= width || y >= height) return;
  const int yu = max(y - 1, 0), yd = min(y + 1, height - 1);
  __global const uchar* row = src + (size_t)y * width;
  __global const uchar* up = src + (size_t)yu * width;
  __global const uchar* down = src + (size_t)yd * width;
  __global ushort* out = dst + (size_t)y * width;
  if (x0 >= 1 && x0 + 9 <= width) {
    const int8 c = convert_int8(vload8(0, row + x0));
    const int8 v = convert_int8(vload8(0, up + x0)) + convert_int8(vload8(0, down + x0)) +
                   convert_int8(vload8(0, row + x0 - 1)) + convert_int8(vload8(0, row + x0 + 1)) -
                   4 * c;
    vstore8(convert_ushort8(abs(v)), 0, out + x0);
    return;
  }
  for (int x = x0; x < min(x0 + 8, width); ++x) {
    const int xl = max(x - 1, 0), xr = min(x + 1, width - 1);
    const int v = (int)up[x] + (int)down[x] + (int)row[xl] + (int)row[xr] - 4 * (int)row[x];
    out[x] = (ushort)abs(v);
  }
}
