// robinsonEdges (host/preprocess/robinson_edges.cpp) as a kernel: the largest of the eight
// compass responses = the largest |response| of four masks (the other four are their negatives).
__kernel void robinson(__global const uchar* src, int width, int height, __global ushort* dst) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= width || y >= height) return;
  const int xl = max(x - 1, 0), xr = min(x + 1, width - 1);
  const int r0 = max(y - 1, 0) * width, r1 = y * width, r2 = min(y + 1, height - 1) * width;
  const int a = src[r0 + xl], b = src[r0 + x], c = src[r0 + xr];
  const int d = src[r1 + xl], f = src[r1 + xr];
  const int g = src[r2 + xl], h = src[r2 + x], i = src[r2 + xr];
  const int n = (a + 2 * b + c) - (g + 2 * h + i);
  const int nw = (2 * a + b + d) - (f + h + 2 * i);
  const int w = (a + 2 * d + g) - (c + 2 * f + i);
  const int sw = (d + 2 * g + h) - (b + 2 * c + f);
  dst[r1 + x] = (ushort)max(max(abs(n), abs(nw)), max(abs(w), abs(sw)));
}
