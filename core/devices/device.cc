#include "core/devices/device.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <thread>

namespace fringe::devices {

base::Status CaptureTogether(const std::vector<Camera*>& cameras, std::vector<cv::Mat>* frames) {
  const size_t n = cameras.size();
  if (n == 0) return base::Status::InvalidArgument("capture: no camera");
  for (size_t i = 0; i < n; ++i)
    if (!cameras[i]) return base::Status::InvalidArgument("capture: camera " + std::to_string(i + 1) + " is not open");
  std::vector<cv::Mat> shot(n);
  std::vector<base::Status> status(n);
  std::vector<std::thread> others;
  for (size_t i = 1; i < n; ++i) others.emplace_back([&, i] { status[i] = cameras[i]->Capture(&shot[i]); });
  status[0] = cameras[0]->Capture(&shot[0]);
  for (auto& t : others) t.join();
  for (size_t i = 0; i < n; ++i) {
    if (status[i].ok()) continue;
    const std::string name = n == 2 ? (i == 0 ? "left camera" : "right camera") : "camera " + std::to_string(i + 1);
    return status[i].WithContext(name);
  }
  *frames = std::move(shot);
  return base::Status::Ok();
}

base::Status Camera::Configure(const CameraSettings& settings, std::vector<std::string>*) {
  if (settings.empty()) return base::Status::Ok();
  return base::Status::Unsupported(Info().name + ": has no exposure, gain, format or trigger controls");
}

namespace {
std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

void ClampToRange(const std::string& field, double min, double max, double* value,
                  std::vector<std::string>* notes) {
  if (!std::isfinite(*value)) {
    if (notes) notes->push_back(field + ": " + Num(*value) + " is not a number; set to the minimum " + Num(min));
    *value = min;
    return;
  }
  if (*value < min) {
    if (notes) notes->push_back(field + ": " + Num(*value) + " is below the minimum " + Num(min) + "; set to " + Num(min));
    *value = min;
  } else if (*value > max) {
    if (notes) notes->push_back(field + ": " + Num(*value) + " is above the maximum " + Num(max) + "; set to " + Num(max));
    *value = max;
  }
}

void NoteReadBack(const std::string& field, double wanted, double read_back, double tolerance,
                  std::vector<std::string>* notes) {
  const double scale = std::max(std::abs(wanted), 1e-9);
  if (notes && std::abs(read_back - wanted) / scale > tolerance)
    notes->push_back(field + ": asked for " + Num(wanted) + ", the camera uses " + Num(read_back));
}

base::Status CheckOffered(const std::string& camera, const std::string& field, const std::string& value,
                          const std::vector<std::string>& offered) {
  if (std::find(offered.begin(), offered.end(), value) != offered.end()) return base::Status::Ok();
  std::string list;
  for (const auto& o : offered) list += (list.empty() ? "" : ", ") + o;
  return base::Status::InvalidArgument(camera + ": " + field + " '" + value + "' is not offered (" +
                                       (list.empty() ? "none" : list) + ")");
}

namespace {

class SerializedCamera : public Camera {
 public:
  explicit SerializedCamera(std::shared_ptr<Camera> inner) : inner_(std::move(inner)) {}
  CameraInfo Info() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return inner_->Info();
  }
  base::Status Capture(cv::Mat* frame) override {
    std::lock_guard<std::mutex> lock(mutex_);
    return inner_->Capture(frame);
  }
  CameraControls Controls() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return inner_->Controls();
  }
  base::Status Configure(const CameraSettings& settings, std::vector<std::string>* notes) override {
    std::lock_guard<std::mutex> lock(mutex_);
    return inner_->Configure(settings, notes);
  }
  FrameInfo LastFrameInfo() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return inner_->LastFrameInfo();
  }

 private:
  std::shared_ptr<Camera> inner_;
  mutable std::mutex mutex_;
};

}  // namespace

std::shared_ptr<Camera> MakeSerializedCamera(std::shared_ptr<Camera> camera) {
  return std::make_shared<SerializedCamera>(std::move(camera));
}

}  // namespace fringe::devices
