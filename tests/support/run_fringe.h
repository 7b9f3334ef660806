#pragma once
// Runs the `fringe` CLI in-process (RunCli) and captures its exit code, stdout and stderr.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/fringe/cli.h"

namespace fringe::testing_support {

struct Result {
  int code = -1;
  std::string out, err;
  /// The last stdout line (the --json summary).
  nlohmann::json Json() const {
    const size_t nl = out.find_last_of('\n', out.size() - 2);
    return nlohmann::json::parse(nl == std::string::npos ? out : out.substr(nl + 1));
  }
};

inline Result RunFringe(std::vector<std::string> args) {
  args.insert(args.begin(), "fringe");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  Result r;
  r.code = cli::RunCli(static_cast<int>(argv.size()), argv.data());
  r.out = testing::internal::GetCapturedStdout();
  r.err = testing::internal::GetCapturedStderr();
  return r;
}

}  // namespace fringe::testing_support
