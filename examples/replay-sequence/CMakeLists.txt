# A standalone application replaying a recording (docs/recordings.md) through the controller, built
# against an installed visp-active:
#   cmake -S examples/replay-sequence -B build/replay-sequence -DCMAKE_PREFIX_PATH=<visp-active prefix>
cmake_minimum_required(VERSION 3.16)
project(replay_sequence LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)

find_package(visp_active 0.3 REQUIRED COMPONENTS core recording vision) # Sequence::load, SequenceReplay

add_executable(replay-sequence main.cpp)
target_link_libraries(replay-sequence PRIVATE visp_active::core visp_active::recording visp_active::vision)
