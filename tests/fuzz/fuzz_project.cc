// Fuzz target: project.json (the manifest of a project folder). Paths in it must never lead
// outside the folder; what it accepts is then opened scan by scan (the files are missing, so each
// scan must fail cleanly).
#include <cstdint>

#include "core/pipeline/project.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)fringe::fuzz::WriteInput("project.json", data, size);
  const std::string& dir = fringe::fuzz::ScratchDir();
  auto project = fringe::pipeline::LoadProject(dir);
  if (project.ok()) {
    for (const auto& scan : project->scans) {
      fringe::pipeline::LoadScanOptions options;
      (void)fringe::pipeline::LoadProjectScan(dir, scan, options);
    }
  }
  return 0;
}
