#pragma once
// Writing decode results: float TIFF maps (exact values) and false-colour PNG previews.

#include <string>

#include "core/base/status.h"
#include "core/decode/decoder.h"

namespace fringe::pipeline {

/// Writes into `dir` (created): wrapped_phase_{u,v}.tiff, absolute_phase_{u,v}.tiff,
/// projector_{u,v}.tiff, modulation.tiff, gamma.tiff, quality.tiff, texture.tiff, mask.png,
/// and a .png preview of each float map (8-bit, min–max scaled; invalid pixels black).
/// A spatially unwrapped direction adds regions_{u,v}.tiff (region index, NaN none) and
/// unwrap_failed_{u,v}.png; left relative, it writes relative_phase_{u,v}.tiff instead of the
/// absolute phase and no projector coordinate. Colour captures add colour_texture.png (BGR).
base::Status WriteDecodeMaps(const decode::DecodeResult& result, const std::string& dir);

/// 8-bit preview of a float map: values scaled from [lo, hi] (lo = hi: the map's finite min/max).
cv::Mat PreviewImage(const cv::Mat& map, double lo = 0, double hi = 0);

/// Writes an image atomically (format from the extension). Errors name the file.
base::Status WriteImageAtomically(const std::string& path, const cv::Mat& image);

}  // namespace fringe::pipeline
