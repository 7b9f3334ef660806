#include "core/devices/aravis_fake.h"

#ifdef FRINGE_WITH_ARAVIS
#include <arv.h>
#endif

#include <atomic>
#include <cstring>

#include "core/sim/renderer.h"

namespace fringe::devices {
using base::Status;

struct FakeGigECamera::Impl {
  Source source;
  std::atomic<int> frames{0};
#ifdef FRINGE_WITH_ARAVIS
  ArvGvFakeCamera* gv = nullptr;
#endif
};

#ifdef FRINGE_WITH_ARAVIS
namespace {
// Called by the fake camera's thread for every frame it sends.
void Fill(ArvBuffer* buffer, void* data, guint32 /*exposure_us*/, guint32 /*gain*/, ArvPixelFormat format) {
  auto* impl = static_cast<FakeGigECamera::Impl*>(data);
  const int w = arv_buffer_get_image_width(buffer);
  const int h = arv_buffer_get_image_height(buffer);
  size_t unused = 0;
  auto* out = static_cast<uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, &unused)));
  if (!out || w <= 0 || h <= 0) return;
  cv::Mat seen = impl->source ? impl->source(std::chrono::steady_clock::now()) : cv::Mat();
  if (seen.empty() || seen.cols != w || seen.rows != h) seen = cv::Mat::zeros(h, w, CV_8UC1);
  if (format == ARV_PIXEL_FORMAT_MONO_16) {
    cv::Mat m16;
    if (seen.depth() == CV_16U) m16 = seen;
    else seen.convertTo(m16, CV_16U, 257.0);
    cv::Mat dst(h, w, CV_16UC1, out);  // little-endian host = GVSP Mono16 layout
    m16.copyTo(dst);
  } else {
    cv::Mat m8;
    if (seen.depth() == CV_8U) m8 = seen;
    else seen.convertTo(m8, CV_8U, 1.0 / 257.0);
    cv::Mat dst(h, w, CV_8UC1, out);
    m8.copyTo(dst);
  }
  ++impl->frames;
}
}  // namespace

base::StatusOr<std::unique_ptr<FakeGigECamera>> FakeGigECamera::Start(const std::string& serial, int width,
                                                                      int height, Source source) {
  if (serial.empty() || serial.size() > 15) return Status::InvalidArgument("fake camera: serial must be 1–15 characters");
  if (width < 16 || height < 16 || width > 2048 || height > 2048)
    return Status::InvalidArgument("fake camera: size must be within 16..2048 pixels a side");
  std::unique_ptr<FakeGigECamera> cam(new FakeGigECamera());
  cam->serial_ = serial;
  cam->impl_ = std::make_unique<Impl>();
  cam->impl_->source = std::move(source);
  cam->impl_->gv = arv_gv_fake_camera_new("127.0.0.1", serial.c_str());
  if (!cam->impl_->gv || !arv_gv_fake_camera_is_running(cam->impl_->gv))
    return Status::IoError("fake camera: cannot listen on 127.0.0.1 (GVCP port 3956 taken, or no loopback)");
  ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(cam->impl_->gv);
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, static_cast<guint32>(width));
  arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT, static_cast<guint32>(height));
  // Answer software triggers within a millisecond (the default polls at 25 Hz).
  arv_fake_camera_set_trigger_frequency(fake, 1000.0);
  arv_fake_camera_set_fill_pattern(fake, Fill, cam->impl_.get());
  return cam;
}

FakeGigECamera::~FakeGigECamera() {
  if (impl_ && impl_->gv) g_object_unref(impl_->gv);
}

#else

base::StatusOr<std::unique_ptr<FakeGigECamera>> FakeGigECamera::Start(const std::string&, int, int, Source) {
  return Status::Unsupported("fake camera: this build has no Aravis");
}
FakeGigECamera::~FakeGigECamera() = default;

#endif

int FakeGigECamera::frames_sent() const { return impl_ ? impl_->frames.load() : 0; }

VirtualSceneFeed::VirtualSceneFeed(const sim::Scenario& scenario, std::shared_ptr<ShownTimeline> timeline)
    : rig_(sim::MakeVirtualRig(scenario)),
      timeline_(std::move(timeline)) {}

int VirtualSceneFeed::width() const { return rig_->rig().camera.width; }
int VirtualSceneFeed::height() const { return rig_->rig().camera.height; }

cv::Mat VirtualSceneFeed::Render(const ShownTimeline::Entry& e) {
  if (!e.sequence || e.index < 0) return rig_->RenderUniform(0.0, 0);
  const auto key = std::make_pair(e.sequence->ToJson(), e.index);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
  }
  cv::Mat img = rig_->RenderFrame(*e.sequence, e.index);
  std::lock_guard<std::mutex> lock(mutex_);
  cache_[key] = img;
  return img;
}

FakeGigECamera::Source VirtualSceneFeed::Source() {
  return [this](std::chrono::steady_clock::time_point t) {
    const auto e = timeline_->VisibleAt(t);
    cv::Mat img = Render(e);
    std::lock_guard<std::mutex> lock(mutex_);
    log_.push_back(e.sequence ? e.index : -1);
    return img;
  };
}

void VirtualSceneFeed::Prime(const patterns::PatternSequence& sequence) {
  auto shared = std::make_shared<const patterns::PatternSequence>(sequence);
  for (int i = 0; i < sequence.FrameCount(); ++i) Render({{}, shared, i});
}

std::vector<int> VirtualSceneFeed::Log() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return log_;
}

void VirtualSceneFeed::ClearLog() {
  std::lock_guard<std::mutex> lock(mutex_);
  log_.clear();
}

}  // namespace fringe::devices
