// Shared by every shader. Only 32-bit types: no shaderInt64, 8- or 16-bit storage features are
// needed, so the same SPIR-V runs on lavapipe, the NVIDIA driver and anything Vulkan 1.0. Narrow
// data (8-bit pixels, 16-bit edges, 8-bit costs) is packed into 32-bit words, little-endian, the
// way the host stores it.

// Work-group size chosen by the host from the device limits (specialisation constant 0).
layout(local_size_x_id = 0) in;

// The same block in every shader, so the host fills one struct.
layout(push_constant) uniform Params {
  int width;
  int height;
  int disparities;
  int weight;       // quantizedLocalWeight, 0..256
  int rgb_is_left;  // 1: other pixel at x - d
  int first_row;    // first row of this tile of the cost volume
  uint count;       // invocations that have work
  uint bytes;       // prematch: cost bytes in this tile
  int radius;       // parabola_inputs: search radius around the coarse disparity
  int channels;     // median: interleaved channels of the 8-bit image
  int ksize;        // median: window side (odd)
  uint descriptor_factor;  // fused_prematch: binaryCostBlend's factors
  uint second_factor;
} pc;

// Dispatches are 2D when one dimension would exceed maxComputeWorkGroupCount[0]; this is the
// flat invocation index either way.
uint flatIndex() {
  return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
}
