#include "program/compile.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "program/io.hpp"
#include "program_fixtures.hpp"
#include "robot/kinematics.hpp"
#include "support/geom_checks.hpp"
#include "support/shapes.hpp"

namespace stentsew::program {
namespace {

using testing::kArmDistance;
using Fixture = testing::DesignAFixture;
const Fixture& fixture() { return testing::designAFixture(); }

TEST(Compile, DesignAOnTheDefaultCellCompiles) {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.plan.delivery && f.plan.delivery->ok());
  const CompileResult r = compileProgram(f.inputs);
  ASSERT_TRUE(r.ok()) << r.file << ": " << r.where << ": " << r.message;
  const Program& p = r.program;
  ASSERT_EQ(p.stitches.size(), f.plan.sequence.size());
  for (std::size_t i = 0; i < p.stitches.size(); ++i) EXPECT_EQ(p.stitches[i].slot, f.plan.sequence[i]);
  ASSERT_EQ(p.reach.size(), 2u);
  for (const auto& m : p.reach) EXPECT_GE(m.min_margin, p.joint_margin - 1e-9) << m.arm;
  EXPECT_EQ(p.tension.threshold, f.cell.force_sensor.tension_threshold);
  EXPECT_NEAR(p.tension.direction_s.norm(), 1.0, 1e-12);
}

// The mandrel's body, which the executor keeps the needle clear of, is the plan's: design A
// (designs/A.yaml) is a straight 90 mm mandrel of 44 mm outer diameter along m's z axis.
TEST(Compile, TheMandrelsBodyComesFromThePlan) {
  const CompileResult r = compileProgram(fixture().inputs);
  ASSERT_TRUE(r.ok()) << r.message;
  const Program::MandrelBody& m = r.program.mandrel;
  ASSERT_TRUE(m.known);
  EXPECT_NEAR(m.length, 0.090, 1e-6);
  EXPECT_NEAR(m.outer_diameter, 0.044, 1e-6);
  EXPECT_NEAR(m.direction.dot(Eigen::Vector3d::UnitZ()), 1.0, 1e-9);
  EXPECT_LT(m.point.norm(), 1e-6);
  EXPECT_TRUE(m.centreline.empty());
  for (const Stitch& st : r.program.stitches) {  // every slot lies on that body
    const Eigen::Vector3d o = st.T_m_s.translation() - m.point;
    const double h = o.dot(m.direction);
    EXPECT_GT(h, 0);
    EXPECT_LT(h, m.length);
    EXPECT_NEAR((o - h * m.direction).norm(), m.outer_diameter / 2, 1e-3) << st.slot;
  }
}

// eq. 8 from an independent composition: the slot seen at the sewing pose in the camera,
// and robot C's forward kinematics at the plan's configuration putting the mandrel there.
TEST(Compile, DeliveryTargetIsEquationEight) {
  const Fixture& f = fixture();
  const CompileResult r = compileProgram(f.inputs);
  ASSERT_TRUE(r.ok()) << r.message;
  const cell::Arm& C = f.cell.armC();
  const geom::Pose T_c_w = f.cell.camera.T_w_c.inverse();
  for (const Stitch& s : r.program.stitches) {
    // T_c_m * T_m_s must be the sewing pose seen from the camera.
    EXPECT_TRUE(testing::posesNear(s.T_c_m * s.T_m_s, T_c_w * f.cell.T_w_sew, 1e-12, 1e-12)) << "stitch " << s.index;
    const geom::Pose T_c_m_fk = T_c_w * C.T_w_base * robot::forwardKinematics(C.model, s.q_C) * f.cell.T_ee_m;
    EXPECT_TRUE(testing::posesNear(s.T_c_m, T_c_m_fk, 1e-6, 1e-5)) << "stitch " << s.index;
    EXPECT_EQ(s.q_path.back(), s.q_C);
  }
}

// Table I: the jaw states and the needle's holder during each primitive follow from the
// initial state (A closed on the needle, B open) and the events.
TEST(Compile, GripperEventsFollowTableI) {
  const std::array<std::pair<bool, bool>, 5> table{{{true, false}, {true, true}, {false, true}, {true, true}, {true, false}}};
  const std::array<char, 5> holder{'A', 'A', 'B', 'B', 'A'};
  const CompileResult r = compileProgram(fixture().inputs);
  ASSERT_TRUE(r.ok()) << r.message;
  bool a = true, b = false;
  char held = 'A';
  std::size_t e = 0;
  for (int i = 1; i <= 5; ++i) {
    EXPECT_EQ(a, table[i - 1].first) << "driver A during P" << i;
    EXPECT_EQ(b, table[i - 1].second) << "driver B during P" << i;
    EXPECT_EQ(held, holder[i - 1]) << "needle holder during P" << i;
    // The moving arm is the holder for needle references, the tool's arm otherwise.
    const Reference& ref = r.program.cycle[i - 1];
    EXPECT_EQ(ref.arm, ref.tool == "needle" ? held : ref.tool.back());
    for (; e < r.program.gripper_events.size() && r.program.gripper_events[e].after_primitive == i; ++e) {
      const GripperEvent& g = r.program.gripper_events[e];
      (g.driver == 'A' ? a : b) = g.close;
    }
    if (a && !b) held = 'A';
    if (b && !a) held = 'B';
  }
  EXPECT_EQ(e, r.program.gripper_events.size());
  EXPECT_TRUE(a && !b) << "the cycle ends in its initial state";
}

// The R-scaled time axis: each step lasts R_k times its demonstrated duration.
TEST(Compile, ReferencesRunOnTheRScaledTimeAxis) {
  const Fixture& f = fixture();
  const CompileResult r = compileProgram(f.inputs);
  ASSERT_TRUE(r.ok()) << r.message;
  double total = 0, total_demo = 0;
  for (int i = 0; i < 5; ++i) {
    const Reference& ref = r.program.cycle[i];
    const demo::PrimitiveSamples& nominal = f.synth.nominal[i];
    ASSERT_EQ(ref.size(), nominal.size());
    double expected = 0;
    for (std::size_t k = 1; k < ref.size(); ++k) {
      const double R = ((k - 1) / 5) % 2 == 0 ? 1.0 : 2.0;  // the fixture's pattern
      expected += R * (nominal.t[k] - nominal.t[k - 1]);
      EXPECT_NEAR(ref.t[k], expected, 1e-9) << "P" << i + 1 << " step " << k;
    }
    EXPECT_NEAR(ref.duration, expected, 1e-9);
    total += expected;
    total_demo += nominal.t.back() - nominal.t.front();
  }
  EXPECT_NEAR(r.program.cycle_duration, total, 1e-9);
  EXPECT_NEAR(r.program.cycle_duration_demo, total_demo, 1e-9);
}

// The nominal joint paths put each tool on its reference (forward kinematics, the cell's
// driver mounting and the grip), within the joint limits less the margin.
// The depth margin lowers P1-P3 (anchored on the slot) rigidly along -z_s and leaves the
// needle-anchored P4-P5 and B's grip alone: compiled with and without it, every
// slot-anchored pose differs by exactly Trans(0, 0, -margin) in s0 (the references as
// learned: the needle's circle is fitted to the poses in the fabric, which the margin changes).
TEST(Compile, DepthMarginLowersTheSlotAnchoredPrimitivesRigidly) {
  const Fixture& f = fixture();
  CompileOptions none, deep;
  none.depth_margin = 0;
  deep.depth_margin = 0.3e-3;
  none.needle_circle = deep.needle_circle = false;
  const CompileResult a = compileProgram(f.inputs, none), b = compileProgram(f.inputs, deep);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  EXPECT_EQ(a.program.depth_margin, 0);
  EXPECT_EQ(b.program.depth_margin, 0.3e-3);
  int lowered = 0;
  for (int i = 0; i < 5; ++i) {
    const Reference &x = a.program.cycle[i], &y = b.program.cycle[i];
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      EXPECT_TRUE(y.T_frame_tool[k].linear().isApprox(x.T_frame_tool[k].linear(), 1e-15));
      const Eigen::Vector3d shift_s0 = y.T_frame_tool[k].translation() - x.T_frame_tool[k].translation();
      if (x.frame == "s0") {
        EXPECT_NEAR((shift_s0 - Eigen::Vector3d(0, 0, -0.3e-3)).norm(), 0, 1e-15) << "P" << i + 1 << " step " << k;
        ++lowered;
      } else {
        EXPECT_EQ(shift_s0.norm(), 0) << "P" << i + 1 << " step " << k;
      }
    }
    EXPECT_TRUE(testing::posesNear(x.T_d_n, y.T_d_n, 1e-12, 1e-12)) << "P" << i + 1;
  }
  EXPECT_GT(lowered, 0);
  CompileOptions bad;
  bad.depth_margin = -1e-4;
  EXPECT_THROW(compileProgram(f.inputs, bad), std::invalid_argument);
}

