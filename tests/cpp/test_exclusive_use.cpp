// One thread at a time per simulation, its sensor and its robot (ExclusiveUse): run from several
// threads at once, separate simulations give the results of sequential runs, and a second thread
// that shares an object gets std::runtime_error instead of a data race. Run under ASan and UBSan
// by `make sanitize`, and by ThreadSanitizer-free reasoning otherwise: the table is behind a mutex.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include <visp_active/simulation/CaseSimulation.h>
#include <visp_active/internal/ExclusiveUse.h>
#include <visp_active/simulation/GeometricSensor.h>
#include <visp_active/vision/ImageSensor.h>

using namespace visp_active;

namespace
{
Scenario shortScenario(unsigned int i)
{
  Scenario sc;
  sc.duration = 0.4;
  sc.cMo = Scenario::poseFromDegrees(0.01 * i, -0.01, 0.6, 5.0 * i, 0, 10);
  return sc;
}

ImageSettings imageSettings()
{
  ImageSettings settings;
  settings.texture = std::string(VISP_ACTIVE_DATA_DIR) + "/tag36h11_0.png";
  settings.rate = 30;
  return settings;
}
} // namespace

TEST(ExclusiveUse, FourThreadsRunTheirOwnSimulationsAsSequentialRunsWould)
{
  std::vector<std::vector<double>> alone(4), together(4);
  for (unsigned int i = 0; i < 4; ++i) {
    const Scenario sc = shortScenario(i);
    CaseSimulation sim(sc, Case::Active, std::make_shared<ImageSensor>(imageSettings(), sc.camera, sc.points));
    alone[i] = sim.run().u;
  }
  std::vector<std::thread> threads;
  for (unsigned int i = 0; i < 4; ++i)
    threads.emplace_back([i, &together] {
      const Scenario sc = shortScenario(i);
      CaseSimulation sim(sc, Case::Active, std::make_shared<ImageSensor>(imageSettings(), sc.camera, sc.points));
      together[i] = sim.run().u;
    });
  for (std::thread &t : threads)
    t.join();
  for (unsigned int i = 0; i < 4; ++i)
    EXPECT_EQ(alone[i], together[i]) << "simulation " << i;
}

TEST(ExclusiveUse, TwoSimulationsSharingASensorRefuseEachOther)
{
  const Scenario sc = shortScenario(0);
  auto sensor = std::make_shared<ImageSensor>(imageSettings(), sc.camera, sc.points);
  std::atomic<int> refused{0}, completed{0};
  std::vector<std::thread> threads;
  for (unsigned int i = 0; i < 4; ++i)
    threads.emplace_back([&] {
      CaseSimulation sim(sc, Case::Observer, sensor);
      try {
        while (sim.runSteps(50) == 50) {
        }
        ++completed;
      } catch (const std::runtime_error &err) {
        EXPECT_NE(std::string(err.what()).find("another thread"), std::string::npos) << err.what();
        ++refused;
      }
    });
  for (std::thread &t : threads)
    t.join();
  EXPECT_EQ(refused + completed, 4);
  EXPECT_GE(completed, 1) << "one of them at least ran";
}

TEST(ExclusiveUse, NestsInOneThreadAndReleasesWhenDone)
{
  int a = 0, b = 0;
  {
    const ExclusiveUse outer({&a, &b}, "a and b");
    const ExclusiveUse inner({&a}, "a"); // the same thread takes a again
    std::thread other([&] {
      EXPECT_TRUE(ExclusiveUse::inUseElsewhere(&a));
      EXPECT_THROW(ExclusiveUse({&b}, "b"), std::runtime_error);
    });
    other.join();
    EXPECT_FALSE(ExclusiveUse::inUseElsewhere(&a)) << "not elsewhere for the holder";
  }
  std::thread other([&] {
    EXPECT_FALSE(ExclusiveUse::inUseElsewhere(&a)) << "released";
    EXPECT_NO_THROW(ExclusiveUse({&a, &b}, "a and b"));
  });
  other.join();
}
