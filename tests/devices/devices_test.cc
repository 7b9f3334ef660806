// Device layer without hardware: pixel formats, setting checks, the shown-pattern timeline, the
// latency measurement against a simulated late projector, and the V4L2 frame handling on
// recordings (image sequence, MJPEG video) read through the same OpenCV videoio path.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <atomic>
#include <chrono>
#include <thread>

#include "core/devices/aravis_fake.h"
#include "core/devices/factory.h"
#include "core/devices/folder_camera.h"
#include "core/devices/pixel_formats.h"
#include "core/devices/sync.h"
#include "core/devices/video_camera.h"
#include "core/devices/virtual_devices.h"
#include "core/pipeline/scan.h"
#include "tests/support/small_scenario.h"

namespace fringe::devices {
namespace {
namespace fs = std::filesystem;
using testing_support::SmallScenario;

fs::path TempDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("fringe_devices_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(PixelFormats, UnpacksTwelveBitLayoutsToSixteenBitFullScale) {
  // Pixels 0xABC and 0x123.
  const uint8_t gige[3] = {0xAB, 0x3C, 0x12};  // p0[11:4], p1[3:0]<<4 | p0[3:0], p1[11:4]
  auto a = ToImage(gige, 3, 2, 1, PixelLayout::kMono12Packed);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->at<uint16_t>(0, 0), 0xABC << 4);
  EXPECT_EQ(a->at<uint16_t>(0, 1), 0x123 << 4);
  const uint8_t pfnc[3] = {0xBC, 0x3A, 0x12};  // p0[7:0], p1[3:0]<<4 | p0[11:8], p1[11:4]
  auto b = ToImage(pfnc, 3, 2, 1, PixelLayout::kMono12p);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->at<uint16_t>(0, 0), 0xABC << 4);
  EXPECT_EQ(b->at<uint16_t>(0, 1), 0x123 << 4);
  const uint8_t mono10[2] = {0xFF, 0x03};  // 1023, little endian
  auto c = ToImage(mono10, 2, 1, 1, PixelLayout::kMono10);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->at<uint16_t>(0, 0), 1023 << 6);
}

TEST(PixelFormats, ShortBufferAndUnknownFormatAreRefusedByName) {
  const uint8_t data[10] = {};
  auto r = ToImage(data, 10, 4, 4, PixelLayout::kMono8);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("needs 16"), std::string::npos) << r.status().message();
  auto f = PixelLayoutFromName("BayerRG8");
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("BayerRG8"), std::string::npos);
}

TEST(CameraSettings, ClampingAndRefusalsAreReported) {
  std::vector<std::string> notes;
  double v = 1e9;
  ClampToRange("exposure_us", 10, 1e7, &v, &notes);
  EXPECT_EQ(v, 1e7);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("above the maximum"), std::string::npos) << notes[0];
  v = 50;
  ClampToRange("gain", 0, 10, &v, &notes);
  EXPECT_EQ(v, 10);
  v = 5;
  ClampToRange("gain", 0, 10, &v, &notes);
  EXPECT_EQ(notes.size(), 2u) << "an in-range value adds no note";
  NoteReadBack("exposure_us", 20000, 19950, 0.01, &notes);
  EXPECT_EQ(notes.size(), 2u);
  NoteReadBack("exposure_us", 20000, 16666, 0.01, &notes);
  EXPECT_EQ(notes.size(), 3u);
  const auto st = CheckOffered("aravis:X", "pixel format", "Mono12Packed", {"Mono8", "Mono16"});
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("Mono12Packed"), std::string::npos);
  EXPECT_NE(st.message().find("Mono8, Mono16"), std::string::npos);
}