// The needle's circle (program/needle_circle.hpp) on the learned primitives: every needle
// pose of P1-P3 in the fabric, B's P2 through its grip included, has the recorded centre
// and axis; the poses far from the fabric and P4-P5 are as learned; B's grip is unchanged.
TEST(Compile, TheNeedleTurnsOnOneCircleInTheFabric) {
  const Fixture& f = fixture();
  CompileOptions learned;
  learned.needle_circle = false;
  const CompileResult a = compileProgram(f.inputs, learned), b = compileProgram(f.inputs);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  EXPECT_FALSE(a.program.needle_circle.applied);
  ASSERT_TRUE(b.program.needle_circle.applied);
  const Eigen::Vector3d c = b.program.needle_circle.centre_s0, ax = b.program.needle_circle.axis_s0;
  const vision::NeedleModel& needle = f.inputs.demos.needle;
  const geom::Pose grip_a = a.program.cycle[1].T_frame_tool.front().inverse() * a.program.cycle[0].T_frame_tool.back();
  const geom::Pose grip_b = b.program.cycle[1].T_frame_tool.front().inverse() * b.program.cycle[0].T_frame_tool.back();
  EXPECT_TRUE(testing::posesNear(grip_a, grip_b, 1e-12, 1e-12));
  int on_circle = 0, as_learned = 0;
  for (int i = 0; i < 5; ++i) {
    const Reference &x = a.program.cycle[i], &y = b.program.cycle[i];
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      const geom::Pose learned_n = i == 1 ? geom::Pose(x.T_frame_tool[k] * grip_a) : x.T_frame_tool[k];
      const geom::Pose circle_n = i == 1 ? geom::Pose(y.T_frame_tool[k] * grip_b) : y.T_frame_tool[k];
      const double h = i < 3 ? lowestArcHeight(needle, learned_n, 33) : INFINITY;
      if (h < 0) {
        EXPECT_LT((circle_n.translation() - c).norm(), 1e-12) << "P" << i + 1 << " step " << k;
        EXPECT_LT((circle_n.linear().col(2) - ax).norm(), 1e-12) << "P" << i + 1 << " step " << k;
        ++on_circle;
      } else if (h >= NeedleCircleOptions{}.blend_height) {
        EXPECT_TRUE(y.T_frame_tool[k].isApprox(x.T_frame_tool[k], 1e-15)) << "P" << i + 1 << " step " << k;
        ++as_learned;
      }
    }
  }
  EXPECT_GT(on_circle, 50);
  EXPECT_GT(as_learned, 100);
  // The learned needle's centre wandered in the fabric; the circle's lies among those centres.
  EXPECT_GT(c.z(), 3.0e-3);
  EXPECT_LT(c.z(), 3.6e-3);
}

