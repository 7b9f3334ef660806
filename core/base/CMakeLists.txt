fringe_add_library(base
  SOURCES check.cc status.cc logging.cc job.cc atomic_file.cc image_probe.cc memory.cc structure_check.cc
  PUBLIC_LINKS opencv_core Threads::Threads
  PRIVATE_LINKS opencv_imgcodecs nlohmann_json::nlohmann_json yaml expat)
