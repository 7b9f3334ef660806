#include "core/base/job.h"

#include <algorithm>

namespace fringe::base {

void JobContext::SetPlan(std::initializer_list<std::pair<const char*, double>> stages) {
  plan_.clear();
  double total = 0.0;
  for (const auto& s : stages) total += s.second;
  for (const auto& s : stages) plan_.emplace_back(s.first, total > 0 ? s.second / total : 0.0);
}

bool JobContext::BeginStage(const std::string& stage, int steps, const std::string& message) {
  stage_start_ = 0.0;
  stage_weight_ = plan_.empty() ? 1.0 : 0.0;
  for (const auto& p : plan_) {
    if (p.first == stage) {
      stage_weight_ = p.second;
      break;
    }
    stage_start_ += p.second;
  }
  if (plan_.empty()) stage_start_ = 0.0;
  stage_ = stage;
  steps_ = std::max(steps, 1);
  step_ = 0;
  fraction_ = stage_start_;
  return Report(message);
}

bool JobContext::Step(const std::string& message) {
  step_ = std::min(step_ + 1, steps_);
  fraction_ = stage_start_ + stage_weight_ * static_cast<double>(step_) / steps_;
  return Report(message);
}

bool JobContext::Report(const std::string& message) {
  if (stop_) return false;
  if (callback_) {
    Progress p;
    p.fraction = std::clamp(fraction_, 0.0, 1.0);
    p.stage = stage_;
    p.message = message;
    if (!callback_(p)) stop_ = true;
  }
  return !stop_;
}

}  // namespace fringe::base
