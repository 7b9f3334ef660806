fringe_add_library(reconstruct
  SOURCES triangulator.cc cubic.cc stereo_phase.cc stereo_visibility.cc
  PUBLIC_LINKS fringe::decode fringe::geometry fringe::base opencv_core)