TEST(DeviceOptions, NonNumbersAndOutOfRangeValuesAreRefused) {
  auto refused = [](DeviceOptions o) {
    std::string why;
    return !o.Check(&why);
  };
  DeviceOptions o;
  EXPECT_FALSE(refused(o));
  o.projector_gamma = 0;
  EXPECT_TRUE(refused(o));
  o.projector_gamma = std::nan("");
  EXPECT_TRUE(refused(o));
  o = {};
  o.noise_sigma = std::nan("");
  EXPECT_TRUE(refused(o));
  o = {};
  o.noise_sigma = -5;
  EXPECT_TRUE(refused(o));
  o = {};
  o.object_yaw_deg = std::nan("");
  EXPECT_TRUE(refused(o));
  o = {};
  o.camera.exposure_us = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(refused(o));
}

TEST(DeviceOptions, DeviceIdsSplitIntoBackendAndSource) {
  DeviceOptions o;
  ASSERT_TRUE(ParseDeviceId("aravis:Basler-123", &o).ok());
  EXPECT_EQ(o.backend, "aravis");
  EXPECT_EQ(o.source, "Basler-123");
  ASSERT_TRUE(ParseDeviceId("v4l2:/dev/video2", &o).ok());
  EXPECT_EQ(o.backend, "v4l2");
  EXPECT_EQ(o.source, "/dev/video2");
  const auto bad = ParseDeviceId("gige:1", &o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("gige:1"), std::string::npos);
}

TEST(Sync, TimelineShowsEachPatternAfterTheDelay) {
  using namespace std::chrono;
  ShownTimeline t(milliseconds(30));
  auto seq = std::make_shared<const patterns::PatternSequence>(
      patterns::PatternSequence::MultiFrequency(64, 64, patterns::Direction::kVertical, {16}, 3));
  t.Record(seq, 0);
  const auto shown = steady_clock::now();
  EXPECT_EQ(t.VisibleAt(shown).index, -1) << "nothing is visible before the delay has passed";
  EXPECT_EQ(t.VisibleAt(shown + milliseconds(31)).index, 0);
  EXPECT_DOUBLE_EQ(WholeRefreshExposureUs(20000, 60), 2 * 1e6 / 60) << "20 ms at 60 Hz: two whole periods";
  EXPECT_DOUBLE_EQ(WholeRefreshExposureUs(1000, 60), 1e6 / 60);
  EXPECT_DOUBLE_EQ(WholeRefreshExposureUs(20000, 0), 20000);
  CameraSettings settings;
  settings.exposure_us = 20000;
  std::vector<std::string> notes;
  RoundExposureToRefresh(60, &settings, &notes);
  EXPECT_DOUBLE_EQ(*settings.exposure_us, 2 * 1e6 / 60);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("rounded up to 2 refresh periods of the 60 Hz projector"), std::string::npos) << notes[0];
  RoundExposureToRefresh(60, &settings, &notes);  // already whole: unchanged, no note
  EXPECT_EQ(notes.size(), 1u);
}

// A camera that sees the virtual scene under what a late projector shows (no network needed).
class TimelineCamera : public Camera {
 public:
  explicit TimelineCamera(FakeGigECamera::Source source) : source_(std::move(source)) {}
  CameraInfo Info() const override { return {"timeline camera", 320, 256, 8}; }
  base::Status Capture(cv::Mat* frame) override {
    *frame = source_(std::chrono::steady_clock::now());
    return base::Status::Ok();
  }

 private:
  FakeGigECamera::Source source_;
};

TEST(Sync, LatencyMeasurementFindsTheInjectedDelay) {
  const auto sc = SmallScenario("plane500");
  for (int delay_ms : {0, 25}) {
    auto timeline = std::make_shared<ShownTimeline>(std::chrono::milliseconds(delay_ms));
    VirtualSceneFeed feed(sc, timeline);
    TimelineProjector projector(sc.rig.projector.width, sc.rig.projector.height, timeline);
    TimelineCamera camera(feed.Source());
    LatencyOptions o;
    o.max_ms = 200;
    auto r = MeasureLatency(projector, camera, o, nullptr);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    // The wait found is the delay rounded up to a step; scheduling may add one or two steps.
    EXPECT_GE(r->latency_ms, delay_ms) << "a shorter wait would show the previous pattern";
    EXPECT_LE(r->latency_ms, delay_ms + 3 * o.step_ms + 2);
    EXPECT_GT(r->bright_level - r->dark_level, 0.3);
  }
}

