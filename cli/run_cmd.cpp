// stentsew run PROGRAM [--cell sim|FILE] [--seed N] [--report DIR] [--resume JOURNAL]: sews
// the program on a cell. The cell file's `drivers:` selects the driver set (only the
// built-in simulated cell, `sim`, in this build); the executor (lib/exec) sees the drivers'
// interfaces only. With the simulated cell the report adds the simulator's ground truth
// for every attempt (stitch size, entry/exit points, the paper's failure causes).
#include <csignal>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>

#include "cell/io.hpp"
#include "commands.hpp"
#include "design/io.hpp"
#include "exec/executor.hpp"
#include "exec/io.hpp"
#include "geom/error.hpp"
#include "plan/io.hpp"
#include "program/io.hpp"
#include "sim/io.hpp"
#include "sim/sim_cell.hpp"
#include "sim/stitch_model.hpp"
#include "vision/image_threads.hpp"
#include "vision/io.hpp"

namespace stentsew::cli {

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void onSignal(int) { g_stop = 1; }

// The simulated cell's ground truth for the report.
class SimScorer : public exec::AttemptScorer {
 public:
  SimScorer(std::shared_ptr<sim::SimWorld> world, const program::Program& prog) : world_(std::move(world)) {
    const Eigen::Vector3d tip = world_->options().needle.tip();
    for (const geom::Pose& T_s_n : prog.cycle[0].T_frame_tool) p1_tip_s_.push_back(T_s_n * tip);
  }

  std::optional<exec::AttemptScore> score(const program::Stitch& st, double t0, double t1) override {
    const sim::StitchScore s = world_->scoreAttempt(t0, t1);
    exec::AttemptScore a;
    a.success = s.success;
    a.cause = sim::toString(s.cause);
    a.detail = s.detail;
    a.punctured = s.punctured;
    if (s.punctured) {
      const geom::Pose T_s_m = st.T_m_s.inverse();
      a.entry_s = T_s_m * s.stitch.entry_m;
      a.exit_s = T_s_m * (s.stitch.exited ? s.stitch.exit_m : s.stitch.entry_m);
      a.stitch_size = s.stitch.size;
      a.puncture_error = (a.entry_s - intendedEntry(st)).head<2>().norm();
      a.wire_clearance = s.stitch.wire_clearance;
      a.straddles = s.stitch.straddles;
      a.touches = s.stitch.touches;
      a.entangled = s.stitch.entangled;
    }
    return a;
  }

  // Where P1's reference, executed in the program's slot frame, puts the needle's tip
  // through the fabric (sim::pathEntry); the slot frame's origin when it never does.
  Eigen::Vector3d intendedEntry(const program::Stitch& st) const {
    return sim::pathEntry(world_->fabric(), st.T_m_s, p1_tip_s_).value_or(Eigen::Vector3d::Zero());
  }

