#include "program/io.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "program_fixtures.hpp"
#include "support/geom_checks.hpp"

namespace stentsew::program {
namespace {

const Program& compiled() {
  static const Program p = [] {
    const CompileResult r = compileProgram(testing::designAFixture().inputs);
    if (!r.ok()) throw std::runtime_error(r.message);
    return r.program;
  }();
  return p;
}

TEST(ProgramIo, Sha256OfKnownTexts) {
  const std::string f = ::testing::TempDir() + "sha_abc.txt";
  std::ofstream(f, std::ios::binary) << "abc";
  EXPECT_EQ(sha256File(f), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::ofstream(f, std::ios::binary | std::ios::trunc) << "";
  EXPECT_EQ(sha256File(f), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_THROW(sha256File("/nonexistent/file"), InputError);
}

TEST(ProgramIo, RoundTripKeepsEveryField) {
  const Program& a = compiled();
  const std::string text = programToYaml(a);
  const Program b = parseProgram(text, "mem.yaml");
  EXPECT_EQ(programToYaml(b), text);
  EXPECT_EQ(b.plan.sha256, a.plan.sha256);
  EXPECT_EQ(b.primitives.path, a.primitives.path);
  EXPECT_EQ(b.cell.referenced.size(), a.cell.referenced.size());
  EXPECT_TRUE(testing::posesNear(b.cell.T_c_sew, a.cell.T_c_sew, 1e-11, 1e-10));
  ASSERT_TRUE(a.needle_circle.applied);
  EXPECT_TRUE(b.needle_circle.applied);
  EXPECT_LT((b.needle_circle.centre_s0 - a.needle_circle.centre_s0).norm(), 1e-12);
  EXPECT_LT((b.needle_circle.axis_s0 - a.needle_circle.axis_s0).norm(), 1e-12);
  for (int i = 0; i < 5; ++i) {
    const Reference &x = a.cycle[i], &y = b.cycle[i];
    EXPECT_EQ(y.tool, x.tool);
    EXPECT_EQ(y.anchor, x.anchor);
    ASSERT_EQ(y.size(), x.size());
    EXPECT_TRUE(testing::posesNear(y.T_d_n, x.T_d_n, 1e-11, 1e-10));
    for (std::size_t k = 0; k < x.size(); ++k) {
      EXPECT_NEAR(y.t[k], x.t[k], 1e-11);
      EXPECT_TRUE(testing::posesNear(y.T_frame_tool[k], x.T_frame_tool[k], 1e-11, 1e-10));
      EXPECT_LT((y.q_nominal[k] - x.q_nominal[k]).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
  ASSERT_EQ(b.stitches.size(), a.stitches.size());
  for (std::size_t i = 0; i < a.stitches.size(); ++i) {
    EXPECT_EQ(b.stitches[i].slot, a.stitches[i].slot);
    EXPECT_TRUE(testing::posesNear(b.stitches[i].T_c_m, a.stitches[i].T_c_m, 1e-11, 1e-10));
    EXPECT_EQ(b.stitches[i].q_path.size(), a.stitches[i].q_path.size());
  }
  EXPECT_EQ(b.recovery.retries, a.recovery.retries);
  EXPECT_EQ(b.recovery.on_failure, a.recovery.on_failure);
  EXPECT_EQ(b.gripper_events.size(), 4u);
  EXPECT_GT(a.tolerances.needle_slide, 0);
  EXPECT_GT(a.depth_margin, 0);
  EXPECT_NEAR(b.depth_margin, a.depth_margin, 1e-15);
  EXPECT_NEAR(b.tolerances.needle_slide, a.tolerances.needle_slide, 1e-11);
  ASSERT_GT(a.demonstrated_stitch.trials, 0);
  EXPECT_EQ(b.demonstrated_stitch.trials, a.demonstrated_stitch.trials);
  EXPECT_NEAR(b.demonstrated_stitch.size, a.demonstrated_stitch.size, 1e-12);
  EXPECT_NEAR(b.demonstrated_stitch.sd, a.demonstrated_stitch.sd, 1e-12);
  ASSERT_TRUE(a.mandrel.known);
  EXPECT_TRUE(b.mandrel.known);
  EXPECT_LT((b.mandrel.point - a.mandrel.point).norm(), 1e-15);
  EXPECT_LT((b.mandrel.direction - a.mandrel.direction).norm(), 1e-15);
  EXPECT_EQ(b.mandrel.length, a.mandrel.length);
  EXPECT_EQ(b.mandrel.outer_diameter, a.mandrel.outer_diameter);
  EXPECT_EQ(b.mandrel.centreline.size(), a.mandrel.centreline.size());
}

// A program written before needle_slide existed: the slide counts towards needle_rotation.
TEST(ProgramIo, NeedleSlideAndDepthMarginAreOptional) {
  Program small = compiled();
  small.stitches.resize(2);
  YAML::Node n = YAML::Load(programToYaml(small));
  n["tolerances"].remove("needle_slide");
  n["cycle"].remove("depth_margin");
  n["cycle"].remove("needle_circle");
  n.remove("demonstrated_stitch");
  n.remove("mandrel");
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << n;
  const Program old = parseProgram(e.c_str(), "old.yaml");
  EXPECT_EQ(old.tolerances.needle_slide, 0.0);
  EXPECT_EQ(old.depth_margin, 0.0);
  EXPECT_FALSE(old.needle_circle.applied);
  EXPECT_EQ(programToYaml(old).find("needle_circle"), std::string::npos);
  EXPECT_EQ(old.demonstrated_stitch.trials, 0);  // unknown: the report leaves it out
  EXPECT_EQ(programToYaml(old).find("demonstrated_stitch"), std::string::npos);
  EXPECT_FALSE(old.mandrel.known);  // the executor keeps the needle clear of the slots' extent alone
  EXPECT_EQ(programToYaml(old).find("mandrel:"), std::string::npos);
}

// Each kind of bad input: the error names the file and the key path.
TEST(ProgramIo, RejectsBadPrograms) {
  Program small = compiled();
  small.stitches.resize(4);  // still a valid program; quicker to damage 30 times
  const std::string text = programToYaml(small);
  auto expectError = [&](const std::function<void(YAML::Node&)>& damage, const std::string& where) {
    YAML::Node n = YAML::Load(text);
    damage(n);
    YAML::Emitter e;
    e.SetDoublePrecision(17);
    e << n;
    try {
      parseProgram(e.c_str(), "bad.yaml");
      ADD_FAILURE() << "accepted: " << where;
    } catch (const InputError& err) {
      EXPECT_EQ(err.file(), "bad.yaml");
      EXPECT_NE(err.where().find(where), std::string::npos) << err.what();
    }
  };
  // Kind and version.
  expectError([](YAML::Node& n) { n["stentsew"] = "program/2"; }, "(top level)");
  expectError([](YAML::Node& n) { n["stentsew"] = "plan/1"; }, "(top level)");
  // Unknown and missing keys.
  expectError([](YAML::Node& n) { n["cycle"]["speed"] = 2; }, "cycle.speed");
  expectError([](YAML::Node& n) { n.remove("recovery"); }, "");
  expectError([](YAML::Node& n) { n["stitches"][2]["delivery"].remove("T_c_m"); }, "stitches[2].delivery");
  // Bad values.
  expectError([](YAML::Node& n) { n["sources"]["plan"]["sha256"] = "00"; }, "sources.plan.sha256");
  expectError([](YAML::Node& n) { n["cycle"]["primitives"][0]["steps"][3]["pose"]["q"][0] = 2.0; },
              "cycle.primitives[0].steps[3].pose.q");
  expectError([](YAML::Node& n) { n["cycle"]["primitives"][1]["steps"][4]["t"] = 0.0; },
              "cycle.primitives[1].steps[4].t");
  expectError([](YAML::Node& n) { n["cycle"]["primitives"][2]["steps"][5]["R"] = 3.0; },
              "cycle.primitives[2].steps[");
  expectError([](YAML::Node& n) { n["cycle"]["primitives"][3]["tool"] = "needle"; }, "cycle.primitives[3].tool");
  expectError([](YAML::Node& n) { n["cycle"]["primitives"][4]["arm"] = "B"; }, "cycle.primitives[4].arm");
  expectError([](YAML::Node& n) { n["cycle"]["primitives"][0].remove("grip"); }, "cycle.primitives[0]");
  expectError([](YAML::Node& n) { n["cycle"]["primitives"][1]["steps"][2]["q"].push_back(0.0); },
              "cycle.primitives[1].steps[2].q");
  expectError([](YAML::Node& n) { n["cycle"]["gripper_events"][1]["action"] = "close"; }, "cycle.gripper_events[1]");
  expectError([](YAML::Node& n) { n["cycle"]["gripper_events"][0]["driver"] = "C"; }, "cycle.gripper_events[0].driver");
  expectError([](YAML::Node& n) { n["cycle"]["tension"]["force_limit"] = 1.0; }, "cycle.tension.force_limit");
  expectError([](YAML::Node& n) { n["cycle"]["tension"]["direction_s"][0] = 3.0; }, "cycle.tension.direction_s");
  expectError([](YAML::Node& n) { n["cycle"]["duration"] = 1.0; }, "cycle.duration");
  expectError([](YAML::Node& n) { n["tolerances"]["servo_position"] = 0.0; }, "tolerances.servo_position");
  expectError([](YAML::Node& n) { n["tolerances"]["needle_slide"] = -0.1; }, "tolerances.needle_slide");
  expectError([](YAML::Node& n) { n["cycle"]["depth_margin"] = 0.01; }, "cycle.depth_margin");
  expectError([](YAML::Node& n) { n["cycle"]["needle_circle"]["axis"][1] = 2.0; }, "cycle.needle_circle.axis");
  expectError([](YAML::Node& n) { n["cycle"]["needle_circle"]["centre"][2] = 0.3; }, "cycle.needle_circle.centre");
  expectError([](YAML::Node& n) { n["cycle"]["needle_circle"]["radius"] = 0.004; }, "cycle.needle_circle.radius");
  expectError([](YAML::Node& n) { n["demonstrated_stitch"]["size"] = -0.004; }, "demonstrated_stitch.size");
  expectError([](YAML::Node& n) { n["demonstrated_stitch"]["trials"] = 2.5; }, "demonstrated_stitch.trials");
  expectError([](YAML::Node& n) { n["demonstrated_stitch"]["mean"] = 0.004; }, "demonstrated_stitch.mean");
  expectError([](YAML::Node& n) { n["mandrel"]["length"] = -0.09; }, "mandrel.length");
  expectError([](YAML::Node& n) { n["mandrel"]["outer_diameter"] = 44.0; }, "mandrel.outer_diameter");
  expectError([](YAML::Node& n) { n["mandrel"]["direction"][2] = 2.0; }, "mandrel.direction");
  expectError([](YAML::Node& n) { n["mandrel"]["point"][0] = 25.0; }, "mandrel.point");
  expectError([](YAML::Node& n) { n["mandrel"]["centreline"].push_back(0.01); }, "mandrel.centreline");
  expectError([](YAML::Node& n) { n["mandrel"]["radius"] = 0.022; }, "mandrel.radius");
  expectError([](YAML::Node& n) { n["recovery"]["on_failure"] = "retry"; }, "recovery.on_failure");
  expectError([](YAML::Node& n) { n["recovery"]["retries"] = -1; }, "recovery.retries");
  expectError([](YAML::Node& n) { n["stitches"][1]["index"] = 5; }, "stitches[1].index");
  expectError([](YAML::Node& n) { n["stitches"][1]["slot"]["id"] = n["stitches"][0]["slot"]["id"].as<int>(); },
              "stitches[1].slot.id");
  expectError([](YAML::Node& n) { n["stitches"][0]["cycle"][2] = 4; }, "stitches[0].cycle[2]");
  expectError([](YAML::Node& n) { n["stitches"][3]["delivery"]["T_c_m"]["p"][0] = 0.5; },
              "stitches[3].delivery.T_c_m");
  expectError([](YAML::Node& n) { n["stitches"][0]["delivery"]["q_path"][0].push_back(0.0); },
              "stitches[0].delivery.q_path[0]");
  expectError([](YAML::Node& n) { n["stitches"][0]["slot"]["kind"] = "apex"; }, "stitches[0].slot.kind");
  EXPECT_THROW(parseProgram("stentsew: program/1\nstitches: [\n", "syntax.yaml"), InputError);
  EXPECT_THROW(parseProgram("", "empty.yaml"), InputError);
  EXPECT_THROW(readProgram("/nonexistent/program.yaml"), InputError);
}

TEST(ProgramIo, DigestsDetectAnotherCell) {
  const auto& f = testing::designAFixture();
  const Program& p = compiled();
  EXPECT_TRUE(verifyProgramDigests(p, f.cell_file).empty());
  EXPECT_NO_THROW(requireProgramDigests(p, "A.program.yaml", f.cell_file));
  // The default cell differs from the fixture's (arms moved): refused, naming the file.
  const std::vector<std::string> bad = verifyProgramDigests(p, testing::defaultCellFile());
  ASSERT_GE(bad.size(), 1u);
  EXPECT_NE(bad[0].find("default.yaml"), std::string::npos) << bad[0];
  try {
    requireProgramDigests(p, "A.program.yaml", testing::defaultCellFile());
    ADD_FAILURE() << "accepted another cell";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "A.program.yaml");
    EXPECT_EQ(e.where(), "sources.cell");
  }
  // A self-contained copy of the cell (relative paths): its digests verify; one byte
  // added to a robot model it references is found, naming that file.
  namespace fs = std::filesystem;
  const std::string dir = testing::tempDir("program_digest");
  const std::string share = std::string(STENTSEW_SOURCE_DIR) + "/share";
  fs::create_directories(dir + "/robots");
  fs::create_directories(dir + "/cell");
  fs::copy(share + "/robots", dir + "/robots", fs::copy_options::recursive);
  fs::copy(share + "/cell/camera", dir + "/cell/camera", fs::copy_options::recursive);
  fs::copy_file(share + "/cell/default.yaml", dir + "/cell/default.yaml");
  Program q = p;
  q.cell = describeCell(cell::readCellConfig(dir + "/cell/default.yaml"));
  EXPECT_TRUE(verifyProgramDigests(q, dir + "/cell/default.yaml").empty());
  for (const auto& r : q.cell.referenced) EXPECT_TRUE(fs::path(r.path).is_relative()) << r.path;
  std::ofstream(dir + "/robots/iiwa7.urdf", std::ios::app) << " ";
  const std::vector<std::string> bad2 = verifyProgramDigests(q, dir + "/cell/default.yaml");
  ASSERT_EQ(bad2.size(), 1u);
  EXPECT_NE(bad2[0].find("iiwa7.urdf"), std::string::npos) << bad2[0];
}

}  // namespace
}  // namespace stentsew::program
