// Searching around a non-nominal grip: the decomposition into a model with another grip
// angle (and possibly the arc flipped) reproduces the needle's point set and pose. A
// closing grip as the simulated cell makes it.
#include "exec/needle_grip.hpp"

#include <gtest/gtest.h>

#include <random>

#include "sim/sim_cell.hpp"
#include "sim/sim_fixtures.hpp"
#include "support/geom_checks.hpp"

namespace stentsew::exec {
namespace {

TEST(NeedleGrip, FlipMapsTheArcOntoItselfReversed) {
  const vision::NeedleModel needle;
  const geom::Pose F = arcFlip(needle);
  EXPECT_TRUE((F * F).isApprox(geom::Pose::Identity(), 1e-12));
  for (double phi = 0; phi <= needle.arc; phi += 0.1)
    EXPECT_LT((F * needle.point(phi) - needle.point(needle.arc - phi)).norm(), 1e-12);
}

TEST(NeedleGrip, AnyGripAlongTheArcOrFlippedIsRecovered) {
  const vision::NeedleModel needle;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1), g(0.2, needle.arc - 0.2);
  for (int k = 0; k < 200; ++k) {
    vision::NeedleModel m = needle;
    m.grip_angle = g(rng);
    const vision::NeedleOffset o{0.002 * u(rng), 0.1 * u(rng), 0.5 * u(rng), 0.3 * u(rng)};
    geom::Pose T = vision::T_d_n(m, o);
    const bool flip = k % 2 == 1;
    if (flip) T = T * arcFlip(needle);
    const GripSearch s = gripSearch(needle, T);
    EXPECT_EQ(s.flipped, flip);
    // The search model at its expected offset is the same needle (same pose after unflipping).
    const geom::Pose back = gripFromDetection(s, vision::T_d_n(s.model, s.expected));
    EXPECT_TRUE(back.isApprox(T, 1e-9)) << k;
    EXPECT_TRUE(vision::NeedleSearchRange{}.contains(s.expected)) << k;
  }
}

// A given grip angle (detectGrip's candidates along the arc): the fitted search is the
// special case at the fitted angle; at another angle the flip is the same, the angle is
// clamped to the arc, and the expected offset is the model's description of the same pose.
TEST(NeedleGrip, AGivenGripAngleDescribesTheSamePose) {
  const vision::NeedleModel needle;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1), g(0.3, needle.arc - 0.3);
  for (int k = 0; k < 50; ++k) {
    vision::NeedleModel m = needle;
    m.grip_angle = g(rng);
    geom::Pose T = vision::T_d_n(m, {0.001 * u(rng), 0.05 * u(rng), 0.3 * u(rng), 0.2 * u(rng)});
    if (k % 2) T = T * arcFlip(needle);
    const GripSearch fitted = gripSearch(needle, T);
    const GripSearch same = gripSearchAt(needle, T, fitted.model.grip_angle);
    EXPECT_EQ(same.flipped, fitted.flipped) << k;
    EXPECT_DOUBLE_EQ(same.expected.tx, fitted.expected.tx) << k;
    EXPECT_DOUBLE_EQ(same.expected.rz, fitted.expected.rz) << k;
    const GripSearch other = gripSearchAt(needle, T, fitted.model.grip_angle + 0.14);
    EXPECT_EQ(other.flipped, fitted.flipped) << k;
    const geom::Pose T_unflipped = other.flipped ? geom::Pose(T * arcFlip(needle)) : T;
    EXPECT_EQ(vision::needleOffset(other.model, T_unflipped).rx, other.expected.rx) << k;
    EXPECT_LE(gripSearchAt(needle, T, needle.arc + 1).model.grip_angle, needle.arc);
    EXPECT_GE(gripSearchAt(needle, T, -1).model.grip_angle, 0.0);
  }
}

// The executor's model of a closing grip against the simulated cell's physics
// (sim_world.hpp), which it must not see at run time: B's jaws close 0.15 mm off the
// wire's centre between the faces and tilted 3 deg out of their plane, on the needle A
// clamps. While A holds it, the cell leaves it as it lies (closedGrip with held_elsewhere),
// not seated; once A lets go it seats (no slip in this cell) as closedGrip without.
TEST(NeedleGrip, AClosingGripIsTheCellsAsItLiesThenSeated) {
  cell::CellConfig cell = cell::readCellConfig(sim::test::defaultCellFile());
  sim::test::placeForHandover(cell);
  const design::DesignTruth truth = sim::test::analyticTruth();
  const geom::Pose T_w_n = sim::makeSimCell(cell, sim::SimNoise::none(), truth, 4).world->T_w_n();
  vision::NeedleModel atB;
  atB.grip_angle = 2.6;  // near the tip
  geom::Pose off = geom::Pose::Identity();
  off.translation() = Eigen::Vector3d(0, 0.15e-3, 0.1e-3);
  off.linear() = Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const geom::Pose T_w_dB = T_w_n * (off * atB.T_d_n_nominal()).inverse();
  const robot::IkResult ik = sim::test::driverBJointsAt(cell, T_w_dB);
  ASSERT_TRUE(ik.ok()) << ik.message;
  sim::SimOptions o;
  o.q_initial[1] = ik.q;
  sim::SimCell sim = sim::makeSimCell(cell, sim::SimNoise::none(), truth, 4, o);
  sim::SimWorld& w = *sim.world;
  const auto waitJaws = [&] { sim.drivers.clock->sleepUntil(sim.drivers.clock->now() + w.options().jaw_time + 0.02); };
  const geom::Pose T_dB_n_closing = w.T_w_d(1).inverse() * w.T_w_n();  // where B closes on it
  const geom::Pose seated = closedGrip(w.options().needle, w.options().jaws, T_dB_n_closing, false);
  ASSERT_GT(geom::poseError(seated, T_dB_n_closing).translation, 0.1e-3);  // seating moves it here

  sim.drivers.needleDriver('B').close();
  waitJaws();
  ASSERT_TRUE(w.holds(0) && w.holds(1));
  EXPECT_TRUE(testing::posesNear(w.T_d_n(1), closedGrip(w.options().needle, w.options().jaws, T_dB_n_closing, true),
                                 1e-9, 1e-9));
  sim.drivers.needleDriver('A').open();
  waitJaws();
  ASSERT_TRUE(w.holds(1) && !w.holds(0));
  EXPECT_TRUE(testing::posesNear(w.T_d_n(1), seated, 1e-9, 1e-9));
}

}  // namespace
}  // namespace stentsew::exec
