// stentsew run end to end on the built-in simulated cell: design A -> plan -> learn the
// shipped demonstrations -> compile -> run. Record-and-replay mode (no camera, so no
// rendering) keeps these tests fast; they check the journal, --resume after an interruption,
// the report's files and every kind of bad input. Closed-loop sewing is measured by the
// experiments in tests/bench/.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "exec/io.hpp"
#include "program/io.hpp"
#include "support/design_a_program.hpp"
#include "support/run_cli.hpp"
#include "support/shapes.hpp"

namespace stentsew::exec {
namespace {

using testing::runCli;
using testing::slurp;

using Fixture = testing::ProgramFixture;

const Fixture& fixture() { return testing::designAProgram("run_cli"); }

std::string fresh(const std::string& name) { return testing::freshDir(fixture(), name); }

int lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

TEST(RunCli, ReplayWritesJournalAndReportAndResumes) {
  const Fixture& f = fixture();
  const std::string dir = fresh("replay");
  auto r = runCli("run '" + f.program + "' --mode replay --stitches 2 --seed 3 --report '" + dir + "'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("stitch 1/2 (slot"), std::string::npos) << r.out;
  const Journal j = readJournal(dir + "/journal.yaml");
  ASSERT_EQ(j.stitches.size(), 2u);
  EXPECT_EQ(j.stitches[0].stitch, 0);
  EXPECT_EQ(j.stitches[1].stitch, 1);
  const std::string first = slurp(dir + "/journal.yaml");
  // The report: one entry per attempt, scored by the simulator.
  const YAML::Node rep = YAML::LoadFile(dir + "/report.yaml");
  EXPECT_EQ(rep["stentsew"].as<std::string>(), "report/1");
  EXPECT_EQ(rep["mode"].as<std::string>(), "replay");
  // The demonstrated stitch size is the program's, measured by compile from the trials.
  const YAML::Node prog = YAML::LoadFile(f.program);
  ASSERT_TRUE(prog["demonstrated_stitch"].IsDefined());
  const double demonstrated = prog["demonstrated_stitch"]["size"].as<double>();
  EXPECT_NEAR(rep["totals"]["demonstrated_stitch_size"].as<double>(), demonstrated, 1e-9);
  EXPECT_NEAR(demonstrated, 0.0041, 0.3e-3);  // the shipped demos were synthesised with 4.1 mm
  int attempts = 0;
  for (const auto& s : j.stitches) attempts += static_cast<int>(s.attempts.size());
  EXPECT_EQ(static_cast<int>(rep["attempts"].size()), attempts);
  for (const auto& a : rep["attempts"]) {
    EXPECT_TRUE(a["success"].IsDefined());
    EXPECT_TRUE(a["cause"].IsDefined());
    EXPECT_GE(a["stitch_size"].as<double>(), 0.0);
  }
  EXPECT_EQ(lines(slurp(dir + "/report.csv")), attempts + 1);
  EXPECT_EQ(slurp(dir + "/stitch_sizes.svg").rfind("<svg", 0), 0u);
  // A second run into the same journal must say --resume.
  r = runCli("run '" + f.program + "' --mode replay --stitches 1 --report '" + dir + "'", dir);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  // --resume continues with the third stitch; the finished ones are neither repeated nor rewritten.
  r = runCli("run '" + f.program + "' --mode replay --stitches 1 --resume '" + dir + "/journal.yaml' --report '" + dir + "'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("stitch 1/"), std::string::npos) << r.out;
  const std::string after = slurp(dir + "/journal.yaml");
  EXPECT_EQ(after.substr(0, first.size()), first);
  const Journal j2 = readJournal(dir + "/journal.yaml");
  ASSERT_EQ(j2.stitches.size(), 3u);
  EXPECT_EQ(j2.stitches[2].stitch, 2);
  EXPECT_EQ(YAML::LoadFile(dir + "/report.yaml")["totals"]["stitches"].as<int>(), 3);
}

TEST(RunCli, AnInterruptedRunLosesNoFinishedStitchAndResumes) {
  const Fixture& f = fixture();
  const std::string dir = fresh("interrupt");
  // SIGTERM once the first stitch is in the journal, during an eight-stitch run.
  const std::string script = dir + "/interrupt.sh";
  std::ofstream(script) << "'" << STENTSEW_BINARY << "' run '" << f.program << "' --mode replay --stitches 8 --journal '"
                        << dir << "/j.yaml' > '" << dir << "/out' 2> '" << dir << "/err' &\n"
                        << "pid=$!\nj='" << dir << "/j.yaml'\n"
                        << "while [ \"$(cat \"$j\" 2>/dev/null | wc -l)\" -lt 4 ] && kill -0 $pid 2>/dev/null; do sleep 0.02; done\n"
                        << "kill -TERM $pid\nwait $pid\n";
  const int status = std::system(("bash '" + script + "'").c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  const Journal j = readJournal(dir + "/j.yaml");
  ASSERT_GE(j.stitches.size(), 1u);
  ASSERT_LT(j.stitches.size(), 8u) << "the run ended before the signal";
  EXPECT_EQ(code, 4) << slurp(dir + "/err");
  EXPECT_NE(slurp(dir + "/err").find("--resume"), std::string::npos) << slurp(dir + "/err");
  EXPECT_TRUE(j.warnings.empty());
  const std::size_t done = j.stitches.size();
  for (std::size_t i = 0; i < done; ++i) EXPECT_EQ(j.stitches[i].stitch, static_cast<int>(i));
  const auto r = runCli("run '" + f.program + "' --mode replay --stitches 1 --resume '" + dir + "/j.yaml'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Journal j2 = readJournal(dir + "/j.yaml");
  ASSERT_EQ(j2.stitches.size(), done + 1);
  EXPECT_EQ(j2.stitches.back().stitch, static_cast<int>(done));
}

// --stitches limits what is sewn, not what the executor knows of the mandrel: the first
// stitch of a one-stitch run is the first of a two-stitch run, byte for byte (full mode, so
// the needle's presentation, which keeps clear of the whole mandrel, is in it).
// ... and whatever number of threads the image processing has.
TEST(RunCli, AStitchIsSewnTheSameWhicheverStitchesAreSewnWithIt) {
  const Fixture& f = fixture();
  const auto firstEntry = [&](int stitches, const std::string& extra = "") {
    const std::string dir = fresh("stitches" + std::to_string(stitches) + (extra.empty() ? "" : "-threads"));
    const auto r = runCli("run '" + f.program + "' --puncture-only --sim-supersample 1 --seed 5 --stitches " +
                              std::to_string(stitches) + extra + " --journal '" + dir + "/j.yaml'",
                          dir);
    EXPECT_EQ(r.code, 0) << r.err;
    std::istringstream in(slurp(dir + "/j.yaml"));
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("- {stitch: 0,", 0) == 0) return line;
    ADD_FAILURE() << "no first stitch in " << dir << "/j.yaml";
    return std::string();
  };
  const std::string one = firstEntry(1), two = firstEntry(2), sequential = firstEntry(1, " --threads 1");
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, sequential);
}

// A's transits with the needle keep it out of the mandrel: design A, seed 7, whose fourth
// stitch had the needle swung through the graft into the mandrel's wall on A's way from
// where it showed the needle to P1 (the simulated cell scores that as needle handling).
TEST(RunCli, TransitsKeepTheNeedleOutOfTheMandrel) {
  const Fixture& f = fixture();
  const std::string dir = fresh("transits");
  const auto r = runCli("run '" + f.program + "' --seed 7 --stitches 4 --report '" + dir + "'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string report = slurp(dir + "/report.yaml");
  EXPECT_EQ(report.find("mandrel's wall"), std::string::npos) << r.out;
}

// Design A's second ring (slots 20-39, past the 18 attempts of the experiment), where the
// mandrel's adaptor stands beside A's home and its far end, past the slots, lies across A's
// way home. On seed 8 the needle went into the mandrel's wall on slot 20's delivery (C's
// first servoed set-point swung its elbow 0.5 rad, the mandrel off its path, through the
// needle A held at home), on A's way home after it (the straight joint path through the far
// end, beyond the slots' extent the executor then kept clear of) and on slot 21's delivery.
// The first 20 stitches are skipped by a journal that says so.
TEST(RunCli, TheSecondRingKeepsTheNeedleOutOfTheMandrel) {
  const Fixture& f = fixture();
  const std::string dir = fresh("second-ring");
  {
    JournalWriter w(dir + "/journal.yaml", {f.program, program::sha256File(f.program)});
    for (int i = 0; i < 20; ++i) {
      StitchOutcome s;
      s.stitch = s.slot = i;
      s.result = StitchOutcome::Result::Skipped;
      AttemptRecord a;
      a.stitch = a.slot = i;
      s.attempts.push_back(a);
      w.append(s);
    }
  }
  const auto r = runCli("run '" + f.program + "' --seed 8 --stitches 2 --resume '" + dir + "/journal.yaml' --report '" +
                            dir + "'",
                        dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Journal j = readJournal(dir + "/journal.yaml");
  ASSERT_EQ(j.stitches.size(), 22u);
  EXPECT_EQ(j.stitches[20].slot, 20);
  EXPECT_EQ(j.stitches[21].slot, 21);
  EXPECT_EQ(slurp(dir + "/report.yaml").find("mandrel's wall"), std::string::npos) << r.out;
}

TEST(RunCli, BadInputIsOneClearLineAndNothingMoves) {
  const Fixture& f = fixture();
  const std::string dir = fresh("bad");
  const std::string src = STENTSEW_SOURCE_DIR;
  // A cell that differs from the one the program was compiled with.
  std::string cell = slurp(src + "/share/cell/default.yaml");
  const std::string cell_other = dir + "/cell_other.yaml", cell_drivers = dir + "/cell_drivers.yaml";
  {
    std::string c = cell;
    c.replace(c.find("tension_threshold: 2.0"), 22, "tension_threshold: 2.5");
    std::ofstream(cell_other) << c;
    std::string d = cell;
    d.replace(d.find("drivers: sim"), 12, "drivers: kuka-fri");
    std::ofstream(cell_drivers) << d;
  }
  // Relative robot/camera paths resolve against the cell file: link share's folders in.
  if (!std::filesystem::exists(dir + "/../robots"))
    std::filesystem::create_directory_symlink(src + "/share/robots", dir + "/../robots");
  std::filesystem::create_directory_symlink(src + "/share/cell/camera", dir + "/camera");
  std::ofstream(dir + "/other.journal.yaml") << "stentsew: journal/1\nprogram: {file: X, sha256: 00}\nstitches:\n";
  struct Case {
    std::string name, args;
    int code;
    std::string expect;
  } cases[] = {
      {"missing program", "run '" + dir + "/none.yaml'", 3, "none.yaml"},
      {"not a program", "run '" + src + "/designs/A.yaml' --mode replay", 3, "A.yaml"},
      {"other cell", "run '" + f.program + "' --cell '" + cell_other + "' --mode replay", 3, "sha256"},
      {"unknown drivers", "run '" + f.program + "' --cell '" + cell_drivers + "' --mode replay", 3, "kuka-fri"},
      {"other journal", "run '" + f.program + "' --mode replay --resume '" + dir + "/other.journal.yaml'", 3,
       "another program"},
      {"bad mode", "run '" + f.program + "' --mode dance", 2, "mode"},
      {"negative threads", "run '" + f.program + "' --mode replay --threads -2", 2, "threads"},
      {"bad truth", "run '" + f.program + "' --mode replay --truth '" + dir + "/none.truth.yaml'", 3, "none.truth.yaml"},
  };
  for (const auto& c : cases) {
    const auto r = runCli(c.args + " --journal '" + dir + "/" + c.name + ".j'", dir);
    EXPECT_EQ(r.code, c.code) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find("stentsew: error:"), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + c.name + ".j")) << c.name << ": a journal was started";
  }
}

}  // namespace
}  // namespace stentsew::exec
