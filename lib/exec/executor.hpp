#pragma once
// The executor: sews a stitch program on a cell through lib/cell's interfaces (drivers and
// camera only; it never sees a simulator's ground truth).
//
// One stitch attempt (the paper's Section III-C, Table I, eqs. 7-10):
//  1. Delivery: robot C follows the plan's joint path to the slot's configuration (open
//     loop, the camera paused as in every joint-space transit; it ends with the mandrel
//     where the plan's configuration puts it, in the configuration where C's servo settles
//     its redundancy, so the servo's first set-points do not swing the arm), then
//     look-and-move on the mandrel adaptor until the slot is seen at the sewing pose,
//     T_c_m* = T_c_s0 * inverse(T_m_si) (eq. 8), within the delivery tolerance.
//  2. The needle in A: A shows it to the camera on its way from home (presentation pose),
//     the needle is detected in its jaws (T_dA_n); A goes to the start of P1; P1 (the needle in the slot frame) is executed as the driver's pose
//     T_c_dA* = T_c_si * T_s0_n(t) * inverse(T_dA_n) (eqs. 9, 10), with T_c_si the measured
//     slot; meanwhile B waits, open, backed off from P2's start.
//  3. B approaches and closes (Table I: after P1); P2 (driver B in the slot frame); A opens
//     and backs off; P3 (the needle in the slot frame, held by B, eq. 9 with B's expected
//     grip: the needle is in the fabric and cannot be shown to the camera).
//  4. At the end of P3 B shows the needle to the camera (lifted clear, at a presentation pose
//     where the needle's plane faces the camera: from above, at the sewing pose, it is seen
//     edge-on) and the needle frame n is B's pose times the detected grip; A approaches and
//     follows P4 (driver A in n) and closes; B opens and backs off; P5 (the needle in n0, the
//     needle as seen at the start of P1) with the expected grip - free space; the grip is
//     detected again before the next P1.
//  5. Tension: A pulls along the thread direction until the force sensor reads the
//     threshold (at most max_travel; above force_limit is a failure), open loop through its
//     correction with the camera paused (pause_vision_in_tension).
//  6. A back to its home with the needle (a joint-space transit), where the next attempt
//     starts; a failure there ends the run, the stitch being sewn.
// Every joint-space transit of a driver holding the needle is checked against the mandrel's
// keep-out (mandrel_keep_out.hpp: its body from the program, its adaptor) before it moves
// and goes by way of detour waypoints when the straight joint path does not clear
// (ExecOptions::transit_clearance, transit_detours). A waits at its home, or above it where
// the mandrel stands there (design A's second ring); before a delivery whose way (C's joint
// path, as its correction predicts the mandrel) would sweep the mandrel through the needle
// A holds, A first stands aside so.
// Every servoed motion runs at the control period: the reference sampled at the elapsed
// (R-scaled) time, mapped through the frames as measured, converted to the flange by the
// arm's hand-eye correction (hand_eye_correction.hpp, updated at every camera frame from
// the Kalman-filtered adaptor pose paired with the joints at the exposure time), solved by
// IK near the previous command and streamed as joint set-points. At each primitive's end
// the driver is held until it is seen within the servo tolerance.
//
// Failures the executor can see (attempt.hpp) end the attempt; the cycle's initial state
// is restored (B opens and goes home, A - holding the needle, as verified by detecting it -
// returns to its start) and the attempt is retried up to the program's recovery.retries,
// then the stitch is skipped or the run aborted (recovery.on_failure). A needle that no
// driver holds cannot be restored: the run aborts.
//
// Modes (the ablations of issue 6): Full; NoNeedleDetection (servoing on the markers, the
// program's nominal grips instead of detected ones); Replay (record-and-replay: the
// compiled nominal joint paths, no camera at all).
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cell/cell_config.hpp"
#include "cell/drivers.hpp"
#include "exec/attempt.hpp"
#include "exec/cell_vision.hpp"
#include "exec/hand_eye_correction.hpp"
#include "program/program.hpp"