TEST(Compile, NominalJointPathsReproduceTheReferences) {
  const Fixture& f = fixture();
  const CompileResult r = compileProgram(f.inputs);
  ASSERT_TRUE(r.ok()) << r.message;
  const Program& p = r.program;
  const geom::Pose T_w_n4 = f.cell.T_w_sew * p.cycle[2].T_frame_tool.back();
  const geom::Pose T_w_n0 = f.cell.T_w_sew * p.cycle[0].T_frame_tool.front();
  for (const Reference& ref : p.cycle) {
    const int a = ref.arm == 'A' ? 0 : 1;
    const cell::Arm& arm = f.cell.arms[a];
    const geom::Pose T_w_frame = ref.frame == "s0" ? f.cell.T_w_sew : ref.frame == "n" ? T_w_n4 : T_w_n0;
    ASSERT_EQ(ref.q_nominal.size(), ref.size());
    for (std::size_t k = 0; k < ref.size(); ++k) {
      const geom::Pose T_w_d = arm.T_w_base * robot::forwardKinematics(arm.model, ref.q_nominal[k]) *
                               f.cell.needle_drivers[a].T_ee_d;
      const geom::Pose T_w_tool = ref.tool == "needle" ? geom::Pose(T_w_d * ref.T_d_n) : T_w_d;
      ASSERT_TRUE(testing::posesNear(T_w_tool, T_w_frame * ref.T_frame_tool[k], 1e-5, 1e-4))
          << "P" << ref.index << " step " << k;
      ASSERT_TRUE(robot::withinLimits(arm.model, ref.q_nominal[k], -p.joint_margin + 1e-9));
    }
  }
  // The grips are those of the demonstrations: B's at the end of P2, A's at the end of P4.
  EXPECT_TRUE(testing::posesNear(p.cycle[1].T_frame_tool.back() * p.cycle[2].T_d_n, p.cycle[2].T_frame_tool.front(),
                                 1e-12, 1e-12));
  EXPECT_TRUE(testing::posesNear(p.cycle[3].T_frame_tool.back() * p.cycle[4].T_d_n, geom::Pose::Identity(), 1e-12,
                                 1e-12));
}

