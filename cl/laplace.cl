// laplaceEdges (host/preprocess/laplace_edges.cpp) as a kernel: |4-neighbour Laplacian| of an
// 8-bit image, replicated border. Integer arithmetic only, so the result equals the reference bit
// for bit. Each work-item computes a run of 8 pixels: away from the left and right borders with
// 8-wide vector loads of the neighbours (a work-item per pixel, with its clamped reads, took
// most of the opencl backend's edge stage on PoCL); at the borders the neighbours are gathered
// with replicated (clamped) columns, as the reference reads them.
int8 laplaceResponse(int8 up, int8 down, int8 left, int8 right, int8 centre) {
  return convert_int8(abs(up + down + left + right - 4 * centre));
}

// Row `row`'s pixels x0 + dx .. x0 + dx + 7, columns clamped to the image.
int8 clampedRun(__global const uchar* row, int x0, int dx, int width) {
  int v[8];
  for (int k = 0; k < 8; ++k) v[k] = row[clamp(x0 + k + dx, 0, width - 1)];
  return vload8(0, v);
}

__kernel void laplace(__global const uchar* src, int width, int height, __global ushort* dst) {
  const int x0 = get_global_id(0) * 8, y = get_global_id(1);
  // The global size is rounded up to whole work-groups; the extra work-items do nothing.
  if (x0 >= width || y >= height) return;
  __global const uchar* row = src + (size_t)y * width;
  __global const uchar* up = src + (size_t)max(y - 1, 0) * width;
  __global const uchar* down = src + (size_t)min(y + 1, height - 1) * width;
  __global ushort* out = dst + (size_t)y * width;
  if (x0 >= 1 && x0 + 9 <= width) {
    const int8 v = laplaceResponse(
        convert_int8(vload8(0, up + x0)), convert_int8(vload8(0, down + x0)),
        convert_int8(vload8(0, row + x0 - 1)), convert_int8(vload8(0, row + x0 + 1)),
        convert_int8(vload8(0, row + x0)));
    vstore8(convert_ushort8(v), 0, out + x0);
    return;
  }
  const int8 v = laplaceResponse(clampedRun(up, x0, 0, width), clampedRun(down, x0, 0, width),
                                 clampedRun(row, x0, -1, width), clampedRun(row, x0, 1, width),
                                 clampedRun(row, x0, 0, width));
  ushort r[8];
  vstore8(convert_ushort8(v), 0, r);
  for (int k = 0; k < min(8, width - x0); ++k) out[x0 + k] = r[k];
}
