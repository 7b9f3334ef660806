#include "core/devices/device.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <thread>

namespace fringe::devices {

base::Status CaptureTogether(Camera& first, Camera& second, cv::Mat* first_frame, cv::Mat* second_frame) {
  cv::Mat a, b;
  base::Status second_status;
  std::thread other([&] { second_status = second.Capture(&b); });
  base::Status first_status = first.Capture(&a);
  other.join();
  if (!first_status.ok()) return first_status.WithContext("left camera");
  if (!second_status.ok()) return second_status.WithContext("right camera");
  *first_frame = std::move(a);
  *second_frame = std::move(b);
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
