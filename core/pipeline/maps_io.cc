#include "core/pipeline/maps_io.h"

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/base/atomic_file.h"

namespace fringe::pipeline {
namespace fs = std::filesystem;
using base::Status;

Status WriteImageAtomically(const std::string& path, const cv::Mat& image) {
  // Encoded in memory, then written with every write checked: imwrite does not report a full disk.
  std::vector<uchar> bytes;
  std::string ext = base::LowerExtension(path);
  if (ext.empty()) ext = "png";
  try {
    if (!cv::imencode("." + ext, image, bytes)) return Status::IoError(path + ": cannot encode the image as " + ext);
  } catch (const cv::Exception& e) {
    return Status::IoError(path + ": cannot encode the image: " + e.err);
  }
  return base::WriteTextFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

cv::Mat PreviewImage(const cv::Mat& map, double lo, double hi) {
  if (lo == hi) {
    lo = 1e300;
    hi = -1e300;
    for (int y = 0; y < map.rows; ++y) {
      const float* p = map.ptr<float>(y);
      for (int x = 0; x < map.cols; ++x) {
        if (!std::isfinite(p[x])) continue;
        lo = std::min(lo, static_cast<double>(p[x]));
        hi = std::max(hi, static_cast<double>(p[x]));
      }
    }
    if (!(hi > lo)) hi = lo + 1;
  }
  cv::Mat out(map.size(), CV_8U);
  const double s = 255.0 / (hi - lo);
  for (int y = 0; y < map.rows; ++y) {
    const float* p = map.ptr<float>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < map.cols; ++x)
      o[x] = std::isfinite(p[x]) ? cv::saturate_cast<uint8_t>((p[x] - lo) * s) : 0;
  }
  return out;
}

Status WriteDecodeMaps(const decode::DecodeResult& r, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create folder: " + ec.message());
  // The maps as one set: written beside their targets, renamed only when all are written (a full
  // disk leaves the previous maps as they were, never some new and some old).
  base::AtomicFileSet set;
  auto image = [&](const std::string& path, const cv::Mat& m) -> Status {
    std::vector<uchar> bytes;
    try {
      if (!cv::imencode("." + base::LowerExtension(path), m, bytes)) return Status::IoError(path + ": cannot encode the image");
    } catch (const cv::Exception& e) {
      return Status::IoError(path + ": cannot encode the image: " + e.err);
    }
    return set.AddText(path, std::string(bytes.begin(), bytes.end()));
  };
  auto write = [&](const std::string& name, const cv::Mat& m, bool preview, double lo = 0,
                   double hi = 0) -> Status {
    if (m.empty()) return Status::Ok();
    FRINGE_RETURN_IF_ERROR(image((fs::path(dir) / (name + ".tiff")).string(), m));
    if (preview) {
      cv::Mat p = PreviewImage(m, lo, hi);
      cv::Mat colour;
      cv::applyColorMap(p, colour, cv::COLORMAP_TURBO);
      for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x < m.cols; ++x)
          if (!std::isfinite(m.at<float>(y, x))) colour.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, 0);
      FRINGE_RETURN_IF_ERROR(image((fs::path(dir) / (name + ".png")).string(), colour));
    }
    return Status::Ok();
  };
  for (const auto* d : {&r.vertical, &r.horizontal}) {
    if (!d->present) continue;
    const std::string s = d == &r.vertical ? "_u" : "_v";
    if (d->wrapped.empty()) {
      // A Gray code alone: the projector coordinate, and the confident bits per pixel (the
      // decode-quality map: 0 = black, every bit confident = white).
      FRINGE_RETURN_IF_ERROR(write("projector" + s, d->coordinate, true));
      if (!d->confident_bits.empty() && d->gray.bits > 0) {
        cv::Mat q;
        d->confident_bits.convertTo(q, CV_32F);
        FRINGE_RETURN_IF_ERROR(write("confident_bits" + s, q, true, 0, d->gray.bits));
      }
      continue;
    }
    FRINGE_RETURN_IF_ERROR(write("wrapped_phase" + s, d->wrapped, true, 0, 2 * M_PI));
    if (d->relative) {
      // Spatially unwrapped without a reference: each region is off by its own 2π·k, so there is
      // no absolute phase and no projector coordinate to write.
      FRINGE_RETURN_IF_ERROR(write("relative_phase" + s, d->absolute, true));
    } else {
      FRINGE_RETURN_IF_ERROR(write("absolute_phase" + s, d->absolute, true));
      FRINGE_RETURN_IF_ERROR(write("projector" + s, d->coordinate, true));
    }
    if (!d->regions.empty()) {
      cv::Mat regions;
      d->regions.convertTo(regions, CV_32F);
      regions.setTo(NAN, d->regions < 0);
      FRINGE_RETURN_IF_ERROR(write("regions" + s, regions, true));
      if (!d->unwrap_failed.empty())
        FRINGE_RETURN_IF_ERROR(image((fs::path(dir) / ("unwrap_failed" + s + ".png")).string(),
                                                    d->unwrap_failed));
    }
  }
  const decode::DirectionMaps& m = r.vertical.present ? r.vertical : r.horizontal;
  FRINGE_RETURN_IF_ERROR(write("modulation", m.modulation, true));
  FRINGE_RETURN_IF_ERROR(write("gamma", r.gamma, true, 0, 1));
  FRINGE_RETURN_IF_ERROR(write("quality", r.quality, true, 0, 1));
  cv::Mat tex8;
  r.texture.convertTo(tex8, CV_8U, 255.0 / r.full_scale);
  FRINGE_RETURN_IF_ERROR(write("texture", r.texture, false));
  FRINGE_RETURN_IF_ERROR(image((fs::path(dir) / "texture.png").string(), tex8));
  if (!r.colour_texture.empty()) {
    cv::Mat colour8;
    r.colour_texture.convertTo(colour8, CV_8UC3, 255.0 / r.full_scale);
    FRINGE_RETURN_IF_ERROR(image((fs::path(dir) / "colour_texture.png").string(), colour8));
  }
  FRINGE_RETURN_IF_ERROR(image((fs::path(dir) / "mask.png").string(), r.mask));
  return set.Commit();
}

}  // namespace fringe::pipeline
