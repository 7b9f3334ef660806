add_subdirectory(fringe)
if(FRINGE_BUILD_GUI)
  add_subdirectory(studio)
endif()
