// The simulated world through its drivers: registration error magnitudes, what state()
// reports (encoders and nominal FK, not the true base), command refusal, injected faults,
// the clock pacing the simulation, and determinism.
#include "sim/sim_world.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cell/io.hpp"
#include "geom/so3.hpp"
#include "robot/kinematics.hpp"
#include "sim/sim_cell.hpp"
#include "sim_fixtures.hpp"

namespace stentsew::sim {
namespace {

class SimWorldTest : public ::testing::Test {
 protected:
  cell::CellConfig cell = cell::readCellConfig(test::defaultCellFile());
  design::DesignTruth truth = test::analyticTruth();
};

TEST_F(SimWorldTest, RegistrationErrorHasTheModelsMagnitudeInRandomDirections) {
  const SimNoise noise;
  Eigen::Vector3d mean_dir = Eigen::Vector3d::Zero(), mean_axis = Eigen::Vector3d::Zero();
  int n = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    SimWorld world(cell, noise, truth, seed);
    for (int i = 0; i < 3; ++i) {
      const geom::Pose T_err = cell.arms[i].T_w_base.inverse() * world.T_w_base_true(i);
      EXPECT_NEAR(T_err.translation().norm(), 0.002, 1e-12);
      EXPECT_NEAR(geom::rotationAngle(T_err.linear()), M_PI / 180, 1e-9);
      mean_dir += T_err.translation().normalized();
      mean_axis += geom::logSO3(T_err.linear()).normalized();
      ++n;
    }
    // Each arm gets its own error.
    EXPECT_FALSE(world.T_w_base_true(0).isApprox(cell.arms[0].T_w_base * cell.arms[1].T_w_base.inverse() * world.T_w_base_true(1)));
  }
  // Uniform directions: the mean of n unit vectors has norm ~ 1/sqrt(n) (0.09 here).
  EXPECT_LT((mean_dir / n).norm(), 0.3);
  EXPECT_LT((mean_axis / n).norm(), 0.3);
  // Other magnitudes scale exactly.
  SimNoise big = noise;
  big.registration_position = 0.005;
  big.registration_rotation = 0.05;
  SimWorld world(cell, big, truth, 3);
  const geom::Pose T_err = cell.arms[2].T_w_base.inverse() * world.T_w_base_true(2);
  EXPECT_NEAR(T_err.translation().norm(), 0.005, 1e-12);
  EXPECT_NEAR(geom::rotationAngle(T_err.linear()), 0.05, 1e-9);
}

TEST_F(SimWorldTest, StateReportsEncodersAndNominalKinematicsNotTheTrueBase) {
  SimCell sim = makeSimCell(cell, SimNoise(), truth, 4);
  for (int i = 0; i < 3; ++i) {
    cell::ArmState s;
    ASSERT_TRUE(sim.drivers.arms[i]->state(s).ok());
    const SimArm& arm = sim.world->arm(i);
    EXPECT_EQ(s.q, arm.q());
    EXPECT_TRUE(s.T_r_ee.isApprox(robot::forwardKinematics(cell.arms[i].model, s.q), 1e-12));
    // The true flange differs from the nominal cell's prediction by the registration
    // error (2 mm, 1 deg at the base: at least ~2 mm minus the lever of the rotation) and
    // the repeatability deviation.
    const geom::Pose predicted = cell.arms[i].T_w_base * s.T_r_ee;
    const double d = (predicted.translation() - sim.world->T_w_ee(i).translation()).norm();
    const double lever = s.T_r_ee.translation().norm();
    EXPECT_GT(d, 0.0);
    EXPECT_LT(d, 0.002 + lever * M_PI / 180 + 0.001);
    const geom::Pose exact = sim.world->T_w_base_true(i) * arm.T_r_ee_true();
    EXPECT_TRUE(exact.isApprox(sim.world->T_w_ee(i), 1e-12));
  }
  EXPECT_EQ(sim.drivers.arm('B').name(), "B");
  EXPECT_EQ(sim.drivers.arm('C').model().dof(), 7);
}

TEST_F(SimWorldTest, CommandsOutsideTheLimitsAreRefusedAndReachableOnesReached) {
  SimCell sim = makeSimCell(cell, SimNoise(), truth, 5);
  cell::ArmDriver& a = sim.drivers.arm('A');
  const robot::JointLimits lim = a.model().limits();
  Eigen::VectorXd q = cell.armA().q_home;
  q[3] = lim.upper[3] + 0.01;
  cell::Status s = a.commandJoints(q, 1.0);
  EXPECT_EQ(s.fault, cell::FaultKind::Refused);
  EXPECT_NE(s.message.find("joint 4"), std::string::npos) << s.message;
  EXPECT_EQ(a.commandJoints(Eigen::VectorXd::Zero(6), 1.0).fault, cell::FaultKind::Refused);
  EXPECT_EQ(a.commandJoints(cell.armA().q_home, -1).fault, cell::FaultKind::Refused);
  EXPECT_EQ(sim.world->arm(0).target(), cell.armA().q_home);  // nothing moved
  // Far out of reach: refused.
  geom::Pose far = geom::Pose::Identity();
  far.translation() = Eigen::Vector3d(3, 0, 0);
  EXPECT_EQ(a.commandPose(far, 1.0).fault, cell::FaultKind::Refused);
  // A pose 3 cm from the current one is reached, as the controller sees it (nominal FK).
  cell::ArmState st;
  ASSERT_TRUE(a.state(st).ok());
  geom::Pose goal = st.T_r_ee;
  goal.translation() += Eigen::Vector3d(0.02, -0.01, 0.02);
  ASSERT_TRUE(a.commandPose(goal, 1.0).ok());
  sim.drivers.clock->sleepUntil(sim.drivers.clock->now() + 2.0);
  ASSERT_TRUE(a.state(st).ok());
  EXPECT_FALSE(st.moving);
  EXPECT_LT((st.T_r_ee.translation() - goal.translation()).norm(), 1e-4);
}

TEST_F(SimWorldTest, ClockPacesTheSimulation) {
  SimOptions o;
  o.step = 0.002;
  SimCell sim = makeSimCell(cell, SimNoise(), truth, 6, o);
  cell::Clock& clock = *sim.drivers.clock;
  EXPECT_EQ(clock.now(), 0.0);
  clock.sleepUntil(0.5);
  EXPECT_NEAR(clock.now(), 0.5, 1e-12);
  EXPECT_EQ(sim.world->steps(), 250);
  clock.sleepUntil(0.1);  // the past: returns at once
  EXPECT_EQ(sim.world->steps(), 250);
  clock.sleepUntil(0.5031);  // not a step multiple: the first step at or after it
  EXPECT_NEAR(clock.now(), 0.504, 1e-12);
}

TEST_F(SimWorldTest, InjectedFaultsAreReportedThroughTheInterfaces) {
  SimCell sim = makeSimCell(cell, SimNoise(), truth, 7);
  SimWorld& w = *sim.world;
  w.faults().arm_unresponsive[1] = {0.25, 0.5};
  w.faults().arm_refuse_commands[2] = 1;
  w.faults().needle_driver_unresponsive[0] = {0.0, 0.15};
  w.faults().force_unresponsive = {1.0, 1.2};
  cell::JawState jaw;
  cell::Status s = sim.drivers.needleDriver('A').state(jaw);
  EXPECT_EQ(s.fault, cell::FaultKind::Timeout);
  EXPECT_EQ(s.device, "needle driver A");
  EXPECT_NEAR(w.time(), w.options().driver_timeout, 1e-9);  // the call blocked
  EXPECT_EQ(sim.drivers.needleDriver('A').state(jaw).fault, cell::FaultKind::Timeout);
  EXPECT_TRUE(sim.drivers.needleDriver('A').state(jaw).ok());
  EXPECT_EQ(jaw, cell::JawState::Closed);
  cell::ArmState st;
  EXPECT_TRUE(sim.drivers.arm('B').state(st).ok());
  sim.drivers.clock->sleepUntil(0.3);
  EXPECT_EQ(sim.drivers.arm('B').state(st).fault, cell::FaultKind::Timeout);
  EXPECT_EQ(sim.drivers.arm('B').commandJoints(cell.armB().q_home, 1).fault, cell::FaultKind::Timeout);
  sim.drivers.clock->sleepUntil(0.6);
  EXPECT_TRUE(sim.drivers.arm('B').state(st).ok());
  EXPECT_EQ(sim.drivers.arm('C').commandJoints(cell.armC().q_home, 1).fault, cell::FaultKind::Refused);
  EXPECT_TRUE(sim.drivers.arm('C').commandJoints(cell.armC().q_home, 1).ok());
  cell::Wrench f;
  EXPECT_TRUE(sim.drivers.force_sensor->read(f).ok());
  sim.drivers.clock->sleepUntil(1.05);
  EXPECT_EQ(sim.drivers.force_sensor->read(f).fault, cell::FaultKind::Timeout);
  w.faults().force_spike = {1.3, 1.4};
  sim.drivers.clock->sleepUntil(1.35);
  ASSERT_TRUE(sim.drivers.force_sensor->read(f).ok());
  EXPECT_NEAR(f.force.z(), 50, 0.2);
}

TEST_F(SimWorldTest, ForceSensorNoiseMatchesTheModelWithoutLoad) {
  SimNoise noise;
  noise.force_sigma = 0.05;
  SimCell sim = makeSimCell(cell, noise, truth, 8);
  double sum2 = 0, sum = 0;
  const int n = 3000;
  for (int k = 0; k < n; ++k) {
    cell::Wrench f;
    ASSERT_TRUE(sim.drivers.force_sensor->read(f).ok());
    sum += f.force.x();
    sum2 += f.force.squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sum2 / (3 * n)), 0.05, 0.003);
  EXPECT_NEAR(sum / n, 0.0, 0.005);
}

