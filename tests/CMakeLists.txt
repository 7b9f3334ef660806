find_package(GTest REQUIRED)

# gtest main that seeds every random generator (COLMAP gtest_main.cc style).
add_library(fringe_test_main STATIC test_main.cc)
target_link_libraries(fringe_test_main PUBLIC GTest::gtest opencv_core)
target_include_directories(fringe_test_main PUBLIC ${PROJECT_SOURCE_DIR})

set(FRINGE_ALL fringe::pipeline)
fringe_add_test(base_test SOURCES base/base_test.cc LINKS fringe::base)
fringe_add_test(geometry_test SOURCES geometry/camera_test.cc geometry/calibration_io_test.cc LINKS fringe::geometry)
fringe_add_test(patterns_test SOURCES patterns/sequence_test.cc LINKS fringe::patterns)
fringe_add_test(decode_test SOURCES decode/phase_test.cc decode/unwrap_test.cc LINKS fringe::decode fringe::sim)
fringe_add_test(reconstruct_test SOURCES reconstruct/triangulator_test.cc LINKS ${FRINGE_ALL})
fringe_add_test(mesh_test SOURCES mesh/mesh_test.cc LINKS fringe::mesh)
fringe_add_test(sim_test SOURCES sim/sim_test.cc LINKS fringe::sim)
fringe_add_test(pipeline_test SOURCES pipeline/scan_test.cc LINKS ${FRINGE_ALL} LABELS "unit;slow")
fringe_add_test(cli_test SOURCES app/cli_test.cc LINKS fringe_cli LABELS "unit;slow")

# Core must stay Qt- and VTK-free: fail on any #include <Q...> / <vtk...> under core/.
add_test(NAME core_layering
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/core_layering_test.cmake)
set_tests_properties(core_layering PROPERTIES LABELS unit)

# The installed core is usable from another project (packaging/consumer).
add_test(NAME packaging_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/packaging_consumer_test.cmake)
set_tests_properties(packaging_consumer PROPERTIES LABELS "packaging;slow" TIMEOUT 600)
