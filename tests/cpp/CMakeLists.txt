find_package(GTest REQUIRED)

# One test per class, linked with the modules it uses (TrueMotion.h, the exact camera motion of
# the tests of the method, is a Scenario's).
set(core_tests switching_phases twist_projection)
set(simulation_tests
  sfm_model interaction_matrix observer second_order_ibvs norm_task alignment_task active_cost
  activation_criterion orbit_excitation active_servo scenario case_simulation case_metrics allocation_free free_camera
  viper850_robot afma6_robot sequence)
set(vision_tests tag_scene tag_detector feature_sensor exclusive_use sequence_replay sequence_load recording_files) # with simulation: the sensors compared

function(visp_active_add_tests)
  cmake_parse_arguments(T "" "" "NAMES;MODULES" ${ARGN})
  foreach(name ${T_NAMES})
    add_executable(test_${name} test_${name}.cpp)
    target_link_libraries(test_${name} PRIVATE ${T_MODULES} GTest::gtest_main)
    target_compile_definitions(test_${name} PRIVATE VISP_ACTIVE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
    add_test(NAME ${name} COMMAND test_${name})
  endforeach()
endfunction()
visp_active_add_tests(NAMES ${core_tests} MODULES visp_active::core)
visp_active_add_tests(NAMES ${simulation_tests} MODULES visp_active::simulation)
visp_active_add_tests(NAMES ${vision_tests} MODULES visp_active::simulation visp_active::vision)

# test_sequence_load compares its replay of examples/replay-log with `visp-active replay`'s, which
# the fixture ReplayLogCommandLine writes when the command is given (make cpp-test gives the venv's).
set(VISP_ACTIVE_CLI "" CACHE FILEPATH "visp-active, for the C++ test that compares its replay with the command line's")
if(VISP_ACTIVE_CLI)
  set(cli_replay ${CMAKE_CURRENT_BINARY_DIR}/replay-log-cli)
  add_test(NAME ReplayLogCommandLine
           COMMAND ${VISP_ACTIVE_CLI} replay ${PROJECT_SOURCE_DIR}/examples/replay-log --out ${cli_replay})
  set_tests_properties(ReplayLogCommandLine PROPERTIES FIXTURES_SETUP replay_log_cli)
  set_tests_properties(sequence_load PROPERTIES FIXTURES_REQUIRED replay_log_cli
                       ENVIRONMENT VISP_ACTIVE_REPLAY_CSV=${cli_replay}/replay.csv)
endif()

# Only the public API is installed: the headers `cmake --install` writes equal installed_headers.txt.
add_test(NAME InstalledHeaders
         COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/installed-headers
                 -DLIST=${CMAKE_CURRENT_SOURCE_DIR}/installed_headers.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/check_installed_headers.cmake)
