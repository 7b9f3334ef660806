#include "core/registration/poses_io.h"

#include <nlohmann/json.hpp>

#include <cmath>

#include "core/base/structure_check.h"
#include "core/base/atomic_file.h"

namespace fringe::registration {
using base::Status;
using nlohmann::json;

Status WritePoses(const std::string& path, const std::vector<NamedPose>& poses) {
  json views = json::array();
  for (const auto& p : poses) {
    json v = {{"name", p.name}};
    if (p.registered) {
      json r = json::array();
      for (int i = 0; i < 3; ++i)
        r.push_back({p.world_from_view.rotation(i, 0), p.world_from_view.rotation(i, 1), p.world_from_view.rotation(i, 2)});
      v["rotation"] = r;
      v["translation"] = {p.world_from_view.translation.x(), p.world_from_view.translation.y(),
                          p.world_from_view.translation.z()};
    } else {
      v["registered"] = false;
      v["rotation"] = nullptr;
      v["translation"] = nullptr;
    }
    for (const auto& [key, value] : p.extra) v[key] = std::isfinite(value) ? json(value) : json(nullptr);
    views.push_back(v);
  }
  return base::WriteTextFileAtomically(path, json({{"views", views}}).dump(2) + "\n");
}

base::StatusOr<std::vector<NamedPose>> ReadPoses(const std::string& path) {
  auto text = base::ReadTextFile(path, size_t{64} << 20);
  if (!text.ok()) return text.status();
  FRINGE_RETURN_IF_ERROR(base::CheckStructure(path, *text, {16}));
  json j;
  try {
    j = json::parse(*text);
  } catch (const json::exception& e) {
    return Status::BadInput(path + ": not JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("views") || !j["views"].is_array())
    return Status::BadInput(path + ": expected {\"views\": [...]}");
  std::vector<NamedPose> out;
  int index = 0;
  for (const auto& v : j["views"]) {
    const std::string where = path + ": views[" + std::to_string(index++) + "]";
    if (!v.is_object() || !v.contains("name") || !v["name"].is_string()) return Status::BadInput(where + ": no \"name\"");
    NamedPose p;
    p.name = v["name"].get<std::string>();
    p.registered = !(v.contains("registered") && v["registered"].is_boolean() && !v["registered"].get<bool>());
    if (p.registered) {
      const json& r = v.contains("rotation") ? v["rotation"] : json();
      const json& t = v.contains("translation") ? v["translation"] : json();
      if (!r.is_array() || r.size() != 3) return Status::BadInput(where + " '" + p.name + "': \"rotation\" must be 3 rows of 3 numbers");
      for (int i = 0; i < 3; ++i) {
        if (!r[i].is_array() || r[i].size() != 3) return Status::BadInput(where + " '" + p.name + "': \"rotation\" must be 3 rows of 3 numbers");
        for (int k = 0; k < 3; ++k) {
          if (!r[i][k].is_number()) return Status::BadInput(where + " '" + p.name + "': \"rotation\" must be 3 rows of 3 numbers");
          p.world_from_view.rotation(i, k) = r[i][k].get<double>();
        }
      }
      const Eigen::Matrix3d& m = p.world_from_view.rotation;
      if (!m.allFinite() || (m * m.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 || m.determinant() < 0)
        return Status::BadInput(where + " '" + p.name + "': \"rotation\" is not a rotation matrix");
      if (!t.is_array() || t.size() != 3 || !t[0].is_number() || !t[1].is_number() || !t[2].is_number())
        return Status::BadInput(where + " '" + p.name + "': \"translation\" must be 3 numbers (mm)");
      p.world_from_view.translation = Eigen::Vector3d(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
      if (!p.world_from_view.translation.allFinite()) return Status::BadInput(where + " '" + p.name + "': \"translation\" is not finite");
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace fringe::registration
