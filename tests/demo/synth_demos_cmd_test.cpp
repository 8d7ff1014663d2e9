// `stentsew synth-demos` end to end, and the shipped demonstration set demos/.
#include <gtest/gtest.h>

#include <filesystem>

#include "demo/io.hpp"
#include "support/run_cli.hpp"
#include "support/shapes.hpp"

namespace stentsew::testing {
namespace {

namespace fs = std::filesystem;

// The exact command of the README, run from the source tree (the generator line records
// the design path as given).
const char* kShippedCommand = "synth-demos --trials 5 --seed 1 --design designs/A.yaml --slot 0";

class SynthDemosCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tempDir("synth_demos");
    fs::current_path(STENTSEW_SOURCE_DIR);
  }
  std::string dir_;
};

TEST_F(SynthDemosCli, RegeneratingGivesTheShippedFilesExactly) {
  const std::string out = dir_ + "/demos";
  const CliResult r = runCli(std::string(kShippedCommand) + " -o '" + out + "'", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string shipped = std::string(STENTSEW_SOURCE_DIR) + "/demos";
  std::vector<std::string> names{"meta.yaml"};
  for (std::size_t k = 0; k < 5; ++k) names.push_back(demo::trialFileName(k));
  for (const auto& n : names) {
    ASSERT_TRUE(exists(shipped + "/" + n)) << n << " is not shipped";
    EXPECT_TRUE(slurp(out + "/" + n) == slurp(shipped + "/" + n)) << n << " differs from demos/" << n;
  }
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(shipped)) files += e.path().extension() == ".csv";
  EXPECT_EQ(files, 5u);
}

TEST_F(SynthDemosCli, ShippedSetIsMarkedSyntheticAndReads) {
  const demo::ReadResult r = demo::readDemoSet(std::string(STENTSEW_SOURCE_DIR) + "/demos");
  EXPECT_EQ(r.set.trials.size(), 5u);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_TRUE(r.set.meta.synthetic);
  EXPECT_NE(r.set.meta.generator.find(kShippedCommand), std::string::npos) << r.set.meta.generator;
  EXPECT_EQ(r.set.meta.rate, 20);
}

TEST_F(SynthDemosCli, OptionsChangeTheOutput) {
  const CliResult a = runCli("synth-demos -o '" + dir_ + "/a' --trials 3 --seed 2 --no-glitches --quiet", dir_);
  ASSERT_EQ(a.code, 0) << a.err;
  const demo::ReadResult r = demo::readDemoSet(dir_ + "/a");
  EXPECT_EQ(r.set.trials.size(), 3u);
  // Without glitches the raw jaw signals change exactly four times (Table I's events).
  for (const auto& t : r.set.trials) {
    int changes = 0;
    for (std::size_t i = 1; i < t.size(); ++i) changes += (t.jaw_A[i] != t.jaw_A[i - 1]) + (t.jaw_B[i] != t.jaw_B[i - 1]);
    EXPECT_EQ(changes, 4);
  }
  EXPECT_NE(r.set.meta.generator.find("--no-glitches"), std::string::npos);
}

TEST_F(SynthDemosCli, BadInputAndUsage) {
  EXPECT_EQ(runCli("synth-demos --trials 5", dir_).code, 2);                          // no -o
  EXPECT_EQ(runCli("synth-demos -o '" + dir_ + "/x' --trials 1", dir_).code, 2);      // < 2 trials
  const CliResult nodesign = runCli("synth-demos -o '" + dir_ + "/x' --design '" + dir_ + "/none.yaml'", dir_);
  EXPECT_EQ(nodesign.code, 3);
  EXPECT_NE(nodesign.err.find("none.yaml"), std::string::npos) << nodesign.err;
  const CliResult noslot = runCli("synth-demos -o '" + dir_ + "/x' --slot 999", dir_);
  EXPECT_EQ(noslot.code, 3);
  EXPECT_NE(noslot.err.find("no slot with id 999"), std::string::npos) << noslot.err;
  EXPECT_FALSE(exists(dir_ + "/x/meta.yaml"));
  // An output path that is a file: an error, nothing written.
  writeBytes(dir_ + "/file", "x");
  EXPECT_EQ(runCli("synth-demos -o '" + dir_ + "/file'", dir_).code, 3);
}

}  // namespace
}  // namespace stentsew::testing
