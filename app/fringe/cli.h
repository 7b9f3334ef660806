#pragma once
// The `fringe` command table. Each subcommand registers its options on a CLI11 sub-app and
// returns an exit code: 0 ok, 1 failure (bad input, no signal, i/o), 2 usage, 3 internal error,
// 130 cancelled. `--json` makes the last line of stdout a machine-readable summary.

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/base/job.h"
#include "core/base/status.h"
#include "core/decode/decoder.h"
#include "core/devices/factory.h"
#include "core/devices/sync.h"
#include "core/pipeline/options_schema.h"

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
/// {"rotation": [[3], [3], [3]], "translation": [x, y, z]} (the CLI's JSON of a pose).
nlohmann::json PoseJson(const geometry::Rigid3& pose);

/// A CLI11 check: a finite number in [lo, hi] (CLI::Range lets NaN through).
CLI::Validator FiniteIn(double lo, double hi);
/// An option `name` taking WIDTHxHEIGHT in pixels, each side in [min_side, 16384], into *width and
/// *height (which must outlive the parse); another text is a usage error naming the option.
CLI::Option* AddSizeOption(CLI::App* app, const std::string& name, int min_side, int* width, int* height,
                           const std::string& help);
/// The schema's options as flags (pipeline::ScanOptionSchema(): one flag per option, its help
/// with unit, range and default), and three older spellings: --depth-range MIN,MAX,
/// --stripe-centres (--refine-edges false) and --colour-calib FILE.
struct UnwrapFlags {
  std::map<std::string, std::string> given;  ///< schema name -> the text given on the command line
  std::string depth, colour_calib;
  bool stripe_centres = false;
};
/// A flag for every schema option of `groups` (empty: every group).
void AddOptionFlags(CLI::App* app, UnwrapFlags* flags, const std::vector<std::string>& groups);
/// Applies the flags given to `settings` (kInvalidArgument naming the flag), then checks them.
base::Status ApplyOptionFlags(const UnwrapFlags& flags, pipeline::ScanSettings* settings);
/// The decode groups (decode, unwrap, references, graycode) for fringe decode and stream.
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

/// The real-camera options of fringe scan and fringe latency, and with `sync` the waits.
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