 private:
  std::shared_ptr<sim::SimWorld> world_;
  std::vector<Eigen::Vector3d> p1_tip_s_;  // P1's reference tip path, in the slot frame
};

// --trace: per control period of a servoed reference, what the executor believed against the
// simulator's truth, in the true slot frame (mm, deg): the slot as measured, the tool's
// commanded pose against its true pose, the grip used against the true grip and, for
// needle references, the needle's tip and centre as intended and as they truly are, and the true
// needle's clearance from the slot's wire (wire_clear, mm: the stitch model's measure over 64
// arc samples, where its tracker takes 25).
class SimTracer {
 public:
  // The program's slots are matched to the truth's by position (the plan numbers the slots
  // it detects its own way; design C's ids differ from the truth's from 16 on).
  SimTracer(const std::string& path, std::shared_ptr<sim::SimWorld> world, const design::DesignTruth& truth,
            const program::Program& prog)
      : out_(path), obs_(replaceExtension(path, ".observations.csv")), world_(std::move(world)) {
    for (const program::Stitch& st : prog.stitches) {
      const design::TruthSlot* best = nullptr;
      double d_best = 0.002;  // m
      for (const auto& t : truth.slots)
        if (const double d = (t.T_m_s.translation() - st.T_m_s.translation()).norm(); d < d_best) best = &t, d_best = d;
      if (best) truth_slot_[st.slot] = best;
    }
    if (!out_ || !obs_) throw InputError(path, "", "cannot be written");
    obs_ << "t_exposure,t,phase,arm,dx_c,dy_c,dz_c,deg\n";
    out_ << "t,phase,arm,slot,slot_dx,slot_dy,slot_dz,slot_deg,tool_dx,tool_dy,tool_dz,tool_deg,grip_mm,grip_deg,"
            "tip_x,tip_y,tip_z,tip_true_x,tip_true_y,tip_true_z,centre_true_x,centre_true_y,centre_true_z,"
            "centre_x,centre_y,centre_z,grip_err_x,grip_err_y,grip_err_z,grip_err_rx,grip_err_ry,grip_err_rz,wire_clear\n";
  }
  void operator()(const exec::TraceSample& ts) {
    const sim::SimWorld& w0 = *world_;
    const geom::Pose T_c_w0 = w0.cell().camera.T_w_c.inverse();
    if (history_.empty() || history_.back().first < w0.time()) {
      history_.push_back({w0.time(), {T_c_w0 * w0.T_w_d(0), T_c_w0 * w0.T_w_d(1), T_c_w0 * w0.T_w_m()}});
      while (history_.size() > 64) history_.pop_front();
    }
    if (ts.kind == exec::TraceSample::Observation) {
      // The tool as seen against its true pose at the exposure time, in c.
      const sim::SimWorld& w = *world_;
      std::size_t k = 0;
      while (k + 1 < history_.size() && history_[k + 1].first <= ts.t) ++k;
      geom::Pose T_c_tool = history_[k].second[ts.arm];
      if (k + 1 < history_.size() && history_[k].first <= ts.t)
        T_c_tool = geom::interpolate(history_[k].second[ts.arm], history_[k + 1].second[ts.arm],
                                     (ts.t - history_[k].first) / (history_[k + 1].first - history_[k].first));
      const Eigen::Vector3d d = 1e3 * (ts.T_c_tool_target.translation() - T_c_tool.translation());
      obs_ << fmt::format("{:.3f},{:.3f},{},{},{:.4f},{:.4f},{:.4f},{:.3f}\n", ts.t, w.time(), ts.phase, "ABC"[ts.arm],
                          d.x(), d.y(), d.z(), geom::poseError(ts.T_c_tool_target, T_c_tool).rotation * 180 / M_PI);
      return;
    }
    const auto it = truth_slot_.find(ts.slot);
    if (it == truth_slot_.end()) return;
    const design::TruthSlot* slot = it->second;
    const sim::SimWorld& w = *world_;
    const geom::Pose T_c_w = w.cell().camera.T_w_c.inverse();
    const geom::Pose T_s_c = (T_c_w * w.T_w_m() * slot->T_m_s).inverse();
    const geom::Pose T_c_tool = ts.arm == 2 ? geom::Pose(T_c_w * w.T_w_m()) : geom::Pose(T_c_w * w.T_w_d(ts.arm));
    const geom::Pose slot_err = T_s_c * ts.T_c_si;                            // identity when exact
    const Eigen::Vector3d tool_d = T_s_c.linear() * (ts.T_c_tool_target.translation() - T_c_tool.translation());
    const double tool_deg = geom::poseError(ts.T_c_tool_target, T_c_tool).rotation * 180 / M_PI;
    out_ << fmt::format("{:.3f},{},{},{},{:.4f},{:.4f},{:.4f},{:.3f},{:.4f},{:.4f},{:.4f},{:.3f}", ts.t, ts.phase,
                        "ABC"[ts.arm], ts.slot, 1e3 * slot_err.translation().x(), 1e3 * slot_err.translation().y(),
                        1e3 * slot_err.translation().z(), Eigen::AngleAxisd(slot_err.linear()).angle() * 180 / M_PI,
                        1e3 * tool_d.x(), 1e3 * tool_d.y(), 1e3 * tool_d.z(), tool_deg);
    if (ts.needle_reference && ts.arm < 2 && w.holds(ts.arm)) {
      const vision::NeedleModel& nm = w.options().needle;
      const geom::Pose T_d_n_true = w.T_d_n(ts.arm);
      const geom::PoseError g = geom::poseError(ts.T_d_n, T_d_n_true);
      // Intended: the reference in the measured slot; true: the needle in the true slot.
      const geom::Pose T_si_n = ts.T_c_si.inverse() * ts.T_c_tool_target * ts.T_d_n;
      const geom::Pose T_s_n_true = T_s_c * T_c_tool * T_d_n_true;
      const Eigen::Vector3d tip = 1e3 * (T_si_n * nm.tip()), tip_t = 1e3 * (T_s_n_true * nm.tip());
      const Eigen::Vector3d c = 1e3 * T_si_n.translation(), c_t = 1e3 * T_s_n_true.translation();
      // The true grip relative to the one used, in the jaw frame d: how far d's origin (the
      // grip point) and the needle's orientation are off (rotation vector).
      const geom::Pose dT = T_d_n_true * ts.T_d_n.inverse();
      const Eigen::AngleAxisd aa(dT.linear());
      const Eigen::Vector3d dp = 1e3 * dT.translation(), dr = aa.angle() * aa.axis() * 180 / M_PI;
      out_ << fmt::format(",{:.4f},{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}"
                          ",{:.4f},{:.4f},{:.4f},{:.3f},{:.3f},{:.3f}",
                          1e3 * g.translation, g.rotation * 180 / M_PI, tip.x(), tip.y(), tip.z(), tip_t.x(), tip_t.y(),
                          tip_t.z(), c_t.x(), c_t.y(), c_t.z(), c.x(), c.y(), c.z(), dp.x(), dp.y(), dp.z(), dr.x(),
                          dr.y(), dr.z());
      // The true needle's clearance from the slot's wire (mm), whether or not it is in the fabric.
      const sim::FabricModel& fabric = w.fabric();
      const int i = fabric.slotIndex(slot->id);
      if (i >= 0 && fabric.slots()[i].wire.size() >= 2) {
        const geom::Pose T_m_n = w.T_w_m().inverse() * w.T_w_d(ts.arm) * T_d_n_true;
        std::vector<Eigen::Vector3d> pts;
        for (const Eigen::Vector3d& p : nm.arcPoints(64)) pts.push_back(T_m_n * p);
        out_ << fmt::format(",{:.4f}", 1e3 * (fabric.wireDistance(i, pts) - fabric.slots()[i].wire_radius -
                                              nm.wire_diameter / 2));
      } else {
        out_ << ",";
      }
    } else {
      out_ << ",,,,,,,,,,,,,,,,,,,,,";
    }
    out_ << "\n";
  }

