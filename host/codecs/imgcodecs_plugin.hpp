// The entry points of libmsstereo_imgcodecs, the plugin that holds OpenCV's imgcodecs for the
// image formats msstereo does not decode itself (TIFF, JPEG, PNM, ...). msstereo::io loads it on
// first use (io/opencv_codecs.cpp), so a program that only reads and writes PNG never loads
// imgcodecs and the hundred libraries behind it. C names, so dlsym finds them unmangled.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

extern "C" {

/// cv::imread(path, IMREAD_UNCHANGED) into *out: 1 when decoded, 0 when OpenCV cannot decode it
/// (an exception from a decoder counts as that).
int msstereo_imgcodecs_read(const char* path, cv::Mat* out);

/// cv::imencode(ext, *image, params[0..n_params)) into *out: 1 when encoded, 0 otherwise with
/// OpenCV's reason (if any) in error[0..error_size).
int msstereo_imgcodecs_encode(const char* ext, const cv::Mat* image, const int* params,
                              int n_params, std::vector<unsigned char>* out, char* error,
                              int error_size);

typedef int (*MsstereoImgcodecsRead)(const char*, cv::Mat*);
typedef int (*MsstereoImgcodecsEncode)(const char*, const cv::Mat*, const int*, int,
                                       std::vector<unsigned char>*, char*, int);
}
