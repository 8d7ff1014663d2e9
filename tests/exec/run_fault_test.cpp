// stentsew run with faults injected into the simulated cell (--sim-faults, stentsew:
// sim-faults/1): an arm that stops answering (for long, and for 40 ms), refused commands, a
// needle driver that stops answering, a force spike and a force sensor that stops answering
// during the tension pull (record-and-replay mode: no camera, fast), a camera dropout and
// occluded markers (full mode, the puncture task, one sample per pixel).
// For each: the exit code (0 when the executor recovered - restored the cycle's initial
// state and retried - and the run completed, 4 when it stopped the run), one line saying
// what happened, the journal intact (the stitches finished before the fault are exactly
// those of a fault-free run with the same seed: the simulation is deterministic), and
// --resume continuing with the next stitch.
//
// The fault windows are placed from a fault-free run's --sim-trace (the times of each
// servoed reference P1..P5, in the first attempt that reaches it), so they bite where
// intended whatever the executor's timing.
// The full-mode runs are resumed in replay mode: what --resume must do (continue the journal)
// does not depend on the mode, and full-mode sewing of the second slot fails without any
// fault for this seed (the needle is lost and the run aborts), which is not under test here.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "exec/io.hpp"
#include "support/design_a_program.hpp"
#include "support/run_cli.hpp"
#include "support/shapes.hpp"

namespace stentsew::exec {
namespace {

using testing::runCli;
using testing::slurp;

constexpr const char* kSeed = " --seed 3";
constexpr const char* kReplay = " --mode replay";
// The puncture task in full mode with the simulated camera's default 2x2 supersampling: at
// 1x1 the jagged marker edges leave arm A's pose ~1-2 mm off before P1 in most seeds (the
// settle then fails), so whether the fault-free run reached P1 depended on the seed.
constexpr const char* kFull = " --puncture-only";

using Fixture = testing::ProgramFixture;

const Fixture& fixture() { return testing::designAProgram("run_fault"); }

std::string fresh(const std::string& name) { return testing::freshDir(fixture(), name); }

// One servoed reference as executed: its phase (P1 .. P5, "withdrawing the needle"), the
// arm and the cell-clock times of its first and last control period.
struct Phase {
  std::string name;
  char arm = 'A';
  double from = 0, until = 0;
  int attempt = 0;  // of its stitch (Baseline::find)
};

std::vector<Phase> readPhases(const std::string& trace_csv) {
  std::ifstream in(trace_csv);
  std::string line;
  std::getline(in, line);  // header
  std::vector<Phase> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string t, phase, arm;
    std::getline(ss, t, ',');
    std::getline(ss, phase, ',');
    std::getline(ss, arm, ',');
    const double time = std::stod(t);
    if (out.empty() || out.back().name != phase || out.back().arm != arm[0] || time > out.back().until + 0.1)
      out.push_back({phase, arm[0], time, time, 0});
    out.back().until = time;
  }
  return out;
}

// A fault-free run: its journal, progress output and the references it executed.
struct Baseline {
  Journal journal;
  std::vector<Phase> phases;
  std::string out;
  std::string observations;  // the trace's camera frames (t_exposure, t, phase, arm, ...)
  // The spans of cell-clock time in which `arm` was seen during `phase`, split where no
  // frame saw it for more than `gap` s (a joint-space transit fetches no frames).
  std::vector<std::pair<double, double>> seenSpans(const std::string& phase, char arm, double gap = 0.25) const {
    std::ifstream in(observations);
    std::string line;
    std::getline(in, line);  // header
    std::vector<std::pair<double, double>> spans;
    double last_exposure = -INFINITY;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string te, t, ph, a;
      std::getline(ss, te, ',');
      std::getline(ss, t, ',');
      std::getline(ss, ph, ',');
      std::getline(ss, a, ',');
      if (ph != phase || a[0] != arm) continue;
      if (std::stod(te) - last_exposure > gap) spans.push_back({std::stod(t), std::stod(t)});
      spans.back().second = std::stod(t);
      last_exposure = std::stod(te);
    }
    if (spans.empty())
      throw std::runtime_error("the fault-free run never saw arm " + std::string(1, arm) + " in " + phase);
    return spans;
  }
  // The cell-clock time of the first camera frame in which `arm` was seen during `phase`.
  double firstSeen(const std::string& phase, char arm) const { return seenSpans(phase, arm).front().first; }
  // The first execution of `phase` in stitch `stitch` (in its first attempt that has one).
  Phase find(int stitch, const std::string& phase) const {
    const auto& attempts = journal.stitches.at(stitch).attempts;
    for (std::size_t k = 0; k < attempts.size(); ++k)
      for (Phase p : phases)
        if (p.name == phase && p.from >= attempts[k].t_begin && p.until <= attempts[k].t_end) {
          p.attempt = static_cast<int>(k);
          return p;
        }
    throw std::runtime_error("the fault-free run has no " + phase + " in stitch " + std::to_string(stitch) + ":\n" + out);
  }
};

