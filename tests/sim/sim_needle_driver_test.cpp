// Needle handling in the simulated cell: a closing driver captures the needle only when
// the wire lies between its jaws, the grip then slips by the noise model's amounts, a
// handover passes the needle, and releasing it from its only holder drops it.
#include "sim/sim_needle_driver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "cell/io.hpp"
#include "robot/ik.hpp"
#include "sim/sim_cell.hpp"
#include "sim_fixtures.hpp"

namespace stentsew::sim {
namespace {

class NeedleTest : public ::testing::Test {
 protected:
  cell::CellConfig cell = cell::readCellConfig(test::defaultCellFile());
  design::DesignTruth truth = test::analyticTruth();
  vision::NeedleModel needle;

  void waitJaws(SimCell& sim) {
    sim.drivers.clock->sleepUntil(sim.drivers.clock->now() + sim.world->options().jaw_time + 0.02);
  }

  // Driver B's grip near the tip of the needle A holds at home (sewing arms 0.62 m from the
  // centre, so that B reaches it), and the options placing B there by IK.
  vision::NeedleModel gripAtB() const {
    vision::NeedleModel atB = needle;
    atB.grip_angle = 2.6;
    return atB;
  }
  geom::Pose handoverNeedlePose() {
    test::placeForHandover(cell);
    SimCell probe = makeSimCell(cell, SimNoise::none(), truth, 4);
    return probe.world->T_w_n();
  }
  SimOptions handoverOptions() {
    const robot::IkResult ik =
        test::driverBJointsAt(cell, handoverNeedlePose() * gripAtB().T_d_n_nominal().inverse());
    EXPECT_TRUE(ik.ok()) << ik.message;
    SimOptions o;
    o.q_initial[1] = ik.q;
    return o;
  }