// The same seed and commands give bitwise the same trajectories; another seed differs.
std::vector<double> runScript(const cell::CellConfig& cell, const design::DesignTruth& truth,
                              unsigned seed) {
  SimCell sim = makeSimCell(cell, SimNoise(), truth, seed);
  std::vector<double> trace;
  std::mt19937 rng(99);  // the command script is the same for every seed
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int k = 0; k < 40; ++k) {
    for (int i = 0; i < 3; ++i) {
      Eigen::VectorXd q = cell.arms[i].q_home;
      for (int j = 0; j < q.size(); ++j) q[j] += u(rng);
      sim.drivers.arms[i]->commandJoints(q, 0.05);
    }
    if (k == 10) sim.drivers.needleDriver('A').open();
    if (k == 20) sim.drivers.needleDriver('B').close();
    sim.drivers.clock->sleepUntil(sim.drivers.clock->now() + 0.05);
    for (int i = 0; i < 3; ++i) {
      const geom::Pose& T = sim.world->T_w_ee(i);
      for (int r = 0; r < 3; ++r) trace.push_back(T.translation()[r]);
      trace.push_back(T.linear()(0, 1));
    }
    for (int r = 0; r < 3; ++r) trace.push_back(sim.world->T_w_n().translation()[r]);
    cell::Wrench f;
    sim.drivers.force_sensor->read(f);
    trace.push_back(f.force.x());
  }
  return trace;
}

