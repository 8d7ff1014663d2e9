// stentsew learn DEMOS_DIR -o PRIMITIVES.yaml: the five GMM/GMR motion primitives of the
// stitch cycle from demonstrations (the paper's Section III-B).
#include <chrono>
#include <filesystem>
#include <sstream>

#include "commands.hpp"
#include "demo/io.hpp"
#include "geom/error.hpp"
#include "learn/io.hpp"
#include "learn/plots.hpp"
#include "learn/primitive_learner.hpp"

namespace stentsew::cli {

namespace {

Run addLearnCommand(CLI::App& app) {
  struct Args {
    std::string demos, output, plots;
    unsigned seed = 1;
    int k_min = 2, k_max = 12, folds = 5;
    double cutoff = demo::FilterOptions{}.cutoff_hz, rate = 20;
    bool skip_bad_trials = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("DEMOS_DIR", a->demos, "Demonstration folder (meta.yaml + trial-*.csv)")->required();
  app.add_option("-o,--output", a->output, "Primitives file to write (stentsew: primitives/1, YAML)")->required();
  app.add_option("--plots", a->plots, "Also write one SVG per primitive into this folder (like the paper's Fig. 8)");
  app.add_option("--seed", a->seed, "Seed of the cross-validation folds and k-means++ (results are reproducible)");
  app.add_option("--k-min", a->k_min, "Smallest number of GMM components tried")->check(CLI::Range(1, 100));
  app.add_option("--k-max", a->k_max, "Largest number of GMM components tried")->check(CLI::Range(1, 100));
  app.add_option("--folds", a->folds, "Folds of the cross-validation choosing K")->check(CLI::Range(2, 50));
  app.add_option("--cutoff", a->cutoff, "Low-pass cutoff, Hz (zero-phase Butterworth)")
      ->check(CLI::PositiveNumber);
  app.add_option("--rate", a->rate, "Control rate of the reference trajectories, Hz")
      ->check(CLI::Range(1.0, 1000.0));
  app.add_flag("--skip-bad-trials", a->skip_bad_trials,
               "Exclude a bad trial with a warning instead of failing (at least 2 must remain)");
  return [a](const Console& con) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    if (a->k_max < a->k_min)
      throw UsageError("--k-max (" + std::to_string(a->k_max) + ") is below --k-min (" +
                       std::to_string(a->k_min) + ")");

    learn::LearnOptions lo;
    lo.filter.cutoff_hz = a->cutoff;
    lo.cv.k_min = a->k_min;
    lo.cv.k_max = a->k_max;
    lo.cv.folds = a->folds;
    lo.cv.em.seed = a->seed;
    lo.control_rate = a->rate;

    con.progress("learn: reading " + a->demos);
    demo::ReadOptions ro;
    ro.skip_bad_trials = a->skip_bad_trials;
    ro.segmentation = lo.segmentation;
    demo::ReadResult read = demo::readDemoSet(a->demos, ro);
    con.progressDone();
    for (const auto& w : read.warnings) con.warn("{}", w);
    const demo::DemoSet& set = read.set;
    if (!(a->cutoff < set.meta.rate / 2))
      throw UsageError("--cutoff " + fmt::format("{:g}", a->cutoff) + " Hz must be below half the recording rate (" +
                       fmt::format("{:g}", set.meta.rate) + " Hz in " + a->demos + "/meta.yaml)");

    con.progress("learn: filtering, segmenting, aligning, fitting (5 primitives)");
    const learn::LearnResult r = learn::learnPrimitives(set, lo);
    con.progressDone();
    if (!r.ok) throw InputError(a->demos, "", r.message);

    learn::PrimitiveSet out;
    out.demos_dir = a->demos;
    out.synthetic = set.meta.synthetic;
    for (const auto& t : set.trials) {
      const std::string name = std::filesystem::path(t.file).filename().string();
      out.trials.push_back({name, learn::sha256OfFile((std::filesystem::path(a->demos) / name).string())});
    }
    out.excluded = read.warnings;
    out.seed = a->seed;
    out.options = learn::optionValues(lo);
    out.primitives = r.primitives;

    AtomicFiles files;
    files.add(a->output, learn::primitivesToYaml(out));
    std::vector<std::string> plots;
    if (!a->plots.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(a->plots, ec);
      if (ec) throw InputError(a->plots, "", "cannot create folder: " + ec.message());
      for (int i = 0; i < 5; ++i) {
        plots.push_back((std::filesystem::path(a->plots) / ("primitive-" + std::to_string(i + 1) + ".svg")).string());
        files.add(plots.back(), learn::primitivePlotSvg(r.primitives[i], r.demos[i]));
      }
    }
    files.commit();

    if (!con.quiet) {
      std::ostringstream summary;
      learn::printLearnSummary(summary, out);
      con.info("{}", summary.str());
      for (const auto& n : r.notes) con.info("note: {}\n", n);
      con.info("wrote {}{} ({:.2f} s)\n", a->output, plots.empty() ? "" : " and " + a->plots + "/primitive-[1-5].svg",
               std::chrono::duration<double>(Clock::now() - t0).count());
    }
    return 0;
  };
}

const Registration registration{"learn", "Demonstrations -> GMM/GMR motion primitives (primitives YAML, optional SVG)",
                                30, addLearnCommand};

}  // namespace

}  // namespace stentsew::cli
