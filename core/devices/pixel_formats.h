#pragma once
// Camera pixel formats to OpenCV images, independent of any camera library (tested headless).
// Everything deeper than 8 bits becomes CV_16UC1 scaled to the full 16-bit range, so a 12-bit
// camera and a 16-bit one give comparable levels downstream.

#include <opencv2/core.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/base/status.h"

namespace fringe::devices {

enum class PixelLayout {
  kMono8,
  kMono10,        ///< 10 bits in 16-bit little-endian words
  kMono12,        ///< 12 bits in 16-bit little-endian words
  kMono16,
  kMono12Packed,  ///< GigE Vision: 2 pixels in 3 bytes, byte 1 holds both low nibbles
  kMono12p,       ///< PFNC: 2 pixels in 3 bytes, LSB first
  kBgr8,          ///< 3 bytes per pixel (converted to grey)
  kRgb8,
};

/// The layout for a GenICam / PFNC name ("Mono12Packed"); kBadInput for anything else.
base::StatusOr<PixelLayout> PixelLayoutFromName(const std::string& name);
/// Bytes one frame of `width`×`height` needs in `layout`.
size_t PixelBytes(PixelLayout layout, int width, int height);

/// Converts `size` bytes at `data` into a CV_8UC1 or CV_16UC1 image (a copy). Fails naming the
/// sizes when the buffer is shorter than the frame needs.
base::StatusOr<cv::Mat> ToImage(const uint8_t* data, size_t size, int width, int height, PixelLayout layout);

/// A camera frame as the pipeline wants it: one grey channel, 8 or 16 bits (colour frames from
/// webcams are converted to grey).
cv::Mat ToGrey(const cv::Mat& frame);

}  // namespace fringe::devices
