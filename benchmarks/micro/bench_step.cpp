// bench_step [STEPS]: runs STEPS control steps of case 1 on the paper's scenario, for profilers:
//   valgrind --tool=callgrind build/cpp/benchmarks/micro/bench_step 2000
#include <cstdlib>
#include <iostream>

#include "StepBenchmarks.h"

int main(int argc, char **argv)
{
  const unsigned int steps = argc > 1 ? static_cast<unsigned int>(std::atoi(argv[1])) : 2000;
  const auto t = visp_active::bench::activeStepSeconds(visp_active::Scenario(), steps, 1);
  std::cout << steps << " steps of case 1: " << t[0] * 1e6 << " us per step\n";
  return 0;
}
