# A ViSP application that asks visp-active for its core alone (no robot, images or file I/O), built
# against the installed package by `make examples`: it builds only if COMPONENTS core suffices.
cmake_minimum_required(VERSION 3.16)
project(core_only LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(visp_active 0.3 REQUIRED COMPONENTS core)

add_executable(core-only main.cpp)
target_link_libraries(core-only PRIVATE visp_active::core)