// A projector that presents a frame `present_ms` after Show() was called (a window waiting for
// its buffer swap) and returns once it is presented.
class SwappingProjector : public Projector {
 public:
  SwappingProjector(std::shared_ptr<Projector> inner, int present_ms) : inner_(std::move(inner)), present_ms_(present_ms) {}
  int Width() const override { return inner_->Width(); }
  int Height() const override { return inner_->Height(); }
  base::Status Show(const patterns::PatternSequence& s, int i) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(present_ms_));
    return inner_->Show(s, i);
  }

 private:
  std::shared_ptr<Projector> inner_;
  int present_ms_;
};

// Black and white alternate: a frame taken before the previous change is visible shows the
// change before that, i.e. the new level. When a change plus the wait take less than the
// latency (a projector that spends 10 or 16 ms per Show), that must not pass as "in time".
TEST(Sync, LatencyMeasurementIsNotFooledByTheChangeBeforeLast) {
  const auto sc = SmallScenario("plane500");
  const int delay_ms = 30;
  for (int present_ms : {10, 16}) {  // both failed before the bound existed
    auto timeline = std::make_shared<ShownTimeline>(std::chrono::milliseconds(delay_ms));
    VirtualSceneFeed feed(sc, timeline);
    SwappingProjector projector(
        std::make_shared<TimelineProjector>(sc.rig.projector.width, sc.rig.projector.height, timeline), present_ms);
    TimelineCamera camera(feed.Source());
    LatencyOptions o;
    o.max_ms = 200;
    auto r = MeasureLatency(projector, camera, o, nullptr);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_GE(r->latency_ms, delay_ms) << "presenting takes " << present_ms << " ms";
    EXPECT_LE(r->latency_ms, delay_ms + 3 * o.step_ms + 2) << "presenting takes " << present_ms << " ms";
    EXPECT_GE(r->bound_ms, delay_ms);
  }
}

TEST(Sync, LatencyMeasurementSaysWhenTheCameraSeesNoProjector) {
  auto timeline = std::make_shared<ShownTimeline>();
  TimelineProjector projector(1024, 768, timeline);
  TimelineCamera dark([](auto) { return cv::Mat(256, 320, CV_8UC1, cv::Scalar(12)); });
  auto r = MeasureLatency(projector, dark, {}, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), base::StatusCode::kNoSignal);
  EXPECT_NE(r.status().message().find("does not see the projector"), std::string::npos);
}

TEST(Sync, SyncedProjectorWaitsLatencyPlusSettle) {
  auto timeline = std::make_shared<ShownTimeline>();
  auto inner = std::make_shared<TimelineProjector>(64, 64, timeline);
  auto synced = MakeSyncedProjector(inner, {20, 10});
  const auto seq = patterns::PatternSequence::MultiFrequency(64, 64, patterns::Direction::kVertical, {16}, 3);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(synced->Show(seq, 1).ok());
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, std::chrono::milliseconds(30));
  EXPECT_EQ(MakeSyncedProjector(inner, {}), inner) << "no waits: the projector itself";
  std::string why;
  EXPECT_FALSE((SyncOptions{-1, 0}.Check(&why)));
  EXPECT_FALSE((SyncOptions{std::nan(""), 0}.Check(&why)));
}

// Frames of the small plane written as a recording; `dir/frame_%03d.png`.
std::vector<cv::Mat> RecordFrames(const sim::Scenario& sc, const fs::path& dir) {
  sim::VirtualRig rig(sc.rig, sc.scene, sc.render);
  std::vector<cv::Mat> frames;
  EXPECT_TRUE(rig.RenderSequence(sc.sequence, &frames).ok());
  for (size_t i = 0; i < frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03zu.png", i);
    EXPECT_TRUE(cv::imwrite((dir / name).string(), frames[i]));
  }
  return frames;
}

