// The option schema: every option's text round-trips, its range and type are enforced with the
// option named, and every option reaches project.json and comes back.
#include "core/pipeline/options_schema.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>

#include "core/pipeline/project.h"

namespace fringe::pipeline {
namespace {
namespace fs = std::filesystem;

// A valid value other than the default for every option (a number moved inside its range, the
// other bool, the next choice).
std::map<std::string, std::string> NonDefaults() {
  std::map<std::string, std::string> out;
  for (const auto& o : ScanOptionSchema()) {
    const std::string d = o.Default();
    switch (o.type) {
      case OptionType::kBool: out[o.name] = d == "true" ? "false" : "true"; break;
      case OptionType::kInt: {
        const long long v = std::stoll(d);
        out[o.name] = std::to_string(v + 1 <= o.max ? v + 1 : v - 1);
        break;
      }
      case OptionType::kDouble: {
        const double v = std::stod(d);
        double n = v > 0 ? v * 1.5 : o.min + 0.5 * (o.max - o.min);
        if (n > o.max) n = 0.5 * (v + o.min);
        char buf[64];
        std::snprintf(buf, sizeof(buf), "%.6g", n);
        out[o.name] = buf;
        break;
      }
      case OptionType::kChoice: {
        size_t i = 0;
        while (i < o.choices.size() && o.choices[i] != d) ++i;
        out[o.name] = o.choices[(i + 1) % o.choices.size()];
        break;
      }
      case OptionType::kText: out[o.name] = o.name == "decode.spatial.reference" ? "5,6" : "10,20,30,40"; break;
    }
  }
  return out;
}

TEST(OptionSchema, NamesFlagsAndDefaultsAreConsistent) {
  std::set<std::string> names, flags;
  ScanSettings defaults;
  std::string why;
  ASSERT_TRUE(defaults.scan.Check(&why)) << why;
  for (const auto& o : ScanOptionSchema()) {
    EXPECT_TRUE(names.insert(o.name).second) << "two options named " << o.name;
    EXPECT_TRUE(flags.insert(o.flag).second) << "two options with the flag " << o.flag;
    EXPECT_EQ(o.flag.rfind("--", 0), 0u) << o.flag;
    EXPECT_EQ(o.name.rfind(o.group == "stereo" || o.group == "sync" || o.group == "filter" || o.group == "mesh" ||
                                   o.group == "triangulation"
                               ? o.group
                               : "decode",
                           0),
              0u)
        << o.name << " in group " << o.group;
    EXPECT_FALSE(o.help.empty() || o.label.empty()) << o.name;
    // The default's text sets the default again (the text form is exact).
    ScanSettings s;
    ASSERT_TRUE(SetOption(o.name, o.Default(), &s).ok()) << o.name << " = '" << o.Default() << "'";
    EXPECT_EQ(OptionValues(s), OptionValues(defaults)) << o.name;
    if (o.type == OptionType::kInt || o.type == OptionType::kDouble) {
      EXPECT_LE(o.min, std::stod(o.Default())) << o.name;
      EXPECT_GE(o.max, std::stod(o.Default())) << o.name;
    }
    if (o.type == OptionType::kChoice)
      EXPECT_NE(std::find(o.choices.begin(), o.choices.end(), o.Default()), o.choices.end()) << o.name;
  }
  EXPECT_GE(ScanOptionSchema().size(), 60u);
  // Every field the studio's scan panel sets is in the schema.
  for (const char* n : {"decode.min_modulation", "decode.min_gamma", "decode.max_unwrap_residual", "triangulation.method",
                        "decode.references.search_window", "sync.latency_ms", "sync.settle_ms"})
    EXPECT_NE(FindOption(n), nullptr) << n;
}

TEST(OptionSchema, BadValuesAreRefusedNamingTheOption) {
  ScanSettings s;
  struct Case {
    const char *name, *text, *expected;
  };
  for (const Case& c : std::vector<Case>{
           {"decode.min_modulation", "-1", "decode.min_modulation: '-1' is not a number in [0, 65535]"},
           {"decode.min_modulation", "4,5", "decode.min_modulation: '4,5' is not a number"},
           {"decode.min_gamma", "nan", "decode.min_gamma: 'nan' is not a number"},
           {"decode.edge_erosion_px", "1.5", "decode.edge_erosion_px: '1.5' is not a whole number in [0, 16]"},
           {"decode.edge_erosion_px", "17", "is not a whole number in [0, 16]"},
           {"decode.unwrap", "spiral", "decode.unwrap: 'spiral' is not one of auto, temporal, gray, quality, raster"},
           {"filter.enabled", "maybe", "filter.enabled: 'maybe' is not true or false"},
           {"decode.references.search_window", "1,2,0,4", "W, H > 0"},
           {"decode.spatial.reference", "3", "X,Y pixels"},
           {"decode.nothing", "1", "decode.nothing: no such option"}}) {
    const base::Status st = SetOption(c.name, c.text, &s);
    ASSERT_FALSE(st.ok()) << c.name << " = " << c.text;
    EXPECT_EQ(st.code(), base::StatusCode::kInvalidArgument);
    EXPECT_NE(st.message().find(c.expected), std::string::npos) << st.ToString();
  }
  EXPECT_EQ(OptionValues(s), OptionValues(ScanSettings{}));  // nothing was set
  // Values that are valid one by one but not together are refused by the whole's Check.
  const base::Status crossed =
      ApplyOptionValues({{"triangulation.min_depth_mm", "900"}, {"triangulation.max_depth_mm", "800"}}, &s, "scan 3");
  EXPECT_FALSE(crossed.ok());
  EXPECT_EQ(crossed.message().rfind("scan 3: ", 0), 0u) << crossed.ToString();
}

TEST(OptionSchema, EveryOptionReachesProjectJsonAndComesBack) {
  const fs::path dir = fs::temp_directory_path() / ("fringe_schema_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ScanPlan plan;
  plan.device.source = "plane500";
  plan.device.camera_width = 160, plan.device.camera_height = 128;
  auto prepared = PrepareScan(plan);
  ASSERT_TRUE(prepared.ok()) << prepared.status().ToString();
  auto result = std::make_shared<ScanResult>();
  ASSERT_TRUE(RunPreparedScan(*prepared, nullptr, result.get()).ok());
  // The setup as a scan made with every option changed records it.
  ScanSettings changed;
  const auto values = NonDefaults();
  ASSERT_TRUE(ApplyOptionValues(values, &changed).ok()) << ApplyOptionValues(values, &changed).ToString();
  result->setup.options = changed.scan;
  result->setup.sync = changed.sync;
  ASSERT_TRUE(AppendScanToProject(dir.string(), "all options", result).ok());
  auto project = LoadProject(dir.string());
  ASSERT_TRUE(project.ok()) << project.status().ToString();
  EXPECT_EQ(project->scans[0].options, values);
  LoadScanOptions lo;
  lo.captures = false;
  auto back = LoadProjectScan(dir.string(), project->scans[0], lo);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(OptionValues({back->setup.options, back->setup.sync}), values);
  for (const auto& [name, value] : values) EXPECT_NE(value, FindOption(name)->Default()) << name;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fringe::pipeline
