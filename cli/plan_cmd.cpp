// stentsew plan MESH -o PLAN.yaml: slot frames and sewing order from a mandrel mesh.
#include <chrono>
#include <sstream>

#include "cell/io.hpp"
#include "commands.hpp"
#include "geom/error.hpp"
#include "mesh/io.hpp"
#include "mesh/validation.hpp"
#include "plan/io.hpp"
#include "plan/planner.hpp"
#include "reference.hpp"

namespace stentsew::cli {

namespace {

Run addPlanCommand(CLI::App& app) {
  struct Args {
    std::string mesh, output, units = "auto", svg, design, truth, cell;
    bool self_intersections = false, no_trajectory = false;
    double margin_deg = 5.0;
    unsigned seed = 1;
  };
  auto a = std::make_shared<Args>();
  app.add_option("MESH", a->mesh, "Mandrel mesh (STL binary/ASCII, OBJ, PLY, OFF, glTF, 3MF)")
      ->required();
  app.add_option("-o,--output", a->output, "Plan file to write (stentsew: plan/1, YAML)")->required();
  app.add_option("--units", a->units, "Units of the mesh file: mm, m or auto (largest extent > 2 => mm)")
      ->check(CLI::IsMember({"mm", "m", "auto"}));
  app.add_option("--svg", a->svg, "Also write the unrolled mandrel surface as SVG");
  app.add_option("--design", a->design, "Cross-check against a design spec's slots (never replaces detection)");
  app.add_option("--truth", a->truth, "Cross-check against a design's truth file (never replaces detection)");
  app.add_flag("--check-self-intersections", a->self_intersections,
               "Also refuse self-intersecting meshes (CGAL; slower)");
  app.add_option("--cell", a->cell, "Cell description (stentsew: cell/1); default: the built-in cell");
  app.add_option("--joint-margin", a->margin_deg,
                 "Required distance of robot C's joints from their limits at every slot, degrees")
      ->check(CLI::Range(0.0, 45.0));
  app.add_option("--seed", a->seed, "Seed of the IK multi-start (results are reproducible)");
  app.add_flag("--no-trajectory", a->no_trajectory, "Slot frames and sequence only, no robot C trajectory");
  return [a](const Console& con) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    con.progress("plan: loading " + a->mesh);
    mesh::LoadOptions lo;
    lo.units = mesh::parseUnits(a->units);
    mesh::LoadedMesh loaded = mesh::loadMesh(a->mesh, lo);

    con.progress("plan: validating " + std::to_string(loaded.mesh.faces.size()) + " triangles");
    mesh::ValidationOptions vo;
    vo.check_self_intersections = a->self_intersections;
    mesh::FaceAdjacency adjacency;
    const mesh::ValidationResult v = mesh::validateAndRepair(loaded.mesh, vo, &adjacency);
    if (!v.ok()) throw InputError(a->mesh, "", v.problem);

    con.progress("plan: detecting slots");
    plan::MeshSource src{a->mesh, loaded.sha256, loaded.format, loaded.units, 0, 0, v.repairs};
    plan::Plan p = plan::makePlan(loaded.mesh, src, {}, &adjacency);
    if (!p.detection.ok()) throw InputError(a->mesh, "", p.detection.message);
    con.progressDone();
    for (const auto& r : v.repairs) con.warn("{}: repaired: {}", a->mesh, r);
    for (const auto& w : p.detection.warnings) con.warn("{}: {}", a->mesh, w);

    for (const std::string* ref : {&a->design, &a->truth}) {
      if (ref->empty()) continue;
      p.cross_check = plan::crossCheck(p.detection.slots, referenceSlots(*ref, ref == &a->design),
                                       *ref);
      for (const auto& d : p.cross_check->disagreements) con.warn("cross-check: {}", d);
    }

    if (!a->no_trajectory) {
      const std::string cell_path = a->cell.empty() ? cell::defaultCellPath() : a->cell;
      con.progress("plan: robot C trajectory");
      const cell::CellConfig cfg = cell::readCellConfig(cell_path);
      const cell::Arm& C = cfg.armC();
      plan::DeliveryProblem problem{C.model, C.T_w_base, cfg.T_ee_m, cfg.T_w_sew, C.q_home};
      plan::DeliveryOptions dopt;
      dopt.min_margin = a->margin_deg * M_PI / 180;
      dopt.ik.seed = a->seed;
      plan::DeliveryPlan d = plan::planDelivery(p.detection.slots, problem, dopt);
      con.progressDone();
      if (!d.ok()) throw InputError(a->mesh, d.failed_slot >= 0 ? "with cell " + cell_path : "", d.message);
      p.cell_file = cell_path;
      for (const auto& j : C.model.joints) p.joint_names.push_back(j.name);
      const robot::JointLimits lim = C.model.limits();
      p.joint_lower = lim.lower;
      p.joint_upper = lim.upper;
      p.required_margin = dopt.min_margin;
      p.delivery = std::move(d);
    }

    AtomicFiles files;
    files.add(a->output, plan::planToYaml(p));
    if (!a->svg.empty()) files.add(a->svg, plan::planToSvg(p));
    files.commit();

    if (!con.quiet) {
      std::ostringstream table;
      plan::printSlotTable(table, p);
      con.info("{}", table.str());
      if (p.cross_check) {
        const auto& cc = *p.cross_check;
        con.info("cross-check against {}: {} matched, {} missing, {} extra; max errors: origin "
                 "{:.4f} mm, normal {:.3f} deg, long axis {:.3f} deg -> {}\n",
                 cc.reference_name, cc.matched, cc.missing, cc.extra, 1e3 * cc.max_origin_error,
                 cc.max_normal_error * 180 / M_PI, cc.max_axis_error * 180 / M_PI,
                 cc.agrees() ? "agrees" : "DISAGREES");
      }
      if (p.delivery) {
        std::ostringstream dt;
        plan::printDeliveryTable(dt, p);
        con.info("{}", dt.str());
      }
      con.info("wrote {}{} ({:.2f} s)\n", a->output, a->svg.empty() ? "" : " and " + a->svg,
               std::chrono::duration<double>(Clock::now() - t0).count());
    }
    return 0;
  };
}

const Registration registration{"plan", "Mandrel mesh -> slot frames, sewing order (plan YAML, optional SVG)", 20, addPlanCommand};

}  // namespace

}  // namespace stentsew::cli
