#include "core/devices/aravis_camera.h"

#ifdef FRINGE_WITH_ARAVIS
#include <arv.h>
#endif

#include <atomic>
#include <chrono>
#include <mutex>

#include "core/devices/pixel_formats.h"

namespace fringe::devices {
using base::Status;

#ifndef FRINGE_WITH_ARAVIS

struct AravisCamera::Impl {};
bool AravisAvailable() { return false; }
std::vector<AttachedCamera> ListAravisCameras() { return {}; }
base::StatusOr<std::unique_ptr<AravisCamera>> AravisCamera::Open(const std::string& id) {
  return Status::Unsupported("aravis:" + id + ": this build has no Aravis (install libaravis-dev and rebuild)");
}
AravisCamera::AravisCamera(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
AravisCamera::~AravisCamera() = default;
CameraInfo AravisCamera::Info() const { return {}; }
Status AravisCamera::Capture(cv::Mat*) { return Status::Unsupported("no Aravis"); }
CameraControls AravisCamera::Controls() const { return {}; }
Status AravisCamera::Configure(const CameraSettings&, std::vector<std::string>*) { return Status::Unsupported("no Aravis"); }
FrameInfo AravisCamera::LastFrameInfo() const { return {}; }
Status AravisCamera::SetRegion(int, int, int, int) { return Status::Unsupported("no Aravis"); }
void AravisCamera::set_timeout_ms(int) {}

#else

namespace {

// Takes a GError, returns its message and frees it ("" when none).
std::string TakeError(GError** error) {
  if (!*error) return "";
  std::string m = (*error)->message ? (*error)->message : "unknown error";
  g_clear_error(error);
  return m;
}

std::vector<std::string> TakeStrings(const char** list, guint n) {
  std::vector<std::string> out;
  for (guint i = 0; list && i < n; ++i)
    if (list[i]) out.emplace_back(list[i]);
  g_free(list);
  return out;
}

int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

struct AravisCamera::Impl {
  std::string id;
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  gulong lost_handler = 0;
  std::atomic<bool> lost{false};
  bool unresponsive = false;  ///< a frame wait timed out: don't wait again for commands to time out
  std::mutex mutex;
  PixelLayout layout = PixelLayout::kMono8;
  std::string trigger = kTriggerFree;
  int timeout_ms = 3000;
  FrameInfo last;
  CameraInfo info;

  ~Impl() {
    StopStream();
    if (camera) {
      if (lost_handler) g_signal_handler_disconnect(arv_camera_get_device(camera), lost_handler);
      g_object_unref(camera);
    }
  }

  std::string Name() const { return "aravis:" + id; }

  Status StartStream() {
    if (stream) return Status::Ok();
    GError* error = nullptr;
    stream = arv_camera_create_stream(camera, nullptr, nullptr, &error);
    if (!stream) return Status::IoError(Name() + ": cannot open the image stream: " + TakeError(&error));
    const guint payload = arv_camera_get_payload(camera, &error);
    if (error) return Status::IoError(Name() + ": payload size: " + TakeError(&error));
    for (int i = 0; i < 4; ++i) arv_stream_push_buffer(stream, arv_buffer_new(payload, nullptr));
    arv_camera_set_acquisition_mode(camera, ARV_ACQUISITION_MODE_CONTINUOUS, &error);
    TakeError(&error);  // not every camera has the feature; continuous is the default
    arv_camera_start_acquisition(camera, &error);
    if (error) {
      const std::string m = TakeError(&error);
      StopStream();
      return Status::IoError(Name() + ": cannot start acquisition: " + m);
    }
    return Status::Ok();
  }

  void StopStream() {
    if (!stream) return;
    GError* error = nullptr;
    if (camera && !lost && !unresponsive) arv_camera_stop_acquisition(camera, &error);
    TakeError(&error);
    g_clear_object(&stream);
  }

  void UpdateInfo() {
    GError* error = nullptr;
    gint x = 0, y = 0, w = 0, h = 0;
    arv_camera_get_region(camera, &x, &y, &w, &h, &error);
    TakeError(&error);
    info.width = w;
    info.height = h;
    const char* fmt = arv_camera_get_pixel_format_as_string(camera, &error);
    TakeError(&error);
    auto layout_or = PixelLayoutFromName(fmt ? fmt : "");
    if (layout_or.ok()) layout = *layout_or;
    info.bit_depth = layout == PixelLayout::kMono8 || layout == PixelLayout::kBgr8 || layout == PixelLayout::kRgb8 ? 8 : 16;
  }
};

bool AravisAvailable() { return true; }

std::vector<AttachedCamera> ListAravisCameras() {
  arv_update_device_list();
  std::vector<AttachedCamera> out;
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i) {
    auto str = [](const char* s) { return std::string(s ? s : ""); };
    AttachedCamera c;
    c.id = str(arv_get_device_id(i));
    c.vendor = str(arv_get_device_vendor(i));
    c.model = str(arv_get_device_model(i));
    c.serial = str(arv_get_device_serial_nbr(i));
    c.protocol = str(arv_get_device_protocol(i));
    c.address = str(arv_get_device_address(i));
    out.push_back(c);
  }
  return out;
}

namespace {
void OnControlLost(ArvDevice*, gpointer data) { static_cast<AravisCamera::Impl*>(data)->lost = true; }
}  // namespace

base::StatusOr<std::unique_ptr<AravisCamera>> AravisCamera::Open(const std::string& id) {
  const auto cams = ListAravisCameras();
  bool found = false;
  std::string ids;
  for (const auto& c : cams) {
    found |= c.id == id || c.serial == id || c.address == id;
    ids += (ids.empty() ? "" : ", ") + c.id;
  }
  if (!found)
    return Status::BadInput("aravis:" + id + ": no such camera (" + (ids.empty() ? "none found" : "found: " + ids) + ")");
  auto impl = std::make_unique<Impl>();
  impl->id = id;
  GError* error = nullptr;
  impl->camera = arv_camera_new(id.c_str(), &error);
  if (!impl->camera)
    return Status::IoError("aravis:" + id + ": cannot open (in use by another program?): " + TakeError(&error));
  if (arv_camera_is_gv_device(impl->camera) &&
      !arv_gv_device_is_controller(ARV_GV_DEVICE(arv_camera_get_device(impl->camera))))
    return Status::IoError("aravis:" + id +
                           ": in use by another program (it holds the GigE control channel); close it and retry");
  // Keep values the camera cannot take from being written blindly: we clamp and report instead.
  arv_camera_set_range_check_policy(impl->camera, ARV_RANGE_CHECK_POLICY_ENABLE);
  impl->lost_handler = g_signal_connect(arv_camera_get_device(impl->camera), "control-lost",
                                        G_CALLBACK(OnControlLost), impl.get());
  const char* vendor = arv_camera_get_vendor_name(impl->camera, &error);
  TakeError(&error);
  const char* model = arv_camera_get_model_name(impl->camera, &error);
  TakeError(&error);
  impl->info.name = std::string(vendor ? vendor : "") + " " + (model ? model : "") + " (" + id + ")";
  // Start in a known state: free running.
  arv_camera_clear_triggers(impl->camera, &error);
  TakeError(&error);
  impl->UpdateInfo();
  return std::unique_ptr<AravisCamera>(new AravisCamera(std::move(impl)));
}

AravisCamera::AravisCamera(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
AravisCamera::~AravisCamera() = default;

CameraInfo AravisCamera::Info() const { return impl_->info; }
FrameInfo AravisCamera::LastFrameInfo() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->last;
}
void AravisCamera::set_timeout_ms(int ms) { impl_->timeout_ms = std::max(1, ms); }

CameraControls AravisCamera::Controls() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  CameraControls c;
  ArvCamera* cam = impl_->camera;
  GError* e = nullptr;
  c.exposure_available = arv_camera_is_exposure_time_available(cam, &e);
  TakeError(&e);
  if (c.exposure_available) {
    arv_camera_get_exposure_time_bounds(cam, &c.exposure_min_us, &c.exposure_max_us, &e);
    c.exposure_us = arv_camera_get_exposure_time(cam, &e);
    TakeError(&e);
  }
  c.gain_available = arv_camera_is_gain_available(cam, &e);
  TakeError(&e);
  if (c.gain_available) {
    arv_camera_get_gain_bounds(cam, &c.gain_min, &c.gain_max, &e);
    c.gain = arv_camera_get_gain(cam, &e);
    TakeError(&e);
  }
  guint n = 0;
  const char** formats = arv_camera_dup_available_pixel_formats_as_strings(cam, &n, &e);
  for (const auto& f : TakeStrings(formats, n))
    if (PixelLayoutFromName(f).ok()) c.pixel_formats.push_back(f);
  TakeError(&e);
  const char* fmt = arv_camera_get_pixel_format_as_string(cam, &e);
  TakeError(&e);
  c.pixel_format = fmt ? fmt : "";
  c.triggers.push_back(kTriggerFree);
  const bool software = arv_camera_is_software_trigger_supported(cam, &e);
  TakeError(&e);
  if (software) c.triggers.push_back(kTriggerSoftware);
  n = 0;
  const char** sources = arv_camera_dup_available_trigger_sources(cam, &n, &e);
  for (const auto& s : TakeStrings(sources, n))
    if (s != "Software") c.triggers.push_back(s);
  TakeError(&e);
  c.trigger = impl_->trigger;
  return c;
}

Status AravisCamera::Configure(const CameraSettings& s, std::vector<std::string>* notes) {
  const CameraControls offered = Controls();
  std::lock_guard<std::mutex> lock(impl_->mutex);
  ArvCamera* cam = impl_->camera;
  const std::string name = impl_->Name();
  GError* e = nullptr;
  if (s.pixel_format) FRINGE_RETURN_IF_ERROR(CheckOffered(name, "pixel format", *s.pixel_format, offered.pixel_formats));
  if (s.trigger) FRINGE_RETURN_IF_ERROR(CheckOffered(name, "trigger", *s.trigger, offered.triggers));
  if ((s.exposure_us && !offered.exposure_available) || (s.gain && !offered.gain_available))
    return Status::Unsupported(name + ": has no " + std::string(s.exposure_us && !offered.exposure_available ? "exposure" : "gain") + " control");
  const bool restart = impl_->stream && (s.pixel_format || s.trigger);
  if (restart) impl_->StopStream();
  if (s.pixel_format) {
    arv_camera_set_pixel_format_from_string(cam, s.pixel_format->c_str(), &e);
    if (e) return Status::IoError(name + ": the camera refused pixel format " + *s.pixel_format + ": " + TakeError(&e));
  }
  if (s.trigger) {
    if (*s.trigger == kTriggerFree) arv_camera_clear_triggers(cam, &e);
    else arv_camera_set_trigger(cam, *s.trigger == kTriggerSoftware ? "Software" : s.trigger->c_str(), &e);
    if (e) return Status::IoError(name + ": the camera refused trigger " + *s.trigger + ": " + TakeError(&e));
    impl_->trigger = *s.trigger;
  }
  if (s.exposure_us) {
    double v = *s.exposure_us;
    ClampToRange("exposure_us", offered.exposure_min_us, offered.exposure_max_us, &v, notes);
    arv_camera_set_exposure_time(cam, v, &e);
    if (e) return Status::IoError(name + ": the camera refused exposure " + std::to_string(v) + " us: " + TakeError(&e));
    NoteReadBack("exposure_us", v, arv_camera_get_exposure_time(cam, &e), 0.01, notes);
    TakeError(&e);
  }
  if (s.gain) {
    double v = *s.gain;
    ClampToRange("gain", offered.gain_min, offered.gain_max, &v, notes);
    arv_camera_set_gain(cam, v, &e);
    if (e) return Status::IoError(name + ": the camera refused gain " + std::to_string(v) + ": " + TakeError(&e));
    NoteReadBack("gain", v, arv_camera_get_gain(cam, &e), 0.01, notes);
    TakeError(&e);
  }
  impl_->UpdateInfo();
  if (restart) return impl_->StartStream();
  return Status::Ok();
}

Status AravisCamera::SetRegion(int x, int y, int width, int height) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const bool restart = impl_->stream != nullptr;
  impl_->StopStream();
  GError* e = nullptr;
  arv_camera_set_region(impl_->camera, x, y, width, height, &e);
  if (e) return Status::InvalidArgument(impl_->Name() + ": region " + std::to_string(width) + "x" + std::to_string(height) + ": " + TakeError(&e));
  impl_->UpdateInfo();
  if (impl_->info.width != width || impl_->info.height != height)
    return Status::InvalidArgument(impl_->Name() + ": the camera set the region to " + std::to_string(impl_->info.width) +
                                   "x" + std::to_string(impl_->info.height) + ", not " + std::to_string(width) + "x" +
                                   std::to_string(height));
  return restart ? impl_->StartStream() : Status::Ok();
}

