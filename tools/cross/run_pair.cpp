// msstereo_run_pair: one rectified RGB/NIR pair through the Pipeline, disparity written as PFM.
// tools/cross_test.sh builds it for x86-64 and for aarch64 from the same source and compares the
// two outputs.
//
//   msstereo_run_pair RGB.ppm NIR.pgm CONFIG.yaml OUT.pfm
//
// The core build has no imgcodecs (its arm64 package pulls in GDAL and the codecs), so the inputs
// are binary netpbm files (P6 colour, P5 gray, 8 bit), which the script makes from the PNGs with
// pngtopnm. The RGB is the left view. OpenCV runs sequentially: see sequential_test_main.cpp.
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/types.hpp"

namespace {

// Reads a binary 8-bit netpbm image: P6 (RGB, returned as BGR like cv::imread) or P5 (gray).
cv::Mat readNetpbm(const std::string& path, const char* magic) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw msstereo::InputError(path + ": cannot open");
  std::string m;
  int width = 0, height = 0, maxval = 0;
  in >> m >> width >> height >> maxval;
  if (!in || m != magic || width < 1 || height < 1 || maxval != 255)
    throw msstereo::InputError(path + ": not an 8-bit binary " + magic + " netpbm file");
  in.get();  // the one whitespace character before the pixels
  const int channels = m == "P6" ? 3 : 1;
  cv::Mat image(height, width, channels == 3 ? CV_8UC3 : CV_8UC1);
  in.read(reinterpret_cast<char*>(image.data),
          static_cast<std::streamsize>(image.total()) * channels);
  if (in.gcount() != static_cast<std::streamsize>(image.total()) * channels)
    throw msstereo::InputError(path + ": file ends inside the pixels");
  if (channels == 3) cv::cvtColor(image, image, cv::COLOR_RGB2BGR);
  return image;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: msstereo_run_pair RGB.ppm NIR.pgm CONFIG.yaml OUT.pfm\n";
    return 2;
  }
  try {
    cv::setNumThreads(0);
    const msstereo::Config config = msstereo::loadConfig(argv[3]);
    const cv::Mat rgb = readNetpbm(argv[1], "P6");
    const cv::Mat nir = readNetpbm(argv[2], "P5");
    const msstereo::PipelineResult r = msstereo::runPipeline(rgb, nir, config, true);
    msstereo::writePfm(argv[4], r.disparity);
    std::printf("%dx%d, max disparity %d, %d superpixels\n", r.disparity.cols, r.disparity.rows,
                config.max_disparity, r.superpixels);
    return 0;
  } catch (const msstereo::InputError& e) {
    std::cerr << "msstereo_run_pair: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "msstereo_run_pair: " << e.what() << "\n";
    return 1;
  }
}