TEST_F(SimWorldTest, SameSeedGivesIdenticalTrajectories) {
  const auto a = runScript(cell, truth, 21), b = runScript(cell, truth, 21);
  const auto c = runScript(cell, truth, 22);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
}


// Stitches driven through the world's fabric (the needle swept along its circle in the
// mandrel frame): entanglement happens in the configured fraction of stitches (binomial
// tolerance), the fabric's slack spreads the stitch size by its standard deviation.
void sweepStitch(SimWorld& w, const geom::Pose& T_m_s, double a0, double h) {
  const vision::NeedleModel& needle = w.options().needle;
  for (double psi = -M_PI / 2; psi < 1.6 * M_PI; psi += 0.03) {
    w.placeNeedleOnMandrel(T_m_s * test::T_s_n_sweep(a0, 0, h, psi, needle.arc));
    w.step();
  }
}

TEST_F(SimWorldTest, EntanglementRateAndSlackSpreadMatchTheModel) {
  const SimNoise noise;  // 3 %, 0.3 mm
  SimWorld w(cell, noise, truth, 31);
  const vision::NeedleModel& needle = w.options().needle;
  const double h = std::sqrt(needle.radius * needle.radius - 0.002 * 0.002);  // 4 mm
  const int n = 1000;
  for (int k = 0; k < n; ++k) sweepStitch(w, w.fabric().slots()[k % 10].T_m_s, 0.0, h);
  const auto& records = w.stitches().records();
  ASSERT_EQ(static_cast<int>(records.size()), n);
  int entangled = 0;
  double sum = 0, sum2 = 0;
  for (const auto& r : records) {
    ASSERT_TRUE(r.through);
    EXPECT_NEAR(r.geometric_size, 0.004, 1e-5);
    EXPECT_NEAR(r.size, r.geometric_size + r.slack, 1e-15);
    entangled += r.entangled;
    sum += r.slack;
    sum2 += r.slack * r.slack;
  }
  // Binomial(1000, 0.03): mean 30, sd 5.4; 3.5 sd.
  EXPECT_NEAR(entangled, 30, 19);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd / noise.fabric_slack, 1.0, 0.1);
  EXPECT_LT(std::abs(mean), 3 * noise.fabric_slack / std::sqrt(n));
  // The scores of the attempts agree with the records: entangled -> that cause.
  const StitchScore s = w.scoreAttempt(records[5].t_entry - 1e-9, records[5].t_through);
  EXPECT_EQ(s.cause, records[5].entangled ? FailureCause::NeedleThreadEntangling : FailureCause::None);
  // Another rate, another seed.
  SimNoise often = noise;
  often.entanglement_rate = 0.3;
  SimWorld w2(cell, often, truth, 32);
  for (int k = 0; k < 300; ++k) sweepStitch(w2, w2.fabric().slots()[k % 10].T_m_s, 0.0, h);
  int e2 = 0;
  for (const auto& r : w2.stitches().records()) e2 += r.entangled;
  EXPECT_NEAR(e2, 90, 28);  // Binomial(300, 0.3): sd 7.9
}