Baseline baseline(const std::string& name, const std::string& mode_args, int stitches) {
  const std::string dir = fresh(name);
  const auto r = runCli("run '" + fixture().program + "'" + mode_args + kSeed + " --stitches " + std::to_string(stitches) +
                            " --journal '" + dir + "/j.yaml' --sim-trace '" + dir + "/trace.csv'",
                        dir);
  if (r.code != 0) throw std::runtime_error("the fault-free run failed: " + r.err);
  return {readJournal(dir + "/j.yaml"), readPhases(dir + "/trace.csv"), r.out, dir + "/trace.observations.csv"};
}

// Two stitches sewn in record-and-replay mode.
const Baseline& replayBaseline() {
  static const Baseline b = baseline("baseline_replay", kReplay, 2);
  return b;
}
// One stitch of the puncture task in full mode.
const Baseline& fullBaseline() {
  static const Baseline b = baseline("baseline_full", kFull, 1);
  return b;
}

// Two stitches sewn in full mode (the whole cycle, no fault).
const Baseline& sewBaseline() {
  static const Baseline b = baseline("baseline_sew", "", 2);
  return b;
}

std::string window(double from, double until) { return "[" + std::to_string(from) + ", " + std::to_string(until) + "]"; }

struct FaultRun {
  std::string dir, journal, mode_args;
  testing::CliResult result;
};

FaultRun runWithFaults(const std::string& name, const std::string& faults, const std::string& mode_args, int stitches) {
  FaultRun f;
  f.dir = fresh(name);
  f.journal = f.dir + "/j.yaml";
  f.mode_args = mode_args;
  std::ofstream(f.dir + "/faults.yaml") << "stentsew: sim-faults/1\n" << faults << "\n";
  f.result = runCli("run '" + fixture().program + "'" + mode_args + kSeed + " --stitches " + std::to_string(stitches) +
                        " --journal '" + f.journal + "' --sim-faults '" + f.dir + "/faults.yaml'",
                    f.dir);
  return f;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> v;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) v.push_back(l);
  return v;
}

// The progress line of an attempt ("stitch 2/2 (slot 1), attempt 1: ...").
std::string progressLine(const std::string& out, int stitch, int total, int attempt) {
  const std::string head = "stitch " + std::to_string(stitch + 1) + "/" + std::to_string(total) + " (slot ";
  const std::string at = "attempt " + std::to_string(attempt + 1) + ":";
  for (const auto& l : splitLines(out))
    if (l.rfind(head, 0) == 0 && l.find(at) != std::string::npos) return l;
  return "";
}

void expectContainsAll(const std::string& text, std::initializer_list<const char*> words) {
  for (const char* w : words) EXPECT_NE(text.find(w), std::string::npos) << "'" << w << "' not in: " << text;
}

// The run stopped: exit 4 and exactly one line on stderr, the error, with `words` in it.
void expectStoppedWithOneLine(const FaultRun& f, std::initializer_list<const char*> words) {
  EXPECT_EQ(f.result.code, 4) << f.result.out << f.result.err;
  const auto err = splitLines(f.result.err);
  ASSERT_EQ(err.size(), 1u) << f.result.err;
  EXPECT_EQ(err[0].rfind("stentsew: error: ", 0), 0u) << err[0];
  expectContainsAll(err[0], words);
}

// The run recovered and completed: exit 0, nothing on stderr.
void expectCompleted(const FaultRun& f) {
  EXPECT_EQ(f.result.code, 0) << f.result.out << f.result.err;
  EXPECT_EQ(f.result.err, "");
}

