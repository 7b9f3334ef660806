// gtest main: seeds every random generator so failures reproduce. FRINGE_TEST_SEED overrides.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/core.hpp>
#include <random>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  unsigned seed = 20261212u;
  if (const char* s = std::getenv("FRINGE_TEST_SEED")) seed = static_cast<unsigned>(std::strtoul(s, nullptr, 10));
  std::srand(seed);
  cv::theRNG().state = seed;
  return RUN_ALL_TESTS();
}
