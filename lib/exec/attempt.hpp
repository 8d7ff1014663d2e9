#pragma once
// What the executor knows about one stitch attempt: from the drivers and vision only.
// The simulated cell's ground truth (stitch size, entry and exit points, the paper's
// failure causes) is added by whoever owns the cell, through an AttemptScorer
// (executor.hpp), never read by the executor. Units: m, rad, s, N.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace stentsew::exec {

// Why the executor judged an attempt failed (what it could observe).
enum class ExecFailure {
  None,
  DeliveryNotConverged,  // the slot was not brought to the sewing pose (eq. 8) in time
  TrackingLost,          // a body needed for servoing was not seen for tracking_timeout
  NeedleNotFound,        // after a handover the needle is not in the driver that should hold it
  NeedleOffGrip,         // it is there, but farther from the expected grip than the tolerance
  ServoNotConverged,     // a driver did not reach a primitive's end within the tolerance
  Unreachable,           // the adapted reference left the arm's reach or limits
  TensionOutOfRange,     // the force exceeded its limit, or the threshold was not reached
  DriverFault,           // a driver reported a fault (timeout, refusal, protective stop)
  Interrupted,           // SIGINT/SIGTERM or a stop request
};
const char* toString(ExecFailure f);
// Parses toString()'s names; nullopt when unknown.
std::optional<ExecFailure> parseExecFailure(const std::string& s);

// A detected needle grip (the held needle relative to the jaws, vision::NeedleOffset).
struct GripRecord {
  int after_primitive = 0;   // 0: before P1
  char driver = 'A';
  bool found = false;
  double tx = 0, rx = 0, ry = 0, rz = 0;  // offset from the expected grip, m / rad
  double deviation_position = 0, deviation_rotation = 0;  // from the expected grip
  double score = 0;
};

// Ground truth attached by the cell's owner (the simulator); absent on real cells.
struct AttemptScore {
  bool success = false;
  std::string cause;         // "none", "needle handling", "stitch-stent missing", ...
  std::string detail;
  bool punctured = false;
  double stitch_size = 0;    // m
  Eigen::Vector3d entry_s = Eigen::Vector3d::Zero(), exit_s = Eigen::Vector3d::Zero();  // in the slot frame
  double puncture_error = 0; // m, entry point from where P1's reference pierces the fabric, in the slot's x-y
  double wire_clearance = 0; // m
  bool straddles = false, touches = false, entangled = false;
};

struct AttemptRecord {
  int stitch = 0;            // index in the program's sewing order
  int slot = 0;
  int attempt = 0;           // 0 = first
  bool completed = false;    // the executor finished the cycle (exec's own verdict)
  ExecFailure failure = ExecFailure::None;
  std::string message;
  double t_begin = 0, t_end = 0;       // s, cell clock
  double delivery_position_error = 0;  // m, seen slot vs sewing pose at the end of delivery
  double delivery_rotation_error = 0;  // rad
  std::vector<GripRecord> grips;
  std::vector<double> servo_position_error;  // m, per primitive end (seen driver vs target)
  double tension_force = 0;            // N, at the end of the pull
  double tension_travel = 0;           // m
  std::optional<AttemptScore> score;
  bool success() const { return score ? score->success : completed; }
};

// The outcome of one stitch: its attempts and what became of it.
struct StitchOutcome {
  int stitch = 0, slot = 0;
  enum class Result { Done, Failed, Skipped, Aborted } result = Result::Done;
  std::vector<AttemptRecord> attempts;
};
const char* toString(StitchOutcome::Result r);
std::optional<StitchOutcome::Result> parseStitchResult(const std::string& s);

}  // namespace stentsew::exec
