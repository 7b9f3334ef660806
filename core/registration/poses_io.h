#pragma once
// poses.json: one rigid pose per view, world_from_view (mm), rows of the rotation matrix:
//   {"views": [{"name": "view0", "rotation": [[1,0,0],[0,1,0],[0,0,1]], "translation": [0,0,0]}, ...]}
// A view that could not be registered has "registered": false and null rotation and translation.

#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/pose.h"

namespace fringe::registration {

struct NamedPose {
  std::string name;
  bool registered = true;
  geometry::Rigid3 world_from_view;
  /// Extra per-view values written next to the pose (rms_mm, overlap, ...), in this order.
  std::vector<std::pair<std::string, double>> extra;
};

/// Atomic write.
base::Status WritePoses(const std::string& path, const std::vector<NamedPose>& poses);
/// Fails with kBadInput naming the file and the view for a malformed file (a rotation that is not
/// 3×3 or not a rotation, a translation that is not 3 numbers, a missing name).
base::StatusOr<std::vector<NamedPose>> ReadPoses(const std::string& path);

}  // namespace fringe::registration