// The journal reads without warnings and has `stitches` stitches in order; the stitches
// and attempts before the fault (`hit`: the phase it hits) are exactly the fault-free run's.
Journal expectJournalIntact(const FaultRun& f, const Baseline& base, std::size_t stitches, std::size_t hit_stitch,
                            int hit_attempt) {
  const Journal j = readJournal(f.journal);
  EXPECT_TRUE(j.warnings.empty()) << j.warnings.front();
  EXPECT_EQ(j.stitches.size(), stitches);
  for (std::size_t i = 0; i < j.stitches.size(); ++i) EXPECT_EQ(j.stitches[i].stitch, static_cast<int>(i));
  for (std::size_t i = 0; i < std::min(hit_stitch, j.stitches.size()); ++i)
    EXPECT_EQ(stitchLine(j.stitches[i]), stitchLine(base.journal.stitches.at(i))) << "stitch " << i;
  if (hit_stitch < j.stitches.size()) {
    const auto &a = j.stitches[hit_stitch].attempts, &b = base.journal.stitches.at(hit_stitch).attempts;
    EXPECT_GT(static_cast<int>(a.size()), hit_attempt);
    for (int k = 0; k < std::min<int>(hit_attempt, a.size()); ++k) {
      EXPECT_EQ(a[k].failure, b.at(k).failure) << "attempt " << k;
      EXPECT_EQ(a[k].message, b.at(k).message) << "attempt " << k;
      EXPECT_EQ(a[k].t_end, b.at(k).t_end) << "attempt " << k;
    }
  }
  return j;
}