namespace stentsew::exec {

enum class ExecMode { Full, NoNeedleDetection, Replay };
const char* toString(ExecMode m);
std::optional<ExecMode> parseExecMode(const std::string& s);

struct ExecOptions {
  ExecMode mode = ExecMode::Full;
  double control_period = 0.02;     // s, set-points streamed to the arms
  double settle_timeout = 2.0;      // s to converge at a primitive's end or a delivery
  int settle_frames = 5;            // frames whose median error must be within tolerance
  // s, how far the arms' joints lag behind a streamed ramp of set-points (their position
  // controller's velocity lag); references are commanded this far ahead.
  double arm_lag = 0.067;
  double transit_speed = 0.6;       // rad/s, joint-space moves between references
  double min_transit = 0.5;         // s, shortest transit
  // Re-solves of C's delivery configuration at most (the executor's deliveryConfiguration).
  int delivery_settle_solves = 50;
  double approach_distance = 0.012; // m, backed-off distance along -x_d before a grasp
  double approach_time = 1.0;       // s
  double transit_lift = 0.02;       // m: to poses near the mandrel from this far above them
  // A transit of a driver holding the needle keeps it this far from the mandrel's keep-out
  // (mandrel_keep_out.hpp); where its straight joint path does not, by way of waypoints
  // this far from its start or end (towards the camera, away from the mandrel's axis, or
  // between; the nearest that clears; none: the straight path). Design A-D, seed 7: 53 of
  // 124 attempts had A's transits swing the needle through the graft into the mandrel's wall.
  double transit_clearance = 0.004;  // m
  std::vector<double> transit_detours{0.04, 0.08, 0.12};  // m
  double linear_range = 0.12;       // m: moves shorter than this are servoed straight lines
  double linear_speed = 0.04;       // m/s along them
  double linear_turn_rate = 0.8;    // rad/s
  double loose_factor = 5.0;        // moves away from a grasp settle to this x the servo tolerance
  // A delivery seen within this x its tolerance when the settle time is up is carried on
  // with: the stitch is sewn in the slot as measured then, not as planned (C's adaptor seen
  // 0.5-0.9 mm / deg off at some of C's postures, by its joints 0.01 mm, failed ~1 in 25
  // deliveries).
  double delivery_soft_factor = 2.0;
  double vision_warmup = 0.5;       // s of frames before the first servoed motion
  // Frames whose detections are combined (median). The grip before P1 sets the needle's
  // height at the wire (the stitch size changes by ~4 mm per mm of it); design A, seed 7:
  // 3 frames 14 / 18 sewn, stitch 4.01 +- 0.53 mm; 8 frames 16 / 18, 3.90 +- 0.48 mm.
  // The in-plane grip angle's error over those 18 stitches (one view) goes as
  // sqrt(2.6^2 + 11.7^2 / frames) deg: 4.9 deg sd at 8 frames, 3.5 at 24, 3.2 at 40.
  int needle_frames = 24;
  // Half-widths of the needle search about an expected grip: a grasp's prediction is off by
  // the hand-over's slip and the error of what the grasp was aimed at (in the simulated cell
  // 3-17 deg, 0.2-1.2 mm); the detector's wide range holds false optima 30-60 deg away.
  vision::NeedleSearchRange grip_box{0.003, 20 * M_PI / 180, 20 * M_PI / 180, 20 * M_PI / 180, {}};
  double grip_slide = 8 * M_PI / 180;  // rad along the arc between the grip angles tried (detectGrip)
  // E's gain floor: the registration is rigid, so E is the mean of the last ~1 / gain
  // frames' samples (5 s at 20 fps). Single frames scatter by ~0.6 mm along the optical
  // axis; a floor of 0.2 (5 frames) passed that on to the tool (+-0.4 mm in depth in P1).
  double correction_min_gain = 0.01;
  // Per-frame garbage poses (an adaptor with a grazing face: the jaws seen 2-5 mm, 0.5-1 deg
  // off, for seconds where the arm holds still) are left out of the correction: the gate is
  // at the tool (good frames scatter by ~0.5 mm in depth and 0.15 deg there). A registration
  // does not change during a run, so the gate never reopens on rejections alone (after 5 s
  // of them it reopened on a held biased view, and E then rejected P1's good frames; after
  // 30 s, on C's view held through a pull, and the next slot was measured 0.9 deg off). A
  // held garbage view that came first (B's first second of a run, design D, seed 107: 1.9 mm,
  // 1 deg off, B then 2 mm off its target through P2 and P3) gives way to the rejected
  // views once 2 s of them agree over more of the arm's motion than E's views, and over
  // 20 mm or 5 deg at least.
  CorrectionGate correction_gate{10, 0.0012, 0.4 * M_PI / 180, 0, 40, 0.02, 5 * M_PI / 180, 10};
  // The drivers A and B are commanded with E this far towards the rigid error fitted to the
  // whole run (HandEyeCorrection::rigidE): E follows the view of the last ~5 s, the fit
  // averages all the views. C: E alone (its slot has SlotEstimateOptions::position_from_encoders).
  double driver_rigid_weight = 0.5;
  // The slot is averaged over the frames of the stitch whose slot lies this close to the
  // one measured at the delivery's end.
  double slot_gate_position = 0.001;        // m
  double slot_gate_rotation = 0.5 * M_PI / 180;  // rad
  // The slot's orientation from C's encoders with the run's mean hand-eye rotation
  // (HandEyeCorrection::meanRotation), its adaptor's position from the camera and the
  // encoders (slot_position_from_encoders). The
  // adaptor's orientation as seen is off by ~0.1 deg for a whole stitch (the error depends
  // on the view), which the ~0.1 m from the adaptor to the slot turn into ~0.1 mm along
  // the slot's normal, where the needle passes under the wire; the mean over the run's
  // poses averages the views' errors. false: the camera's orientation of the adaptor. The
  // delivery's measurement and every frame's alike (exec/slot_estimate.hpp).
  bool slot_rotation_from_encoders = true;
  // The weight of C's encoders in the adaptor's position (SlotEstimateOptions::
  // position_from_encoders); 0: the camera's alone.
  double slot_position_from_encoders = 0.5;
  // The needle puncture task (the paper's experiment 1): delivery, needle detection, P1,
  // then P1 reversed to withdraw the needle; nothing else.
  bool puncture_only = false;
  bool pause_vision_in_transit = true;  // fetch no frames during joint-space transits
  // Nor during the thread's pull (step 5): the force sensor ends it, A moves through its
  // correction, and the next stitch's delivery measures the slot anew. Its frames were 11 %
  // of a stitch's (design A: 136 of 1218).
  bool pause_vision_in_tension = true;
  double jaw_timeout = 1.0;         // s for a jaw to report Closed / Open
  double device_recovery_timeout = 5.0;  // s a restore waits for drivers that stopped answering
  // Needle detection: the driver shows the needle to the camera (Executor::Impl::presentation).
  double present_tilt = 35 * M_PI / 180;  // rad, jaw axis from the optical axis
  double present_lift = 0.03;             // m towards the camera from the sewing pose
  double present_offset = 0.03;           // m sideways from the sewing pose, towards the arm
  double present_clearance = 25;          // px between the needle and the mandrel or the other driver
  // Driver A before P1: a second look at the needle from the same place with the jaws
  // tilted by this much (the needle's plane nearer face-on), the grip the mean of the two
  // views' (design A, seed 7, 18 stitches, 24 frames per view: in-plane grip error 3.5 ->
  // 2.6 deg sd, the grip's error along the slot normal 0.037 +- 0.044 -> 0.002 +- 0.041 mm;
  // the same second look from the next place instead: 3.8 deg).
  bool present_second_view = true;
  double present_second_tilt = -0.2;      // rad
  vision::JawModel jaws;
  CellVisionOptions vision;
};

// Ground truth for the report, supplied by the cell's owner (e.g. the simulator); the
// executor calls it after every attempt with the attempt's time window (from its start to
// the end of its restore, or of A's way home) and never looks at what it returns.
class AttemptScorer {
 public:
  virtual ~AttemptScorer() = default;
  virtual std::optional<AttemptScore> score(const program::Stitch& stitch, double t_begin, double t_end) = 0;
};

// What the executor believes at one control period of a servoed reference (for tracing
// against a simulator's ground truth): the tool's commanded pose, the measured slot and the
// grip the reference is mapped through (identity for references of the driver itself).
struct TraceSample {
  // Reference: a control period of a servoed reference; Observation: an adaptor seen in a
  // camera frame (T_c_tool_target is then the tool as seen, t the exposure time).
  enum Kind { Reference, Observation } kind = Reference;
  double t = 0;                 // s, cell clock
  std::string phase;            // P1 .. P5
  int arm = 0;                  // 0 = A, 1 = B, 2 = C
  int slot = -1;
  geom::Pose T_c_tool_target;   // camera frame
  geom::Pose T_c_si;            // the slot as measured at delivery
  geom::Pose T_d_n = geom::Pose::Identity();  // the grip used (needle references)
  bool needle_reference = false;
};

struct RunCallbacks {
  std::function<bool()> stop_requested;                       // polled every control period
  std::function<void(const TraceSample&)> trace;              // every period of a reference
  std::function<void(const StitchOutcome&)> stitch_finished;  // e.g. the journal
  std::function<void(const AttemptRecord&)> attempt_finished; // e.g. progress
  AttemptScorer* scorer = nullptr;
};

struct RunSummary {
  enum class Status { Completed, Aborted, Interrupted } status = Status::Completed;
  std::string message;
  std::vector<StitchOutcome> stitches;  // this run's, in order
};
const char* toString(RunSummary::Status s);

class Executor {
 public:
  // Preconditions: the program was read and its digests checked against `cell`; the drivers
  // are the cell's (camera present unless mode == Replay).
  Executor(const program::Program& program, const cell::CellConfig& cell, cell::Drivers& drivers,
           ExecOptions options = {});
  ~Executor();
  // Sews at most `count` of the program's stitches from `first` (0-based, in sewing order).
  // What the executor knows of the mandrel (where its slots are) is the whole program's,
  // so a stitch is sewn the same whichever stitches are sewn with it.
  RunSummary run(std::size_t first, std::size_t count, const RunCallbacks& callbacks);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stentsew::exec