TEST(Compile, RefusesAnArmWhoseBaseIsOutOfReach) {
  const Fixture& f = fixture();
  const std::string dir = testing::tempDir("program_far_arm");
  for (const auto& [arm, from, to, expect_arm, expect_primitive] :
       {std::tuple<std::string, std::string, std::string, char, std::string>{
            "A", "T_w_base: {p: [0.0, -0.750000, 0.0]", "T_w_base: {p: [0.0, -2.750000, 0.0]", 'A', "P1"},
        {"B", "T_w_base: {p: [0.0, 0.750000, 0.0]", "T_w_base: {p: [2.0, 0.750000, 0.0]", 'B', "P2"}}) {
    const std::string cell_file = dir + "/far-" + arm + ".yaml";
    testing::writeText(cell_file, testing::replaced(testing::sewingArmsAt(kArmDistance), from, to));
    CompileInputs in = loadCompileInputs(f.dir + "/A.plan.yaml", f.dir + "/primitives.yaml", cell_file);
    EXPECT_FALSE(in.plan_cell_matches);
    CompileOptions o;
    o.force = true;  // robot C is where it was: the plan still holds
    const CompileResult r = compileProgram(in, o);
    ASSERT_EQ(r.status, CompileResult::Status::Unreachable) << arm << ": " << r.message;
    EXPECT_NE(r.message.find(std::string("arm ") + expect_arm), std::string::npos) << r.message;
    EXPECT_NE(r.where.find(expect_primitive + " ("), std::string::npos) << r.where;
    EXPECT_NE(r.where.find("step 0"), std::string::npos) << r.where;
    EXPECT_NE(r.where.find(fmt::format("slot {}", f.plan.sequence.front())), std::string::npos) << r.where;
  }
}

TEST(Compile, JointMarginIsEnforced) {
  const Fixture& f = fixture();
  const CompileResult ok = compileProgram(f.inputs);
  ASSERT_TRUE(ok.ok());
  // A margin beyond the least margin found with the default one cannot be met by the
  // same path... unless redundancy finds another: it must then report at least that margin.
  CompileOptions o;
  o.joint_margin = 40.0 * M_PI / 180;
  const CompileResult r = compileProgram(f.inputs, o);
  if (r.ok()) {
    for (const auto& m : r.program.reach) EXPECT_GE(m.min_margin, o.joint_margin - 1e-9);
  } else {
    EXPECT_EQ(r.status, CompileResult::Status::Unreachable);
    EXPECT_NE(r.message.find("40.0 deg"), std::string::npos) << r.message;
  }
}

TEST(Compile, DemonstrationSlotPoseMustMatchTheSewingPose) {
  const Fixture& f = fixture();
  const geom::Pose T_m_s0 = f.plan.detection.slots.front().T_m_s;
  for (const auto& [offset, angle, accepted] : {std::tuple<double, double, bool>{0.0005, 0.0, true},
                                                {0.006, 0.0, false}, {0.0, 5.0, false}}) {
    geom::Pose T_sew_s0 = geom::Pose::Identity();
    T_sew_s0.translate(Eigen::Vector3d(offset, 0, 0));
    T_sew_s0.rotate(Eigen::AngleAxisd(angle * M_PI / 180, Eigen::Vector3d::UnitX()));
    const demo::SynthResult synth = testing::synthDemos(f.cell, T_m_s0, T_sew_s0, 7);
    const std::string dir = testing::tempDir("program_demo_offset");
    testing::writeDemosAndPrimitives(synth, dir);
    const CompileInputs in = loadCompileInputs(f.dir + "/A.plan.yaml", dir + "/primitives.yaml", f.cell_file);
    const CompileResult r = compileProgram(in);
    if (accepted) {
      ASSERT_TRUE(r.ok()) << r.message;
      // The recorded deviation is the offset, up to the demonstrations' measurement noise.
      EXPECT_NEAR(r.program.demo_slot_position_error, offset, 2e-4);
    } else {
      ASSERT_EQ(r.status, CompileResult::Status::DemoSlotMismatch) << offset << " m " << angle << " deg";
      EXPECT_NE(r.file.find("trial-01.csv"), std::string::npos) << r.file;
      EXPECT_EQ(r.where, "T_c_s0");
    }
  }
}

