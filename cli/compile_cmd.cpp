// stentsew compile PLAN PRIMITIVES -o PROGRAM: the stitch program for the cell.
#include <chrono>
#include <sstream>

#include "cell/io.hpp"
#include "commands.hpp"
#include "geom/error.hpp"
#include "program/compile.hpp"
#include "program/io.hpp"

namespace stentsew::cli {

namespace {

Run addCompileCommand(CLI::App& app) {
  struct Args {
    std::string plan, primitives, output, cell, demos, on_failure = "skip";
    int retries = 2;
    double margin_deg = 5.0;
    double depth_margin_mm = program::CompileOptions{}.depth_margin * 1e3;
    bool force = false, as_learned = false;
  };
  auto a = std::make_shared<Args>();
  app.add_option("PLAN", a->plan, "Sewing plan (stentsew: plan/1) made with the same cell")->required();
  app.add_option("PRIMITIVES", a->primitives, "Learned primitives (stentsew: primitives/1)")->required();
  app.add_option("-o,--output", a->output, "Program file to write (stentsew: program/1, YAML)")->required();
  app.add_option("--cell", a->cell, "Cell description (stentsew: cell/1); default: the built-in cell");
  app.add_option("--demos", a->demos,
                 "Demonstration folder the primitives were learned from (default: the one they record)");
  app.add_option("--retries", a->retries, "Attempts after a failed one, each from the cycle's restored initial state")
      ->check(CLI::Range(0, 100));
  app.add_option("--on-failure", a->on_failure, "When the retries are used up: skip the stitch or abort the run")
      ->check(CLI::IsMember({"skip", "abort"}));
  app.add_option("--joint-margin", a->margin_deg,
                 "Required distance of arms A's and B's joints from their limits along every reference, degrees")
      ->check(CLI::Range(0.0, 45.0));
  app.add_option("--depth-margin", a->depth_margin_mm,
                 "Lower the slot-anchored primitives (P1-P3) by this much below the demonstrated path "
                 "along the slot's normal: wire clearance for a longer stitch, millimetres")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_flag("--as-learned", a->as_learned,
               "Keep P1-P3's needle poses in the fabric as learned (default: on one circle about the needle's axis)");
  app.add_flag("--force", a->force, "Accept a plan made for another cell file (its deliveries are still checked)");
  return [a](const Console& con) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const std::string cell_path = a->cell.empty() ? cell::defaultCellPath() : a->cell;
    con.progress("compile: reading inputs");
    const program::CompileInputs in = program::loadCompileInputs(a->plan, a->primitives, cell_path, a->demos);
    program::CompileOptions opt;
    opt.joint_margin = a->margin_deg * M_PI / 180;
    opt.depth_margin = a->depth_margin_mm * 1e-3;
    opt.recovery.retries = a->retries;
    opt.recovery.on_failure = a->on_failure == "abort" ? program::RecoveryPolicy::OnFailure::Abort
                                                       : program::RecoveryPolicy::OnFailure::Skip;
    opt.force = a->force;
    opt.needle_circle = !a->as_learned;
    con.progress("compile: checking reach and limits");
    const program::CompileResult r = program::compileProgram(in, opt);
    con.progressDone();
    if (!r.ok()) throw InputError(r.file, r.where, r.message);
    for (const auto& w : r.warnings) con.warn("{}", w);

    AtomicFiles files;
    files.add(a->output, program::programToYaml(r.program));
    files.commit();
    if (!con.quiet) {
      std::ostringstream s;
      program::printCompileSummary(s, r.program);
      con.info("{}", s.str());
      con.info("wrote {} ({:.2f} s)\n", a->output, std::chrono::duration<double>(Clock::now() - t0).count());
    }
    return 0;
  };
}

const Registration registration{"compile", "Plan + primitives -> stitch program for the cell (program YAML)", 40,
                                addCompileCommand};

}  // namespace

}  // namespace stentsew::cli
