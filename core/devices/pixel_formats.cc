#include "core/devices/pixel_formats.h"

#include <opencv2/imgproc.hpp>

namespace fringe::devices {
using base::Status;

base::StatusOr<PixelLayout> PixelLayoutFromName(const std::string& n) {
  if (n == "Mono8") return PixelLayout::kMono8;
  if (n == "Mono10") return PixelLayout::kMono10;
  if (n == "Mono12") return PixelLayout::kMono12;
  if (n == "Mono16") return PixelLayout::kMono16;
  if (n == "Mono12Packed") return PixelLayout::kMono12Packed;
  if (n == "Mono12p") return PixelLayout::kMono12p;
  if (n == "BGR8" || n == "BGR8Packed") return PixelLayout::kBgr8;
  if (n == "RGB8" || n == "RGB8Packed") return PixelLayout::kRgb8;
  return Status::BadInput("pixel format '" + n +
                          "' is not supported (Mono8, Mono10, Mono12, Mono12Packed, Mono12p, Mono16, RGB8, BGR8)");
}

size_t PixelBytes(PixelLayout layout, int width, int height) {
  const size_t n = static_cast<size_t>(std::max(0, width)) * static_cast<size_t>(std::max(0, height));
  switch (layout) {
    case PixelLayout::kMono8: return n;
    case PixelLayout::kMono10:
    case PixelLayout::kMono12:
    case PixelLayout::kMono16: return 2 * n;
    case PixelLayout::kMono12Packed:
    case PixelLayout::kMono12p: return (3 * n + 1) / 2;
    case PixelLayout::kBgr8:
    case PixelLayout::kRgb8: return 3 * n;
  }
  return n;
}

base::StatusOr<cv::Mat> ToImage(const uint8_t* data, size_t size, int width, int height, PixelLayout layout) {
  if (width <= 0 || height <= 0 || width > 65536 || height > 65536)
    return Status::BadInput("frame size " + std::to_string(width) + "x" + std::to_string(height) + " is not valid");
  const size_t need = PixelBytes(layout, width, height);
  if (!data || size < need)
    return Status::BadInput("frame buffer has " + std::to_string(size) + " bytes, a " + std::to_string(width) + "x" +
                            std::to_string(height) + " frame needs " + std::to_string(need));
  switch (layout) {
    case PixelLayout::kMono8: return cv::Mat(height, width, CV_8UC1, const_cast<uint8_t*>(data)).clone();
    case PixelLayout::kMono10:
    case PixelLayout::kMono12:
    case PixelLayout::kMono16: {
      const int shift = layout == PixelLayout::kMono10 ? 6 : layout == PixelLayout::kMono12 ? 4 : 0;
      cv::Mat out(height, width, CV_16UC1);
      for (int y = 0; y < height; ++y) {
        const uint8_t* src = data + static_cast<size_t>(y) * width * 2;
        auto* dst = out.ptr<uint16_t>(y);
        for (int x = 0; x < width; ++x) {
          const uint32_t v = src[2 * x] | (static_cast<uint32_t>(src[2 * x + 1]) << 8);
          dst[x] = static_cast<uint16_t>(std::min<uint32_t>(65535, v << shift));
        }
      }
      return out;
    }
    case PixelLayout::kMono12Packed:
    case PixelLayout::kMono12p: {
      cv::Mat out(height, width, CV_16UC1);
      const size_t n = static_cast<size_t>(width) * height;
      auto* dst = reinterpret_cast<uint16_t*>(out.data);
      for (size_t i = 0; i < n; ++i) {
        const uint8_t* b = data + (i / 2) * 3;
        uint32_t v;
        if (layout == PixelLayout::kMono12Packed) {
          // byte0 = p0[11:4], byte1 = p1[3:0]<<4 | p0[3:0], byte2 = p1[11:4]
          v = (i % 2 == 0) ? (static_cast<uint32_t>(b[0]) << 4) | (b[1] & 0x0F)
                           : (static_cast<uint32_t>(b[2]) << 4) | (b[1] >> 4);
        } else {
          // byte0 = p0[7:0], byte1 = p1[3:0]<<4 | p0[11:8], byte2 = p1[11:4]
          v = (i % 2 == 0) ? b[0] | (static_cast<uint32_t>(b[1] & 0x0F) << 8)
                           : (b[1] >> 4) | (static_cast<uint32_t>(b[2]) << 4);
        }
        dst[i] = static_cast<uint16_t>(v << 4);
      }
      return out;
    }
    case PixelLayout::kBgr8:
    case PixelLayout::kRgb8: {
      cv::Mat colour(height, width, CV_8UC3, const_cast<uint8_t*>(data));
      cv::Mat grey;
      cv::cvtColor(colour, grey, layout == PixelLayout::kBgr8 ? cv::COLOR_BGR2GRAY : cv::COLOR_RGB2GRAY);
      return grey;
    }
  }
  return Status::BadInput("unknown pixel layout");
}

cv::Mat ToGrey(const cv::Mat& frame) {
  if (frame.empty()) return frame;
  cv::Mat grey;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4) cv::cvtColor(frame, grey, cv::COLOR_BGRA2GRAY);
  else grey = frame;
  if (grey.depth() != CV_8U && grey.depth() != CV_16U) {
    cv::Mat g16;
    grey.convertTo(g16, CV_16U);
    grey = g16;
  }
  return grey;
}

}  // namespace fringe::devices
