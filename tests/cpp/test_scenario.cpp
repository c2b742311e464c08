#include <gtest/gtest.h>

#include <string>

#include <visp_active/simulation/Scenario.h>

using namespace visp_active;

namespace
{
/*! Expects validate() to throw std::invalid_argument whose message contains key. */
void expectRejected(const Scenario &sc, const std::string &key)
{
  try {
    sc.validate();
    FAIL() << "accepted a bad " << key;
  } catch (const std::invalid_argument &err) {
    EXPECT_NE(std::string(err.what()).find(key), std::string::npos) << err.what();
  }
}
} // namespace

TEST(Scenario, DefaultIsThePapersSquareAndPoses)
{
  const Scenario sc;
  ASSERT_NO_THROW(sc.validate());
  vpColVector s, chi;
  ASSERT_EQ(sc.project(sc.cdMo, s, chi), -1);
  for (unsigned int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(chi[i], 2.0); // Z* = 0.5 m, plane facing the camera
    EXPECT_DOUBLE_EQ(std::abs(s[2 * i]), 0.1); // h / Z* = 0.05 / 0.5
    EXPECT_DOUBLE_EQ(std::abs(s[2 * i + 1]), 0.1);
  }
  const vpColVector p = Scenario::poseToDegrees(sc.cMo);
  const double expected[6] = {0.05, -0.03, 0.65, 10, -15, 30};
  for (unsigned int j = 0; j < 6; ++j)
    EXPECT_NEAR(p[j], expected[j], 1e-9); // theta-u extraction round trip
}

TEST(Scenario, RejectsNegativeGains)
{
  for (auto [member, key] : {std::pair<double Scenario::*, const char *>{&Scenario::kp, "control.kp"},
                             {&Scenario::kv, "control.kv"},
                             {&Scenario::alpha, "observer.alpha"},
                             {&Scenario::kD, "active.k_d"},
                             {&Scenario::kSigma, "active.k_sigma"}}) {
    Scenario sc;
    sc.*member = -1;
    expectRejected(sc, key);
  }
}

TEST(Scenario, RejectsNonPositiveStep)
{
  Scenario sc;
  sc.dt = 0;
  expectRejected(sc, "simulation.dt");
  sc.dt = -1e-3;
  expectRejected(sc, "simulation.dt");
}

TEST(Scenario, RejectsFewerThanThreePoints)
{
  Scenario sc;
  sc.points.resize(2, 3);
  expectRejected(sc, "target.points");
}

TEST(Scenario, RejectsPointBehindTheCamera)
{
  Scenario sc;
  sc.cMo = Scenario::poseFromDegrees(0, 0, -0.3, 0, 0, 0);
  expectRejected(sc, "poses.initial");
  Scenario sc2;
  sc2.points[2][2] = -0.6; // 0.6 m behind the object plane, i.e. behind the camera at the desired pose
  expectRejected(sc2, "poses.desired");
}
