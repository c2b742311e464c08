add_executable(bench_step bench_step.cpp StepBenchmarks.cpp)
target_link_libraries(bench_step PRIVATE visp_active::simulation ${VISP_LIBRARIES})
