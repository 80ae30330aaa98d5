// Pre-checks for OpenCV's FileStorage reader; every rule was found by fuzz_calibration.
#include "calib/opencv_safe_text.hpp"

#include <algorithm>
#include <cstddef>
#include <string>

#include "common/control_bytes.hpp"
#include "msstereo/types.hpp"

namespace msstereo::calib {
namespace {

void refuseNonText(const std::string& text, const std::string& where) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    int follow = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    bool ok = follow >= 0 && !isForbiddenControlByte(c);
    for (int k = 1; ok && k <= follow; ++k)
      ok = i + k < text.size() && (static_cast<unsigned char>(text[i + k]) >> 6) == 2;
    if (!ok)
      throw InputError(where + " is not a text file (byte " + std::to_string(c) + " at offset " +
                       std::to_string(i) + ")");
    i += static_cast<std::size_t>(std::max(0, follow));
  }
}

bool startsWith(const std::string& s, std::size_t at, const char* prefix) {
  return s.compare(at, std::char_traits<char>::length(prefix), prefix) == 0;
}

// Whether the rest of a line from `at` is blank or a comment.
bool restIsEmpty(const std::string& line, std::size_t at) {
  const std::size_t k = line.find_first_not_of(" \t\r", at);
  return k == std::string::npos || line[k] == '#';
}

// The line rules: empty keys in any format, the document structure in YAML only. OpenCV counts
// columns after a UTF-8 byte-order mark, which it skips, so the lines start at `start` (after it).
void refuseLinesOpenCvMishandles(const std::string& text, std::size_t start, bool yaml,
                                 const std::string& where) {
  bool content = false;  // whether the top-level map has started
  bool marker = false;   // whether the one "---" line was seen
  std::size_t line_no = 0;
  for (std::size_t begin = start; begin < text.size();) {
    ++line_no;
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    const std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    auto at = [&] { return where + " line " + std::to_string(line_no); };
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (line[first] == ':') throw InputError(at() + ": a key is empty");
    if (!yaml) continue;
    const bool is_marker = startsWith(line, first, "---") || startsWith(line, first, "...");
    if (content) {
      if (is_marker)
        throw InputError(at() +
                         ": a document marker ('---' or '...') after the entries; a "
                         "calibration is one YAML document");
      continue;
    }
    if (line[first] == '%') continue;  // a directive such as %YAML:1.0
    if (is_marker) {
      if (marker || line[first] == '.' || !restIsEmpty(line, first + 3))
        throw InputError(at() + ": only one '---' line, alone, may come before the entries");
      marker = true;
      continue;
    }
    if (first != 0)
      throw InputError(at() + ": the first entry is indented; top-level entries start in column 1");
    if (line[first] == '-' || line[first] == '{' || line[first] == '[')
      throw InputError(at() + ": the top level is not a block of 'name: value' entries");
    content = true;
  }
}

}  // namespace

void refuseTextOpenCvMishandles(const std::string& text, const std::string& where) {
  refuseNonText(text, where);
  const std::string bom = "\xEF\xBB\xBF";
  const std::size_t start = startsWith(text, 0, bom.c_str()) ? bom.size() : 0;
  const bool yaml = !startsWith(text, start, "{") && !startsWith(text, start, "<?xml");
  refuseLinesOpenCvMishandles(text, start, yaml, where);
}

}  // namespace msstereo::calib
