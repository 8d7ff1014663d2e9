#include "program/compile.hpp"

#include <fmt/core.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "robot/kinematics.hpp"
#include "program/timing.hpp"

namespace stentsew::program {
namespace {

constexpr double kDeg = 180.0 / M_PI;

CompileResult failure(CompileResult::Status s, std::string file, std::string where, std::string message) {
  CompileResult r;
  r.status = s;
  r.file = std::move(file);
  r.where = std::move(where);
  r.message = std::move(message);
  return r;
}

const char* anchorOf(const std::string& frame) {
  if (frame == "s0") return "slot";
  if (frame == "n") return "needle";
  return "needle_at_cycle_start";
}

}  // namespace

const char* toString(RecoveryPolicy::OnFailure f) {
  return f == RecoveryPolicy::OnFailure::Skip ? "skip" : "abort";
}

const char* toString(CompileResult::Status s) {
  switch (s) {
    case CompileResult::Status::Ok: return "ok";
    case CompileResult::Status::BadPrimitives: return "bad primitives";
    case CompileResult::Status::DemoSlotMismatch: return "demonstration slot pose differs from the sewing pose";
    case CompileResult::Status::PlanCellMismatch: return "plan made for another cell";
    case CompileResult::Status::PlanInconsistent: return "plan inconsistent with the cell";
    case CompileResult::Status::Unreachable: return "unreachable";
  }
  return "?";
}

char movingArm(int primitive) { return primitive == 2 || primitive == 3 ? 'B' : 'A'; }

std::string expectedTool(int primitive) {
  switch (primitive) {
    case 2: return "driver_B";
    case 4: return "driver_A";
    default: return "needle";
  }
}

std::string expectedFrame(int primitive) {
  switch (primitive) {
    case 4: return "n";
    case 5: return "n0";
    default: return "s0";
  }
}

std::vector<GripperEvent> tableIGripperEvents() {
  // Table I: P1 A closed/B open, P2 both closed, P3 A open/B closed, P4 both closed,
  // P5 A closed/B open; the state changes between consecutive primitives.
  return {{1, 'B', true}, {2, 'A', false}, {3, 'A', true}, {4, 'B', false}};
}

CompileResult compileProgram(const CompileInputs& in, const CompileOptions& opt) {
  const std::string& prim_file = in.primitives_digest.path;
  const std::string& plan_file = in.plan_digest.path;
  const std::string& cell_file = in.cell_used.file.path;
  Program prog;
  prog.plan = in.plan_digest;
  prog.primitives = in.primitives_digest;
  prog.cell = in.cell_used;
  prog.cell.T_c_sew = in.cell.camera.T_w_c.inverse() * in.cell.T_w_sew;
  prog.T_d_n_nominal = in.demos.needle.T_d_n_nominal();
  prog.joint_margin = opt.joint_margin;
  prog.recovery = opt.recovery;
  prog.tolerances = opt.tolerances;
  prog.gripper_events = tableIGripperEvents();
  std::vector<std::string> warnings;

  // Primitives: Table I's tools and frames; R-scaled time.
  for (int i = 0; i < 5; ++i) {
    const learn::Primitive& p = in.primitives.primitives[i];
    const std::string where = fmt::format("primitives[{}]", i);
    if (p.index != i + 1)
      return failure(CompileResult::Status::BadPrimitives, prim_file, where + ".index",
                     fmt::format("expected primitive {}, found {}", i + 1, p.index));
    if (p.tool != expectedTool(i + 1))
      return failure(CompileResult::Status::BadPrimitives, prim_file, where + ".tool",
                     fmt::format("P{} moves '{}' in Table I, found '{}'", i + 1, expectedTool(i + 1), p.tool));
    if (p.frame != expectedFrame(i + 1))
      return failure(CompileResult::Status::BadPrimitives, prim_file, where + ".frame",
                     fmt::format("P{} is expressed in '{}' in Table I, found '{}'", i + 1, expectedFrame(i + 1), p.frame));
    if (p.t.size() < 2 || p.mean.size() != p.t.size() || p.speed_ratio.size() != p.t.size() ||
        p.covariance.size() != p.t.size())
      return failure(CompileResult::Status::BadPrimitives, prim_file, where + ".trajectory",
                     "trajectory arrays disagree in length or have fewer than 2 steps");
    Reference& r = prog.cycle[i];
    r.index = i + 1;
    r.tool = p.tool;
    r.frame = p.frame;
    r.arm = movingArm(i + 1);
    r.anchor = anchorOf(p.frame);
    r.t_demo = p.t;
    r.speed_ratio = p.speed_ratio;
    r.t = scaledTimes(p.t, p.speed_ratio);
    for (std::size_t k = 0; k < p.t.size(); ++k) {
      if (!p.t_scaled.empty() && std::abs(p.t_scaled[k] - r.t[k]) > opt.t_scaled_tolerance)
        return failure(CompileResult::Status::BadPrimitives, prim_file, fmt::format("{}.trajectory[{}].t_scaled", where, k),
                       fmt::format("{:.9g} s, but the integral of R dt gives {:.9g} s", p.t_scaled[k], r.t[k]));
      r.T_frame_tool.push_back(p.mean[k]);
      r.sigma.push_back(p.covariance[k].diagonal().cwiseMax(0.0).cwiseSqrt());
    }
    r.duration_demo = p.t.back() - p.t.front();
    r.duration = r.t.back();
    prog.cycle_duration_demo += r.duration_demo;
    prog.cycle_duration += r.duration;
  }

  // The demonstrations' slot pose against the cell's sewing pose.
  if (in.demos.T_c_s0.empty())
    return failure(CompileResult::Status::DemoSlotMismatch, prim_file, "source.demos",
                   "no demonstration slot pose available (the demonstrations were not found)");
  for (std::size_t i = 0; i < in.demos.T_c_s0.size(); ++i) {
    const geom::PoseError e = geom::poseError(in.demos.T_c_s0[i], prog.cell.T_c_sew);
    if (e.translation > opt.demo_slot_position || e.rotation > opt.demo_slot_rotation)
      return failure(CompileResult::Status::DemoSlotMismatch,
                     in.demos.dir + "/" + (i < in.demos.trials.size() ? in.demos.trials[i] : "?"), "T_c_s0",
                     fmt::format("the demonstration slot is {:.2f} mm and {:.2f} deg from the sewing pose of cell {} "
                                 "(tolerance {:.2f} mm, {:.2f} deg): the primitives were recorded at another slot pose",
                                 1e3 * e.translation, e.rotation * kDeg, cell_file, 1e3 * opt.demo_slot_position,
                                 opt.demo_slot_rotation * kDeg));
  }
  prog.T_c_s0_demo = geom::meanPose(in.demos.T_c_s0);
  const demo::DemonstratedStitch& ds = in.demos.stitch;
  if (ds.found > 0) {
    prog.demonstrated_stitch = {ds.size_mean, ds.size_sd, ds.found};
  }
  for (const demo::TrialStitch& t : ds.trials)
    if (!t.found) warnings.push_back(fmt::format("{}: no stitch measured ({})", t.trial, t.message));
  {
    const geom::PoseError e = geom::poseError(prog.T_c_s0_demo, prog.cell.T_c_sew);
    prog.demo_slot_position_error = e.translation;
    prog.demo_slot_rotation_error = e.rotation;
  }

  // The plan against this cell.
  const plan::PlanFile& pl = in.plan;
  if (!pl.mandrel_trajectory)
    return failure(CompileResult::Status::PlanInconsistent, plan_file, "mandrel_trajectory",
                   "the plan has no robot C trajectory (made with --no-trajectory?); plan it with a cell");
  const double outer_diameter = std::max(pl.mandrel.outer_diameter_min, pl.mandrel.outer_diameter_max);
  if (pl.mandrel.length > 0 && outer_diameter > 0)
    prog.mandrel = {true, pl.mandrel.point, pl.mandrel.direction.normalized(), pl.mandrel.length, outer_diameter,
                    pl.mandrel.centreline};
  const plan::PlanFile::MandrelTrajectory& mt = *pl.mandrel_trajectory;
  if (!in.plan_cell_matches) {
    const std::string msg = fmt::format("the plan was made for cell '{}', not '{}'", mt.cell, cell_file);
    if (!opt.force)
      return failure(CompileResult::Status::PlanCellMismatch, plan_file, "mandrel_trajectory.cell",
                     msg + " (re-plan for this cell, or --force if the cells are equivalent)");
    warnings.push_back(msg + " (--force: checking the plan's deliveries against this cell)");
  }
  const cell::Arm& C = in.cell.armC();
  if (static_cast<int>(mt.joint_names.size()) != C.model.dof())
    return failure(CompileResult::Status::PlanInconsistent, plan_file, "mandrel_trajectory.joint_names",
                   fmt::format("{} joints, but robot C of cell {} has {}", mt.joint_names.size(), cell_file, C.model.dof()));
  for (int j = 0; j < C.model.dof(); ++j)
    if (mt.joint_names[j] != C.model.joints[j].name)
      return failure(CompileResult::Status::PlanInconsistent, plan_file, fmt::format("mandrel_trajectory.joint_names[{}]", j),
                     fmt::format("'{}', but robot C's joint {} is '{}' in cell {}", mt.joint_names[j], j + 1,
                                 C.model.joints[j].name, cell_file));
  for (std::size_t i = 0; i < pl.sequence.size(); ++i) {
    const int id = pl.sequence[i];
    const plan::PlanFile::Slot* slot = pl.slot(id);
    const plan::PlanFile::Delivery* d = i < mt.deliveries.size() ? &mt.deliveries[i] : nullptr;
    const std::string where = fmt::format("mandrel_trajectory.deliveries[{}] (stitch {}, slot {})", i, i, id);
    if (!slot || !d || d->slot != id)
      return failure(CompileResult::Status::PlanInconsistent, plan_file, where, "no delivery for this slot of the sequence");
    for (const Eigen::VectorXd* q : {&d->q}) {
      for (int j = 0; j < C.model.dof(); ++j)
        if ((*q)[j] < C.model.joints[j].lower || (*q)[j] > C.model.joints[j].upper)
          return failure(CompileResult::Status::PlanInconsistent, plan_file, where + ".q",
                         fmt::format("joint {} at {:.2f} deg is outside robot C's limits [{:.1f}, {:.1f}] deg in cell {}",
                                     C.model.joints[j].name, (*q)[j] * kDeg, C.model.joints[j].lower * kDeg,
                                     C.model.joints[j].upper * kDeg, cell_file));
    }
    for (std::size_t k = 0; k < d->segment_q.size(); ++k)
      if (!robot::withinLimits(C.model, d->segment_q[k]))
        return failure(CompileResult::Status::PlanInconsistent, plan_file, fmt::format("{}.segment.q[{}]", where, k),
                       fmt::format("outside robot C's joint limits in cell {}", cell_file));
    const geom::Pose T_w_s = C.T_w_base * robot::forwardKinematics(C.model, d->q) * in.cell.T_ee_m * slot->T_m_s;
    const geom::PoseError e = geom::poseError(T_w_s, in.cell.T_w_sew);
    if (e.translation > opt.plan_fk_position || e.rotation > opt.plan_fk_rotation)
      return failure(CompileResult::Status::PlanInconsistent, plan_file, where + ".q",
                     fmt::format("robot C at this configuration presents the slot {:.3f} mm and {:.3f} deg from the "
                                 "sewing pose of cell {} (tolerance {:.3f} mm, {:.3f} deg): the plan is for another cell",
                                 1e3 * e.translation, e.rotation * kDeg, cell_file, 1e3 * opt.plan_fk_position,
                                 opt.plan_fk_rotation * kDeg));
    Stitch st;
    st.index = static_cast<int>(i);
    st.slot = id;
    st.ring = slot->ring;
    st.kind = slot->kind;
    st.T_m_s = slot->T_m_s;
    st.T_c_m = prog.cell.T_c_sew * slot->T_m_s.inverse();  // eq. 8
    st.q_C = d->q;
    st.t = d->segment_t;
    st.t_offset = d->segment_t_offset;
    st.q_path = d->segment_q;
    st.rewind = d->rewind;
    st.note = d->note;
    prog.stitches.push_back(std::move(st));
  }

  // The depth margin: the slot-anchored references (the needle going in, B reaching for
  // its tip, the needle drawn through) lowered together, so the needle stays on its circle
  // through the fabric and B's grip on it (P2's end against P3's start) is unchanged.
  if (!(opt.depth_margin >= 0 && opt.depth_margin <= 1e-3))
    throw std::invalid_argument(fmt::format("compile: depth margin {:.3g} m outside [0, 1 mm]", opt.depth_margin));
  prog.depth_margin = opt.depth_margin;
  geom::Pose T_s0_aim = geom::Pose::Identity();
  T_s0_aim.translation() = Eigen::Vector3d(0, 0, -opt.depth_margin);
  for (Reference& r : prog.cycle)
    if (r.frame == "s0")
      for (geom::Pose& T : r.T_frame_tool) T = T_s0_aim * T;
  if (opt.needle_circle) {
    const NeedleCircleResult nc = constrainToNeedleCircle(in.demos.needle, prog.cycle[0].T_frame_tool,
                                                          prog.cycle[1].T_frame_tool, prog.cycle[2].T_frame_tool,
                                                          opt.needle_circle_options);
    if (nc.constrained()) {
      prog.needle_circle.applied = true;
      prog.needle_circle.centre_s0 = nc.centre_s0;
      prog.needle_circle.axis_s0 = nc.axis_s0;
    } else {
      warnings.push_back(fmt::format("{}: {}", prim_file, nc.message));
    }
  }

  // Reach: the moving arm's flange along every reference, frames anchored nominally.
  // An arm that holds the needle from one primitive into the next cannot re-configure in
  // between, so its references are checked as one continuous path: B over P2-P3, A over
  // P4-P5 and the tension pull; A's P1 starts from its home configuration.
  const geom::Pose& T_w_s0 = in.cell.T_w_sew;
  const geom::Pose T_w_n_P4 = T_w_s0 * prog.cycle[2].T_frame_tool.back();   // needle at the end of P3
  const geom::Pose T_w_n0 = T_w_s0 * prog.cycle[0].T_frame_tool.front();    // needle at the start of P1
  // The grips (program.hpp, Reference::T_d_n).
  prog.cycle[0].T_d_n = prog.T_d_n_nominal;
  prog.cycle[2].T_d_n = prog.cycle[1].T_frame_tool.back().inverse() * prog.cycle[2].T_frame_tool.front();
  prog.cycle[4].T_d_n = prog.cycle[3].T_frame_tool.back().inverse();
  ReachOptions ro = opt.reach;
  ro.joint_margin = opt.joint_margin;
  const int first_slot = prog.stitches.empty() ? -1 : prog.stitches.front().slot;
  std::array<ReachMargin, 2> least;
  for (int a = 0; a < 2; ++a) {
    least[a].arm = a == 0 ? 'A' : 'B';
    least[a].min_margin = INFINITY;
  }
  auto flangeOf = [&](int arm, const geom::Pose& T_w_d) {
    return in.cell.arms[arm].T_w_base.inverse() * T_w_d * in.cell.needle_drivers[arm].T_ee_d.inverse();
  };

  // Tension: robot A pulls from the end of P5 along the thread, slot origin -> swage.
  const geom::Pose T_s0_n_end = prog.cycle[0].T_frame_tool.front() * prog.cycle[4].T_frame_tool.back();
  TensionStep& ts = prog.tension;
  {
    // The swage, where the thread leaves the needle (vision/needle_model.hpp).
    const Eigen::Vector3d swage_s = T_s0_n_end * in.demos.needle.swage();
    ts.direction_s = swage_s.norm() > 1e-3 ? Eigen::Vector3d(swage_s.normalized()) : Eigen::Vector3d::UnitZ();
    ts.threshold = in.cell.force_sensor.tension_threshold;
    ts.force_limit = std::min(in.cell.force_sensor.range, opt.tension_force_limit_factor * ts.threshold);
    ts.max_travel = opt.tension_max_travel;
    ts.speed = opt.tension_speed;
  }
  constexpr int kPullSteps = 10;

  struct Step {
    int primitive;  // 1..5, 0 = tension pull
    std::size_t k;
  };
  const std::array<std::pair<int, std::vector<int>>, 3> segments{
      {{0, {1}}, {1, {2, 3}}, {0, {4, 5, 0}}}};
  for (const auto& [arm, prims] : segments) {
    std::vector<geom::Pose> flange;
    std::vector<double> t;
    std::vector<Step> steps;
    double t0 = 0;
    for (int i : prims) {
      if (i == 0) {
        const geom::Pose T_w_dA_end = T_w_s0 * T_s0_n_end * prog.cycle[4].T_d_n.inverse();
        const Eigen::Vector3d dir_w = T_w_s0.linear() * ts.direction_s;
        for (int k = 1; k <= kPullSteps; ++k) {
          geom::Pose T = T_w_dA_end;
          T.pretranslate(dir_w * ts.max_travel * k / kPullSteps);
          flange.push_back(flangeOf(arm, T));
          t.push_back(t0 + ts.max_travel / ts.speed * k / kPullSteps);
          steps.push_back({0, static_cast<std::size_t>(k - 1)});
        }
        continue;
      }
      const Reference& r = prog.cycle[i - 1];
      const geom::Pose T_w_frame = r.frame == "s0" ? T_w_s0 : r.frame == "n" ? T_w_n_P4 : T_w_n0;
      // A handover between references of one path takes one control step.
      const double gap = t.empty() ? 0 : r.t[1] - r.t[0];
      for (std::size_t k = 0; k < r.size(); ++k) {
        const geom::Pose T_w_tool = T_w_frame * r.T_frame_tool[k];
        flange.push_back(flangeOf(arm, r.tool == "needle" ? geom::Pose(T_w_tool * r.T_d_n.inverse()) : T_w_tool));
        t.push_back(t0 + gap + r.t[k]);
        steps.push_back({i, k});
      }
      t0 = t.back();
    }
    const ReachResult rr = checkReach(in.cell.arms[arm].model, flange, t, in.cell.arms[arm].q_home, ro);
    if (!rr.ok()) {
      const Step& s = steps[rr.failed_step];
      const std::string what =
          s.primitive == 0
              ? fmt::format("tension pull, step {} ({:.1f} of {:.1f} mm)", s.k, 1e3 * ts.max_travel * (s.k + 1) / kPullSteps,
                            1e3 * ts.max_travel)
              : fmt::format("P{} ({} in {}), step {} (t = {:.3f} s)", s.primitive, prog.cycle[s.primitive - 1].tool,
                            prog.cycle[s.primitive - 1].frame, s.k, prog.cycle[s.primitive - 1].t[s.k]);
      return failure(CompileResult::Status::Unreachable, prim_file,
                     fmt::format("stitch 0 (slot {}), {}", first_slot, what),
                     fmt::format("arm {} of cell {}: {}", arm == 0 ? 'A' : 'B', cell_file, rr.message));
    }
    for (std::size_t n = 0; n < steps.size(); ++n)
      if (steps[n].primitive > 0) prog.cycle[steps[n].primitive - 1].q_nominal.push_back(rr.q[n]);
    if (rr.min_margin < least[arm].min_margin) {
      least[arm].min_margin = rr.min_margin;
      least[arm].primitive = steps[rr.min_margin_step].primitive;
      least[arm].step = steps[rr.min_margin_step].k;
      least[arm].joint = in.cell.arms[arm].model.joints[rr.min_margin_joint].name;
    }
  }
  prog.reach.assign(least.begin(), least.end());

  CompileResult res;
  res.program = std::move(prog);
  res.warnings = std::move(warnings);
  return res;
}

}  // namespace stentsew::program
