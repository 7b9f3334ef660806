// Capture files are read header first (issue 28): a file that is not whole is refused by name in
// every format a capture folder holds, and a header that claims another size or more memory than
// a capture may take is refused before any decoder allocates for it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/base/image_probe.h"
#include "core/devices/folder_camera.h"
#include "core/patterns/sequence.h"

namespace fringe::devices {
namespace {
namespace fs = std::filesystem;

std::string Encode(const cv::Mat& m, const std::string& ext) {
  std::vector<uchar> buf;
  EXPECT_TRUE(cv::imencode(ext, m, buf)) << ext;
  return std::string(buf.begin(), buf.end());
}

cv::Mat Pattern(int w, int h, int type) {
  cv::Mat m(h, w, type);
  cv::randu(m, 0, CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255);  // noise: no format compresses it away
  return m;
}

TEST(CaptureFiles, WholeFilesOfEveryFormatReportTheirHeader) {
  struct Case {
    const char* ext;
    int type, channels, bytes;
    const char* format;
  };
  for (const Case& c : {Case{".png", CV_8UC1, 1, 1, "png"}, Case{".png", CV_16UC1, 1, 2, "png"}, Case{".png", CV_8UC3, 3, 1, "png"},
                        Case{".jpg", CV_8UC1, 1, 1, "jpeg"}, Case{".jpg", CV_8UC3, 3, 1, "jpeg"},
                        Case{".tiff", CV_16UC1, 1, 2, "tiff"}, Case{".tiff", CV_8UC3, 3, 1, "tiff"},
                        Case{".bmp", CV_8UC3, 3, 1, "bmp"}, Case{".pgm", CV_8UC1, 1, 1, "pnm"},
                        Case{".pgm", CV_16UC1, 1, 2, "pnm"}, Case{".ppm", CV_8UC3, 3, 1, "pnm"}}) {
    SCOPED_TRACE(std::string(c.ext) + " type " + std::to_string(c.type));
    const std::string bytes = Encode(Pattern(123, 45, c.type), c.ext);
    auto p = base::ProbeImage("frame" + std::string(c.ext), bytes);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    EXPECT_EQ(p->format, c.format);
    EXPECT_EQ(p->width, 123);
    EXPECT_EQ(p->height, 45);
    EXPECT_EQ(p->channels, c.channels);
    EXPECT_EQ(p->bytes_per_sample, c.bytes);
  }
}

TEST(CaptureFiles, TruncatedFilesAreRefusedByNameInEveryFormat) {
  for (const char* ext : {".png", ".jpg", ".tiff", ".bmp", ".pgm"}) {
    const std::string bytes = Encode(Pattern(320, 256, CV_8UC1), ext);
    for (double keep : {0.3, 0.9, 0.999}) {
      SCOPED_TRACE(std::string(ext) + " cut to " + std::to_string(keep));
      const std::string cut = bytes.substr(0, static_cast<size_t>(keep * bytes.size()));
      auto p = base::ProbeImage("/captures/frame_002" + std::string(ext), cut);
      ASSERT_FALSE(p.ok());
      EXPECT_EQ(p.status().code(), base::StatusCode::kBadInput);
      EXPECT_NE(p.status().message().find("frame_002"), std::string::npos) << p.status().message();
      EXPECT_NE(p.status().message().find("truncated"), std::string::npos) << p.status().message();
    }
  }
  EXPECT_EQ(base::ProbeImage("x.bin", "not a picture").status().code(), base::StatusCode::kUnsupported);
  EXPECT_FALSE(base::ProbeImage("x.png", "").ok());
}

uint32_t Crc(const std::string& s) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xffffffffu;
}

std::string Chunk(const std::string& type, const std::string& data) {
  auto be = [](uint32_t v) { return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; };
  return be(static_cast<uint32_t>(data.size())) + type + data + be(Crc(type + data));
}

// A PNG whose header claims 16384 x 16383 16-bit RGBA (2 GiB decoded) in a few hundred bytes.
std::string BombPng() {
  auto be = [](uint32_t v) { return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; };
  const std::string ihdr = be(16384) + be(16383) + std::string{16, 6, 0, 0, 0};
  const std::string data(64, 0);  // never decoded: the header alone is refused
  return std::string("\x89PNG\r\n\x1a\n", 8) + Chunk("IHDR", ihdr) + Chunk("IDAT", data) + Chunk("IEND", "");
}

class CaptureFolderFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe_capture_files_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    seq_.AddPhaseShift(patterns::Direction::kVertical, 16, 3);
    seq_.NameFiles();
    for (const auto& f : seq_.groups[0].files) cv::imwrite((dir_ / f).string(), Pattern(64, 48, CV_8UC1));
    ASSERT_TRUE(seq_.Save((dir_ / "sequence.json").string()).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  base::Status Load(const CaptureLimits& limits = {}) {
    auto folder = OpenCaptureFolder(dir_.string());
    if (!folder.ok()) return folder.status();
    std::vector<cv::Mat> frames;
    return LoadCaptures(*folder, &frames, limits);
  }
  std::string File(int i) const { return (dir_ / seq_.groups[0].files[i]).string(); }
  fs::path dir_;
  patterns::PatternSequence seq_;
};

TEST_F(CaptureFolderFiles, HeadersAreComparedBeforeDecoding) {
  ASSERT_TRUE(Load().ok());
  // A frame of another size: named from its header.
  cv::imwrite(File(1), Pattern(128, 96, CV_8UC1));
  base::Status s = Load();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(seq_.groups[0].files[1] + ": image is 128x96, but"), std::string::npos) << s.message();
  // The camera's expected size, when the caller knows it (its calibration).
  cv::imwrite(File(1), Pattern(64, 48, CV_8UC1));
  CaptureLimits camera;
  camera.width = 640, camera.height = 480, camera.what = "the calibrated camera";
  s = Load(camera);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("image is 64x48, but the calibrated camera is 640x480"), std::string::npos) << s.message();
  // A decompression bomb anywhere in the set: refused from its header, never decoded.
  std::ofstream(File(0), std::ios::binary) << BombPng();
  s = Load();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("16384x16383"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("not decoded"), std::string::npos) << s.message();
  auto one = ReadCapture(File(0));
  ASSERT_FALSE(one.ok());
  EXPECT_NE(one.status().message().find("not decoded"), std::string::npos) << one.status().message();
}

TEST_F(CaptureFolderFiles, ASetIsBudgetedBeforeItsFramesAreRead) {
  // One file named by every frame of a long sequence: the set's decoded size is budgeted from
  // the first frame's header and the count, before the frames are read.
  CaptureLimits small;
  small.max_total_bytes = 64 * 48 * 2;  // two frames' worth
  base::Status s = Load(small);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("sequence.json: its 3 frames of 64x48"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace fringe::devices
