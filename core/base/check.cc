#include "core/base/check.h"

#include <cstring>

namespace fringe::base {

void ThrowCheckFailure(const char* file, int line, const char* expr, const std::string& message) {
  const char* slash = std::strrchr(file, '/');
  std::ostringstream os;
  os << "[" << (slash ? slash + 1 : file) << ":" << line << "] check failed: " << expr;
  if (!message.empty()) os << " (" << message << ")";
  throw InternalError(os.str());
}

}  // namespace fringe::base