// The stitch the trials sewed (the synthesiser's 4.1 mm, moved by its per-trial offsets
// and the recording noise); a trial whose needle never reaches the fabric is left out with
// a warning naming it.
TEST(Compile, DemonstratedStitchIsMeasuredFromTheTrials) {
  const Fixture& f = fixture();
  const CompileResult r = compileProgram(f.inputs);
  ASSERT_TRUE(r.ok()) << r.message;
  const demo::SynthOptions synth_options;
  EXPECT_EQ(r.program.demonstrated_stitch.trials, static_cast<int>(f.synth.set.trials.size()));
  EXPECT_NEAR(r.program.demonstrated_stitch.size, synth_options.stitch_length, 0.3e-3);
  EXPECT_GT(r.program.demonstrated_stitch.sd, 0);
  for (const auto& w : r.warnings) EXPECT_EQ(w.find("no stitch"), std::string::npos) << w;

  demo::SynthResult lifted = f.synth;
  demo::Trial& t = lifted.set.trials[1];
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d normal_c = (t.T_c_m[i] * lifted.set.meta.T_m_s0).linear().col(2);
    t.T_c_n[i].translation() += 0.005 * normal_c;  // 5 mm above: it never goes in
  }
  const std::string dir = testing::tempDir("program_demo_lifted");
  testing::writeDemosAndPrimitives(lifted, dir);
  const CompileResult l = compileProgram(loadCompileInputs(f.dir + "/A.plan.yaml", dir + "/primitives.yaml", f.cell_file));
  ASSERT_TRUE(l.ok()) << l.message;
  EXPECT_EQ(l.program.demonstrated_stitch.trials, static_cast<int>(f.synth.set.trials.size()) - 1);
  bool warned = false;
  for (const auto& w : l.warnings) warned = warned || (w.find("trial-02.csv: no stitch measured") != std::string::npos);
  EXPECT_TRUE(warned);
}

TEST(Compile, PlanForAnotherCellNeedsForceAndMustStillAgree) {
  const Fixture& f = fixture();
  CompileInputs in = f.inputs;
  in.plan_cell_matches = false;
  CompileResult r = compileProgram(in);
  EXPECT_EQ(r.status, CompileResult::Status::PlanCellMismatch);
  EXPECT_EQ(r.where, "mandrel_trajectory.cell");
  CompileOptions o;
  o.force = true;
  r = compileProgram(in, o);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.warnings.size(), 1u);
  // A delivery that does not present its slot at this cell's sewing pose is refused even
  // with --force, naming the stitch.
  in.plan.mandrel_trajectory->deliveries[3].q[1] += 0.01;
  in.plan.mandrel_trajectory->deliveries[3].segment_q.back()[1] += 0.01;
  r = compileProgram(in, o);
  EXPECT_EQ(r.status, CompileResult::Status::PlanInconsistent);
  EXPECT_NE(r.where.find("stitch 3"), std::string::npos) << r.where;
  // A plan without robot C's trajectory.
  in.plan.mandrel_trajectory.reset();
  r = compileProgram(in, o);
  EXPECT_EQ(r.status, CompileResult::Status::PlanInconsistent);
  EXPECT_EQ(r.where, "mandrel_trajectory");
}

TEST(Compile, RefusesPrimitivesThatAreNotTableI) {
  const Fixture& f = fixture();
  {
    CompileInputs in = f.inputs;
    std::swap(in.primitives.primitives[1].tool, in.primitives.primitives[3].tool);
    const CompileResult r = compileProgram(in);
    EXPECT_EQ(r.status, CompileResult::Status::BadPrimitives);
    EXPECT_EQ(r.where, "primitives[1].tool");
  }
  {
    CompileInputs in = f.inputs;
    in.primitives.primitives[3].frame = "s0";
    EXPECT_EQ(compileProgram(in).where, "primitives[3].frame");
  }
  {
    CompileInputs in = f.inputs;
    in.primitives.primitives[2].t_scaled[7] += 0.01;
    const CompileResult r = compileProgram(in);
    EXPECT_EQ(r.status, CompileResult::Status::BadPrimitives);
    EXPECT_EQ(r.where, "primitives[2].trajectory[7].t_scaled");
  }
}

}  // namespace
}  // namespace stentsew::program
