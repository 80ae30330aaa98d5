// The cameras Aravis sees on its interfaces.
#include <arv.h>

#include "msstereo/acquisition.hpp"

namespace msstereo {

std::vector<CameraInfo> listCameras(bool include_fake) {
  // The fake interface is off by default in Aravis; it is switched on only when asked for, so
  // that `msstereo cameras` on a robot lists real cameras only.
  if (include_fake) arv_enable_interface("Fake");
  arv_update_device_list();
  std::vector<CameraInfo> cameras;
  const auto text = [](const char* s) { return std::string(s ? s : ""); };
  for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
    CameraInfo info{text(arv_get_device_id(i)),       text(arv_get_device_vendor(i)),
                    text(arv_get_device_model(i)),    text(arv_get_device_serial_nbr(i)),
                    text(arv_get_device_protocol(i)), text(arv_get_device_address(i))};
    if (!include_fake && info.protocol == "Fake") continue;
    cameras.push_back(info);
  }
  return cameras;
}

}  // namespace msstereo
