find_package(GTest REQUIRED)

set(VISP_ACTIVE_TESTS
  sfm_model interaction_matrix observer second_order_ibvs norm_task alignment_task active_cost
  activation_criterion switching_phases scenario case_simulation tag_scene tag_detector feature_sensor active_servo
  free_camera viper850_robot case_metrics allocation_free exclusive_use)
foreach(name ${VISP_ACTIVE_TESTS})
  add_executable(test_${name} test_${name}.cpp)
  target_link_libraries(test_${name} PRIVATE visp_active GTest::gtest_main)
  target_compile_definitions(test_${name} PRIVATE VISP_ACTIVE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  add_test(NAME ${name} COMMAND test_${name})
endforeach()
