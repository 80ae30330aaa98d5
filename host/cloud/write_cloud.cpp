// PCL clouds into binary PCD / PLY, written by us rather than by pcl_io: linking pcl_io (VTK and
// its dependencies) cost every `msstereo` start about 40 ms. pcl::io reads both files back
// (tests/test_cloud.cpp).
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "msstereo/cloud.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

void append(std::vector<char>& out, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  out.insert(out.end(), p, p + n);
}

}  // namespace

void writeCloudPcd(const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud) {
  // The cloud's own layout (an organised cloud keeps its width and height, NaN points included),
  // as pcl::io::savePCDFileBinary writes it; rgb is PCL's packed 0x00RRGGBB.
  const std::string header =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\n"
      "SIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH " +
      std::to_string(cloud.width) + "\nHEIGHT " + std::to_string(cloud.height) +
      "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(cloud.size()) + "\nDATA binary\n";
  std::vector<char> out;
  out.reserve(header.size() + 16 * cloud.size());
  append(out, header.data(), header.size());
  for (const pcl::PointXYZRGB& p : cloud.points) {
    const float xyz[3] = {p.x, p.y, p.z};
    const std::uint32_t rgb = p.rgba & 0x00FFFFFFu;
    append(out, xyz, sizeof xyz);
    append(out, &rgb, sizeof rgb);
  }
  detail::writeBytesAtomic(path, out.data(), out.size(), "PCD file");
}

void writeCloudPly(const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud) {
  // An empty cloud (a scene that is all sky) gives a header-only file of the same layout.
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment msstereo\nelement vertex " +
      std::to_string(cloud.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nend_header\n";
  std::vector<char> out;
  out.reserve(header.size() + 15 * cloud.size());
  append(out, header.data(), header.size());
  for (const pcl::PointXYZRGB& p : cloud.points) {
    const float xyz[3] = {p.x, p.y, p.z};
    const std::uint8_t rgb[3] = {p.r, p.g, p.b};
    append(out, xyz, sizeof xyz);
    append(out, rgb, sizeof rgb);
  }
  detail::writeBytesAtomic(path, out.data(), out.size(), "PLY file");
}

}  // namespace msstereo