// --resume (without faults) sews the next stitch: exit 0, the journal's earlier lines
// untouched, one stitch appended, none of the journaled ones sewn again. `mode_args`: the
// resumed run's mode (default: the faulty run's).
void expectResumes(const FaultRun& f, std::string mode_args = "") {
  if (mode_args.empty()) mode_args = f.mode_args;
  const std::string before = slurp(f.journal);
  const std::size_t done = readJournal(f.journal).stitches.size();
  const bool aborted = readJournal(f.journal).stitches.back().result == StitchOutcome::Result::Aborted;
  const auto r = runCli("run '" + fixture().program + "'" + mode_args + kSeed + " --stitches 1 --resume '" + f.journal + "'",
                        f.dir);
  ASSERT_EQ(r.code, 0) << r.err;
  if (aborted) {
    EXPECT_NE(r.err.find("aborted at stitch"), std::string::npos) << r.err;
  }
  for (std::size_t k = 1; k <= done; ++k)
    EXPECT_EQ(r.out.find("stitch " + std::to_string(k) + "/"), std::string::npos) << "stitch " << k << " again:\n" << r.out;
  EXPECT_NE(r.out.find("stitch " + std::to_string(done + 1) + "/"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(f.journal).substr(0, before.size()), before);
  const Journal j = readJournal(f.journal);
  EXPECT_TRUE(j.warnings.empty());
  ASSERT_EQ(j.stitches.size(), done + 1);
  EXPECT_EQ(j.stitches.back().stitch, static_cast<int>(done));
}

// Arm B stops answering in the middle of P2 of the second stitch and does not come back for
// a minute: the run stops, the first stitch is kept.
TEST(RunFaults, AnArmThatStopsAnsweringStopsTheRun) {
  const Baseline& base = replayBaseline();
  const Phase p2 = base.find(1, "P2");
  ASSERT_EQ(p2.arm, 'B');
  const int k = p2.attempt;
  const FaultRun f =
      runWithFaults("arm", "arm_unresponsive: {B: " + window(p2.from + 0.3, p2.from + 60.3) + "}", kReplay, 2);
  expectStoppedWithOneLine(f, {"arm B", "timeout", "no answer"});
  expectContainsAll(progressLine(f.result.out, 1, 2, k), {"driver fault", "P2", "arm B", "timeout"});
  const Journal j = expectJournalIntact(f, base, 2, 1, k);
  ASSERT_EQ(j.stitches.size(), 2u);
  EXPECT_EQ(j.stitches[1].result, StitchOutcome::Result::Aborted);
  ASSERT_EQ(j.stitches[1].attempts.size(), k + 1u);
  EXPECT_EQ(j.stitches[1].attempts[k].failure, ExecFailure::DriverFault);
  EXPECT_GE(j.stitches[1].attempts[k].t_end, p2.from + 0.3);
  expectResumes(f);
}

// Arm B misses the answers of 40 ms in P2 of the second stitch (shorter than its
// driver's timeout, so it answers again once the call has timed out): the attempt fails, the
// cycle is restored and the stitch retried.
TEST(RunFaults, AnArmThatMissesAnAnswerIsRetried) {
  const Baseline& base = replayBaseline();
  const Phase p2 = base.find(1, "P2");
  const int k = p2.attempt;
  const FaultRun f =
      runWithFaults("arm_glitch", "arm_unresponsive: {B: " + window(p2.from + 0.3, p2.from + 0.34) + "}", kReplay, 2);
  expectCompleted(f);
  expectContainsAll(progressLine(f.result.out, 1, 2, k), {"driver fault", "P2", "arm B", "timeout"});
  const Journal j = expectJournalIntact(f, base, 2, 1, k);
  ASSERT_EQ(j.stitches.size(), 2u);
  const auto& at = j.stitches[1].attempts;
  ASSERT_GE(at.size(), k + 2u) << "not retried";
  EXPECT_EQ(at[k].failure, ExecFailure::DriverFault);
  for (std::size_t n = k + 1; n < at.size(); ++n) EXPECT_NE(at[n].failure, ExecFailure::DriverFault) << at[n].message;
  // The failed attempt's time runs to the end of its restore, where the retry starts.
  EXPECT_NEAR(at[k + 1].t_begin, at[k].t_end, 0.05);
  expectResumes(f);
}

// The attempts of a run abut: each one's time (what the scorer judges) runs from its
// delivery to A back at its home, where the next starts, so nothing the cell does between
// two stitches (A's way home swinging the needle, say) escapes the report.
TEST(RunFaults, AttemptsCoverTheWholeRun) {
  const Baseline& base = replayBaseline();
  const auto& s = base.journal.stitches;
  ASSERT_EQ(s.size(), 2u);
  ASSERT_FALSE(s[0].attempts.empty());
  ASSERT_FALSE(s[1].attempts.empty());
  EXPECT_LT(s[0].attempts.front().t_begin, 0.05);
  for (std::size_t a = 1; a < s[0].attempts.size(); ++a)
    EXPECT_NEAR(s[0].attempts[a].t_begin, s[0].attempts[a - 1].t_end, 0.05);
  EXPECT_NEAR(s[1].attempts.front().t_begin, s[0].attempts.back().t_end, 0.05);
}

// Arm C refuses its first command (the first stitch's delivery): the attempt fails, the
// cycle is restored and the stitch retried.
TEST(RunFaults, ARefusedCommandIsRetried) {
  const Baseline& base = replayBaseline();
  const FaultRun f = runWithFaults("refused", "arm_refuse_commands: {C: 1}", kReplay, 1);
  expectCompleted(f);
  expectContainsAll(progressLine(f.result.out, 0, 1, 0), {"driver fault", "delivery", "arm C", "refused"});
  const Journal j = expectJournalIntact(f, base, 1, 0, 0);
  ASSERT_EQ(j.stitches.size(), 1u);
  const auto& at = j.stitches[0].attempts;
  ASSERT_GE(at.size(), 2u) << "not retried";
  EXPECT_EQ(at[0].failure, ExecFailure::DriverFault);
  EXPECT_NE(at[1].failure, ExecFailure::DriverFault) << at[1].message;
  EXPECT_FALSE(progressLine(f.result.out, 0, 1, 1).empty()) << f.result.out;
  expectResumes(f);
}

// Needle driver B stops answering, for a minute, when it should close on the needle
// (between the end of P1 and P2) in the second stitch: the run stops.
TEST(RunFaults, ANeedleDriverThatStopsAnsweringStopsTheRun) {
  const Baseline& base = replayBaseline();
  const Phase p1 = base.find(1, "P1"), p2 = base.find(1, "P2");
  ASSERT_EQ(p1.attempt, p2.attempt);
  const int k = p2.attempt;
  const FaultRun f = runWithFaults(
      "needle_driver", "needle_driver_unresponsive: {B: " + window(p1.until, p2.from + 60.0) + "}", kReplay, 2);
  expectStoppedWithOneLine(f, {"needle driver B", "timeout", "no answer"});
  expectContainsAll(progressLine(f.result.out, 1, 2, k), {"driver fault", "needle driver B", "timeout"});
  const Journal j = expectJournalIntact(f, base, 2, 1, k);
  ASSERT_EQ(j.stitches.size(), 2u);
  EXPECT_EQ(j.stitches[1].result, StitchOutcome::Result::Aborted);
  ASSERT_EQ(j.stitches[1].attempts.size(), k + 1u);
  EXPECT_EQ(j.stitches[1].attempts[k].failure, ExecFailure::DriverFault);
  expectResumes(f);
}

// A 50 N spike in the force readings while A pulls the thread (after P5) in the second
// stitch: the pull stops at once (above the force limit), the cycle is restored and the
// stitch retried; the retry's pull is not disturbed.
TEST(RunFaults, AForceSpikeDuringTheTensionStopsThePullAndIsRetried) {
  const Baseline& base = replayBaseline();
  const Phase p5 = base.find(1, "P5");
  const int k = p5.attempt;
  const double limit = 10.0;  // N: the compiled program's force_limit (5 x the 2 N threshold)
  const FaultRun f = runWithFaults(
      "force", "force_spike: {window: " + window(p5.until, p5.until + 1.5) + ", force: [0, 0, 50]}", kReplay, 2);
  expectCompleted(f);
  expectContainsAll(progressLine(f.result.out, 1, 2, k), {"tension", "above the limit"});
  const Journal j = expectJournalIntact(f, base, 2, 1, k);
  ASSERT_EQ(j.stitches.size(), 2u);
  const auto& at = j.stitches[1].attempts;
  ASSERT_GE(at.size(), k + 2u) << "not retried";
  EXPECT_EQ(at[k].failure, ExecFailure::TensionOutOfRange);
  EXPECT_GT(at[k].tension_force, limit);
  EXPECT_GE(at[k].t_end, p5.until);
  // Stopped within the spike: the pull (0.01 m/s) went less far than the spike lasted.
  EXPECT_LT(at[k].tension_travel, 0.01 * (1.5 + 0.1));
  for (std::size_t n = k + 1; n < at.size(); ++n) EXPECT_LE(at[n].tension_force, limit) << "attempt " << n;
  expectResumes(f);
}

// The force sensor gives no reading for 1.5 s from the start of the tension pull of the
// second stitch: the pull stops (a driver fault), the cycle is restored and the stitch
// retried with the sensor back.
TEST(RunFaults, AForceSensorThatStopsAnsweringStopsThePullAndIsRetried) {
  const Baseline& base = replayBaseline();
  const Phase p5 = base.find(1, "P5");
  const int k = p5.attempt;
  const FaultRun f = runWithFaults("force_sensor", "force_unresponsive: " + window(p5.until, p5.until + 1.5), kReplay, 2);
  expectCompleted(f);
  expectContainsAll(progressLine(f.result.out, 1, 2, k), {"driver fault", "tension", "force sensor", "timeout"});
  const Journal j = expectJournalIntact(f, base, 2, 1, k);
  ASSERT_EQ(j.stitches.size(), 2u);
  const auto& at = j.stitches[1].attempts;
  ASSERT_GE(at.size(), k + 2u) << "not retried";
  EXPECT_EQ(at[k].failure, ExecFailure::DriverFault);
  EXPECT_GE(at[k].t_end, p5.until);
  for (std::size_t n = k + 1; n < at.size(); ++n) EXPECT_NE(at[n].failure, ExecFailure::DriverFault) << at[n].message;
  // The failed attempt's time runs to the end of its restore, where the retry starts.
  EXPECT_NEAR(at[k + 1].t_begin, at[k].t_end, 0.05);
  expectResumes(f);
}

// The camera delivers no frame for 1.5 s during P1 (full mode): the driver is not tracked,
// the attempt stops, the cycle is restored (the needle is detected in A again, with the
// camera back; else the run aborts, the needle lost) and the stitch retried (when the
// attempt was not its last one) - the run completes.
TEST(RunFaults, ACameraDropoutLosesTrackingAndTheStitchIsRetried) {
  const Baseline& base = fullBaseline();
  const Phase p1 = base.find(0, "P1");
  const int k = p1.attempt;
  const int retries = YAML::LoadFile(fixture().program)["recovery"]["retries"].as<int>();
  const FaultRun f = runWithFaults("camera", "camera_dropout: " + window(p1.from + 1.0, p1.from + 2.5), kFull, 1);
  expectCompleted(f);
  expectContainsAll(progressLine(f.result.out, 0, 1, k), {"tracking lost", "P1", "arm A", "not seen"});
  const Journal j = expectJournalIntact(f, base, 1, 0, k);
  ASSERT_EQ(j.stitches.size(), 1u);
  EXPECT_NE(j.stitches[0].result, StitchOutcome::Result::Aborted);
  const auto& at = j.stitches[0].attempts;
  ASSERT_GT(at.size(), static_cast<std::size_t>(k));
  EXPECT_EQ(at[k].failure, ExecFailure::TrackingLost);
  if (k < retries) {
    ASSERT_GE(at.size(), k + 2u) << "not retried";
    EXPECT_GE(at[k + 1].t_begin, p1.from + 2.5);  // the camera is back
  }
  expectResumes(f, kReplay);
}

// Driver A's five markers are hidden from P1 onwards for longer than the executor's
// restoring the cycle takes (it must see A to find the needle in it): the run stops.
TEST(RunFaults, OccludedMarkersLoseTrackingAndStopTheRun) {
  const Baseline& base = fullBaseline();
  const Phase p1 = base.find(0, "P1");
  ASSERT_EQ(p1.arm, 'A');
  const int k = p1.attempt;
  const FaultRun f = runWithFaults(
      "occlusion", "occlusions: [{markers: [10, 11, 12, 13, 14], window: " + window(p1.from + 1.0, p1.from + 30.0) + "}]",
      kFull, 1);
  expectStoppedWithOneLine(f, {"arm A", "not seen"});
  expectContainsAll(progressLine(f.result.out, 0, 1, k), {"tracking lost", "P1", "arm A", "not seen"});
  const Journal j = expectJournalIntact(f, base, 1, 0, k);
  ASSERT_EQ(j.stitches.size(), 1u);
  EXPECT_EQ(j.stitches[0].result, StitchOutcome::Result::Aborted);
  ASSERT_EQ(j.stitches[0].attempts.size(), k + 1u);
  EXPECT_EQ(j.stitches[0].attempts[k].failure, ExecFailure::TrackingLost);
  expectResumes(f, kReplay);
}

// A one-stitch fault run of the puncture task that completed, the fault ending no attempt:
// its first attempt (empty when none was journaled).
AttemptRecord expectFirstAttemptCompleted(const FaultRun& f, const Baseline& base) {
  expectCompleted(f);
  const Journal j = expectJournalIntact(f, base, 1, 0, 0);
  if (j.stitches.size() != 1 || j.stitches[0].attempts.empty()) {
    ADD_FAILURE() << "no attempt journaled";
    return {};
  }
  const AttemptRecord& a = j.stitches[0].attempts[0];
  EXPECT_EQ(a.failure, ExecFailure::None) << a.message;
  EXPECT_TRUE(a.completed);
  return a;
}

// The needle detections of `driver` after primitive `after_primitive` that found it.
int gripsFound(const AttemptRecord& a, char driver, int after_primitive) {
  int n = 0;
  for (const auto& g : a.grips)
    if (g.driver == driver && g.after_primitive == after_primitive && g.found) ++n;
  return n;
}

// Driver A's markers hidden for 1.5 s from the start of its lift before P1 (the needle is
// clear of the fabric there): the lift stops where A was last seen and the attempt goes on
// to the presentation (a joint-space transit) and P1, as a grazing view of the adaptor
// lifted from its home had better not end the attempt.
TEST(RunFaults, AdaptorLostDuringTheLiftBeforeP1IsNotAFailure) {
  const Baseline& base = fullBaseline();
  ASSERT_EQ(base.journal.stitches.at(0).attempts.at(0).failure, ExecFailure::None);
  const double lift = base.firstSeen("needle in A before P1", 'A');
  const FaultRun f = runWithFaults(
      "lift_occlusion", "occlusions: [{markers: [10, 11, 12, 13, 14], window: " + window(lift, lift + 1.5) + "}]", kFull,
      1);
  EXPECT_GT(expectFirstAttemptCompleted(f, base).t_end, lift + 1.5);
}

// Before P1 driver A shows the needle from two views (the second tilted nearer face-on) and
// sews with the mean of the two grips: the fault-free run detects it in both.
TEST(RunFaults, TheNeedleIsDetectedFromTwoViewsBeforeP1) {
  const Baseline& base = fullBaseline();
  EXPECT_EQ(gripsFound(base.journal.stitches.at(0).attempts.at(0), 'A', 0), 2);
  // Lift, first view, second view: A seen in three spans before P1.
  EXPECT_GE(base.seenSpans("needle in A before P1", 'A').size(), 3u);
}

// Only A before P1 takes the second view: B after P3 holds the needle with the thread
// through the fabric, and the tilted jaws swung it into the mandrel (the thread then held
// at the pull). B's tilted pose is out of reach at design A's first slot and within reach
// at its second (a build that lets B take the second view records two grips there).
TEST(RunFaults, BShowsTheNeedleAfterP3FromOneView) {
  const Journal& j = sewBaseline().journal;
  ASSERT_EQ(j.stitches.size(), 2u);
  for (const auto& s : j.stitches) {
    const auto& a = s.attempts.at(0);
    EXPECT_EQ(gripsFound(a, 'A', 0), 2) << "stitch " << s.stitch;
    EXPECT_EQ(gripsFound(a, 'B', 3), 1) << "stitch " << s.stitch;
  }
}

// Driver B's markers (20-24) hidden for `hidden` s from the first frame of `phase` in the
// first stitch of the fault-free full-mode run: the one-stitch fault run completes its
// cycle without a failure.
AttemptRecord expectBsCycleCompletes(const std::string& name, const std::string& phase, double hidden) {
  const Baseline& base = sewBaseline();
  const auto& clean = base.journal.stitches.at(0).attempts.at(0);
  EXPECT_EQ(clean.failure, ExecFailure::None);
  const double from = base.firstSeen(phase, 'B');
  EXPECT_LT(from, clean.t_end);  // in the first stitch
  const FaultRun f = runWithFaults(
      name, "occlusions: [{markers: [20, 21, 22, 23, 24], window: " + window(from, from + hidden) + "}]", "", 1);
  expectCompleted(f);
  const Journal j = readJournal(f.journal);
  if (j.stitches.size() != 1 || j.stitches[0].attempts.size() != 1) {
    ADD_FAILURE() << "expected one stitch of one attempt journaled";
    return {};
  }
  const AttemptRecord& a = j.stitches[0].attempts[0];
  EXPECT_EQ(a.failure, ExecFailure::None) << a.message;
  EXPECT_TRUE(a.completed);
  EXPECT_GT(a.t_end, from + hidden);
  return a;
}

// From the start of B's lift after P3 (the needle just drawn out of the fabric), 1.5 s: B
// finishes the lift through its correction and shows the needle once seen again.
TEST(RunFaults, BsAdaptorLostInTheLiftAfterP3IsNotAFailure) {
  EXPECT_EQ(gripsFound(expectBsCycleCompletes("lift_after_p3_occlusion", "needle in B after P3", 1.5), 'B', 3), 1);
}

// From the start of B's straight-line transit back from where it showed the needle to above
// P3's end, 1.2 s: the line goes on through B's correction and the settle above sees B again.
TEST(RunFaults, BsAdaptorLostOnItsWayBackAfterP3IsNotAFailure) {
  expectBsCycleCompletes("back_after_p3_occlusion", "B back to P3's end", 1.2);
}

// Driver A's markers hidden from the second view's arrival for 1.2 s: the settle there loses
// A, and the attempt goes on with the first view's grip.
TEST(RunFaults, ASecondViewThatLosesTheAdaptorFallsBackOnTheFirst) {
  const Baseline& base = fullBaseline();
  ASSERT_EQ(base.journal.stitches.at(0).attempts.at(0).failure, ExecFailure::None);
  const auto spans = base.seenSpans("needle in A before P1", 'A');
  ASSERT_GE(spans.size(), 3u);
  const double second = spans[2].first;
  const FaultRun f = runWithFaults(
      "second_view_occlusion",
      "occlusions: [{markers: [10, 11, 12, 13, 14], window: " + window(second - 0.05, second + 1.2) + "}]", kFull, 1);
  EXPECT_EQ(gripsFound(expectFirstAttemptCompleted(f, base), 'A', 0), 1);
}

}  // namespace
}  // namespace stentsew::exec