Status AravisCamera::Capture(cv::Mat* frame) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Impl& m = *impl_;
  if (m.lost) return Status::IoError(m.Name() + ": camera lost (unplugged, powered off or the network is down)");
  FRINGE_RETURN_IF_ERROR(m.StartStream());
  m.unresponsive = false;
  // Drop frames queued before this call: they were exposed under the previous pattern.
  while (ArvBuffer* old = arv_stream_try_pop_buffer(m.stream)) arv_stream_push_buffer(m.stream, old);
  GError* e = nullptr;
  const double exposure_us = arv_camera_get_exposure_time(m.camera, &e);
  TakeError(&e);
  const gint64 call_real_ns = g_get_real_time() * 1000;
  const bool software = m.trigger == kTriggerSoftware;
  const bool free_running = m.trigger == kTriggerFree;
  const guint64 timeout_us = static_cast<guint64>(m.timeout_ms) * 1000 + static_cast<guint64>(std::max(0.0, exposure_us));
  int broken = 0;
  for (int attempt = 0; attempt < 64; ++attempt) {
    if (software && (attempt == 0 || broken > 0)) {
      arv_camera_software_trigger(m.camera, &e);
      if (e) return Status::IoError(m.Name() + ": software trigger failed: " + TakeError(&e));
    }
    ArvBuffer* b = arv_stream_timeout_pop_buffer(m.stream, timeout_us);
    if (!b) {
      m.unresponsive = true;
      if (m.lost) return Status::IoError(m.Name() + ": camera lost (unplugged, powered off or the network is down)");
      return Status::IoError(m.Name() + ": no frame within " + std::to_string(timeout_us / 1000) +
                             " ms (camera unplugged, or the trigger never came)");
    }
    if (arv_buffer_get_status(b) != ARV_BUFFER_STATUS_SUCCESS) {
      const int status = arv_buffer_get_status(b);
      arv_stream_push_buffer(m.stream, b);
      if (++broken >= 3)
        return Status::IoError(m.Name() + ": frames arrive incomplete (buffer status " + std::to_string(status) +
                               "; check the network packet size and bandwidth)");
      continue;
    }
    // Free running: a frame whose exposure started before the call saw the previous pattern.
    if (free_running && static_cast<gint64>(arv_buffer_get_system_timestamp(b)) -
                                static_cast<gint64>(exposure_us * 1000) < call_real_ns) {
      arv_stream_push_buffer(m.stream, b);
      continue;
    }
    size_t size = 0;
    const auto* data = static_cast<const uint8_t*>(arv_buffer_get_image_data(b, &size));
    auto layout = PixelLayoutFromName(arv_camera_get_pixel_format_as_string(m.camera, &e) ?: "");
    TakeError(&e);
    if (!layout.ok()) {
      arv_stream_push_buffer(m.stream, b);
      return layout.status().WithContext(m.Name());
    }
    auto img = ToImage(data, size, arv_buffer_get_image_width(b), arv_buffer_get_image_height(b), *layout);
    m.last.frame_id = arv_buffer_get_frame_id(b);
    m.last.timestamp_ns = static_cast<int64_t>(arv_buffer_get_timestamp(b));
    m.last.received_ns = SteadyNs();
    // The host's time stamp of the buffer (at or after the exposure began), on the steady clock.
    const int64_t real_to_steady = SteadyNs() - g_get_real_time() * 1000;
    m.last.exposure_steady_ns = static_cast<int64_t>(arv_buffer_get_system_timestamp(b)) + real_to_steady;
    arv_stream_push_buffer(m.stream, b);
    if (!img.ok()) return img.status().WithContext(m.Name());
    *frame = std::move(img).value();
    return Status::Ok();
  }
  return Status::IoError(m.Name() + ": no frame exposed after the request arrived (64 old frames dropped)");
}

#endif  // FRINGE_WITH_ARAVIS

}  // namespace fringe::devices
