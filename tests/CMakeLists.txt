find_package(GTest REQUIRED)
include(GoogleTest)

# gtest main that seeds every random generator (COLMAP gtest_main.cc style).
add_library(fringe_test_main STATIC test_main.cc)
target_link_libraries(fringe_test_main PUBLIC GTest::gtest opencv_core)
target_include_directories(fringe_test_main PUBLIC ${PROJECT_SOURCE_DIR})

set(FRINGE_ALL fringe::pipeline)
fringe_add_test(base_test SOURCES base/base_test.cc LINKS fringe::base)
fringe_add_test(geometry_test SOURCES geometry/camera_test.cc geometry/calibration_io_test.cc geometry/sensor_test.cc LINKS fringe::geometry)
fringe_add_test(patterns_test SOURCES patterns/sequence_test.cc LINKS fringe::patterns)
fringe_add_test(decode_test SOURCES decode/phase_test.cc decode/unwrap_test.cc decode/spatial_unwrap_test.cc
                 decode/absolute_phase_test.cc LINKS fringe::decode fringe::sim)
fringe_add_test(graycode_test SOURCES decode/graycode_test.cc LINKS fringe::pipeline)
fringe_add_test(reconstruct_test SOURCES reconstruct/triangulator_test.cc LINKS ${FRINGE_ALL})
fringe_add_test(calib_test SOURCES calib/calibration_test.cc LINKS fringe::pipeline)
fringe_add_test(omni_test SOURCES calib/omni_test.cc LINKS fringe::calib opencv_imgcodecs LABELS "unit;realdata")
target_compile_definitions(omni_test PRIVATE FRINGE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
fringe_add_test(mesh_test SOURCES mesh/mesh_test.cc LINKS fringe::mesh)
fringe_add_test(sim_test SOURCES sim/sim_test.cc LINKS fringe::sim)
fringe_add_test(registration_test SOURCES registration/registration_test.cc LINKS ${FRINGE_ALL} fringe::registration)
fringe_add_test(pipeline_test SOURCES pipeline/scan_test.cc pipeline/calibrate_test.cc pipeline/colour_test.cc
                 pipeline/live3d_test.cc pipeline/project_replay_test.cc pipeline/options_schema_test.cc LINKS ${FRINGE_ALL} LABELS "unit;slow")
fringe_add_test(capture_test SOURCES pipeline/capture_test.cc pipeline/preview_test.cc LINKS ${FRINGE_ALL})
fringe_add_test(devices_test SOURCES devices/devices_test.cc devices/capture_files_test.cc LINKS ${FRINGE_ALL} opencv_videoio opencv_imgcodecs)
# Aravis's fake GigE camera on loopback, in a private network namespace.
add_executable(aravis_test devices/aravis_test.cc)
target_link_libraries(aravis_test PRIVATE ${FRINGE_ALL} fringe_test_main GTest::gtest)
fringe_set_options(aravis_test)
# One ctest entry per test case (Aravis.<case>), each in its own namespace with its own fake.
# RUN_SERIAL only for the one that times the fake camera's answers to triggers against the
# projector's latency, which a loaded machine delays (docs/devices.md); the others wait on the
# fake's timeouts and run beside the rest of the suite.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/devices/aravis_test.cc aravis_cases REGEX "^TEST_F\\(Aravis, [A-Za-z0-9_]+\\)")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/devices/aravis_test.cc)
foreach(line ${aravis_cases})
  string(REGEX REPLACE "^TEST_F\\(Aravis, ([A-Za-z0-9_]+)\\).*" "\\1" case "${line}")
  add_test(NAME Aravis.${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/devices/in_netns.sh $<TARGET_FILE:aravis_test>
           --gtest_filter=Aravis.${case} --gtest_brief=1)
  set_tests_properties(Aravis.${case} PROPERTIES LABELS "unit;devices" SKIP_RETURN_CODE 77 TIMEOUT 300)
  if(case MATCHES "Trigger")
    set_tests_properties(Aravis.${case} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()
fringe_add_test(cli_test SOURCES app/cli_test.cc LINKS fringe_cli fringe::registration LABELS "unit;slow")
target_compile_definitions(cli_test PRIVATE FRINGE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
fringe_add_test(reliability_test SOURCES app/reliability_test.cc LINKS fringe_cli LABELS "unit;reliability")
target_compile_definitions(reliability_test PRIVATE FRINGE_CLI_PATH="$<TARGET_FILE:fringe>"
                           FRINGE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
add_dependencies(reliability_test fringe)
# A project folder is the user's: clean-up, links, manifests, concurrent writers (issue 28).
fringe_add_test(project_safety_test SOURCES app/project_safety_test.cc LINKS fringe_cli LABELS "unit;reliability")
target_compile_definitions(project_safety_test PRIVATE FRINGE_CLI_PATH="$<TARGET_FILE:fringe>")
add_dependencies(project_safety_test fringe)
# 20 SIGKILLs during `fringe scan --project`: the project always reopens unmixed.
fringe_add_test(kill_test SOURCES app/kill_test.cc LINKS fringe_cli LABELS "slow;reliability")
target_compile_definitions(kill_test PRIVATE FRINGE_CLI_PATH="$<TARGET_FILE:fringe>")
add_dependencies(kill_test fringe)
# Real captures from ../shared/data (skipped with a reason when absent; FRINGE_DATA_DIR overrides).
fringe_add_test(realdata_test SOURCES realdata/procam_slstudio_test.cc LINKS fringe_cli opencv_imgcodecs LABELS "realdata;slow")
target_compile_definitions(realdata_test PRIVATE FRINGE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")

# Regression inputs of the fuzz targets, replayed without libFuzzer.
add_subdirectory(fuzz)

# The whole suite again under ASan + UBSan + LeakSanitizer (build-asan/, about 1 h 20 min on 2 cores):
# `scripts/test.sh -L sanitize`; the default run leaves it out.
add_test(NAME sanitize_suite COMMAND ${PROJECT_SOURCE_DIR}/scripts/sanitize.sh)
set_tests_properties(sanitize_suite PROPERTIES LABELS sanitize TIMEOUT 7200)

# Core must stay Qt- and VTK-free: fail on any #include <Q...> / <vtk...> under core/.
add_test(NAME core_layering
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/core_layering_test.cmake)
set_tests_properties(core_layering PROPERTIES LABELS unit)

# The installed core is usable from another project (packaging/consumer).
add_test(NAME packaging_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
          "-DCONSUMER_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/packaging_consumer_test.cmake)
set_tests_properties(packaging_consumer PROPERTIES LABELS "packaging;slow" TIMEOUT 600)

# GUI tests: real widgets under Xvfb (OpenGL through Mesa), the projector window on Qt's
# offscreen platform with two configured screens.
if(FRINGE_BUILD_GUI)
  find_program(XVFB_RUN xvfb-run REQUIRED)
  set(CMAKE_AUTOMOC ON)
  set(FRINGE_XVFB ${XVFB_RUN} -a -s "-screen 0 1600x1000x24")
  # One ctest entry per QTest function of `source` (its private slots: `  void name() {`), so
  # `ctest -j` spreads a GUI test's functions over the cores. With XVFB N each runs under its own
  # X server (xvfb-run looks for a free display from N + the function's index up, so parallel
  # entries do not race for one); without, the test sets its own Qt platform.
  function(fringe_add_qtest_functions target source)
    cmake_parse_arguments(ARG "" "TIMEOUT;XVFB" "LABELS;ENVIRONMENT" ${ARGN})
    file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${source} lines REGEX "^  void [a-z][A-Za-z0-9_]*\\(\\) {")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${source})
    set(index 0)
    foreach(line ${lines})
      string(REGEX REPLACE "^  void ([A-Za-z0-9_]+)\\(\\).*" "\\1" fn "${line}")
      if(fn MATCHES "^(initTestCase|cleanupTestCase|init|cleanup)$")
        continue()
      endif()
      math(EXPR index "${index} + 1")
      if(ARG_XVFB)
        math(EXPR display "${ARG_XVFB} + 3 * ${index}")
        set(runner ${XVFB_RUN} -a -n ${display} -s "-screen 0 1600x1000x24")
      else()
        set(runner)
      endif()
      add_test(NAME ${target}.${fn} COMMAND ${runner} $<TARGET_FILE:${target}> ${fn})
      set_tests_properties(${target}.${fn} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT} COST 30
        ENVIRONMENT "${ARG_ENVIRONMENT}")
    endforeach()
    if(index EQUAL 0)
      message(FATAL_ERROR "${source}: no test functions found")
    endif()
  endfunction()
  function(fringe_add_gui_test name source labels)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE fringe::ui Qt6::Test opencv_imgcodecs)
    target_compile_definitions(${name} PRIVATE
      FRINGE_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/baselines"
      FRINGE_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
      FRINGE_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    fringe_set_options(${name})
  endfunction()
  fringe_add_gui_test(studio_test ui/studio_test.cc "gui")
  target_link_libraries(studio_test PRIVATE fringe_cli GTest::gtest)
  target_compile_definitions(studio_test PRIVATE FRINGE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  # One ctest entry per test function (studio_test.<function>), each under its own Xvfb. Not
  # serial: the GUI-thread stalls and the preview rate it measures are reported, not asserted
  # (fringe bench times the preview frame), and its waits allow for a loaded machine.
  fringe_add_qtest_functions(studio_test ui/studio_test.cc XVFB 110 TIMEOUT 600 LABELS "gui;slow;realdata"
    ENVIRONMENT "FRINGE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  # The session model, headless (no window, no display).
  fringe_add_test(studio_session_test SOURCES ui/studio_session_test.cc LINKS fringe::ui)
  fringe_add_gui_test(render_test ui/render_test.cc "render")
  add_test(NAME render_test COMMAND ${FRINGE_XVFB} $<TARGET_FILE:render_test>)
  set_tests_properties(render_test PROPERTIES LABELS "render;gui" TIMEOUT 300
    ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  fringe_add_gui_test(calibration_wizard_test ui/calibration_wizard_test.cc "gui")
  target_compile_definitions(calibration_wizard_test PRIVATE FRINGE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  fringe_add_qtest_functions(calibration_wizard_test ui/calibration_wizard_test.cc TIMEOUT 600 LABELS "gui;slow;realdata"
    ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  # A real camera in the studio: Aravis's fake GigE camera on loopback, in a private network
  # namespace (with its own Xvfb).
  fringe_add_gui_test(studio_devices_test ui/studio_devices_test.cc "gui")
  target_link_libraries(studio_devices_test PRIVATE GTest::gtest)  # tests/support/small_scenario.h
  # RUN_SERIAL: the scan measures the projector latency against the fake's injected 30 ms, and
  # like aravis_test the fake camera's trigger delays vary on a loaded machine. The other
  # functions assert no timing (the fake sees what the window presented before Show returns) and
  # run beside the rest of the suite.
  add_test(NAME studio_devices_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/devices/in_netns.sh ${FRINGE_XVFB}
           $<TARGET_FILE:studio_devices_test> scanThroughTheCameraWithTheProjectorWindowMatchesTheVirtualDevice)
  set_tests_properties(studio_devices_test PROPERTIES LABELS "gui;devices" SKIP_RETURN_CODE 77 TIMEOUT 600
    RUN_SERIAL TRUE ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  set(index 0)
  # The other functions, one ctest entry each (studio_devices_test.<function>), each in its own
  # namespace with its own fake; they wait on the fake's timeouts more than they compute.
  foreach(fn hotPlugListsACameraWhenItAppearsAndDropsItWhenItGoes cameraLostMidScanKeepsItsFramesAndTheStudioStaysUsable
          rigCalibratedThroughTheCameraAndTheProjectorWindow aCameraInUseElsewhereGivesAClearMessageAndKeepsTheDevice
          closingTheProjectorWindowAbortsTheScanWithAMessage)
    math(EXPR display "400 + 3 * ${index}")  # each its own X server (see fringe_add_qtest_functions)
    math(EXPR index "${index} + 1")
    add_test(NAME studio_devices_test.${fn} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/devices/in_netns.sh ${XVFB_RUN} -a -n ${display}
             -s "-screen 0 1600x1000x24" $<TARGET_FILE:studio_devices_test> ${fn})
    set_tests_properties(studio_devices_test.${fn} PROPERTIES LABELS "gui;devices" SKIP_RETURN_CODE 77 TIMEOUT 600
      ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}")
  endforeach()
  fringe_add_gui_test(projector_test ui/projector_test.cc "gui")
  add_test(NAME projector_test COMMAND projector_test)
  set_tests_properties(projector_test PROPERTIES LABELS "gui" TIMEOUT 120
    ENVIRONMENT "XDG_RUNTIME_DIR=${CMAKE_CURRENT_BINARY_DIR}")
endif()
