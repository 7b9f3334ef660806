#include "core/base/image_probe.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/base/atomic_file.h"
#include "core/base/memory.h"

namespace fringe::base {
namespace {

using Bytes = const unsigned char*;

uint32_t Crc32(Bytes data, size_t n, uint32_t crc = 0xffffffffu) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return crc;
}

uint32_t Be32(Bytes p) { return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]}; }
uint16_t Be16(Bytes p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
uint32_t Le32(Bytes p) { return (uint32_t{p[3]} << 24) | (uint32_t{p[2]} << 16) | (uint32_t{p[1]} << 8) | uint32_t{p[0]}; }
uint16_t Le16(Bytes p) { return static_cast<uint16_t>((p[1] << 8) | p[0]); }

Status SizeProblem(const std::string& path, const char* format, int64_t w, int64_t h) {
  if (w <= 0 || h <= 0 || w > 65535 || h > 65535)
    return Status::BadInput(path + ": " + format + " header claims " + std::to_string(w) + "x" + std::to_string(h) +
                            " pixels (1 to 65535 a side)");
  return Status::Ok();
}

StatusOr<ImageProbe> ProbePng(const std::string& path, Bytes b, size_t n) {
  ImageProbe p;
  p.format = "png";
  size_t at = 8;
  bool ihdr = false, data = false;
  while (at + 12 <= n) {
    const uint32_t length = Be32(b + at);
    if (length > n - at - 12)
      return Status::BadInput(path + ": truncated PNG (a chunk at byte " + std::to_string(at) + " runs past the end)");
    Bytes type = b + at + 4;
    const uint32_t crc = Be32(b + at + 8 + length);
    const std::string name(type, type + 4);
    if ((Crc32(type, 4 + length) ^ 0xffffffffu) != crc)
      return Status::BadInput(path + ": damaged PNG (checksum error in the chunk at byte " + std::to_string(at) + ")");
    if (!ihdr) {
      if (name != "IHDR" || length != 13) return Status::BadInput(path + ": malformed PNG (no IHDR chunk first)");
      p.width = static_cast<int>(std::min<uint32_t>(Be32(type + 4), 1u << 30));
      p.height = static_cast<int>(std::min<uint32_t>(Be32(type + 8), 1u << 30));
      FRINGE_RETURN_IF_ERROR(SizeProblem(path, "PNG", Be32(type + 4), Be32(type + 8)));
      const int depth = type[12], colour = type[13];
      static const int kChannels[] = {1, 0, 3, 3, 2, 0, 4};
      if (colour > 6 || kChannels[colour] == 0 || (depth != 1 && depth != 2 && depth != 4 && depth != 8 && depth != 16))
        return Status::BadInput(path + ": malformed PNG (bit depth " + std::to_string(depth) + ", colour type " +
                                std::to_string(colour) + ")");
      p.channels = kChannels[colour];
      p.bytes_per_sample = depth == 16 ? 2 : 1;
      ihdr = true;
    }
    data |= name == "IDAT";
    if (name == "IEND") {
      if (!data) return Status::BadInput(path + ": malformed PNG (no image data)");
      return p;
    }
    at += 12 + length;
  }
  return Status::BadInput(path + ": truncated PNG (it ends before its IEND chunk)");
}

StatusOr<ImageProbe> ProbeJpeg(const std::string& path, Bytes b, size_t n) {
  ImageProbe p;
  p.format = "jpeg";
  bool frame = false, scan = false;
  size_t i = 2;  // after SOI
  while (true) {
    if (i >= n) break;
    if (b[i] != 0xFF)
      return Status::BadInput(path + ": damaged JPEG (no marker at byte " + std::to_string(i) + ")");
    while (i < n && b[i] == 0xFF) ++i;  // fill bytes
    if (i >= n) break;
    const int m = b[i++];
    if (m == 0xD9) {  // EOI
      if (!frame || !scan) return Status::BadInput(path + ": malformed JPEG (it ends before any image data)");
      return p;
    }
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;  // markers without a length
    if (m == 0xD8 || m == 0x00) return Status::BadInput(path + ": damaged JPEG (a stray marker at byte " + std::to_string(i - 2) + ")");
    if (i + 2 > n) break;
    const size_t length = Be16(b + i);
    if (length < 2) return Status::BadInput(path + ": damaged JPEG (a segment of length " + std::to_string(length) + ")");
    if (length > n - i) break;
    const bool sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (sof) {
      if (length < 8) return Status::BadInput(path + ": damaged JPEG (a frame header of " + std::to_string(length) + " bytes)");
      const int precision = b[i + 2];
      const int h = Be16(b + i + 3), w = Be16(b + i + 5);
      if (h == 0) return Status::Unsupported(path + ": JPEG whose height follows the image data (DNL marker)");
      FRINGE_RETURN_IF_ERROR(SizeProblem(path, "JPEG", w, h));
      p.width = w;
      p.height = h;
      p.channels = b[i + 7];
      if (p.channels < 1 || p.channels > 4)
        return Status::BadInput(path + ": damaged JPEG (" + std::to_string(p.channels) + " components)");
      p.bytes_per_sample = precision > 8 ? 2 : 1;
      frame = true;
    }
    i += length;
    if (m == 0xDA) {  // SOS: entropy-coded data up to the next marker that is not a restart
      if (!frame) return Status::BadInput(path + ": malformed JPEG (image data before the frame header)");
      scan = true;
      while (i + 1 < n) {
        if (b[i] == 0xFF) {
          const int x = b[i + 1];
          if (x == 0x00 || (x >= 0xD0 && x <= 0xD7) || x == 0xFF) {
            i += x == 0xFF ? 1 : 2;
            continue;
          }
          break;  // a marker: the outer loop reads it
        }
        ++i;
      }
      if (i + 1 >= n) break;
    }
  }
  return Status::BadInput(path + ": truncated JPEG (it ends before its end-of-image marker" +
                          std::string(scan ? ", inside the image data)" : ")"));
}

StatusOr<ImageProbe> ProbeTiff(const std::string& path, Bytes b, size_t n) {
  ImageProbe p;
  p.format = "tiff";
  const bool le = b[0] == 'I';
  auto u16 = [&](size_t at) { return le ? Le16(b + at) : Be16(b + at); };
  auto u32 = [&](size_t at) { return le ? Le32(b + at) : Be32(b + at); };
  const size_t ifd = u32(4);
  if (ifd < 8 || ifd > n - 2) return Status::BadInput(path + ": truncated TIFF (its first directory lies past the end)");
  const size_t entries = u16(ifd);
  if (entries == 0 || entries > (n - ifd - 2) / 12)
    return Status::BadInput(path + ": truncated TIFF (its directory of " + std::to_string(entries) + " entries runs past the end)");
  uint32_t width = 0, height = 0, spp = 1, bits = 1, compression = 1;
  std::vector<uint64_t> offsets, counts;
  // Values of an entry: SHORT or LONG, inline when they fit 4 bytes; their count from the file is
  // checked against the file's size before anything is kept for it.
  auto values = [&](size_t e, std::vector<uint64_t>* out) -> Status {
    const int type = u16(e + 2);
    const uint64_t count = u32(e + 4);
    const int size = type == 3 ? 2 : type == 4 ? 4 : 0;
    if (size == 0) return Status::BadInput(path + ": damaged TIFF (tag " + std::to_string(u16(e)) + " of type " + std::to_string(type) + ")");
    if (count == 0 || count > n / size) return Status::BadInput(path + ": truncated TIFF (tag " + std::to_string(u16(e)) + " claims " + std::to_string(count) + " values)");
    const uint64_t at = count * size <= 4 ? e + 8 : u32(e + 8);
    if (at + count * size > n) return Status::BadInput(path + ": truncated TIFF (tag " + std::to_string(u16(e)) + "'s values lie past the end)");
    out->clear();
    for (uint64_t k = 0; k < count; ++k) out->push_back(size == 2 ? u16(at + k * 2) : u32(at + k * 4));
    return Status::Ok();
  };
  std::vector<uint64_t> v;
  for (size_t k = 0; k < entries; ++k) {
    const size_t e = ifd + 2 + 12 * k;
    switch (u16(e)) {
      case 256: FRINGE_RETURN_IF_ERROR(values(e, &v)); width = static_cast<uint32_t>(v[0]); break;
      case 257: FRINGE_RETURN_IF_ERROR(values(e, &v)); height = static_cast<uint32_t>(v[0]); break;
      case 258: FRINGE_RETURN_IF_ERROR(values(e, &v)); bits = static_cast<uint32_t>(v[0]); break;
      case 259: FRINGE_RETURN_IF_ERROR(values(e, &v)); compression = static_cast<uint32_t>(v[0]); break;
      case 277: FRINGE_RETURN_IF_ERROR(values(e, &v)); spp = static_cast<uint32_t>(v[0]); break;
      case 273: case 324: FRINGE_RETURN_IF_ERROR(values(e, &offsets)); break;
      case 279: case 325: FRINGE_RETURN_IF_ERROR(values(e, &counts)); break;
      default: break;
    }
  }
  FRINGE_RETURN_IF_ERROR(SizeProblem(path, "TIFF", width, height));
  if (spp < 1 || spp > 4 || bits < 1 || bits > 32)
    return Status::BadInput(path + ": damaged TIFF (" + std::to_string(spp) + " samples of " + std::to_string(bits) + " bits)");
  if (offsets.empty() || offsets.size() != counts.size())
    return Status::BadInput(path + ": damaged TIFF (" + std::to_string(offsets.size()) + " strips or tiles but " +
                            std::to_string(counts.size()) + " byte counts)");
  uint64_t total = 0;
  for (size_t k = 0; k < offsets.size(); ++k) {
    if (offsets[k] > n || counts[k] > n - offsets[k])
      return Status::BadInput(path + ": truncated TIFF (strip or tile " + std::to_string(k) + " runs past the end)");
    total += counts[k];
  }
  p.width = static_cast<int>(width);
  p.height = static_cast<int>(height);
  p.channels = static_cast<int>(spp);
  p.bytes_per_sample = static_cast<int>((bits + 7) / 8);
  if (compression == 1 && total < uint64_t{width} * height * spp * bits / 8)
    return Status::BadInput(path + ": truncated TIFF (" + std::to_string(total) + " bytes of pixels for " +
                            std::to_string(width) + "x" + std::to_string(height) + ")");
  return p;
}

StatusOr<ImageProbe> ProbeBmp(const std::string& path, Bytes b, size_t n) {
  ImageProbe p;
  p.format = "bmp";
  if (n < 26) return Status::BadInput(path + ": truncated BMP (its header is cut)");
  const uint32_t offset = Le32(b + 10), header = Le32(b + 14);
  int64_t w = 0, h = 0;
  int bpp = 0;
  uint32_t compression = 0;
  if (header == 12) {
    w = Le16(b + 18), h = Le16(b + 20), bpp = Le16(b + 24);
  } else {
    if (header < 40 || n < 34) return Status::BadInput(path + ": truncated BMP (its header is cut)");
    w = static_cast<int32_t>(Le32(b + 18));
    h = static_cast<int32_t>(Le32(b + 22));
    bpp = Le16(b + 28);
    compression = Le32(b + 30);
  }
  if (h < 0) h = -h;  // top-down rows
  FRINGE_RETURN_IF_ERROR(SizeProblem(path, "BMP", w, h));
  if (bpp != 1 && bpp != 4 && bpp != 8 && bpp != 16 && bpp != 24 && bpp != 32)
    return Status::BadInput(path + ": damaged BMP (" + std::to_string(bpp) + " bits a pixel)");
  if (offset >= n) return Status::BadInput(path + ": truncated BMP (its pixels lie past the end)");
  if (compression == 0 || compression == 3) {
    const uint64_t stride = (static_cast<uint64_t>(w) * bpp + 31) / 32 * 4;
    if (stride * static_cast<uint64_t>(h) > n - offset)
      return Status::BadInput(path + ": truncated BMP (" + std::to_string(n - offset) + " bytes of pixels for " +
                              std::to_string(w) + "x" + std::to_string(h) + " at " + std::to_string(bpp) + " bits)");
  }
  p.width = static_cast<int>(w);
  p.height = static_cast<int>(h);
  p.channels = bpp == 32 ? 4 : 3;  // palettes decode to colour
  p.bytes_per_sample = 1;
  return p;
}

StatusOr<ImageProbe> ProbePnm(const std::string& path, Bytes b, size_t n) {
  ImageProbe p;
  p.format = "pnm";
  const char kind = static_cast<char>(b[1]);
  size_t i = 2;
  auto number = [&](int64_t* out) -> bool {
    while (i < n) {
      if (b[i] == '#') {
        while (i < n && b[i] != '\n') ++i;
      } else if (std::isspace(b[i])) {
        ++i;
      } else {
        break;
      }
    }
    if (i >= n || !std::isdigit(b[i])) return false;
    int64_t v = 0;
    while (i < n && std::isdigit(b[i]) && v < (int64_t{1} << 40)) v = v * 10 + (b[i++] - '0');
    *out = v;
    return true;
  };
  int64_t w = 0, h = 0, maxval = 1;
  const bool bitmap = kind == '1' || kind == '4';
  if (!number(&w) || !number(&h) || (!bitmap && !number(&maxval)))
    return Status::BadInput(path + ": truncated PNM (its header is cut)");
  FRINGE_RETURN_IF_ERROR(SizeProblem(path, "PNM", w, h));
  if (maxval < 1 || maxval > 65535) return Status::BadInput(path + ": damaged PNM (maximum value " + std::to_string(maxval) + ")");
  p.width = static_cast<int>(w);
  p.height = static_cast<int>(h);
  p.channels = kind == '3' || kind == '6' ? 3 : 1;
  p.bytes_per_sample = maxval > 255 ? 2 : 1;
  const uint64_t need = kind == '4' ? (static_cast<uint64_t>(w) + 7) / 8 * h
                        : kind == '5' || kind == '6' ? static_cast<uint64_t>(w) * h * p.channels * p.bytes_per_sample
                                                     : 0;  // ASCII: decoded as read
  if (need > 0 && (i + 1 > n || need > n - i - 1))
    return Status::BadInput(path + ": truncated PNM (" + std::to_string(n > i + 1 ? n - i - 1 : 0) + " bytes of pixels for " +
                            std::to_string(w) + "x" + std::to_string(h) + ")");
  return p;
}

}  // namespace

