// The texts OpenCV's FileStorage reader is known to mishandle, refused before it sees them.
// Internal to msstereo_calib.
#pragma once

#include <string>

namespace msstereo::calib {

/// Throws InputError (message starting with `where`) unless `text` is one that OpenCV 4.6's
/// FileStorage can parse or reject without ending or hanging the process. Each rule comes from a
/// fuzzing finding:
/// - only UTF-8 text without control characters other than tab and line breaks (binary bytes
///   made the parser call std::terminate);
/// - no line whose key is empty (its first non-blank character a ':'; std::terminate);
/// - in YAML, one document whose top-level map starts in the first column, with at most one
///   `---` line (alone) before it and no `---` or `...` line after it. A document that ends
///   before the file does (an indented or flow-style top level, a second marker) sends OpenCV's
///   document loop into an endless loop when the next line starts with a '-'.
/// Files starting with '{' (JSON) or "<?xml" (XML), as OpenCV tells them apart, get the first two.
void refuseTextOpenCvMishandles(const std::string& text, const std::string& where);

}  // namespace msstereo::calib
