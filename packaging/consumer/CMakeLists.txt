# Smoke test: a project outside the tree that uses the installed core.
cmake_minimum_required(VERSION 3.22)
project(FringeConsumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(FringeStudio REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE fringe::pipeline)