TEST(VideoCamera, ImageSequenceRecordingGivesTheFramesBackExactlyAndInOrder) {
  const auto sc = SmallScenario("plane500");
  const fs::path dir = TempDir("seq");
  const auto frames = RecordFrames(sc, dir);
  auto cam = VideoCamera::OpenRecording((dir / "frame_%03d.png").string());
  ASSERT_TRUE(cam.ok()) << cam.status().ToString();
  EXPECT_EQ((*cam)->Info().width, 320);
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat f;
    ASSERT_TRUE((*cam)->Capture(&f).ok()) << i;
    ASSERT_EQ(f.type(), CV_8UC1) << "colour decoded frames become grey";
    EXPECT_EQ(cv::norm(f, frames[i], cv::NORM_INF), 0) << "frame " << i;
  }
  cv::Mat f;
  const auto end = (*cam)->Capture(&f);
  ASSERT_FALSE(end.ok());
  EXPECT_NE(end.message().find("no more frames"), std::string::npos);
  // A live camera drops what its driver queued before the call: one stale frame per capture.
  auto live_like = VideoCamera::OpenRecording((dir / "frame_%03d.png").string());
  ASSERT_TRUE(live_like.ok());
  (*live_like)->set_stale_frames(1);
  ASSERT_TRUE((*live_like)->Capture(&f).ok());
  EXPECT_EQ(cv::norm(f, frames[1], cv::NORM_INF), 0) << "the queued frame 0 was dropped";
  fs::remove_all(dir);
}

TEST(VideoCamera, MjpegRecordingDecodesWithinJpegError) {
  const auto sc = SmallScenario("plane500");
  const fs::path dir = TempDir("mjpg");
  const auto frames = RecordFrames(sc, dir);
  const std::string avi = (dir / "webcam.avi").string();
  {
    // A webcam's MJPEG stream is colour (YUV 4:2:0 JPEG).
    cv::VideoWriter w(avi, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, frames[0].size(), true);
    ASSERT_TRUE(w.isOpened());
    w.set(cv::VIDEOWRITER_PROP_QUALITY, 95);
    for (const auto& f : frames) {
      cv::Mat bgr;
      cv::cvtColor(f, bgr, cv::COLOR_GRAY2BGR);
      w.write(bgr);
    }
  }
  auto cam = VideoCamera::OpenRecording(avi);
  ASSERT_TRUE(cam.ok()) << cam.status().ToString();
  EXPECT_EQ((*cam)->Controls().pixel_format, "MJPG");
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat f;
    ASSERT_TRUE((*cam)->Capture(&f).ok());
    ASSERT_EQ(f.size(), frames[i].size());
    // JPEG at quality 95 on smooth fringes: a few DN.
    EXPECT_LT(cv::norm(f, frames[i], cv::NORM_L2) / std::sqrt(double(f.total())), 3.0) << "frame " << i;
  }
  std::vector<std::string> notes;
  const auto st = (*cam)->Configure({std::nullopt, 2.0, std::nullopt, std::nullopt}, &notes);
  ASSERT_FALSE(st.ok()) << "a recording has no gain control";
  EXPECT_NE(st.message().find("gain"), std::string::npos);
  fs::remove_all(dir);
}

TEST(VideoCamera, MissingDevicesAndRecordingsAreNamed) {
  auto a = VideoCamera::OpenV4l2("/dev/video97");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("/dev/video97"), std::string::npos);
  auto b = VideoCamera::OpenV4l2("/dev/null");
  ASSERT_FALSE(b.ok()) << "/dev/null is a character device but no camera";
  auto c = VideoCamera::OpenRecording("/nonexistent/x.avi");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("/nonexistent/x.avi"), std::string::npos);
}

