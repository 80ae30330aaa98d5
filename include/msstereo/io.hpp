// Image and disparity file formats. Every writer is atomic: it writes to a temporary name in the
// target folder and renames it into place, so a crash never leaves a partial file under the final
// name. Readers throw InputError naming the file and what is wrong.
#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace msstereo {

/// Reads a PFM file (grayscale "Pf" only) into CV_32FC1, top row first. Infinite values (the
/// Middlebury "unknown") become NaN. Handles both byte orders. Reads regular files only and no
/// more bytes than the header announces; errors name `what` and the file.
cv::Mat readPfm(const std::string& path, const std::string& what = "disparity file");

/// Writes CV_32FC1 as little-endian grayscale PFM; NaN is written as +inf (Middlebury convention).
void writePfm(const std::string& path, const cv::Mat& disparity);

/// Writes a KITTI-style 16-bit PNG: value = round(d * 256), 0 = invalid (NaN, negative, or too
/// large for 16 bits).
void writeDisparity16(const std::string& path, const cv::Mat& disparity);

/// Reads a KITTI-style 16-bit PNG back to CV_32FC1 (value / 256, 0 -> NaN).
cv::Mat readDisparity16(const std::string& path);

/// Writes a CV_32FC1 image as an uncompressed float32 TIFF (NaN preserved).
void writeFloatTiff(const std::string& path, const cv::Mat& image);

/// The row filter of a PNG (each row stored as its difference from a prediction, which deflate
/// then compresses). Measured with libdeflate's fastest level on our 1280x1024 pictures (README,
/// "What a streaming frame's files cost"): Up is smaller and faster than Sub (OpenCV's choice)
/// on photos, overlays and the 16-bit disparity; None is best for pictures of a few flat colours
/// (class maps, colour-mapped disparity, confidence), where deflate's matches find the repeated
/// colours themselves: 20-45 % less time and 7-21 % smaller files than Sub there.
/// The values are PNG's own filter type codes, the byte that starts each row in the file.
enum class PngFilter : std::uint8_t { kNone = 0, kSub = 1, kUp = 2 };

/// Writes any image OpenCV can encode (PNG, TIFF, ...) atomically; a PNG with PngFilter::kUp.
void writeImageAtomic(const std::string& path, const cv::Mat& image);
/// The same with the PNG row filter chosen (`filter` is unused for other formats).
void writeImageAtomic(const std::string& path, const cv::Mat& image, PngFilter filter);

/// Writes a text file atomically.
void writeTextAtomic(const std::string& path, const std::string& text);

/// Reads an image with cv::IMREAD_UNCHANGED; throws InputError when the file is missing,
/// unreadable or not an image (message names the file and the problem).
cv::Mat readImageChecked(const std::string& path, const std::string& what);

/// Throws InputError "WHAT 'PATH': ..." unless `path` is an existing regular file (after
/// following links): a FIFO, a device or a folder would block, never end, or is a mistake.
void requireRegularFile(const std::string& path, const std::string& what);

/// The whole content of a regular file of at most `max_bytes` bytes (InputError otherwise).
std::string readRegularFile(const std::string& path, const std::string& what,
                            std::uintmax_t max_bytes);

/// One file of a set written by writeFileSet: its name inside the folder and the function that
/// writes it to the path it is given.
struct FileWriter {
  std::string name;
  std::function<void(const std::string& path)> write;
};

/// Writes `files` into `dir` (created if missing) all at once or not at all: into a hidden
/// staging folder first, then moved into place, each earlier file of the same name set aside and
/// restored if anything fails. Files of `stale_names` left from an earlier run are removed when
/// this set does not write them (a success never leaves a mix of two runs); a failure leaves
/// `dir` exactly as it was (removed if this call created it). Other files are never touched.
void writeFileSet(const std::string& dir, const std::vector<FileWriter>& files,
                  const std::vector<std::string>& stale_names = {});

/// A temporary path next to `final_path` (same folder, unique name) for atomic writes.
std::string temporaryPathFor(const std::string& final_path);

/// Renames `tmp` onto `final_path` (same file system), throwing on failure.
void commitFile(const std::string& tmp, const std::string& final_path);

}  // namespace msstereo
