// stentsew compile end to end: design -> plan (both by the executable) -> compile, with
// demonstrations synthesised at the sewing pose and primitives written with learn's writer.
#include <gtest/gtest.h>

#include "learn/io.hpp"
#include "program/compile.hpp"
#include "program/io.hpp"
#include "program_fixtures.hpp"
#include "support/run_cli.hpp"

namespace stentsew::program {
namespace {

using testing::exists;
using testing::runCli;

struct CliFixture {
  std::string dir, cell, plan, primitives;
};

const CliFixture& cliFixture() {
  static const CliFixture f = [] {
    CliFixture x;
    x.dir = testing::tempDir("compile_cli");
    x.cell = x.dir + "/cell.yaml";
    testing::writeText(x.cell, testing::sewingArmsAt(testing::kArmDistance));
    const std::string design = std::string(STENTSEW_SOURCE_DIR) + "/designs/A.yaml";
    auto r = runCli("design '" + design + "' -o '" + x.dir + "/A.stl' --quiet", x.dir);
    if (r.code != 0) throw std::runtime_error("design failed: " + r.err);
    x.plan = x.dir + "/A.plan.yaml";
    r = runCli("plan '" + x.dir + "/A.stl' -o '" + x.plan + "' --cell '" + x.cell + "' --quiet", x.dir);
    if (r.code != 0) throw std::runtime_error("plan failed: " + r.err);
    const plan::PlanFile pl = plan::readPlan(x.plan);
    const cell::CellConfig c = cell::readCellConfig(x.cell);
    testing::writeDemosAndPrimitives(testing::synthDemos(c, pl.slot(pl.sequence.front())->T_m_s), x.dir);
    x.primitives = x.dir + "/primitives.yaml";
    return x;
  }();
  return f;
}

std::string args(const CliFixture& f, const std::string& out, const std::string& extra = "") {
  return "compile '" + f.plan + "' '" + f.primitives + "' -o '" + out + "' --cell '" + f.cell + "' " + extra;
}

TEST(CompileCli, WritesAProgramThatReadsBackAndSummarises) {
  const CliFixture& f = cliFixture();
  const std::string out = f.dir + "/A.program.yaml";
  const auto r = runCli(args(f, out, "--retries 4 --on-failure abort --joint-margin 3"), f.dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("stitches; cycle"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("arm A: least joint-limit margin"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("arm B: least joint-limit margin"), std::string::npos) << r.out;
  const Program p = readProgram(out);
  const plan::PlanFile pl = plan::readPlan(f.plan);
  EXPECT_EQ(p.stitches.size(), pl.sequence.size());
  EXPECT_EQ(p.recovery.retries, 4);
  EXPECT_EQ(p.recovery.on_failure, RecoveryPolicy::OnFailure::Abort);
  EXPECT_NEAR(p.joint_margin, 3 * M_PI / 180, 1e-12);
  EXPECT_EQ(p.plan.sha256, sha256File(f.plan));
  EXPECT_EQ(p.primitives.sha256, sha256File(f.primitives));
  EXPECT_NO_THROW(requireProgramDigests(p, out, f.cell));
  // Deterministic: the same inputs give the same bytes.
  const std::string again = f.dir + "/A2.program.yaml";
  ASSERT_EQ(runCli(args(f, again, "--retries 4 --on-failure abort --joint-margin 3 --quiet"), f.dir).code, 0);
  EXPECT_EQ(testing::slurp(again), testing::slurp(out));
}

// The primitives `stentsew learn` makes from the shipped demos/ compile for design A.
TEST(CompileCli, CompilesThePrimitivesLearnedFromTheShippedDemonstrations) {
  const CliFixture& f = cliFixture();
  const std::string prims = f.dir + "/learned.yaml", out = f.dir + "/learned.program.yaml";
  auto r = runCli("learn '" + std::string(STENTSEW_SOURCE_DIR) + "/demos' -o '" + prims + "' --quiet", f.dir);
  ASSERT_EQ(r.code, 0) << r.err;
  r = runCli("compile '" + f.plan + "' '" + prims + "' -o '" + out + "' --cell '" + f.cell + "' --as-learned", f.dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Program p = readProgram(out);
  EXPECT_FALSE(p.needle_circle.applied);
  const learn::PrimitiveSet set = learn::readPrimitives(prims);
  for (int i = 0; i < 5; ++i) {
    // The program's time axis is the learned one, scaled by R; the poses are the GMR means
    // (--as-learned: the in-fabric ones not put on the needle's circle), the slot-anchored
    // ones lowered by the default depth margin along -z_s.
    ASSERT_EQ(p.cycle[i].size(), set.primitives[i].t.size());
    EXPECT_NEAR(p.cycle[i].duration, set.primitives[i].duration_scaled, 1e-6);
    geom::Pose T_aim = geom::Pose::Identity();
    if (p.cycle[i].frame == "s0") T_aim.translation().z() = -CompileOptions{}.depth_margin;
    EXPECT_LT(geom::poseError(p.cycle[i].T_frame_tool.back(), T_aim * set.primitives[i].mean.back()).translation, 1e-9);
  }
  EXPECT_LT(p.demo_slot_position_error, 1e-3);
}

TEST(CompileCli, RefusesUnreachableAndMismatchedInputsWithoutOutput) {
  const CliFixture& f = cliFixture();
  const std::string out = f.dir + "/refused.program.yaml";
  // Arm A's base 2 m further away: exit 3, one line naming the arm, primitive and step.
  const std::string far = f.dir + "/far.yaml";
  testing::writeText(far, testing::replaced(testing::sewingArmsAt(testing::kArmDistance),
                                            "T_w_base: {p: [0.0, -0.750000, 0.0]", "T_w_base: {p: [0.0, -2.750000, 0.0]"));
  auto r = runCli("compile '" + f.plan + "' '" + f.primitives + "' -o '" + out + "' --cell '" + far + "' --force", f.dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("stentsew: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("arm A"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("P1 (needle in s0), step 0"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(exists(out));
  // The same plan without --force: made for another cell.
  r = runCli("compile '" + f.plan + "' '" + f.primitives + "' -o '" + out + "' --cell '" + far + "'", f.dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("mandrel_trajectory.cell"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(out));
  // Bad files.
  r = runCli(args(f, out).replace(args(f, out).find(f.primitives), f.primitives.size(), f.dir + "/missing.yaml"), f.dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
  testing::writeText(f.dir + "/notaplan.yaml", "stentsew: design/1\n");
  r = runCli("compile '" + f.dir + "/notaplan.yaml' '" + f.primitives + "' -o '" + out + "' --cell '" + f.cell + "'", f.dir);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("expected a 'plan' file"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(out));
  // Usage errors.
  EXPECT_EQ(runCli(args(f, out, "--on-failure retry"), f.dir).code, 2);
  EXPECT_EQ(runCli(args(f, out, "--joint-margin 90"), f.dir).code, 2);
  EXPECT_EQ(runCli("compile '" + f.plan + "'", f.dir).code, 2);
  EXPECT_FALSE(exists(out));
}

}  // namespace
}  // namespace stentsew::program