TEST(VideoCamera, RecordedWebcamFramesScanLikeTheFolderReplay) {
  const auto sc = SmallScenario("plane500");
  const fs::path dir = TempDir("scan");
  RecordFrames(sc, dir);
  auto cam = VideoCamera::OpenRecording((dir / "frame_%03d.png").string());
  ASSERT_TRUE(cam.ok());
  DeviceSet devs;
  devs.camera = std::shared_ptr<Camera>(std::move(cam).value());
  devs.projector = std::make_shared<ReplayProjector>(sc.rig.projector.width, sc.rig.projector.height);
  pipeline::ScanResult via_video;
  ASSERT_TRUE(pipeline::RunScan(devs, sc.sequence, sc.rig, {}, nullptr, &via_video).ok());
  auto virt = MakeVirtualDevices(sc);
  pipeline::ScanResult direct;
  ASSERT_TRUE(pipeline::RunScan(virt, sc.sequence, sc.rig, {}, nullptr, &direct).ok());
  EXPECT_NEAR(double(via_video.points), double(direct.points), 0.005 * direct.points);
  EXPECT_GT(via_video.points, 0.9 * 320 * 256);
  fs::remove_all(dir);
}

// Two cameras captured together: each Capture waits (up to 5 s) for the other to have begun, so
// captures one after the other fail here.
class RendezvousCamera : public Camera {
 public:
  RendezvousCamera(std::atomic<int>* started, int value, bool fail = false)
      : started_(started), value_(value), fail_(fail) {}
  CameraInfo Info() const override { return {"rendezvous", 4, 4, 8}; }
  base::Status Capture(cv::Mat* frame) override {
    started_->fetch_add(1);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (started_->load() % 2 != 0 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (started_->load() % 2 != 0) return base::Status::IoError("the other camera never started its exposure");
    if (fail_) return base::Status::IoError("cable pulled");
    *frame = cv::Mat(4, 4, CV_8U, cv::Scalar(value_));
    return base::Status::Ok();
  }

 private:
  std::atomic<int>* started_;
  int value_;
  bool fail_;
};

TEST(TwoCameras, CaptureTogetherExposesBothAtOnceAndNamesTheFailingCamera) {
  std::atomic<int> started{0};
  RendezvousCamera left(&started, 1), right(&started, 2), unplugged(&started, 3, true);
  std::vector<cv::Mat> shot;
  base::Status s = CaptureTogether({&left, &right}, &shot);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_EQ(shot.size(), 2u);
  EXPECT_EQ(shot[0].at<uint8_t>(0, 0), 1);
  EXPECT_EQ(shot[1].at<uint8_t>(0, 0), 2);
  std::vector<cv::Mat> none;
  s = CaptureTogether({&left, &unplugged}, &none);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("right camera"), std::string::npos) << s.ToString();
  EXPECT_NE(s.message().find("cable pulled"), std::string::npos) << s.ToString();
  EXPECT_TRUE(none.empty());  // no frame is kept
}

// Any number of cameras: each exposes on its own thread at once (a camera that starts alone
// waits for a partner, so the pairs' counter only stays even when all started together).
TEST(CameraRig, CaptureTogetherTakesNCamerasAtOnceAndNamesTheFailingOne) {
  std::atomic<int> started{0};
  RendezvousCamera a(&started, 1), b(&started, 2), c(&started, 3), d(&started, 4), broken(&started, 5, true);
  std::vector<cv::Mat> shot;
  base::Status s = CaptureTogether({&a, &b, &c, &d}, &shot);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_EQ(shot.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(shot[i].at<uint8_t>(0, 0), i + 1);
  std::vector<cv::Mat> kept;
  s = CaptureTogether({&a, &b, &broken, &c}, &kept);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("camera 3"), std::string::npos) << s.ToString();
  EXPECT_TRUE(kept.empty());
  EXPECT_FALSE(CaptureTogether({}, &kept).ok());
}

