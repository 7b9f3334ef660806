#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>
#include <unistd.h>

#include "core/base/atomic_file.h"
#include "core/base/check.h"
#include "core/base/job.h"
#include "core/base/logging.h"
#include "core/base/parallel.h"
#include "core/base/status.h"

namespace fringe::base {
namespace {
namespace fs = std::filesystem;

TEST(Status, CarriesCodeMessageAndContext) {
  EXPECT_TRUE(Status::Ok().ok());
  const Status s = Status::BadInput("frame_003.png: image is 640x480").WithContext("captures");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kBadInput);
  EXPECT_EQ(s.ToString(), "bad input: captures: frame_003.png: image is 640x480");
}

// Messages quote files: a terminal escape in a file's contents is shown, never acted on.
TEST(Status, PrintableEscapesControlCharactersAndKeepsUtf8) {
  EXPECT_EQ(Printable("element '\x1b[2J' in scan.ply"), "element '\\x1b[2J' in scan.ply");
  EXPECT_EQ(Printable("a\tb\nc\x7f"), "a\\x09b\\x0ac\\x7f");
  EXPECT_EQ(Printable("Messung_\xc3\xa4\xe2\x82\xac.ply"), "Messung_\xc3\xa4\xe2\x82\xac.ply");  // ä, €
  EXPECT_EQ(Printable("\xc2\x9b" "2J"), "\\xc2\\x9b2J");  // C1 CSI
  EXPECT_EQ(Printable("\xff\xe2\x82"), "\\xff\\xe2\\x82");  // not UTF-8
}

TEST(StatusOr, HoldsValueOrStatus) {
  StatusOr<int> v = 7;
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v, 7);
  StatusOr<int> e = Status::IoError("disk");
  EXPECT_FALSE(e.ok());
  EXPECT_EQ(e.status().message(), "disk");
}

TEST(Check, ThrowsWithFileAndLine) {
  try {
    FRINGE_CHECK_MSG(1 + 1 == 3, "arithmetic " << 42);
    FAIL() << "no throw";
  } catch (const InternalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("base_test.cc:"), std::string::npos) << what;
    EXPECT_NE(what.find("1 + 1 == 3"), std::string::npos) << what;
    EXPECT_NE(what.find("arithmetic 42"), std::string::npos) << what;
  }
}

TEST(Job, ReportsWeightedProgressAndCancels) {
  std::vector<double> seen;
  JobContext job([&](const Progress& p) {
    seen.push_back(p.fraction);
    return p.fraction < 0.7;  // cancel once past 70 %
  });
  job.SetPlan({{"a", 1}, {"b", 3}});
  ASSERT_TRUE(job.BeginStage("a", 2));
  ASSERT_TRUE(job.Step());
  ASSERT_TRUE(job.Step());
  EXPECT_NEAR(job.fraction(), 0.25, 1e-12);
  ASSERT_TRUE(job.BeginStage("b", 4));
  EXPECT_TRUE(job.Step());   // 0.4375
  EXPECT_TRUE(job.Step());   // 0.625
  EXPECT_FALSE(job.Step());  // 0.8125 -> callback says stop
  EXPECT_TRUE(job.Cancelled());
  EXPECT_FALSE(job.Step());
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);
}

TEST(Job, RequestStopFromAnotherThreadIsSeen) {
  JobContext job;
  job.BeginStage("x", 10);
  std::thread t([&] { job.RequestStop(); });
  t.join();
  EXPECT_FALSE(job.Step());
}

TEST(Logging, SinkReceivesMessagesAtOrAboveLevel) {
  std::vector<std::pair<LogLevel, std::string>> got;
  SetLogSink([&](LogLevel l, const std::string& m) { got.emplace_back(l, m); });
  SetLogLevel(LogLevel::kInfo);
  FRINGE_LOG(kDebug) << "hidden";
  FRINGE_LOG(kWarning) << "shown " << 3;
  SetLogSink(nullptr);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].first, LogLevel::kWarning);
  EXPECT_EQ(got[0].second, "shown 3");
}

TEST(ParallelForRows, CoversEveryRowOnce) {
  std::vector<std::atomic<int>> hits(1001);
  ParallelForRows(1001, [&](int a, int b) {
    for (int r = a; r < b; ++r) hits[r]++;
  }, 7);
  for (auto& h : hits) EXPECT_EQ(h.load(), 1);
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fringe_atomic_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFileTest, FailedWriterKeepsOldFileAndLeavesNoTemp) {
  const std::string path = (dir_ / "out.txt").string();
  ASSERT_TRUE(WriteTextFileAtomically(path, "old").ok());
  const Status s = WriteFileAtomically(path, [](const std::string& temp) {
    std::ofstream(temp) << "half";
    return Status::IoError("simulated failure");
  });
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("out.txt"), std::string::npos);
  EXPECT_EQ(*ReadTextFile(path), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(AtomicFileTest, ThrowingWriterIsReported) {
  const std::string path = (dir_ / "t.txt").string();
  const Status s = WriteFileAtomically(path, [](const std::string&) -> Status {
    throw std::runtime_error("boom");
  });
  EXPECT_FALSE(s.ok());
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(AtomicFileTest, MissingFolderAndMissingFileAreClear) {
  EXPECT_NE(WriteTextFileAtomically((dir_ / "nope" / "x.txt").string(), "x").message().find("does not exist"),
            std::string::npos);
  EXPECT_NE(ReadTextFile((dir_ / "absent.json").string()).status().message().find("absent.json"),
            std::string::npos);
  EXPECT_EQ(LowerExtension("/a/b/Scan.PLY"), "ply");
}

}  // namespace
}  // namespace fringe::base
