find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_core
  src/module.cpp
  src/bind_activation_criterion.cpp
  src/bind_benchmarks.cpp
  ${PROJECT_SOURCE_DIR}/benchmarks/StepBenchmarks.cpp
  src/bind_active_cost.cpp
  src/bind_active_servo.cpp
  src/bind_free_camera.cpp
  src/bind_robot.cpp
  src/bind_servo_settings.cpp
  src/bind_viper850_robot.cpp
  src/bind_alignment_task.cpp
  src/bind_case_metrics.cpp
  src/bind_case_simulation.cpp
  src/bind_feature_sensor.cpp
  src/bind_tag_detector.cpp
  src/bind_tag_scene.cpp
  src/bind_interaction_matrix.cpp
  src/bind_norm_task.cpp
  src/bind_observer.cpp
  src/bind_scenario.cpp
  src/bind_second_order_ibvs.cpp
  src/bind_sfm_model.cpp
  src/bind_switching_phases.cpp
)
target_link_libraries(_core PRIVATE visp_active)
target_include_directories(_core PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
install(TARGETS _core LIBRARY DESTINATION visp_active COMPONENT python)
install(FILES ${PROJECT_SOURCE_DIR}/data/tag36h11_0.png ${PROJECT_SOURCE_DIR}/data/paper.toml
              ${PROJECT_SOURCE_DIR}/data/batch-example.toml
        DESTINATION visp_active/data COMPONENT python)