StatusOr<ImageProbe> ProbeImage(const std::string& path, const std::string& bytes) {
  const auto* b = reinterpret_cast<Bytes>(bytes.data());
  const size_t n = bytes.size();
  if (n >= 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n", 8) == 0) return ProbePng(path, b, n);
  if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return ProbeJpeg(path, b, n);
  if (n >= 8 && (bytes.compare(0, 4, "II*\0", 4) == 0 || bytes.compare(0, 4, "MM\0*", 4) == 0)) return ProbeTiff(path, b, n);
  if (n >= 2 && b[0] == 'B' && b[1] == 'M') return ProbeBmp(path, b, n);
  if (n >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6' && std::isspace(b[2])) return ProbePnm(path, b, n);
  if (n == 0) return Status::BadInput(path + ": empty file, not an image");
  return Status::Unsupported(path + ": not an image (not a PNG, JPEG, TIFF, BMP or PNM file)");
}

StatusOr<cv::Mat> ReadImageFile(const std::string& path, int flags, uint64_t max_bytes) {
  if (max_bytes == 0) max_bytes = std::min<uint64_t>(uint64_t{1} << 30, MemoryBudgetBytes() / 4);
  auto bytes = ReadTextFile(path, size_t{1} << 30);
  if (!bytes.ok()) return bytes.status();
  auto probe = ProbeImage(path, *bytes);
  if (!probe.ok()) return Status::BadInput(probe.status().message());
  if (probe->DecodedBytes() > max_bytes)
    return Status::BadInput(path + ": its header claims " + std::to_string(probe->width) + "x" + std::to_string(probe->height) +
                            " pixels (" + std::to_string(probe->DecodedBytes() >> 20) + " MiB decoded), more than the " +
                            std::to_string(max_bytes >> 20) + " MiB an image may take; not decoded");
  cv::Mat m;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes->size()), CV_8U, bytes->data());
    m = cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {
    return Status::BadInput(path + ": cannot read image: " + e.what());
  }
  if (m.empty()) return Status::BadInput(path + ": cannot read image (damaged?)");
  return m;
}

}  // namespace fringe::base
