#pragma once
// Shared by the fuzz targets: the loaders under test read files (they check that the path is a
// regular file of bounded size), so each input is written to one scratch file per process first.
// Built two ways (tests/fuzz/CMakeLists.txt): with libFuzzer (clang, -fsanitize=fuzzer) by
// scripts/fuzz.sh, and with replay_main.cc as a plain program that ctest runs on the regression
// inputs in tests/fuzz/corpus/<target>/.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace fringe::fuzz {

/// A folder private to this process, under $TMPDIR (or /tmp); removed at exit.
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/fringe-fuzz-XXXXXX";
    if (!mkdtemp(pattern.data())) {
      std::perror("fringe fuzz: mkdtemp");
      std::abort();
    }
    return pattern;
  }();
  return dir;
}

/// Writes `data` to ScratchDir()/name (replacing it) and returns the path.
inline std::string WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  std::string path = ScratchDir() + "/" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(("fringe fuzz: " + path).c_str());
    std::abort();
  }
  return path;
}

}  // namespace fringe::fuzz
