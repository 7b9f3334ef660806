# Helper functions shared by every folder.
#
# fringe_add_library(NAME SOURCES ... [PUBLIC_LINKS ...] [PRIVATE_LINKS ...])
#   A static library `fringe_<NAME>` (alias fringe::<NAME>) whose public include root is the
#   repository root, so headers are included as "core/<module>/<file>.h".
# fringe_add_test(NAME SOURCES ... [LINKS ...] [LABELS ...])
#   A gtest executable registered with CTest, using the project's own gtest main (seeded RNGs).

set(FRINGE_WARNINGS -Wall -Wextra -Wno-unused-parameter)
if(FRINGE_WERROR)
  list(APPEND FRINGE_WARNINGS -Werror)
endif()

function(fringe_set_options target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${FRINGE_WARNINGS}>)
  # No errno from sqrt and no FP traps: lets per-pixel loops with selects vectorise. The project
  # never reads errno or FP exception flags. (Not -ffast-math: NaN marks invalid pixels and must
  # keep IEEE semantics, and RoundNearest in decode/fast_math.h needs strict evaluation order.)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno -fno-trapping-math>)
  if(FRINGE_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()

function(fringe_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LINKS;PRIVATE_LINKS" ${ARGN})
  add_library(fringe_${name} STATIC ${ARG_SOURCES})
  add_library(fringe::${name} ALIAS fringe_${name})
  target_include_directories(fringe_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:include/fringe>)
  target_link_libraries(fringe_${name} PUBLIC ${ARG_PUBLIC_LINKS} PRIVATE ${ARG_PRIVATE_LINKS})
  set_target_properties(fringe_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  fringe_set_options(fringe_${name})
  set_property(GLOBAL APPEND PROPERTY FRINGE_CORE_TARGETS fringe_${name})
endfunction()

function(fringe_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LINKS} fringe_test_main GTest::gtest GTest::gmock)
  fringe_set_options(${name})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  # A fresh build has no timing data: long suites (label slow) start first, so the run does not
  # end on them alone.
  set(cost 1)
  if("slow" IN_LIST ARG_LABELS)
    set(cost 20)
  endif()
  # One ctest entry per test case (so `ctest -j` spreads a binary's cases over the cores), listed
  # when ctest runs (a build does not run the tests).
  gtest_discover_tests(${name} EXTRA_ARGS --gtest_brief=1 DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABELS}" COST ${cost}
    ENVIRONMENT "FRINGE_SOURCE_DIR=${PROJECT_SOURCE_DIR};FRINGE_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared")
endfunction()
