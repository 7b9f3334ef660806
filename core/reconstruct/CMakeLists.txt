fringe_add_library(reconstruct
  SOURCES triangulator.cc cubic.cc
  PUBLIC_LINKS fringe::decode fringe::geometry fringe::base opencv_core)