 private:
  std::ofstream out_, obs_;
  std::deque<std::pair<double, std::array<geom::Pose, 3>>> history_;  // true tool poses in c
  std::shared_ptr<sim::SimWorld> world_;
  std::map<int, const design::TruthSlot*> truth_slot_;  // program slot id -> truth slot
};

std::string resolveNear(const std::string& path, const std::string& near_file) {
  if (path.empty() || std::filesystem::exists(path)) return path;
  const std::filesystem::path p(path);
  if (p.is_relative()) {
    const auto q = std::filesystem::path(near_file).parent_path() / p.filename();
    if (std::filesystem::exists(q)) return q.string();
  }
  return path;
}

Run addRunCommand(CLI::App& app) {
  struct Args {
    std::string program, cell = "sim", report, resume, journal, noise, truth, mode = "full", trace, faults;
    unsigned seed = 1;
    int stitches = -1, supersample = 2, threads = 0;
    bool puncture = false;
    std::vector<double> needle_offset;
  };
  auto a = std::make_shared<Args>();
  app.add_option("PROGRAM", a->program, "Stitch program (stentsew: program/1) made by compile")->required();
  app.add_option("--cell", a->cell,
                 "'sim' (the built-in simulated cell, default) or a cell file (stentsew: cell/1) whose `drivers:` "
                 "selects the drivers");
  app.add_option("--seed", a->seed, "Seed of the simulated cell (noise, registration errors, slips)");
  app.add_option("--noise", a->noise, "Noise model of the simulated cell (stentsew: sim-noise/1); default share/sim/noise.yaml");
  app.add_option("--truth", a->truth,
                 "The mandrel's design truth for the simulated cell (stentsew: truth/1); default: beside the plan's mesh");
  app.add_option("--report", a->report, "Write DIR/report.yaml (stentsew: report/1), report.csv and stitch_sizes.svg");
  app.add_option("--journal", a->journal, "Journal to append finished stitches to (default: DIR/journal.yaml with "
                                          "--report, else PROGRAM with .journal.yaml)");
  app.add_option("--resume", a->resume, "Continue an interrupted run from its journal (skips its finished stitches)");
  app.add_option("--mode", a->mode, "full, no-needle-detection (markers only) or replay (record-and-replay, no camera)")
      ->check(CLI::IsMember({"full", "no-needle-detection", "replay"}));
  app.add_option("--stitches", a->stitches, "Sew at most this many stitches of the program (from the first unfinished)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--puncture-only", a->puncture,
               "The needle puncture task: deliver, detect the needle, P1 and withdraw (the paper's experiment 1)");
  app.add_option("--sim-needle-offset", a->needle_offset,
                 "Simulated cell: the needle's initial grip in driver A, offset from the nominal: tx (mm), rx, ry, rz (deg)")
      ->expected(4);
  app.add_option("--sim-trace", a->trace,
                 "Simulated cell: write a CSV of the executor's belief against the ground truth at every control period "
                 "of a servoed reference (for diagnosis)");
  app.add_option("--threads", a->threads,
                 "Worker threads of the image processing (0: one per core). 1 when several runs share the cores")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--sim-supersample", a->supersample, "Simulated camera: renderer samples per pixel and axis")
      ->check(CLI::Range(1, 4));
  app.add_option("--sim-faults", a->faults,
                 "Simulated cell: inject the faults of FILE (stentsew: sim-faults/1: unresponsive arms, needle drivers "
                 "or force sensor, refused commands, force spikes, camera dropouts, occluded markers; times on the "
                 "cell clock, the progress lines' t)");
  return [a](const Console& con) {
    vision::setImageThreads(a->threads);
    // Everything is validated before anything moves.
    const program::Program prog = program::readProgram(a->program);
    const std::string program_sha = program::sha256File(a->program);
    const std::string cell_path = a->cell == "sim" ? cell::defaultCellPath() : a->cell;
    const cell::CellConfig cellc = cell::readCellConfig(cell_path);
    if (cellc.drivers != "sim")
      throw InputError(cell_path, "drivers",
                       "driver set '" + cellc.drivers + "' is not available in this build (available: sim)");
    program::requireProgramDigests(prog, a->program, cell_path);

    const std::string journal_path = !a->resume.empty() ? a->resume
                                     : !a->journal.empty() ? a->journal
                                     : !a->report.empty() ? (std::filesystem::path(a->report) / "journal.yaml").string()
                                                          : replaceExtension(a->program, ".journal.yaml");
    std::vector<exec::StitchOutcome> previous;
    if (!a->resume.empty()) {
      const exec::Journal j = exec::readJournal(a->resume);
      for (const auto& w : j.warnings) con.warn("{}", w);
      if (j.header.program_sha256 != program_sha)
        throw InputError(a->resume, "program", "the journal is of another program (sha256 " + j.header.program_sha256 +
                                                   ", " + a->program + " has " + program_sha + ")");
      for (std::size_t i = 0; i < j.stitches.size(); ++i)
        if (j.stitches[i].stitch != static_cast<int>(i) || i >= prog.stitches.size() ||
            j.stitches[i].slot != prog.stitches[i].slot)
          throw InputError(a->resume, "stitches[" + std::to_string(i) + "]",
                           "the journal's stitches are not the program's first ones in order");
      previous = j.stitches;
    } else if (std::filesystem::exists(journal_path)) {
      throw InputError(journal_path, "", "a journal of an earlier run exists: continue it with --resume " + journal_path +
                                             ", or remove it");
    }
    const std::size_t first = previous.size();
    if (!previous.empty() && previous.back().result == exec::StitchOutcome::Result::Aborted)
      con.warn("the journal's run aborted at stitch {}; continuing after it", previous.back().stitch + 1);
    exec::ExecOptions eo;
    eo.mode = *exec::parseExecMode(a->mode);
    eo.puncture_only = a->puncture;

    // The drivers: the built-in simulated cell.
    const std::string noise_path = a->noise.empty() ? sim::defaultSimNoisePath() : a->noise;
    const sim::SimNoise noise = sim::readSimNoise(noise_path);
    const sim::SimFaults faults = a->faults.empty() ? sim::SimFaults{} : sim::readSimFaults(a->faults);
    std::string truth_path = a->truth;
    if (truth_path.empty()) {
      const plan::PlanFile plan = plan::readPlan(resolveNear(prog.plan.path, a->program));
      truth_path = resolveNear(replaceExtension(plan.source.path, ".truth.yaml"), prog.plan.path);
      if (!std::filesystem::exists(truth_path))
        throw InputError(a->program, "sources.plan",
                         "the simulated cell needs the mandrel's design truth (" + truth_path +
                             " not found): give --truth FILE (written by `stentsew design`)");
    }
    const design::DesignTruth truth = design::readTruth(truth_path);
    sim::SimCameraOptions camo;
    camo.supersample = a->supersample;
    sim::SimOptions so;
    if (!a->needle_offset.empty()) {
      const auto& o = a->needle_offset;
      so.initial_offset = {1e-3 * o[0], o[1] * M_PI / 180, o[2] * M_PI / 180, o[3] * M_PI / 180};
      if (!vision::NeedleSearchRange{}.contains(so.initial_offset))
        throw UsageError("--sim-needle-offset: outside the needle detector's search range (5 mm, 10, 60, 30 deg)");
    }
    sim::SimCell simcell = sim::makeSimCell(cellc, noise, truth, a->seed, so,
                                            vision::readStereoCalibration(cellc.camera.calibration), camo);
    simcell.world->faults() = faults;
    SimScorer scorer(simcell.world, prog);

    if (!a->report.empty()) std::filesystem::create_directories(a->report);
    exec::JournalWriter journal(journal_path, {a->program, program_sha});

    const std::size_t count = a->stitches > 0 ? static_cast<std::size_t>(a->stitches) : prog.stitches.size();
    const std::size_t total = std::min(prog.stitches.size(), first + count);
    exec::Executor executor(prog, cellc, simcell.drivers, eo);
    g_stop = 0;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    exec::RunCallbacks cb;
    cb.stop_requested = [] { return g_stop != 0; };
    cb.scorer = &scorer;
    std::optional<SimTracer> tracer;
    if (!a->trace.empty()) {
      tracer.emplace(a->trace, simcell.world, truth, prog);
      cb.trace = [&](const exec::TraceSample& ts) { (*tracer)(ts); };
    }
    cb.attempt_finished = [&](const exec::AttemptRecord& r) {
      std::string what = r.score ? (r.score->success ? fmt::format("success, stitch {:.2f} mm", 1e3 * r.score->stitch_size)
                                                     : "failed: " + r.score->cause + " (" + r.score->detail + ")")
                                 : (r.completed ? "completed" : "failed");
      if (!r.completed) what += fmt::format("; executor: {}: {}", exec::toString(r.failure), r.message);
      con.info("stitch {}/{} (slot {}), attempt {}: {} [t = {:.1f} s]\n", r.stitch + 1, total, r.slot, r.attempt + 1,
               what, r.t_end);
    };
    cb.stitch_finished = [&](const exec::StitchOutcome& s) { journal.append(s); };
    const exec::RunSummary summary = executor.run(first, count, cb);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);

    // The journal's stitches and this run's finished ones (an interrupted stitch is in neither).
    std::vector<exec::StitchOutcome> all = previous;
    all.insert(all.end(), summary.stitches.begin(), summary.stitches.end());
    if (!a->report.empty()) {
      exec::ReportInfo info;
      info.program_file = a->program;
      info.program_sha256 = program_sha;
      info.cell_file = cell_path;
      info.mode = a->mode;
      info.noise_file = noise_path;
      info.seed = a->seed;
      info.status = exec::toString(summary.status);
      info.message = summary.message;
      info.demonstrated_stitch_size = prog.demonstrated_stitch.size;
      const std::filesystem::path dir(a->report);
      AtomicFiles files;
      files.add((dir / "report.yaml").string(), exec::reportYaml(info, all));
      files.add((dir / "report.csv").string(), exec::reportCsv(all));
      files.add((dir / "stitch_sizes.svg").string(), exec::stitchSizesSvg(info, all));
      files.commit();
    }
    const exec::ReportTotals t = exec::reportTotals(all);
    con.info("{} stitch(es), {} attempt(s): {} successful ({:.0f} %), stitch size {:.2f} +- {:.2f} mm; {}\n", t.stitches,
             t.attempts, t.successes, 100 * t.success_rate, 1e3 * t.size_mean, 1e3 * t.size_sd,
             exec::toString(summary.status));
    if (summary.status == exec::RunSummary::Status::Completed) return 0;
    std::fprintf(stderr, "stentsew: error: %s: %s%s\n", a->program.c_str(), summary.message.c_str(),
                 summary.status == exec::RunSummary::Status::Interrupted
                     ? (" (continue with --resume " + journal_path + ")").c_str()
                     : "");
    return 4;
  };
}

const Registration registration{"run", "Sew a stitch program on a cell (default: the built-in simulated cell)", 50,
                                addRunCommand};

}  // namespace

}  // namespace stentsew::cli
