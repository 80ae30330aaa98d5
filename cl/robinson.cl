// robinsonEdges (host/preprocess/robinson_edges.cpp) as a kernel: the largest of the eight
// compass responses = the largest |response| of four masks (the other four are their negatives).
// Each work-item computes a run of 8 pixels: away from the left and right borders its neighbours
// are 8-wide vector loads; at the borders they are gathered with replicated (clamped) columns, as
// the reference reads them (clampedRun, laplace.cl: the cl/*.cl files are one program, in name
// order).
int8 robinsonResponse(int8 a, int8 b, int8 c, int8 d, int8 f, int8 g, int8 h, int8 i) {
  const int8 n = (a + 2 * b + c) - (g + 2 * h + i);
  const int8 nw = (2 * a + b + d) - (f + h + 2 * i);
  const int8 w = (a + 2 * d + g) - (c + 2 * f + i);
  const int8 sw = (d + 2 * g + h) - (b + 2 * c + f);
  return convert_int8(max(max(abs(n), abs(nw)), max(abs(w), abs(sw))));
}

__kernel void robinson(__global const uchar* src, int width, int height, __global ushort* dst) {
  const int x0 = get_global_id(0) * 8, y = get_global_id(1);
  if (x0 >= width || y >= height) return;
  __global const uchar* p0 = src + (size_t)max(y - 1, 0) * width;
  __global const uchar* p1 = src + (size_t)y * width;
  __global const uchar* p2 = src + (size_t)min(y + 1, height - 1) * width;
  __global ushort* out = dst + (size_t)y * width;
  if (x0 >= 1 && x0 + 9 <= width) {
    const int8 r = robinsonResponse(
        convert_int8(vload8(0, p0 + x0 - 1)), convert_int8(vload8(0, p0 + x0)),
        convert_int8(vload8(0, p0 + x0 + 1)), convert_int8(vload8(0, p1 + x0 - 1)),
        convert_int8(vload8(0, p1 + x0 + 1)), convert_int8(vload8(0, p2 + x0 - 1)),
        convert_int8(vload8(0, p2 + x0)), convert_int8(vload8(0, p2 + x0 + 1)));
    vstore8(convert_ushort8(r), 0, out + x0);
    return;
  }
  const int8 r = robinsonResponse(
      clampedRun(p0, x0, -1, width), clampedRun(p0, x0, 0, width), clampedRun(p0, x0, 1, width),
      clampedRun(p1, x0, -1, width), clampedRun(p1, x0, 1, width), clampedRun(p2, x0, -1, width),
      clampedRun(p2, x0, 0, width), clampedRun(p2, x0, 1, width));
  ushort v[8];
  vstore8(convert_ushort8(r), 0, v);
  for (int k = 0; k < min(8, width - x0); ++k) out[x0 + k] = v[k];
}
