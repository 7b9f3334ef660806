#pragma once
// Parallel loops over image rows (OpenCV's thread pool, so kernels share one pool with OpenCV).

#include <opencv2/core/utility.hpp>

#include <algorithm>

namespace fringe::base {

/// Calls body(row_begin, row_end) on disjoint row blocks of [0, rows) in parallel.
/// `rows_per_task` bounds the block size so work stays balanced on few cores.
template <typename Body>
void ParallelForRows(int rows, Body&& body, int rows_per_task = 32) {
  if (rows <= 0) return;
  const int tasks = std::max(1, (rows + rows_per_task - 1) / rows_per_task);
  cv::parallel_for_(cv::Range(0, tasks), [&](const cv::Range& r) {
    const int begin = r.start * rows_per_task;
    const int end = std::min(rows, r.end * rows_per_task);
    if (begin < end) body(begin, end);
  });
}

}  // namespace fringe::base
