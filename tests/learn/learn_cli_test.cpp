// `stentsew learn` end to end: the shipped demonstrations give a readable primitives file,
// five SVG figures and a summary; each kind of bad demonstration is one error line naming
// the file and line, exit 3, no output left behind; --skip-bad-trials excludes the bad
// trial with a warning and still learns; usage errors exit 2.
#include <fmt/core.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "demo/demo_fixtures.hpp"
#include "demo/io.hpp"
#include "learn/io.hpp"
#include "support/run_cli.hpp"

namespace stentsew {
namespace {

namespace fs = std::filesystem;
using testing::runCli;

const std::string kDemos = std::string(STENTSEW_SOURCE_DIR) + "/demos";

// CSV columns (DESIGN.md): t, A pose (1-7), A_jaw 8, B pose (9-15), B_jaw 16, M pose
// (17-23), holder 24, N pose (25-31).
constexpr int kAx = 1, kBjaw = 16, kHolder = 24, kNqw = 28;

class LearnCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("stentsew-learn-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A freshly synthesised set (seed per test name length: varied but reproducible).
    demo::SynthOptions o;
    o.seed = 100 + static_cast<unsigned>(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()).size());
    demo::SynthResult s = testing::synthSet(o);
    demo::writeDemoSet(s.set, (dir_ / "demos").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string demos() const { return (dir_ / "demos").string(); }
  std::string out() const { return (dir_ / "p.yaml").string(); }
  std::string trial(int i) const {
    char name[32];
    std::snprintf(name, sizeof name, "trial-%02d.csv", i);
    return (dir_ / "demos" / name).string();
  }

  static std::vector<std::string> lines(const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> v;
    for (std::string l; std::getline(in, l);) v.push_back(l);
    return v;
  }
  static void write(const std::string& path, const std::vector<std::string>& v) {
    std::ofstream o(path, std::ios::trunc);
    for (const auto& l : v) o << l << "\n";
  }
  static std::vector<std::string> split(const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    return f;
  }
  static std::string join(const std::vector<std::string>& f) {
    std::string s;
    for (std::size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + f[i];
    return s;
  }
  // Sets field `col` of the 1-based line `line_no` of trial i.
  void setField(int i, int line_no, int col, const std::string& value) {
    auto v = lines(trial(i));
    auto f = split(v[line_no - 1]);
    f[col] = value;
    v[line_no - 1] = join(f);
    write(trial(i), v);
  }
  std::string field(int i, int line_no, int col) { return split(lines(trial(i))[line_no - 1])[col]; }

  // Runs learn and expects exit 3 with one error line naming `file` (and `where`).
  void expectInputError(const std::string& file, const std::string& where, const std::string& extra = "") {
    const auto r = runCli("learn '" + demos() + "' -o '" + out() + "' " + extra, dir_.string());
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_EQ(r.err.rfind("stentsew: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out()));
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }

  fs::path dir_;
};

TEST_F(LearnCli, ShippedDemonstrations) {
  const auto r = runCli("learn '" + kDemos + "' -o '" + out() + "'", dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const learn::PrimitiveSet set = learn::readPrimitives(out());
  EXPECT_TRUE(set.synthetic);
  EXPECT_EQ(set.trials.size(), 5u);
  EXPECT_NE(r.out.find("synthetic demonstrations"), std::string::npos) << r.out;
}

TEST_F(LearnCli, SynthesisedDemonstrationsGiveAFilePlotsAndASummary) {
  const std::string plots = (dir_ / "plots").string();
  const auto r = runCli("learn '" + demos() + "' -o '" + out() + "' --plots '" + plots + "' --seed 3", dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const learn::PrimitiveSet set = learn::readPrimitives(out());
  EXPECT_EQ(set.seed, 3u);
  EXPECT_TRUE(set.synthetic);
  EXPECT_EQ(set.trials.size(), 5u);
  EXPECT_TRUE(set.excluded.empty());
  EXPECT_EQ(set.trials[0].sha256, learn::sha256OfFile(trial(1)));
  for (int i = 0; i < 5; ++i) {
    const auto& p = set.primitives[i];
    EXPECT_EQ(p.index, i + 1);
    EXPECT_GE(p.K, 2);
    EXPECT_LE(p.K, 12);
    EXPECT_EQ(p.cv_ks.size(), 11u) << "K = 2..12 all scored for P" << i + 1;
    // The summary names K and the durations of every primitive.
    EXPECT_NE(r.out.find(fmt::format("{:>2}  ", i + 1)), std::string::npos);
    const std::string svg = testing::slurp(plots + "/primitive-" + std::to_string(i + 1) + ".svg");
    EXPECT_EQ(svg.rfind("<svg", 0), 0u);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 10, true);
  }
  EXPECT_NE(r.out.find("CV loglik"), std::string::npos) << r.out;
  // The same seed gives the same file.
  const std::string first = testing::slurp(out());
  ASSERT_EQ(runCli("-q learn '" + demos() + "' -o '" + out() + "' --seed 3", dir_.string()).code, 0);
  EXPECT_EQ(testing::slurp(out()), first);
}

TEST_F(LearnCli, UnknownColumn) {
  auto v = lines(trial(3));
  v[0].replace(v[0].find("A_jaw"), 5, "A_grip");
  write(trial(3), v);
  expectInputError("trial-03.csv", "line 1");
}

TEST_F(LearnCli, MissingColumn) {
  auto v = lines(trial(2));
  for (auto& l : v) l = l.substr(0, l.rfind(','));
  write(trial(2), v);
  expectInputError("trial-02.csv", "line 1");
}

TEST_F(LearnCli, TimeStampsGoingBack) {
  setField(4, 12, 0, field(4, 9, 0));
  expectInputError("trial-04.csv", "line 12");
}

TEST_F(LearnCli, DuplicatedTimeStamp) {
  setField(1, 30, 0, field(1, 29, 0));
  expectInputError("trial-01.csv", "line 30");
}

TEST_F(LearnCli, NotANumber) {
  setField(5, 17, kAx, "nan");
  expectInputError("trial-05.csv", "line 17");
}

TEST_F(LearnCli, Infinite) {
  setField(2, 40, kAx + 2, "inf");
  expectInputError("trial-02.csv", "line 40");
}

TEST_F(LearnCli, QuaternionFarFromUnit) {
  setField(3, 25, kNqw, fmt::format("{:.17g}", 1.05 * std::stod(field(3, 25, kNqw)) + 0.05));
  expectInputError("trial-03.csv", "line 25");
}

TEST_F(LearnCli, QuaternionSlightlyOffIsRenormalised) {
  auto v = lines(trial(3));
  auto f = split(v[24]);
  for (int c = kNqw; c < kNqw + 4; ++c) f[c] = fmt::format("{:.17g}", std::stod(f[c]) * (1 + 2e-4));
  v[24] = join(f);
  write(trial(3), v);
  const auto r = runCli("-q learn '" + demos() + "' -o '" + out() + "'", dir_.string());
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(LearnCli, HolderInconsistentWithTheJaws) {
  // In the middle of primitive 1 (A closed, B open) the needle cannot be with B.
  auto v = lines(trial(2));
  for (int l = 20; l < 30; ++l) {
    auto f = split(v[l - 1]);
    ASSERT_EQ(f[kHolder], "A");
    f[kHolder] = "B";
    v[l - 1] = join(f);
  }
  write(trial(2), v);
  expectInputError("trial-02.csv", "line ");
}

TEST_F(LearnCli, TrialMissingAPrimitive) {
  // B never closes: no primitive 2 (nor 3-5).
  auto v = lines(trial(4));
  for (std::size_t l = 1; l < v.size(); ++l) {
    auto f = split(v[l]);
    if (f.size() > kBjaw) f[kBjaw] = "0";
    v[l] = join(f);
  }
  write(trial(4), v);
  expectInputError("trial-04.csv", "line ");
}

TEST_F(LearnCli, FewerThanTwoTrials) {
  for (int i = 2; i <= 5; ++i) fs::remove(trial(i));
  expectInputError("demos", "");
}

TEST_F(LearnCli, SkipBadTrialsWarnsAndLearnsFromTheRest) {
  setField(4, 12, 0, field(4, 9, 0));
  const auto r = runCli("learn '" + demos() + "' -o '" + out() + "' --skip-bad-trials", dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("trial-04.csv"), std::string::npos) << r.err;
  const learn::PrimitiveSet set = learn::readPrimitives(out());
  ASSERT_EQ(set.trials.size(), 4u);
  for (const auto& t : set.trials) EXPECT_NE(t.file, "trial-04.csv");
  ASSERT_EQ(set.excluded.size(), 1u);
  EXPECT_NE(set.excluded[0].find("trial-04.csv"), std::string::npos);
  for (const auto& p : set.primitives) EXPECT_EQ(p.trials, 4);
}

TEST_F(LearnCli, SkipBadTrialsStillNeedsTwo) {
  for (int i = 3; i <= 5; ++i) fs::remove(trial(i));
  setField(2, 12, 0, field(2, 9, 0));
  expectInputError("demos", "", "--skip-bad-trials");
}

TEST_F(LearnCli, MissingFolderOrMeta) {
  fs::remove(dir_ / "demos" / "meta.yaml");
  expectInputError("meta.yaml", "");
}

TEST_F(LearnCli, UsageErrors) {
  for (const std::string args : {"--k-min 5 --k-max 3", "--cutoff 15", "--folds 1", ""}) {
    const auto r = runCli("learn '" + demos() + "' " + (args.empty() ? "" : "-o '" + out() + "' " + args),
                          dir_.string());
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out())) << args;
  }
}

TEST_F(LearnCli, UnwritableOutput) {
  const auto r = runCli("learn '" + demos() + "' -o '" + (dir_ / "no" / "such" / "p.yaml").string() + "'", dir_.string());
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("p.yaml"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace stentsew
