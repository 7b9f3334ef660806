# Google Benchmark binary for the per-pixel kernels (built with the tests, run by hand):
#   build/bench/fringe_benchmarks --benchmark_repetitions=5 --benchmark_report_aggregates_only
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: bench/ skipped")
  return()
endif()
add_executable(fringe_benchmarks kernels_benchmark.cc)
target_link_libraries(fringe_benchmarks PRIVATE fringe::pipeline benchmark::benchmark)
if(TARGET opencv_structured_light)
  target_link_libraries(fringe_benchmarks PRIVATE opencv_structured_light)
  target_compile_definitions(fringe_benchmarks PRIVATE FRINGE_HAVE_CV_STRUCTURED_LIGHT=1)
endif()
fringe_set_options(fringe_benchmarks)
