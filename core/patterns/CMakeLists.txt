fringe_add_library(patterns
  SOURCES sequence.cc design.cc
  PUBLIC_LINKS fringe::base opencv_core
  PRIVATE_LINKS nlohmann_json::nlohmann_json)