  // Robot C placed by IK so that driver A's needle (at home) passes through the fabric of
  // a slot: C's joints, the needle in w and in the mandrel frame.
  struct InFabric {
    Eigen::VectorXd q_C;
    geom::Pose T_w_n, T_m_n;
    Eigen::Vector3d normal_m;  // the slot's outward normal
  };
  InFabric needleInFabric() {
    SimCell probe = makeSimCell(cell, SimNoise::none(), truth, 5);
    InFabric f;
    f.T_w_n = probe.world->T_w_n();
    const double h = std::sqrt(needle.radius * needle.radius - 4e-6);
    // The first slot, and turn of the mandrel about its normal, that C can reach.
    robot::IkResult ik;
    for (int slot = 0; slot < 10 && !ik.ok(); ++slot)
      for (int turn = 0; turn < 8 && !ik.ok(); ++turn) {
        const geom::Pose& T_m_s = probe.world->fabric().slots()[slot].T_m_s;
        f.T_m_n = T_m_s * test::T_s_n_sweep(0, 0, h, 0.0, needle.arc);
        f.normal_m = T_m_s.linear().col(2);
        const geom::Pose T_w_m = f.T_w_n * f.T_m_n.inverse();
        // The needle stays fixed: the mandrel turns about the slot normal through the
        // needle's centre (the tip stays below the fabric).
        const Eigen::Vector3d c_w = f.T_w_n.translation();
        geom::Pose about = geom::Pose::Identity();
        const Eigen::Vector3d axis = (T_w_m.linear() * T_m_s.linear().col(2)).normalized();
        about.linear() = Eigen::AngleAxisd(turn * M_PI / 4, axis).toRotationMatrix();
        about.translation() = c_w - about.linear() * c_w;
        const geom::Pose T_w_m_turned = about * T_w_m;
        f.T_m_n = T_w_m_turned.inverse() * f.T_w_n;
        const geom::Pose T_w_ee = T_w_m_turned * cell.T_ee_m.inverse();
        robot::IkOptions ik_options;
        ik_options.max_starts = 16;
        ik = robot::solveIk(cell.armC().model, cell.armC().T_w_base.inverse() * T_w_ee,
                            cell.armC().q_home, ik_options);
      }
    EXPECT_TRUE(ik.ok()) << ik.message;
    f.q_C = ik.q;
    return f;
  }
  // Robot C backs the mandrel 2 cm away along the slot's normal in 1 s (the needle comes out
  // of the fabric, its tail last), and the cell runs 1.5 s on.
  void drawMandrelOff(SimCell& sim, const InFabric& f) {
    cell::ArmState st;
    ASSERT_TRUE(sim.drivers.arm('C').state(st).ok());
    const Eigen::Vector3d normal_w = sim.world->T_w_m().linear() * f.normal_m;
    const Eigen::Vector3d normal_r = cell.armC().T_w_base.linear().transpose() * normal_w;
    geom::Pose away = st.T_r_ee;
    away.translation() -= 0.02 * normal_r.normalized();
    ASSERT_TRUE(sim.drivers.arm('C').commandPose(away, 1.0).ok());
    sim.drivers.clock->sleepUntil(sim.world->time() + 1.5);
  }
  static bool hasEvent(const SimWorld& w, SimEvent::Kind kind) {
    for (const auto& e : w.events())
      if (e.kind == kind) return true;
    return false;
  }
  static SimNoise slipOnly(bool at_capture) {
    SimNoise n = SimNoise::none();
    n.slip_translation = 0.001;
    n.slip_rotation = 5 * M_PI / 180;
    n.slip_at_capture = at_capture;
    return n;
  }
};

TEST_F(NeedleTest, CaptureOnlyWithinTolerance) {
  struct Case {
    Eigen::Vector3d shift_d;  // needle offset from the nominal grip, in d
    bool captured;
  };
  const std::vector<Case> cases = {
      {{0, 0, 0}, true},           {{0, 0.0005, 0}, true},     {{0, -0.0015, 0}, true},
      {{0, 0.0019, 0}, true},      {{0, 0.0021, 0}, false},    {{0, -0.003, 0}, false},
      {{-0.005, 0.001, 0}, true},  // deeper in the jaws (they reach to x = -10.5 mm)
      {{0.0025, 0, 0}, false},     // beyond the jaws' tips (x = 1.5 mm)
      {{-0.012, 0, 0}, false},     // behind the jaws
      {{0, 0, 0.006}, false},      // the wire's crossing point off the jaws' width
  };
  for (const Case& c : cases) {
    SimCell sim = makeSimCell(cell, SimNoise::none(), truth, 1);
    SimWorld& w = *sim.world;
    geom::Pose shift = geom::Pose::Identity();
    shift.translation() = c.shift_d;
    const geom::Pose T_w_n = w.T_w_d(1) * shift * needle.T_d_n_nominal();
    w.placeNeedleFree(T_w_n);
    cell::JawState jaw;
    ASSERT_TRUE(sim.drivers.needleDriver('B').state(jaw).ok());
    EXPECT_EQ(jaw, cell::JawState::Open);
    ASSERT_TRUE(sim.drivers.needleDriver('B').close().ok());
    sim.drivers.clock->sleepUntil(0.05);
    ASSERT_TRUE(sim.drivers.needleDriver('B').state(jaw).ok());
    EXPECT_EQ(jaw, cell::JawState::Closing);
    waitJaws(sim);
    ASSERT_TRUE(sim.drivers.needleDriver('B').state(jaw).ok());
    EXPECT_EQ(jaw, cell::JawState::Closed);
    EXPECT_EQ(w.holds(1), c.captured) << c.shift_d.transpose();
    if (c.captured) {
      EXPECT_EQ(w.needlePlace(), NeedlePlace::Held);
      EXPECT_NEAR(w.jawOpening(1), needle.wire_diameter, 1e-12);
      // Centred between the jaws (y removed), nothing else changed.
      geom::Pose expected = needle.T_d_n_nominal();
      expected.translation() += Eigen::Vector3d(c.shift_d.x(), 0, c.shift_d.z());
      EXPECT_LT(geom::poseError(w.T_d_n(1), expected).translation, 1e-9) << c.shift_d.transpose();
      EXPECT_LT(geom::poseError(w.T_d_n(1), expected).rotation, 1e-7) << c.shift_d.transpose();
    } else {
      EXPECT_EQ(w.needlePlace(), NeedlePlace::Free);
      EXPECT_EQ(w.jawOpening(1), 0.0);
      EXPECT_TRUE(w.T_w_n().isApprox(T_w_n));
      EXPECT_EQ(w.events().back().kind, SimEvent::ClosedEmpty);
    }
  }
}

TEST_F(NeedleTest, TiltedWireIsLaidFlatAcrossTheJaws) {
  for (double tilt : {0.1, -0.2, 0.3}) {
    SimCell sim = makeSimCell(cell, SimNoise::none(), truth, 1);
    SimWorld& w = *sim.world;
    // Tilt the needle about the jaw axis x_d through the grip point: the wire's tangent
    // leaves the jaw plane (gains a y_d component).
    geom::Pose tilt_pose = geom::Pose::Identity();
    tilt_pose.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
    w.placeNeedleFree(w.T_w_d(1) * tilt_pose * needle.T_d_n_nominal());
    sim.drivers.needleDriver('B').close();
    waitJaws(sim);
    ASSERT_TRUE(w.holds(1));
    const geom::Pose T = w.T_d_n(1);
    const Eigen::Vector3d grip = T * needle.point(needle.grip_angle);
    const Eigen::Vector3d tangent = T.linear() * needle.tangent(needle.grip_angle);
    EXPECT_NEAR(grip.y(), 0, 1e-9);
    EXPECT_NEAR(tangent.y(), 0, 1e-9) << tilt;
  }
}

TEST_F(NeedleTest, SlipAtEachCaptureMatchesTheModel) {
  const SimNoise noise;  // +-1 mm, +-5 deg, uniform
  SimCell sim = makeSimCell(cell, noise, truth, 12);
  SimWorld& w = *sim.world;
  const int n = 400;
  std::vector<std::array<double, 4>> slips;
  for (int k = 0; k < n; ++k) {
    w.placeNeedleFree(w.T_w_d(1) * needle.T_d_n_nominal());
    sim.drivers.needleDriver('B').close();
    waitJaws(sim);
    ASSERT_TRUE(w.holds(1));
    const vision::NeedleOffset o = vision::needleOffset(needle, w.T_d_n(1));
    const vision::NeedleOffset& reported = w.events().back().slip;
    EXPECT_NEAR(o.tx, reported.tx, 1e-9);
    EXPECT_NEAR(o.rz, reported.rz, 1e-9);
    slips.push_back({o.tx, o.rx, o.ry, o.rz});
    sim.drivers.needleDriver('B').open();
    waitJaws(sim);
    EXPECT_FALSE(w.holds(1));
  }
  const std::array<double, 4> bound = {noise.slip_translation, noise.slip_rotation,
                                       noise.slip_rotation, noise.slip_rotation};
  for (int c = 0; c < 4; ++c) {
    double sum = 0, sum2 = 0, max_abs = 0;
    for (const auto& s : slips) sum += s[c], sum2 += s[c] * s[c], max_abs = std::max(max_abs, std::abs(s[c]));
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    const double sd_model = bound[c] / std::sqrt(3.0);  // uniform on [-a, a]
    EXPECT_LE(max_abs, bound[c] * (1 + 1e-9)) << c;
    EXPECT_GT(max_abs, 0.95 * bound[c]) << c;   // the range is used
    EXPECT_LT(std::abs(mean), 3 * sd_model / std::sqrt(n)) << c;
    EXPECT_NEAR(sd / sd_model, 1.0, 0.1) << c;  // sd of the sd estimate ~ 3 %
  }
}

TEST_F(NeedleTest, ReleaseByTheOnlyHolderDropsTheNeedle) {
  SimCell sim = makeSimCell(cell, SimNoise(), truth, 3);
  SimWorld& w = *sim.world;
  ASSERT_TRUE(w.holds(0));
  EXPECT_EQ(w.needleHolder(), 0);
  const double t0 = w.time();
  ASSERT_TRUE(sim.drivers.needleDriver('A').open().ok());
  waitJaws(sim);
  EXPECT_EQ(w.needleHolder(), -1);
  EXPECT_EQ(w.needlePlace(), NeedlePlace::Free);
  EXPECT_EQ(w.T_w_n().translation().z(), 0.0);  // on the table
  cell::JawState jaw;
  sim.drivers.needleDriver('A').state(jaw);
  EXPECT_EQ(jaw, cell::JawState::Open);
  // Closing again finds nothing: the needle is on the table.
  sim.drivers.needleDriver('A').close();
  waitJaws(sim);
  EXPECT_FALSE(w.holds(0));
  const StitchScore s = w.scoreAttempt(t0, w.time());
  EXPECT_TRUE(s.handover_missed);
  EXPECT_EQ(s.cause, FailureCause::NeedleHandling);
}

// A handover A -> B: A at home holds the needle, B is placed by IK so that its jaws
// (parallel to A's) cross the wire near the tip; the needle follows the newest grip and
// opening A leaves it with B, which carries it away.
TEST_F(NeedleTest, HandoverPassesTheNeedle) {
  const geom::Pose T_w_n = handoverNeedlePose();
  const geom::Pose T_dB_n = gripAtB().T_d_n_nominal();
  SimCell sim = makeSimCell(cell, SimNoise::none(), truth, 4, handoverOptions());
  SimWorld& w = *sim.world;
  ASSERT_TRUE(w.holds(0));
  EXPECT_TRUE(w.T_w_n().isApprox(T_w_n, 1e-9));
  sim.drivers.needleDriver('B').close();
  waitJaws(sim);
  ASSERT_TRUE(w.holds(1));
  EXPECT_TRUE(w.holds(0));
  EXPECT_EQ(w.needleHolder(), 1);
  const auto gripError = [&] { return geom::poseError(w.T_d_n(1), T_dB_n); };
  EXPECT_LT(gripError().translation, 1e-5);  // B was placed by IK to 1e-6 m, 1e-5 rad
  EXPECT_LT(gripError().rotation, 1e-4);
  sim.drivers.needleDriver('A').open();
  waitJaws(sim);
  EXPECT_FALSE(w.holds(0));
  EXPECT_EQ(w.needleHolder(), 1);
  EXPECT_EQ(w.needlePlace(), NeedlePlace::Held);
  // Move B up by 5 cm: the needle goes with it.
  cell::ArmState st;
  sim.drivers.arm('B').state(st);
  geom::Pose away = st.T_r_ee;
  away.translation().z() += 0.05;
  ASSERT_TRUE(sim.drivers.arm('B').commandPose(away, 1.0).ok());
  sim.drivers.clock->sleepUntil(w.time() + 1.6);
  EXPECT_LT(gripError().translation, 1e-5);
  EXPECT_LT(gripError().rotation, 1e-4);
  EXPECT_NEAR((w.T_w_n().translation() - T_w_n.translation()).norm(), 0.05, 2e-4);
  for (const auto& e : w.events()) {
    EXPECT_NE(e.kind, SimEvent::HandoverMissedDropped);
    EXPECT_NE(e.kind, SimEvent::HandoverMissedInFabric);
  }
}


// A needle released by its only holder while it is in the fabric stays there, moving with
// the mandrel: robot C placed by IK so that driver A's needle (at home) has its tip below
// the fabric of slot 0.
TEST_F(NeedleTest, ReleaseInTheFabricLeavesTheNeedleThere) {
  const InFabric f = needleInFabric();
  const geom::Pose T_w_n = f.T_w_n;
  const geom::Pose T_m_n = f.T_m_n;
  SimOptions o;
  o.q_initial[2] = f.q_C;
  SimCell sim = makeSimCell(cell, SimNoise::none(), truth, 5, o);
  SimWorld& w = *sim.world;
  sim.drivers.clock->sleepUntil(0.01);
  EXPECT_TRUE(w.stitches().inFabric());
  const double t0 = w.time();
  sim.drivers.needleDriver('A').open();
  waitJaws(sim);
  EXPECT_EQ(w.needlePlace(), NeedlePlace::InFabric);
  EXPECT_EQ(w.needleHolder(), -1);
  bool in_fabric_event = false;
  for (const auto& e : w.events()) in_fabric_event = in_fabric_event || e.kind == SimEvent::HandoverMissedInFabric;
  EXPECT_TRUE(in_fabric_event);
  EXPECT_TRUE(w.scoreAttempt(t0, w.time()).handover_missed);
  // It moves with the mandrel: turn C's last joint.
  Eigen::VectorXd q = f.q_C;
  q[6] += 0.2;
  ASSERT_TRUE(sim.drivers.arm('C').commandJoints(q, 0.5).ok());
  sim.drivers.clock->sleepUntil(w.time() + 1.5);
  EXPECT_LT(geom::poseError(w.T_w_m().inverse() * w.T_w_n(), T_m_n).translation, 1e-9);
  EXPECT_GT((w.T_w_n().translation() - T_w_n.translation()).norm(), 1e-3);
}

// The slip of a handover in the air: B's jaws close on the needle A clamps, which stays
// where it is (now moving with B) until A lets go; then it settles into B's jaws by the
// slip drawn at the capture. With slip_at_capture it moves at the capture.
TEST_F(NeedleTest, TheNeedleSettlesIntoTheNewJawsWhenTheyAloneHoldIt) {
  for (bool at_capture : {false, true}) {
    const geom::Pose T_w_n = handoverNeedlePose();
    const vision::NeedleModel atB = gripAtB();
    SimCell sim = makeSimCell(cell, slipOnly(at_capture), truth, 21, handoverOptions());
    SimWorld& w = *sim.world;
    sim.drivers.needleDriver('B').close();
    waitJaws(sim);
    ASSERT_TRUE(w.holds(0) && w.holds(1));
    const auto capture = std::find_if(w.events().begin(), w.events().end(),
                                      [](const SimEvent& e) { return e.kind == SimEvent::Capture; });
    ASSERT_NE(capture, w.events().end());
    const vision::NeedleOffset slip = capture->slip;
    ASSERT_GT(std::abs(slip.tx), 1e-4);  // this seed's slip is large enough to see
    const auto expectSlipped = [&] {
      const vision::NeedleOffset o = vision::needleOffset(atB, w.T_d_n(1));
      EXPECT_NEAR(o.tx, slip.tx, 2e-5) << at_capture;
      EXPECT_NEAR(o.rx, slip.rx, 2e-4) << at_capture;
      EXPECT_NEAR(o.ry, slip.ry, 2e-4) << at_capture;
      EXPECT_NEAR(o.rz, slip.rz, 2e-4) << at_capture;
    };
    EXPECT_EQ(w.needleHolder(), 1);
    if (at_capture) {
      expectSlipped();
    } else {
      EXPECT_LT((w.T_w_n().translation() - T_w_n.translation()).norm(), 1e-12);
      EXPECT_FALSE(hasEvent(w, SimEvent::Settle));
    }
    sim.drivers.needleDriver('A').open();
    waitJaws(sim);
    ASSERT_EQ(w.needleHolder(), 1);
    EXPECT_EQ(hasEvent(w, SimEvent::Settle), !at_capture);
    expectSlipped();
  }
}

// A needle through the fabric is held by it: A, closing again on the needle it had let go
// in the fabric, grips it as it lies, and it settles into A's jaws only once the mandrel
// has moved away and no part of it is below the fabric.
TEST_F(NeedleTest, TheFabricHoldsTheNeedleUntilItIsOut) {
  for (bool at_capture : {false, true}) {
    const InFabric f = needleInFabric();
    SimOptions o;
    o.q_initial[2] = f.q_C;
    SimCell sim = makeSimCell(cell, slipOnly(at_capture), truth, 22, o);
    SimWorld& w = *sim.world;
    sim.drivers.clock->sleepUntil(0.01);
    ASSERT_TRUE(w.stitches().inFabric());
    sim.drivers.needleDriver('A').open();
    waitJaws(sim);
    ASSERT_EQ(w.needlePlace(), NeedlePlace::InFabric);
    const geom::Pose T_w_n_left = w.T_w_n();
    sim.drivers.needleDriver('A').close();
    waitJaws(sim);
    ASSERT_TRUE(w.holds(0));
    const vision::NeedleOffset slip = w.events().back().slip;
    ASSERT_EQ(w.events().back().kind, SimEvent::Capture);
    const double moved = (w.T_w_n().translation() - T_w_n_left.translation()).norm();
    if (at_capture)
      EXPECT_GT(moved, 1e-5);
    else
      EXPECT_LT(moved, 1e-12);
    // The mandrel backs away: the needle comes out.
    bool settled_in_fabric = false;
    w.addObserver([&](const SimWorld& world) {
      if (world.stitches().inFabric() && !world.events().empty() &&
          world.events().back().kind == SimEvent::Settle)
        settled_in_fabric = true;
    });
    drawMandrelOff(sim, f);
    ASSERT_FALSE(w.stitches().inFabric());
    EXPECT_FALSE(settled_in_fabric);
    EXPECT_EQ(hasEvent(w, SimEvent::Settle), !at_capture);
    const vision::NeedleOffset now = vision::needleOffset(needle, w.T_d_n(0));
    EXPECT_NEAR(now.tx, slip.tx, 2e-5) << at_capture;
    EXPECT_NEAR(now.rz, slip.rz, 2e-4) << at_capture;
  }
}

// The surface blocks the seating: the needle drawn out of the fabric (the mandrel backing
// away, the needle's tail last) settles into A's jaws only once the seated needle clears
// the surface by the wire's diameter, and never goes into the mandrel's wall, whatever the
// seed's slip (up to 1 mm along the jaws, the needle just out of the fabric by less).
TEST_F(NeedleTest, TheSurfaceBlocksASeatingIntoIt) {
  const InFabric f = needleInFabric();
  const std::vector<Eigen::Vector3d> arc = needle.arcPoints(25);
  int seatings = 0, in_wall_after = 0;
  double lowest_at_settle = INFINITY, lowest_when_out = INFINITY;
  for (unsigned seed = 22; seed < 42; ++seed) {
    SimOptions o;
    o.q_initial[2] = f.q_C;
    SimCell sim = makeSimCell(cell, slipOnly(false), truth, seed, o);
    SimWorld& w = *sim.world;
    sim.drivers.clock->sleepUntil(0.01);
    sim.drivers.needleDriver('A').open();
    waitJaws(sim);
    sim.drivers.needleDriver('A').close();
    waitJaws(sim);
    ASSERT_TRUE(w.holds(0));
    const auto lowest = [&](const SimWorld& world) {
      const geom::Pose T_m_n = world.T_w_m().inverse() * world.T_w_n();
      double h = INFINITY;
      for (const Eigen::Vector3d& p : arc) h = std::min(h, world.fabric().height(T_m_n * p));
      return h;
    };
    bool was_in = true, settled = false;
    std::size_t seen_events = w.events().size();
    w.addObserver([&](const SimWorld& world) {
      if (was_in && !world.stitches().inFabric()) lowest_when_out = std::min(lowest_when_out, lowest(world));
      was_in = world.stitches().inFabric();
      for (; seen_events < world.events().size(); ++seen_events)
        if (world.events()[seen_events].kind == SimEvent::Settle) {
          ++seatings;
          settled = true;
          lowest_at_settle = std::min(lowest_at_settle, lowest(world));
        }
      if (settled) {
        const geom::Pose T_m_n = world.T_w_m().inverse() * world.T_w_n();
        if (std::any_of(arc.begin(), arc.end(), [&](const auto& p) { return world.fabric().inWall(T_m_n * p); }))
          ++in_wall_after;
      }
    });
    drawMandrelOff(sim, f);
    EXPECT_TRUE(settled) << "seed " << seed;
  }
  EXPECT_EQ(seatings, 20);
  EXPECT_EQ(in_wall_after, 0);
  EXPECT_GE(lowest_at_settle, needle.wire_diameter);
  // The needle leaves the fabric (each step's motion) closer to the surface than a seating's shift.
  EXPECT_LT(lowest_when_out, 5e-4);
}

}  // namespace
}  // namespace stentsew::sim
