// gtest main: seeds every random generator so failures reproduce. FRINGE_TEST_SEED overrides.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/core.hpp>
#include <random>

namespace {

// Every test starts from the same generator state, so a test's result does not depend on which
// tests ran before it (or on --gtest_filter).
class ReseedEachTest : public testing::EmptyTestEventListener {
 public:
  explicit ReseedEachTest(unsigned seed) : seed_(seed) {}
  void OnTestStart(const testing::TestInfo&) override {
    std::srand(seed_);
    cv::theRNG().state = seed_;
  }

 private:
  unsigned seed_;
};

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  unsigned seed = 20261212u;
  if (const char* s = std::getenv("FRINGE_TEST_SEED")) seed = static_cast<unsigned>(std::strtoul(s, nullptr, 10));
  testing::UnitTest::GetInstance()->listeners().Append(new ReseedEachTest(seed));
  return RUN_ALL_TESTS();
}
