// stentsew synth-demos -o DIR: a SYNTHETIC demonstration set (meta.yaml + trial-*.csv, the
// format `record` writes) from the documented model of a human stitch (demo/synthesiser.hpp).
#include <filesystem>

#include "cell/io.hpp"
#include "commands.hpp"
#include "demo/io.hpp"
#include "demo/synthesiser.hpp"
#include "design/io.hpp"
#include "design/mandrel.hpp"
#include "geom/error.hpp"

namespace stentsew::cli {

namespace {

Run addSynthDemosCommand(CLI::App& app) {
  struct Args {
    std::string output, design = "designs/A.yaml", cell;
    int trials = 5, slot = 0;
    unsigned seed = 1;
    bool no_glitches = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("-o,--output", a->output, "Folder to write meta.yaml and trial-01.csv ... into")->required();
  app.add_option("--trials", a->trials, "Number of trials")->check(CLI::Range(2, 100));
  app.add_option("--seed", a->seed, "Seed of the per-trial variation and noise (reproducible)");
  app.add_flag("--no-glitches", a->no_glitches, "No spurious jaw-state flips");
  app.add_option("--design", a->design, "Design spec whose slot the stitch is demonstrated on");
  app.add_option("--slot", a->slot, "Slot id of the design (s0 of the demonstrations)")->check(CLI::NonNegativeNumber);
  app.add_option("--cell", a->cell, "Cell description (stentsew: cell/1); default: the built-in cell");
  return [a](const Console& con) {
    const design::DesignTruth truth = design::designTruth(design::readDesignSpec(a->design));
    const design::TruthSlot* slot = nullptr;
    for (const auto& s : truth.slots)
      if (s.id == a->slot) slot = &s;
    if (!slot)
      throw InputError(a->design, "slots", "no slot with id " + std::to_string(a->slot) + " (the design has " +
                                               std::to_string(truth.slots.size()) + ")");
    const std::string cell_path = a->cell.empty() ? cell::defaultCellPath() : a->cell;
    const cell::CellConfig cfg = cell::readCellConfig(cell_path);

    demo::DemoMeta meta;
    meta.rate = cfg.camera.rate;
    meta.camera = std::filesystem::path(cfg.camera.calibration)
                      .lexically_relative(std::filesystem::path(cell_path).parent_path())
                      .string();
    meta.T_m_s0 = slot->T_m_s;
    meta.generator = "stentsew synth-demos --trials " + std::to_string(a->trials) + " --seed " +
                     std::to_string(a->seed) + (a->no_glitches ? " --no-glitches" : "") + " --design " +
                     a->design + " --slot " + std::to_string(a->slot) +
                     (a->cell.empty() ? "" : " --cell " + a->cell);
    // The mandrel is held so that slot s0 lies at the cell's sewing pose, as when recording.
    const geom::Pose T_c_m0 = cfg.camera.T_w_c.inverse() * cfg.T_w_sew * slot->T_m_s.inverse();

    demo::SynthOptions o;
    o.trials = a->trials;
    o.seed = a->seed;
    o.jaw_glitches = !a->no_glitches;
    const demo::SynthResult r = demo::synthesiseDemos(o, meta, T_c_m0);
    demo::writeDemoSet(r.set, a->output);

    con.info("synthetic demonstrations (design {}, slot {}, seed {}) -> {}\n", truth.name, a->slot, a->seed, a->output);
    con.info("  trial         samples  duration   P1-P5 (s)\n");
    for (std::size_t k = 0; k < r.set.trials.size(); ++k) {
      const demo::Trial& t = r.set.trials[k];
      const demo::SegmentationResult seg = demo::segmentTrial(t, {});
      std::string d;
      for (const auto& s : seg.segments) d += fmt::format(" {:.2f}", t.t[s.end - 1] - t.t[s.begin] + 1 / meta.rate);
      con.info("  {:<12}  {:7}  {:6.2f} s {}\n", demo::trialFileName(k), t.size(), t.t.back() - t.t.front(), d);
    }
    return 0;
  };
}

const Registration registration{"synth-demos",
                                "Synthetic demonstrations of the stitch (meta.yaml + trial-*.csv) from a documented model",
                                35, addSynthDemosCommand};

}  // namespace

}  // namespace stentsew::cli
