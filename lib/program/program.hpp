#pragma once
// The stitch program (`stentsew: program/1`) that `compile` writes and `run` executes:
// everything the executor needs, nothing it must look up elsewhere except the cell file
// (whose digest it checks). Plain data; program/io.hpp reads and writes it.
//
// Frames (DESIGN.md): c camera, w world, m mandrel, s_i slot i, s0 the demonstration slot,
// n needle, n0 the needle's pose at the start of the cycle, dA/dB the needle drivers' jaw
// frames. Units: m, rad, s, N.
//
// The stitch cycle is stored once (`cycle`) and every stitch refers to it. Justification:
// the five references are expressed in frames that move with the work (P1-P3 in the slot
// frame, P4 in the needle frame, P5 in n0), and every slot is presented at the same
// sewing pose (eq. 8), so each stitch executes exactly the same references with s0
// replaced by its own slot s_i (eq. 10: T_c_d* = T_c_si * T_s0_d*), anchored at run time
// on the measured slot and needle poses. A stitch entry therefore states its slot, its
// delivery (robot C) and the eq. 8 target; the cycle's nominal joint paths for arms A
// and B are the same for every stitch and are checked once against reach and limits.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "geom/pose.hpp"
#include "mesh/slot_detection.hpp"

namespace stentsew::program {

struct FileDigest {
  std::string path;    // as given to compile
  std::string sha256;  // of the file's bytes, lowercase hex
};

// The cell file and the files it references (robot models, limits, camera calibration).
struct CellUsed {
  FileDigest file;
  std::vector<FileDigest> referenced;
  geom::Pose T_c_sew = geom::Pose::Identity();  // inverse(T_w_c) * T_w_sew
};

// One primitive of Table I as executed: the GMR mean of the learned primitive, in its
// reference frame, on the R-scaled time axis t (t' = integral of R dt from 0).
struct Reference {
  int index = 0;               // 1..5
  std::string tool, frame;     // "needle" | "driver_A" | "driver_B"; "s0" | "n" | "n0"
  char arm = 'A';              // the arm that moves: the tool's driver, or the needle's holder
  // How the frame is found at run time: "slot" (the delivered slot s_i, measured through
  // the mandrel adaptor: s0 -> s_i), "needle" (the needle as detected at the primitive's
  // start), "needle_at_cycle_start" (the needle as detected at the start of P1).
  std::string anchor;
  // Needle tools: the grip the reference assumes, T_d_n of the holding driver (eq. 9).
  // P1: the nominal grip (NeedleModel::T_d_n_nominal); P3: driver B's grip at the end of
  // P2, inverse(T_s0_dB(P2 end)) * T_s0_n(P3 start); P5: driver A's grip at the end of P4,
  // inverse(T_n_dA(P4 end)). At run time the detected grip replaces it. Identity for drivers.
  geom::Pose T_d_n = geom::Pose::Identity();
  std::vector<double> t_demo;               // s, the demonstrations' time axis
  std::vector<double> t;                    // s, after the speed ratio
  std::vector<double> speed_ratio;          // R per step (duration factor on [t_k, t_k+1])
  std::vector<geom::Pose> T_frame_tool;     // mean pose per step
  std::vector<geom::Vector6d> sigma;        // per step, sqrt of the GMR covariance's diagonal
                                            // ([x, y, z] m, [rx, ry, rz] rad)
  // The moving arm's nominal joint path (nominal calibration, nominal grip), one per step:
  // what the reach check solved; a warm start for the executor, not a command.
  std::vector<Eigen::VectorXd> q_nominal;
  double duration_demo = 0, duration = 0;   // s
  std::size_t size() const { return t.size(); }
};

// A needle driver opens or closes after a primitive (Table I): B closes after P1, A opens
// after P2, A closes after P3, B opens after P4.
struct GripperEvent {
  int after_primitive = 0;
  char driver = 'A';
  bool close = true;
};

// Robot A pulls the thread after P5: along `direction_s` (unit, in the current slot frame)
// at `speed` until the force sensor reads `threshold`, at most `max_travel`; a reading
// above `force_limit` is a failure.
struct TensionStep {
  char arm = 'A';
  Eigen::Vector3d direction_s = Eigen::Vector3d::UnitZ();
  double threshold = 0;    // N, the cell's force_sensor.tension_threshold
  double force_limit = 0;  // N
  double max_travel = 0;   // m
  double speed = 0;        // m/s
};

struct Tolerances {
  // The detected needle deviating from where the reference expects it by more than this
  // (after a handover, or at the start of a primitive) triggers a retry.
  double needle_position = 0, needle_rotation = 0;    // m, rad
  // Look-and-move convergence of the drivers to the reference's last pose.
  double servo_position = 0, servo_rotation = 0;      // m, rad
  // Look-and-move convergence of the delivered slot to T_c_sew (eq. 8).
  double delivery_position = 0, delivery_rotation = 0;  // m, rad
  double tracking_timeout = 0;  // s without a marker pose before the attempt fails
  // After a handover, the wire's slide through the jaws along its own arc
  // (vision::gripDeviation) that is accepted apart from the needle tolerance: the primitives
  // are adapted to the detected grip, and a slide only moves where on the wire the jaws
  // hold it. 0: the slide counts towards needle_rotation like any other rotation.
  double needle_slide = 0;  // rad
};

struct RecoveryPolicy {
  enum class OnFailure { Skip, Abort };
  int retries = 0;  // attempts after the first, each from the restored initial state
  OnFailure on_failure = OnFailure::Skip;  // when the retries are used up
};

// The least joint-limit margin an arm keeps along the cycle and where.
struct ReachMargin {
  char arm = 'A';
  double min_margin = 0;  // rad
  int primitive = 0;      // 1..5 (0: the tension pull)
  std::size_t step = 0;
  std::string joint;
};

struct Stitch {
  int index = 0;  // 0-based sewing order
  int slot = 0, ring = -1;
  mesh::SlotKind kind = mesh::SlotKind::Peak;
  geom::Pose T_m_s = geom::Pose::Identity();
  // eq. 8: where the mandrel must be seen for this slot, T_c_m = T_c_s0 * inverse(T_m_si)
  // (T_c_s0 = the cell's sewing pose T_c_sew).
  geom::Pose T_c_m = geom::Pose::Identity();
  // Robot C's delivery from the plan: the configuration and the joint path from the
  // previous stop (times relative to t_offset on the plan's trajectory clock).
  Eigen::VectorXd q_C;
  std::vector<double> t;
  double t_offset = 0;
  std::vector<Eigen::VectorXd> q_path;
  bool rewind = false;
  std::string note;
};

struct Program {
  FileDigest plan, primitives;
  CellUsed cell;
  // The demonstration slot pose (mean over trials of T_c_m * T_m_s0) and its deviation
  // from the cell's sewing pose (checked by compile).
  geom::Pose T_c_s0_demo = geom::Pose::Identity();
  double demo_slot_position_error = 0, demo_slot_rotation_error = 0;  // m, rad
  geom::Pose T_d_n_nominal = geom::Pose::Identity();  // the needle model's nominal grip
  double joint_margin = 0;  // rad, required distance of A's and B's joints from their limits

