#pragma once
// Programmer-error checks. FRINGE_CHECK throws fringe::base::InternalError with "[file:line]";
// it never aborts, so a GUI session survives a bug in one job.

#include <sstream>
#include <stdexcept>
#include <string>

namespace fringe::base {

/// Thrown for violated preconditions and invariants (bugs), never for bad user input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] void ThrowCheckFailure(const char* file, int line, const char* expr,
                                    const std::string& message);

}  // namespace fringe::base

#define FRINGE_CHECK(cond)                                                 \
  do {                                                                     \
    if (!(cond)) ::fringe::base::ThrowCheckFailure(__FILE__, __LINE__, #cond, ""); \
  } while (0)

#define FRINGE_CHECK_MSG(cond, msg)                                        \
  do {                                                                     \
    if (!(cond)) {                                                         \
      std::ostringstream fringe_check_os_;                                 \
      fringe_check_os_ << msg;                                             \
      ::fringe::base::ThrowCheckFailure(__FILE__, __LINE__, #cond,         \
                                        fringe_check_os_.str());           \
    }                                                                      \
  } while (0)
