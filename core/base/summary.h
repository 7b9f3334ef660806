#pragma once
// Summary: what a finished job reports besides its result (Ceres Solver::Summary style).

#include <map>
#include <sstream>
#include <string>

#include "core/base/status.h"

namespace fringe::base {

struct Summary {
  Status status;                              ///< ok, or why the job stopped
  std::map<std::string, double> statistics;   ///< named figures ("points", "decode_ms", ...)

  /// "ok: decode_ms=8.2 points=1298391 ..." (statistics in name order).
  std::string BriefReport() const {
    std::ostringstream os;
    os << status.ToString();
    for (const auto& [name, value] : statistics) os << " " << name << "=" << value;
    return os.str();
  }
};

}  // namespace fringe::base
