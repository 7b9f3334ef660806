#pragma once
// One description of every option a scan is decoded, triangulated, filtered, meshed, matched and
// synchronised with (F3D's options schema is the model): its name, type, default, range, unit,
// help, and how to set and get it as text. The CLI's flags (`fringe scan|reconstruct|decode`),
// the studio's option panel and project.json are made from it, and `fringe options --json` prints
// it; a test checks that every option reaches each of them.
//
//   ScanSettings s;
//   Status st = SetOption("decode.min_modulation", "6.5", &s);   // kInvalidArgument naming the option
//   std::string v = GetOption("decode.min_modulation", s);       // "6.5"
//
// Names are "group.field" (the project.json key); each has a CLI flag ("--min-modulation").
// Values as text: numbers in C locale with round-trip precision, bools "true"/"false", choices
// by name.

#include <map>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/devices/sync.h"
#include "core/pipeline/scan.h"

namespace fringe::pipeline {

/// Everything the schema describes: the scan's options and the projector waits.
struct ScanSettings {
  ScanOptions scan;
  devices::SyncOptions sync;
};

enum class OptionType { kBool, kInt, kDouble, kChoice, kText };
const char* OptionTypeName(OptionType t);  ///< "bool", "int", "double", "choice", "text"

struct OptionSpec {
  std::string name;   ///< "decode.min_modulation": project.json's key and the studio's field
  std::string flag;   ///< "--min-modulation": the CLI's flag (without the value)
  std::string label;  ///< "Min. modulation": the studio's label
  OptionType type = OptionType::kDouble;
  std::string group;  ///< decode, graycode, unwrap, references, triangulation, filter, mesh, stereo, sync
  std::string unit;   ///< "DN", "rad", "px", "mm", "ms", "" (none)
  double min = 0, max = 0;           ///< inclusive range of kInt / kDouble
  std::vector<std::string> choices;  ///< kChoice: the names accepted
  std::string help;
  /// The value in `s` as text.
  std::string (*get)(const ScanSettings& s) = nullptr;
  /// Sets the value from text already checked against type, range and choices.
  void (*set)(const std::string& text, ScanSettings* s) = nullptr;

  std::string Default() const;  ///< get() of a default ScanSettings
  /// "min. I'' (8-bit DN) [0, 65535], default 4": the help with unit, range and default.
  std::string LongHelp() const;
};

/// All options, grouped, in a stable order.
const std::vector<OptionSpec>& ScanOptionSchema();
/// nullptr for an unknown name.
const OptionSpec* FindOption(const std::string& name);

/// Parses `text` for `name` and sets it. kInvalidArgument naming the option, what was given and
/// what it accepts (an unknown name, a value of the wrong type, out of range, not a choice).
base::Status SetOption(const std::string& name, const std::string& text, ScanSettings* s);
/// FRINGE_CHECKs that `name` exists.
std::string GetOption(const std::string& name, const ScanSettings& s);

/// Every option's value as text, by name (project.json's "options").
std::map<std::string, std::string> OptionValues(const ScanSettings& s);
/// Sets every value of `values` (unknown names are errors: a file from a newer version says so),
/// then checks the whole (ScanOptions::Check, SyncOptions::Check). `where` prefixes the errors
/// ("project.json: scans[2].options").
base::Status ApplyOptionValues(const std::map<std::string, std::string>& values, ScanSettings* s,
                               const std::string& where = "options");

}  // namespace fringe::pipeline
