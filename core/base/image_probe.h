#pragma once
// What an image file says about itself, read from its bytes before any decoder sees them: the
// format, the size and sample layout its header claims, and whether the file is whole. Decoders
// fill a truncated JPEG's missing part with grey and allocate whatever a header claims; callers
// compare the claim with what they expect and refuse before decoding (issue 28).

#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

#include "core/base/status.h"

namespace fringe::base {

struct ImageProbe {
  std::string format;       ///< "png", "jpeg", "tiff", "bmp", "pnm"
  int width = 0, height = 0;
  int channels = 0;         ///< samples per pixel
  int bytes_per_sample = 0; ///< 1 or 2 (more for formats a capture never uses)
  /// Bytes a decoder needs for the pixels (width x height x channels x bytes per sample).
  uint64_t DecodedBytes() const {
    return static_cast<uint64_t>(width) * static_cast<uint64_t>(height) * static_cast<uint64_t>(channels) *
           static_cast<uint64_t>(bytes_per_sample);
  }
};

/// Reads the header of the image file `bytes` (named `path` in messages) and checks that the file
/// is whole: PNG chunks with their checksums up to IEND; JPEG segments and the entropy-coded data
/// up to the EOI marker; TIFF strips or tiles inside the file; BMP and PNM pixel data present.
/// kBadInput naming the file and what is wrong; kUnsupported for another format.
StatusOr<ImageProbe> ProbeImage(const std::string& path, const std::string& bytes);

/// Reads the image file `path` with OpenCV's `flags` (cv::IMREAD_*), checked first: a regular
/// file (never a FIFO or device, which would never end), whole (ProbeImage), and a header that
/// claims at most `max_bytes` decoded (default: a quarter of base::MemoryBudgetBytes). Errors
/// name the file.
StatusOr<cv::Mat> ReadImageFile(const std::string& path, int flags, uint64_t max_bytes = 0);

}  // namespace fringe::base
