# The command-line tool: a table of subcommands over the core (COLMAP exe/colmap.cc style).
add_library(fringe_cli STATIC commands.cc commands_scan.cc commands_calibrate.cc commands_devices.cc commands_stream.cc
            commands_experiment.cc commands_register.cc commands_omni.cc bench.cc)
target_include_directories(fringe_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fringe_cli PUBLIC fringe::pipeline fringe::registration CLI11::CLI11 nlohmann_json::nlohmann_json
                                 opencv_imgcodecs opencv_calib3d)
if(OpenCV_structured_light_FOUND OR TARGET opencv_structured_light)
  target_link_libraries(fringe_cli PRIVATE opencv_structured_light)
  target_compile_definitions(fringe_cli PRIVATE FRINGE_HAVE_CV_STRUCTURED_LIGHT=1)
endif()
if(TARGET opencv_phase_unwrapping)
  target_link_libraries(fringe_cli PRIVATE opencv_phase_unwrapping)
  target_compile_definitions(fringe_cli PRIVATE FRINGE_HAVE_CV_PHASE_UNWRAPPING=1)
endif()
fringe_set_options(fringe_cli)

add_executable(fringe main.cc)
target_link_libraries(fringe PRIVATE fringe_cli)
fringe_set_options(fringe)
install(TARGETS fringe RUNTIME DESTINATION bin COMPONENT runtime)
