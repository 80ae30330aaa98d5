#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <string>

#include "io/atomic_file.hpp"
#include "msstereo/cloud.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

namespace {

// PCL reports failure through both return codes and exceptions depending on the code path; one
// InputError (after which the temporary is removed) covers both.
template <typename SaveFn>
void saveAtomically(const std::string& path, const char* what, SaveFn save) {
  detail::writeViaTemporary(path, [&](const std::string& tmp) {
    int rc = 0;
    std::string reason;
    try {
      rc = save(tmp);
    } catch (const pcl::PCLException& e) {
      rc = -1;
      reason = std::string(" (") + e.detailedMessage() + ")";
    }
    if (rc != 0) {
      throw InputError(std::string(what) + " '" + path + "': cannot write point cloud" + reason);
    }
  });
}

}  // namespace

void writeCloudPcd(const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud) {
  saveAtomically(path, "PCD file",
                 [&](const std::string& tmp) { return pcl::io::savePCDFileBinary(tmp, cloud); });
}

void writeCloudPly(const std::string& path, const pcl::PointCloud<pcl::PointXYZRGB>& cloud) {
  if (cloud.empty()) {
    // PCL's PLY writer refuses empty clouds, but a scene that is all sky legitimately has no
    // points; a header-only file with the same vertex layout keeps downstream tools working.
    static const std::string kEmptyPly =
        "ply\nformat binary_little_endian 1.0\ncomment msstereo: no points\nelement vertex 0\n"
        "property float x\nproperty float y\nproperty float z\nproperty uchar red\n"
        "property uchar green\nproperty uchar blue\nend_header\n";
    detail::writeBytesAtomic(path, kEmptyPly.data(), kEmptyPly.size(), "PLY file");
    return;
  }
  saveAtomically(path, "PLY file",
                 [&](const std::string& tmp) { return pcl::io::savePLYFileBinary(tmp, cloud); });
}

}  // namespace msstereo
