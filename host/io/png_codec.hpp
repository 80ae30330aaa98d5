// PNG without OpenCV's imgcodecs (internal to msstereo::io): libpng decodes, libdeflate encodes.
// OpenCV's imgcodecs drags in GDAL and a hundred more libraries whose loading cost every `msstereo`
// start about 0.1 s; the PNGs we read and write on every frame no longer need it (opencv_codecs.hpp
// loads it for the other formats).
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "msstereo/io.hpp"

namespace msstereo::detail {

/// True when `data` (at least 8 bytes) starts with the PNG signature.
bool hasPngSignature(const std::uint8_t* data, std::size_t size);

/// The image of PNG bytes as cv::imread(..., IMREAD_UNCHANGED) decodes it: 8- or 16-bit (16-bit
/// samples in host order), gray 1 channel (1/2/4-bit gray scaled to 8), colour BGR, BGRA where
/// the file has alpha or a tRNS chunk for a colour or palette image, gray + alpha as BGRA.
/// Throws InputError "WHAT 'PATH': cannot decode image (REASON)" on bad or truncated data.
cv::Mat decodePng(const std::uint8_t* data, std::size_t size, const std::string& what,
                  const std::string& path);

/// PNG bytes of an 8- or 16-bit image with 1, 3 (BGR) or 4 (BGRA) channels, every row with
/// `filter` (see PngFilter), compressed with libdeflate's fastest level; the same pixels as
/// cv::imencode(".png", image) stores. Other types throw InputError naming `path`.
std::vector<std::uint8_t> encodePng(const cv::Mat& image, const std::string& what,
                                    const std::string& path, PngFilter filter = PngFilter::kUp);

}  // namespace msstereo::detail
