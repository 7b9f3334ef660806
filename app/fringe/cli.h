#pragma once
// The `fringe` command table. Each subcommand registers its options on a CLI11 sub-app and
// returns an exit code: 0 ok, 1 failure (bad input, no signal, i/o), 2 usage, 3 internal error,
// 130 cancelled. `--json` makes the last line of stdout a machine-readable summary.

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/decode/decoder.h"
#include "core/devices/factory.h"
#include "core/devices/sync.h"

namespace fringe::cli {

struct Command {
  const char* name;
  const char* help;
  /// Adds options to `app` and returns the function that runs the command once parsed.
  std::function<std::function<int()>(CLI::App* app)> setup;
};

const std::vector<Command>& Commands();
/// Runs `fringe` with the given arguments (argv[0] included); used by main() and tests.
int RunCli(int argc, char** argv);

/// Prints "fringe: <message>" to stderr and maps the status to an exit code.
int Fail(const base::Status& status);
/// Prints JSON (one line) or nothing.
void PrintJson(const nlohmann::json& j);

/// A CLI11 check: a finite number in [lo, hi] (CLI::Range lets NaN through).
CLI::Validator FiniteIn(double lo, double hi);
/// --unwrap, --absolute, --search-window, --depth-range and --colour-calib of fringe
/// decode/reconstruct/scan;
/// the returned function applies the parsed strings to the options (false + message on error).
struct UnwrapFlags {
  std::string unwrap = "auto", absolute = "auto", window, depth;
  std::string colour_calib;  ///< --colour-calib: crosstalk compensation of colour single shots
  std::string mrf = "m1", smoothness = "l1";  ///< Gray code alone: labelling and MRF smoothness
  double xi = 0.4, k_c = 0.1, k_r = 15, rho = 0;
  int margin = 1;
  uint64_t seed = 1;
  bool stripe_centres = false;  ///< Gray code alone: no sub-pixel refinement by the stripe edges
};
void AddUnwrapOptions(CLI::App* app, UnwrapFlags* flags);
base::Status ApplyUnwrapOptions(const UnwrapFlags& flags, decode::DecodeOptions* options);
/// The JSON of how one direction was unwrapped and made absolute (null when absent).
nlohmann::json UnwrapJson(const decode::DirectionMaps& d);
/// The JSON of a Gray code alone (confident_fraction, icm_iterations, energy, …), null when absent.
nlohmann::json GrayJson(const decode::DirectionMaps& d);
/// Prints the decoder's notes (markers not found, regions left out) to stderr.
void PrintDecodeNotes(const decode::DecodeResult& r);

/// Expands shell-style patterns (quoted so the shell leaves them) and plain paths, in order;
/// kBadInput for a pattern that matches nothing (commands_calibrate.cc).
base::Status ExpandImages(const std::vector<std::string>& patterns, std::vector<std::string>* out);
/// --progress: percent, stage and message on one stderr line (empty when `on` is false).
base::ProgressCallback ProgressToStderr(bool on);

/// The real-camera and synchronisation options of fringe scan and fringe latency.
void AddCameraOptions(CLI::App* app, devices::DeviceOptions* device, devices::SyncOptions* sync);

// Registered in their own files.
std::function<int()> SetupBench(CLI::App* app);
std::function<int()> SetupDevices(CLI::App* app);  // commands_devices.cc
std::function<int()> SetupLatency(CLI::App* app);
std::function<int()> SetupStream(CLI::App* app);  // commands_stream.cc
std::function<int()> SetupRegister(CLI::App* app);  // commands_register.cc
std::function<int()> SetupOmni(CLI::App* app);       // commands_omni.cc
std::function<int()> SetupCalibrateOmni(CLI::App* omni);  // commands_omni.cc: `calibrate omni`

}  // namespace fringe::cli