TEST(TwoCameras, VirtualStereoPresetHasTwoCamerasLitByOneProjector) {
  DeviceOptions o;
  o.source = "stereo-plane";
  o.supersampling = 1;
  auto about = DescribeDevice(o);
  ASSERT_TRUE(about.ok()) << about.status().ToString();
  EXPECT_TRUE(about->two_cameras);
  ASSERT_TRUE(about->stereo && about->rig && about->own_sequence);
  EXPECT_EQ(about->own_sequence->FrameCount(), 18);
  auto opened = OpenDevices(o);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  ASSERT_TRUE(opened->devices.CameraCount() == 2 && opened->second_scenario);
  ASSERT_TRUE(opened->devices.projector->Show(*about->own_sequence, 7).ok());
  std::vector<cv::Mat> shot;
  ASSERT_TRUE(CaptureTogether({opened->devices.CameraAt(0), opened->devices.CameraAt(1)}, &shot).ok());
  const cv::Mat& r = shot[1];
  ASSERT_EQ(r.size(), cv::Size(1280, 1024));
  // Each camera renders its own view of the pattern the one projector shows.
  const sim::Scenario& right = *opened->second_scenario;
  const cv::Mat expected = sim::VirtualRig(right.rig, right.scene, right.render).RenderFrame(*about->own_sequence, 7);
  EXPECT_EQ(cv::norm(r, expected, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(shot[0], r, cv::NORM_L1) / shot[0].total(), 5.0);  // another viewpoint, another image
  // The object pose, given in the left camera's frame, moves the board for both cameras.
  o.object_offset_mm = 50;
  auto moved = VirtualStereoScenario(o);
  ASSERT_TRUE(moved.ok());
  EXPECT_NEAR(moved->left.scene.planes[0].center.z(), 550, 1e-9);
  const Eigen::Vector3d seen = moved->stereo.right_from_left * Eigen::Vector3d(0, 0, 550);
  EXPECT_LT((moved->right.scene.planes[0].center - seen).norm(), 1e-9);
  // Second cameras: the virtual scanner and folders bring their own; a real pair needs two cameras.
  o.second_camera = "v4l2:/dev/video9";
  auto refused = DescribeDevice(o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("brings its own"), std::string::npos) << refused.status().ToString();
  DeviceOptions pair;
  pair.backend = "v4l2";
  pair.source = "/dev/video0";
  pair.second_camera = "/dev/video0";
  EXPECT_NE(DescribeDevice(pair).status().message().find("is the first camera"), std::string::npos);
  pair.second_camera = "virtual:plane500";
  EXPECT_NE(DescribeDevice(pair).status().message().find("not a real camera"), std::string::npos);
  pair.second_camera = "/dev/video1";
  auto described = DescribeDevice(pair);
  ASSERT_TRUE(described.ok()) << described.status().ToString();
  EXPECT_TRUE(described->two_cameras);
  EXPECT_NE(described->description.find("v4l2:/dev/video1"), std::string::npos);
  auto missing = OpenDevices(pair);  // no video nodes on this machine: the first camera is named
  EXPECT_FALSE(missing.ok());
  DeviceOptions fake;
  fake.backend = "aravis";
  fake.fake_scene = "plane500";
  fake.second_camera = "aravis:FS02";
  EXPECT_NE(DescribeDevice(fake).status().message().find("is one camera"), std::string::npos);
}

}  // namespace
}  // namespace fringe::devices

namespace fringe::devices {
namespace {

// One meaning of the stored waits, whoever measured them: the delay, then the margin after it.
TEST(Latency, AMeasurementGivesTheDelayAndItsMarginAsTheSyncWaits) {
  LatencyResult r;
  r.latency_ms = 30;
  LatencyOptions o;
  o.step_ms = 2.5;
  const SyncOptions s = r.Sync(o);
  EXPECT_EQ(s.latency_ms, 30);
  EXPECT_EQ(s.settle_ms, 5);
  EXPECT_EQ(s.latency_ms + s.settle_ms, r.RecommendedWaitMs(o));
  EXPECT_TRUE(s.Check(nullptr));
}

}  // namespace
}  // namespace fringe::devices