// The needle swung into the mandrel away from the slots (a transit's arc through the
// graft) is an event at its first step, and fails the attempt whose time it falls in; a
// stitch sewn in the slot before it stays the attempt's scored stitch.
TEST_F(SimWorldTest, TheNeedleInTheMandrelsWallFailsItsAttempt) {
  SimWorld w(cell, SimNoise::none(), truth, 35);
  const vision::NeedleModel& needle = w.options().needle;
  const double h = std::sqrt(needle.radius * needle.radius - 0.002 * 0.002);
  const geom::Pose& T_m_s = w.fabric().slots()[0].T_m_s;
  const double t0 = w.time();
  sweepStitch(w, T_m_s, 0.0, h);  // through slot 0's hole: no contact
  const double t1 = w.time();
  int events = 0;
  for (const SimEvent& e : w.events()) events += e.kind == SimEvent::NeedleInWall;
  EXPECT_EQ(events, 0);
  const StitchScore sewn = w.scoreAttempt(t0, t1);
  ASSERT_TRUE(sewn.success) << sewn.detail;
  // The same sweep 3 mm to the side of the hole (its half-width is 1 mm): the arc below the
  // fabric is in the wall.
  bool reaches_wall = false;
  for (double psi = -M_PI / 2; psi < 1.6 * M_PI; psi += 0.03)
    for (const Eigen::Vector3d& p : needle.arcPoints(25))
      reaches_wall = reaches_wall || w.fabric().inWall(T_m_s * test::T_s_n_sweep(0.0, 0.003, h, psi, needle.arc) * p);
  ASSERT_TRUE(reaches_wall);
  for (double psi = -M_PI / 2; psi < 1.6 * M_PI; psi += 0.03) {
    w.placeNeedleOnMandrel(T_m_s * test::T_s_n_sweep(0.0, 0.003, h, psi, needle.arc));
    w.step();
  }
  const double t2 = w.time();
  std::vector<double> t_hits;
  for (const SimEvent& e : w.events())
    if (e.kind == SimEvent::NeedleInWall) t_hits.push_back(e.t);
  ASSERT_EQ(t_hits.size(), 1u);  // one episode, one event
  EXPECT_GT(t_hits[0], t1);
  const StitchScore both = w.scoreAttempt(t0, t2);
  EXPECT_FALSE(both.success);
  EXPECT_EQ(both.cause, FailureCause::NeedleHandling);
  EXPECT_NE(both.detail.find("wall"), std::string::npos) << both.detail;
  // The stitch in the slot is still the one scored (its entry, not the poke's).
  EXPECT_LT((both.stitch.entry_m - sewn.stitch.entry_m).norm(), 1e-12);
  EXPECT_TRUE(w.scoreAttempt(t0, t1).success);
}

TEST_F(SimWorldTest, ThreadTensionIsWhatTheForceSensorReads) {
  SimCell sim = makeSimCell(cell, SimNoise::none(), truth, 33);
  SimWorld& w = *sim.world;
  const vision::NeedleModel& needle = w.options().needle;
  const geom::Pose T_m_s = w.fabric().slots()[2].T_m_s;
  sweepStitch(w, T_m_s, 0.0, std::sqrt(needle.radius * needle.radius - 4e-6));
  const StitchRecord r = w.stitches().records().back();
  ASSERT_TRUE(r.through);
  const ThreadOptions& t = w.options().thread;
  for (double d : {0.03, 0.079, 0.085, 0.1}) {
    // Swage at distance d from the exit along the slot's normal.
    const Eigen::Vector3d n_m = T_m_s.linear().col(2);
    geom::Pose T_m_n = geom::Pose::Identity();
    T_m_n.translation() = r.exit_m + d * n_m - needle.swage();
    w.placeNeedleOnMandrel(T_m_n);
    w.step();
    const double path = (r.exit_m - r.entry_m).norm() + d;  // the first stitch anchors at its entry
    const double tension = t.stiffness * std::max(0.0, path - t.free_length) / t.free_length;
    EXPECT_NEAR(w.thread().tension(), tension, 1e-9) << d;
    cell::Wrench f;
    ASSERT_TRUE(sim.drivers.force_sensor->read(f).ok());
    const geom::Pose T_f_m = (w.T_w_ee(2) * cell.force_sensor.T_ee_f).inverse() * w.T_w_m();
    EXPECT_NEAR((f.force - tension * T_f_m.linear() * n_m).norm(), 0, 1e-9) << d;
    EXPECT_NEAR((f.torque - (T_f_m * r.exit_m).cross(f.force)).norm(), 0, 1e-9);
  }
  EXPECT_TRUE(w.stitches().records().back().tightened);
}

}  // namespace
}  // namespace stentsew::sim
