// The one rule for control characters in the text files we read (YAML configs, scenes, camera
// infos, OpenCV calibrations): yaml-cpp and OpenCV would keep such a byte inside a value, so a
// name printed back would differ from the one loaded.
#pragma once

namespace msstereo {

/// A C0 control character other than tab, line feed and carriage return, or DEL.
inline bool isForbiddenControlByte(unsigned char c) {
  return (c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F;
}

}  // namespace msstereo