  std::array<Reference, 5> cycle;
  std::vector<GripperEvent> gripper_events;  // in order
  TensionStep tension;
  Tolerances tolerances;
  RecoveryPolicy recovery;
  std::vector<ReachMargin> reach;  // one per arm, A then B
  double cycle_duration_demo = 0, cycle_duration = 0;  // s, sum over the five references
  // How far compile lowered the slot-anchored references (P1-P3) along -z_s below the
  // demonstrated mean (CompileOptions::depth_margin); they include it. 0 when absent.
  double depth_margin = 0;  // m
  // The circle compile put the in-fabric needle poses of P1-P3 on (program/needle_circle.hpp),
  // in s0 (after the depth margin); absent (applied = false) when they are as learned.
  struct NeedleCircle {
    bool applied = false;
    Eigen::Vector3d centre_s0 = Eigen::Vector3d::Zero();  // m
    Eigen::Vector3d axis_s0 = Eigen::Vector3d::UnitZ();   // unit
  } needle_circle;
  // The stitch the demonstrations sewed (demo/demonstrated_stitch.hpp), the size the sewn
  // stitches are compared with: mean and sd over the `trials` where it was found (m);
  // trials = 0 when unknown (none found, or a file without the key).
  struct DemonstratedStitch {
    double size = 0, sd = 0;
    int trials = 0;
  } demonstrated_stitch;
  // The mandrel's body in m, from the plan (plan::PlanFile::Mandrel): its axis from `point`
  // (the mesh's low end) along the unit `direction` for `length`, its largest outer
  // diameter; a bent mandrel's centreline (every ~5 mm). What the executor keeps the needle
  // clear of beyond the slots (a straight mandrel runs past them: design A's 90 mm against
  // its slots' 17-70 mm). known = false in a program without it.
  struct MandrelBody {
    bool known = false;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();       // m
    Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit
    double length = 0, outer_diameter = 0;                 // m
    std::vector<Eigen::Vector3d> centreline;               // m; bent mandrels only
  } mandrel;
  std::vector<Stitch> stitches;    // in sewing order
};

const char* toString(RecoveryPolicy::OnFailure f);

}  // namespace stentsew::program
