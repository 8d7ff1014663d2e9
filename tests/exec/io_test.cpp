// Journal: append-only, survives a kill mid-line, rejects malformed lines and other
// programs' journals; report totals against hand-computed values.
#include "exec/io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <yaml-cpp/yaml.h>

#include "geom/error.hpp"
#include "support/run_cli.hpp"

namespace stentsew::exec {
namespace {

std::string tempDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("stentsew_exec_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

AttemptRecord attempt(int stitch, int slot, int n, bool success, const std::string& cause, double size) {
  AttemptRecord r;
  r.stitch = stitch, r.slot = slot, r.attempt = n;
  r.completed = success;
  r.failure = success ? ExecFailure::None : ExecFailure::NeedleNotFound;
  r.message = success ? "" : "after P3: no needle\nin B";
  r.t_begin = 10.0 * stitch, r.t_end = 10.0 * stitch + 9.5;
  r.delivery_position_error = 1e-4, r.delivery_rotation_error = 2e-3;
  r.grips.push_back({0, 'A', true, 1e-4, 0.01, -0.02, 0.03, 2e-4, 0.04, 0.6});
  r.servo_position_error = {1e-4, 2e-4};
  r.tension_force = 2.1, r.tension_travel = 0.012;
  AttemptScore s;
  s.success = success;
  s.cause = cause;
  s.punctured = size > 0;
  s.stitch_size = size;
  s.entry_s = {-0.002, 1e-4, 0}, s.exit_s = {0.002, -1e-4, 0};
  s.puncture_error = 3e-4;
  s.wire_clearance = 5e-4;
  r.score = s;
  return r;
}

StitchOutcome stitch(int i, int slot, std::vector<AttemptRecord> a, StitchOutcome::Result res) {
  StitchOutcome s;
  s.stitch = i, s.slot = slot, s.result = res, s.attempts = std::move(a);
  return s;
}

void expectSame(const StitchOutcome& a, const StitchOutcome& b) {
  EXPECT_EQ(a.stitch, b.stitch);
  EXPECT_EQ(a.slot, b.slot);
  EXPECT_EQ(a.result, b.result);
  ASSERT_EQ(a.attempts.size(), b.attempts.size());
  for (std::size_t i = 0; i < a.attempts.size(); ++i) {
    const AttemptRecord &x = a.attempts[i], &y = b.attempts[i];
    EXPECT_EQ(x.failure, y.failure);
    EXPECT_EQ(x.completed, y.completed);
    EXPECT_DOUBLE_EQ(x.t_end, y.t_end);
    ASSERT_EQ(x.grips.size(), y.grips.size());
    EXPECT_DOUBLE_EQ(x.grips[0].rz, y.grips[0].rz);
    EXPECT_EQ(x.servo_position_error, y.servo_position_error);
    ASSERT_TRUE(y.score.has_value());
    EXPECT_EQ(x.score->cause, y.score->cause);
    EXPECT_DOUBLE_EQ(x.score->stitch_size, y.score->stitch_size);
    EXPECT_DOUBLE_EQ(x.score->entry_s.x(), y.score->entry_s.x());
  }
}

TEST(Journal, RoundTripsAndAppends) {
  const std::string dir = tempDir("journal"), path = dir + "/j.yaml";
  const StitchOutcome s0 = stitch(0, 4, {attempt(0, 4, 0, true, "none", 0.0041)}, StitchOutcome::Result::Done);
  const StitchOutcome s1 = stitch(1, 7, {attempt(1, 7, 0, false, "needle handling", 0), attempt(1, 7, 1, true, "none", 0.0037)},
                                  StitchOutcome::Result::Done);
  {
    JournalWriter w(path, {"A.program.yaml", "abc123"});
    w.append(s0);
  }
  {
    JournalWriter w(path, {"A.program.yaml", "abc123"});  // reopened: appends, header kept
    w.append(s1);
  }
  const Journal j = readJournal(path);
  EXPECT_EQ(j.header.program_sha256, "abc123");
  ASSERT_EQ(j.stitches.size(), 2u);
  expectSame(s0, j.stitches[0]);
  expectSame(s1, j.stitches[1]);
  EXPECT_TRUE(j.warnings.empty());
  // Another program's journal is refused.
  EXPECT_THROW(JournalWriter(path, {"B.program.yaml", "def456"}), InputError);
}

TEST(Journal, AKilledWriteLosesOnlyItsOwnLine) {
  const std::string dir = tempDir("killed"), path = dir + "/j.yaml";
  {
    JournalWriter w(path, {"A.program.yaml", "abc"});
    w.append(stitch(0, 1, {attempt(0, 1, 0, true, "none", 0.004)}, StitchOutcome::Result::Done));
  }
  const std::string line = "- " + stitchLine(stitch(1, 2, {attempt(1, 2, 0, true, "none", 0.004)}, StitchOutcome::Result::Done));
  std::ofstream(path, std::ios::app) << line.substr(0, line.size() / 2);  // died mid-write
  const Journal j = readJournal(path);
  EXPECT_EQ(j.stitches.size(), 1u);
  ASSERT_EQ(j.warnings.size(), 1u);
  EXPECT_NE(j.warnings[0].find("line 5"), std::string::npos) << j.warnings[0];
}

TEST(Journal, MalformedFilesAreErrorsNamingTheLine) {
  const std::string dir = tempDir("bad");
  const std::string good = "stentsew: journal/1\nprogram: {file: A, sha256: abc}\nstitches:\n";
  const std::string ok_line = "- " + stitchLine(stitch(0, 1, {attempt(0, 1, 0, true, "none", 0.004)}, StitchOutcome::Result::Done)) + "\n";
  struct Case {
    std::string name, text, expect;
  } cases[] = {
      {"other kind", "stentsew: report/1\nprogram: {file: A, sha256: abc}\nstitches:\n", "journal"},
      {"newer", "stentsew: journal/2\nprogram: {file: A, sha256: abc}\nstitches:\n", "newer than"},
      {"not a journal", "hello\n", "line 1"},
      {"no program", "stentsew: journal/1\nstitches:\n", "lines 2-3"},
      {"not an item", good + ok_line + "stitch: 3\n", "line 5"},
      {"bad yaml", good + "- {stitch: 0, slot: [\n", "line 4"},
      {"unknown result", good + "- {stitch: 0, slot: 1, result: maybe, attempts: []}\n", "maybe"},
      {"no attempts", good + "- {stitch: 0, slot: 1, result: done, attempts: []}\n", "at least one attempt"},
  };
  for (const auto& c : cases) {
    const std::string path = dir + "/" + std::to_string(&c - cases) + ".yaml";
    std::ofstream(path) << c.text;
    try {
      readJournal(path);
      ADD_FAILURE() << c.name << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << c.name << ": " << e.what();
    }
  }
  EXPECT_THROW(readJournal(dir + "/missing.yaml"), InputError);
}

TEST(Report, TotalsCountCausesAndStitchSizes) {
  // 4 attempts: successes of 4.0 and 3.0 mm, one needle-handling failure, one entangling.
  const std::vector<StitchOutcome> s{
      stitch(0, 1, {attempt(0, 1, 0, true, "none", 0.004)}, StitchOutcome::Result::Done),
      stitch(1, 2, {attempt(1, 2, 0, false, "needle handling", 0), attempt(1, 2, 1, true, "none", 0.003)},
             StitchOutcome::Result::Done),
      stitch(2, 3, {attempt(2, 3, 0, false, "needle-thread entangling", 0.0035)}, StitchOutcome::Result::Skipped)};
  const ReportTotals t = reportTotals(s);
  EXPECT_EQ(t.attempts, 4);
  EXPECT_EQ(t.successes, 2);
  EXPECT_DOUBLE_EQ(t.success_rate, 0.5);
  EXPECT_EQ(t.stitches, 3);
  EXPECT_EQ(t.stitches_done, 2);
  EXPECT_EQ(t.size_count, 2);
  EXPECT_NEAR(t.size_mean, 0.0035, 1e-15);
  EXPECT_NEAR(t.size_variance, 0.5e-6, 1e-18);  // sample variance of {4, 3} mm
  ASSERT_GE(t.causes.size(), 4u);
  EXPECT_EQ(t.causes[0], std::make_pair(std::string("needle handling"), 1));
  EXPECT_EQ(t.causes[1].second, 0);
  EXPECT_EQ(t.causes[3], std::make_pair(std::string("needle-thread entangling"), 1));
  ReportInfo info;
  info.program_file = "A.program.yaml";
  info.mode = "full";
  const std::string yaml = reportYaml(info, s);
  EXPECT_EQ(yaml.rfind("stentsew: report/1", 0), 0u);
  const YAML::Node n = YAML::Load(yaml);
  EXPECT_EQ(n["attempts"].size(), 4u);
  EXPECT_EQ(n["totals"]["failures"]["needle handling"].as<int>(), 1);
  EXPECT_DOUBLE_EQ(n["attempts"][3]["stitch_size"].as<double>(), 0.0035);
  const std::string csv = reportCsv(s);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  const std::string svg = stitchSizesSvg(info, s);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  int failed = 0;
  for (std::size_t p = svg.find("failed ("); p != std::string::npos; p = svg.find("failed (", p + 1)) ++failed;
  EXPECT_EQ(failed, 2);
}

}  // namespace
}  // namespace stentsew::exec
