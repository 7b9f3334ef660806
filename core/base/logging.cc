#include "core/base/logging.h"

#include <atomic>
#include <iostream>
#include <mutex>

#include "core/base/status.h"

namespace fringe::base {
namespace {

struct LogState {
  std::mutex mutex;
  LogSink sink;
  std::atomic<int> level{static_cast<int>(LogLevel::kInfo)};
};

LogState& State() {
  static LogState state;
  return state;
}

}  // namespace

const char* LogLevelName(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug: return "debug";
    case LogLevel::kInfo: return "info";
    case LogLevel::kWarning: return "warning";
    case LogLevel::kError: return "error";
    case LogLevel::kOff: return "off";
  }
  return "?";
}

void SetLogSink(LogSink sink) {
  std::lock_guard<std::mutex> lock(State().mutex);
  State().sink = std::move(sink);
}

void SetLogLevel(LogLevel level) { State().level = static_cast<int>(level); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(State().level.load()); }
bool LogEnabled(LogLevel level) { return static_cast<int>(level) >= State().level.load(); }

void Log(LogLevel level, const std::string& message) {
  if (!LogEnabled(level)) return;
  std::lock_guard<std::mutex> lock(State().mutex);
  if (State().sink) {
    State().sink(level, message);
  } else {
    std::cerr << "[" << LogLevelName(level) << "] " << Printable(message) << "\n";
  }
}

}  // namespace fringe::base
