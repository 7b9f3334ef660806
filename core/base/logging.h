#pragma once
// Logging facade. Core code logs through Log()/FRINGE_LOG; the application decides where messages
// go by installing a sink (the CLI prints to stderr, the GUI queues for its log dock).
//
// Levels: kDebug (developer detail), kInfo (progress a user may want), kWarning (something is off
// but work continues), kError (an operation failed). Messages below the threshold are dropped
// before formatting.
//
//   fringe::base::SetLogSink([](LogLevel l, const std::string& m) { ... });
//   FRINGE_LOG(kInfo) << "decoded " << n << " pixels";

#include <functional>
#include <sstream>
#include <string>

namespace fringe::base {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kOff = 4 };

using LogSink = std::function<void(LogLevel, const std::string&)>;

/// Replaces the sink (thread-safe). An empty function restores the default stderr sink.
void SetLogSink(LogSink sink);
/// Messages below `level` are dropped. Default: kInfo.
void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();
bool LogEnabled(LogLevel level);
void Log(LogLevel level, const std::string& message);
const char* LogLevelName(LogLevel level);

/// Collects one message and sends it to the sink when destroyed.
class LogMessage {
 public:
  explicit LogMessage(LogLevel level) : level_(level) {}
  ~LogMessage() { Log(level_, stream_.str()); }
  std::ostream& stream() { return stream_; }

 private:
  LogLevel level_;
  std::ostringstream stream_;
};

}  // namespace fringe::base

namespace fringe::base {
/// Turns `stream << ...` into void so FRINGE_LOG can be a single expression (`&` binds looser than `<<`).
struct LogVoidify {
  void operator&(std::ostream&) {}
};
}  // namespace fringe::base

// One expression, not an if/else: safe as the body of an unbraced `if`, and free when disabled.
#define FRINGE_LOG(level)                                               \
  !::fringe::base::LogEnabled(::fringe::base::LogLevel::level)          \
      ? (void)0                                                         \
      : ::fringe::base::LogVoidify() & ::fringe::base::LogMessage(::fringe::base::LogLevel::level).stream()
