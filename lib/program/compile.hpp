#pragma once
// Compiling a stitch program from a plan, the learned primitives and the cell (issue 6).
//
// What each stitch executes (Section III-C):
//   - delivery of slot i by robot C, the plan's joint path, to the eq. 8 target
//       T_c_m_i = T_c_s0 * inverse(T_m_si),  T_c_s0 = T_c_sew = inverse(T_w_c) * T_w_sew;
//   - the five references of Table I on the R-scaled time axis t' = integral of R dt
//     (program/timing.hpp), in their frames (P1, P3: needle in s0; P2: driver B in s0;
//     P4: driver A in n; P5: needle in n0), executed by eq. 10 with s0 -> s_i;
//   - gripper events after P1 (B closes), P2 (A opens), P3 (A closes), P4 (B opens);
//   - the tension pull by robot A (the cell's force threshold, a maximum travel).
//
// Checks before anything is produced, each failure a result value naming the file, the
// place and the value:
//   - primitives: Table I's tools and frames in order; the file's t_scaled equals the
//     integral of R dt;
//   - the demonstrations' slot pose T_c_s0 (per trial: T_c_m * T_m_s0) against the cell's
//     sewing pose T_c_sew, within demo_slot_position / demo_slot_rotation;
//   - the plan: made for this cell (unless `force`), robot C's joints those of the cell,
//     every delivery within C's limits and presenting its slot at T_w_sew through C's
//     forward kinematics in this cell (plan_fk_position / plan_fk_rotation);
//   - reach: every reference step mapped to the moving arm's flange,
//       needle tools:  T_w_d = T_w_n * inverse(T_d_n)   (eq. 9; the grip of Reference::T_d_n)
//       flange:        T_base_flange = inverse(T_w_base) * T_w_d * inverse(T_ee_d)
//     with the frames anchored nominally at the sewing pose (s0 -> T_w_sew; n -> the
//     needle at the end of P3; n0 -> the needle at the start of P1), solved by IK within
//     the joint limits less joint_margin and within the velocity limits (program/reach.hpp);
//     also the tension pull's end.
#include <string>
#include <vector>

#include "cell/cell_config.hpp"
#include "demo/demonstrated_stitch.hpp"
#include "learn/primitive.hpp"
#include "plan/plan_file.hpp"
#include "program/needle_circle.hpp"
#include "program/program.hpp"
#include "program/reach.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::program {

// The demonstrations the primitives were learned from, as far as compile needs them.
struct DemoSlotPoses {
  std::string dir;
  std::vector<std::string> trials;       // file names, for messages
  std::vector<geom::Pose> T_c_s0;        // per trial: T_c_m (first sample) * T_m_s0
  vision::NeedleModel needle;            // the demonstrations' needle (meta.yaml)
  demo::DemonstratedStitch stitch;       // the stitch each trial sewed (demo/demonstrated_stitch.hpp)
};

struct CompileInputs {
  plan::PlanFile plan;
  learn::PrimitiveSet primitives;
  cell::CellConfig cell;
  DemoSlotPoses demos;
  FileDigest plan_digest, primitives_digest;
  CellUsed cell_used;
  // Whether the plan's mandrel_trajectory.cell names this cell file (paths compared by the
  // caller after resolving them).
  bool plan_cell_matches = true;
};

struct CompileOptions {
  double joint_margin = 5.0 * M_PI / 180.0;        // rad, for arms A and B
  RecoveryPolicy recovery{2, RecoveryPolicy::OnFailure::Skip};
  bool force = false;                               // accept a plan made for another cell file
  double demo_slot_position = 2e-3;                 // m
  double demo_slot_rotation = 2.0 * M_PI / 180.0;   // rad
  double plan_fk_position = 1e-5;                   // m
  double plan_fk_rotation = 1e-4;                   // rad
  double t_scaled_tolerance = 1e-6;                 // s, file's t_scaled against the integral
  Tolerances tolerances{2e-3, 15.0 * M_PI / 180.0,  // needle deviation -> retry (slip up to 5 deg per axis)
                        2e-4, 0.5 * M_PI / 180.0,   // servo convergence
                        5e-4, 0.5 * M_PI / 180.0,   // slot delivery convergence
                        1.0,                        // s without tracking
                        30.0 * M_PI / 180.0};       // slide along the arc after a handover (2.1 mm of an 8 mm needle's wire)
  // The slot-anchored primitives (P1-P3) lowered by this much along the slot's normal -z_s:
  // the demonstrated path passes ~0.2 mm under the stent wire, and the look-and-move error
  // along the normal (the camera's depth axis at the sewing pose) is ~0.2 mm sd, while on
  // the deep side the needle has the whole 10 mm slot. Each 0.1 mm deeper gives ~0.09 mm
  // more wire clearance and a ~0.33 mm longer stitch (a half-circle 8 mm needle). README,
  // "Where it stands", has the measured trade-off (with the two-view grip, designs A and C
  // at seed 8: 0.05 mm 29 / 36 sewn, 5 touching; 0.08 mm 33 / 36, 1 touching; stitch 4.15
  // and 4.10 mm). With the needle's circle (below) the 124 of issue 6 sewed 4.18 mm stitches
  // at 0.08 mm (115 / 124, 5 touching) and 4.23 mm at 0.10 mm (118 / 124, 3 touching).
  double depth_margin = 0.10e-3;                    // m, >= 0
  // P1-P3's needle poses in the fabric put on one circle (program/needle_circle.hpp).
  bool needle_circle = true;
  NeedleCircleOptions needle_circle_options;
  double tension_max_travel = 0.12;                 // m (beyond the thread's slack)
  double tension_speed = 0.01;                      // m/s
  double tension_force_limit_factor = 5.0;          // force_limit = min(range, factor * threshold)
  ReachOptions reach;                               // joint_margin is set from the field above
};

struct CompileResult {
  enum class Status { Ok, BadPrimitives, DemoSlotMismatch, PlanCellMismatch, PlanInconsistent, Unreachable };
  Status status = Status::Ok;
  // On failure: the file at fault, the place in it (key, stitch/slot, primitive, step) and
  // the problem with its values; an InputError(file, where, message) for the CLI.
  std::string file, where, message;
  Program program;
  std::vector<std::string> warnings;
  bool ok() const { return status == Status::Ok; }
};

CompileResult compileProgram(const CompileInputs& inputs, const CompileOptions& options = {});

// Table I: which arm moves in primitive i (1..5), its tool and frame names.
char movingArm(int primitive);
std::string expectedTool(int primitive);
std::string expectedFrame(int primitive);
std::vector<GripperEvent> tableIGripperEvents();

const char* toString(CompileResult::Status s);

}  // namespace stentsew::program
