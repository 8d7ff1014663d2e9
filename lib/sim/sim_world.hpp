#pragma once
// The simulated cell's ground truth and physics. Nothing here is visible through lib/cell's
// interfaces: the drivers (sim_*_driver.hpp, sim_clock.hpp, sim_force_sensor.hpp) read and
// command it the way real hardware would be read and commanded, and the report reads the
// stitch scores. Frames: w world (= the cell file's), r_X arm X's TRUE base, ee flanges,
// m mandrel, d jaw frames, n needle, f force-sensing frame. Units: m, rad, s, N.
//
// Per step of options.step s (the executor's Clock::sleepUntil paces it):
//  1. arms (sim_arm.hpp) track their set-points; T_w_ee = T_w_r_true * T_r_ee_true, with
//     T_w_r_true = T_w_base (cell file) * T_err, T_err the registration error
//     (sim_noise.hpp);
//  2. the needle drivers' jaws move at max_opening / jaw_time m/s. A closing jaw that
//     reaches the needle's wire diameter captures the needle when, at that moment, the
//     wire lies between its jaws: the arc's point nearest to the jaws' axis x_d (within
//     their length, JawModel) lies within half the jaw width along z_d and within
//     capture_tolerance of the jaws' mid plane along y_d (default: half the maximum
//     opening). Otherwise the jaw closes on nothing. A needle that nothing else holds (not
//     the other driver, no part of it below the fabric) then settles into the jaws: they
//     centre that point of the wire (translation along y_d), lay it across the jaw faces
//     (its tangent perpendicular to y_d), and the grip slips by the noise model's random
//     NeedleOffset. A needle held elsewhere too stays where it is, gripped as it lies, and
//     settles (seated and slipped, event Settle) at the first step at which these jaws
//     alone hold it and the seated needle clears the surface by the wire's diameter (the
//     surface blocks a seating that would push the tail, just out of the fabric, into it):
//     closing jaws cannot drag a needle that the other driver clamps, or that passes
//     through the fabric into a slot of the rigid mandrel, across the slot.
//     With SimNoise::slip_at_capture the needle settles at the capture whatever holds it
//     (the harsher model). The needle moves with its newest grip; opening the jaw that
//     holds it hands it to the other driver if that one holds it too, else the handover
//     is missed: the needle stays in the fabric when part of it is below the fabric
//     (moving with the mandrel), otherwise it falls to the table (z_w = 0);
//  3. the stitch tracker (stitch_model.hpp) follows the needle through the fabric; at each
//     entry the fabric's slack is drawn (N(0, fabric_slack)), at each pass-through whether
//     the thread entangles (probability entanglement_rate, its own random stream);
//  4. the thread (thread_model.hpp) follows the swage; its tension loads the mandrel;
//  5. the needle against the mandrel: the first step at which any of its arc samples lies
//     in the mandrel's wall outside every slot's hole (FabricModel::inWall; the needle
//     driven through the graft into the mandrel, whatever the motion) is event NeedleInWall,
//     and an attempt in which one happened fails (needle handling).
// Deterministic: the same cell, noise, truth, options, seed and command sequence give
// bitwise the same trajectories.
#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cell/cell_config.hpp"
#include "cell/force_sensor.hpp"
#include "cell/needle_driver.hpp"
#include "design/mandrel.hpp"
#include "sim/fabric_model.hpp"
#include "sim/sim_arm.hpp"
#include "sim/sim_noise.hpp"
#include "sim/stitch_model.hpp"
#include "sim/thread_model.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::sim {

struct SimOptions {
  double step = 0.001;                 // s
  SimArmOptions arm;                   // repeatability fields are taken from SimNoise
  double jaw_time = 0.25;              // s for a full stroke
  double capture_tolerance = std::numeric_limits<double>::quiet_NaN();  // m; NaN: half opening
  vision::NeedleModel needle;
  vision::JawModel jaws;
  vision::NeedleOffset initial_offset;  // the needle in driver A at the start
  ThreadOptions thread;
  double driver_timeout = 0.1;          // s a call that times out blocks the caller
  // Per arm (A, B, C) the initial joint angles; empty = the cell file's q_home.
  std::array<Eigen::VectorXd, 3> q_initial;
};

// A fault window [from, until) on the simulation clock.
struct FaultWindow {
  double from = std::numeric_limits<double>::infinity();
  double until = std::numeric_limits<double>::infinity();
  bool active(double t) const { return t >= from && t < until; }
};

// Faults injected for tests: during a window the device does not answer (its calls block
// for driver_timeout and return Timeout; an arm keeps its last set-point); the next
// refuse_commands commands of an arm are refused; a force spike adds `spike_force` (in f)
// to the readings during its window; camera windows are for the camera driver.
struct SimFaults {
  std::array<FaultWindow, 3> arm_unresponsive;
  std::array<int, 3> arm_refuse_commands{0, 0, 0};
  std::array<FaultWindow, 2> needle_driver_unresponsive;
  FaultWindow force_unresponsive;
  FaultWindow force_spike;
  Eigen::Vector3d spike_force = Eigen::Vector3d(0, 0, 50);  // N, in f
  FaultWindow camera_dropout;          // frames exposed in it never arrive
  struct Occlusion {
    std::vector<int> marker_ids;
    FaultWindow window;
  };
  std::vector<Occlusion> occlusions;    // markers hidden (e.g. by the thread or a hand)
};

struct SimEvent {
  enum Kind { Capture, Settle, ClosedEmpty, Release, HandoverMissedDropped, HandoverMissedInFabric,
              Entry, Exit, Through, Tight, NeedleInWall };
  double t = 0;
  Kind kind = Capture;
  int driver = -1;  // 0 = A, 1 = B (needle events)
  int slot = -1;    // stitch events
  vision::NeedleOffset slip;  // Capture: the slip drawn; Settle: the slip applied
};
const char* toString(SimEvent::Kind kind);

// Held by a driver; in the fabric (released there, moving with the mandrel); free (fallen
// to the table, or placed at a fixed world pose).
enum class NeedlePlace { Held, InFabric, Free };

class SimWorld {
 public:
  // Throws std::invalid_argument for an initial configuration outside the limits.
  SimWorld(const cell::CellConfig& cell, const SimNoise& noise,
           const design::DesignTruth& truth, unsigned seed, const SimOptions& options = {});
  SimWorld(const SimWorld&) = delete;  // the tracker and observers refer to this world
  SimWorld& operator=(const SimWorld&) = delete;

  // --- time ---
  double time() const { return static_cast<double>(steps_) * options_.step; }
  long steps() const { return steps_; }
  void step();
  void advanceTo(double t);  // steps until time() >= t (nothing when t <= time())
  // Called after every step (e.g. the camera latching exposures).
  void addObserver(std::function<void(const SimWorld&)> observer);

  // --- what the drivers command and read ---
  SimArm& arm(int i) { return arms_.at(i); }
  const SimArm& arm(int i) const { return arms_.at(i); }
  void closeJaw(int driver);
  void openJaw(int driver);
  cell::JawState jawState(int driver) const;
  double jawOpening(int driver) const { return jaws_.at(driver).opening; }  // m
  // The tared force-sensor reading (without noise), in f: the thread's pull on the mandrel.
  cell::Wrench sensorWrench() const;
  SimFaults& faults() { return faults_; }
  const SimFaults& faults() const { return faults_; }
  std::mt19937_64& sensorRng() { return rng_sensor_; }
  std::mt19937_64& cameraRng() { return rng_camera_; }

  // --- ground truth (scoring, rendering, tests) ---
  const cell::CellConfig& cell() const { return cell_; }
  const SimNoise& noise() const { return noise_; }
  const SimOptions& options() const { return options_; }
  const geom::Pose& T_w_base_true(int arm) const { return T_w_r_true_.at(arm); }
  const geom::Pose& T_w_ee(int arm) const { return T_w_ee_.at(arm); }  // true flange
  geom::Pose T_w_m() const { return T_w_ee_[2] * cell_.T_ee_m; }
  geom::Pose T_w_d(int driver) const { return T_w_ee_.at(driver) * cell_.needle_drivers.at(driver).T_ee_d; }
  const geom::Pose& T_w_n() const { return T_w_n_; }
  NeedlePlace needlePlace() const { return place_; }
  int needleHolder() const { return holder_; }         // -1 when not held
  bool holds(int driver) const { return holds_.at(driver); }
  geom::Pose T_d_n(int driver) const;                   // the grip of a holding driver
  const FabricModel& fabric() const { return fabric_; }
  const StitchTracker& stitches() const { return tracker_; }
  const ThreadModel& thread() const { return thread_; }
  const std::vector<SimEvent>& events() const { return events_; }

  // The score of a stitch attempt made in [t_begin, t_end]: its last puncture and whether
  // a handover was missed in the window (stitch_model.hpp's scoring).
  StitchScore scoreAttempt(double t_begin, double t_end) const;

  // --- scenario set-up and tests (ground-truth manipulation, not for the executor) ---
  // Takes the needle from every driver (their jaws stay as they are) and puts it free at
  // T_w_n, or in the fabric at T_m_n (moving with the mandrel; the stitch tracker sees it
  // at the next step).
  void placeNeedleFree(const geom::Pose& T_w_n);
  void placeNeedleOnMandrel(const geom::Pose& T_m_n);

 private:
  struct Jaw {
    double opening = 0;
    bool closing = false;
    bool decided = false;  // a closing jaw reached the wire: captured or not
  };
  void stepJaw(int i, double dt);
  bool tryCapture(int i);
  void release(int i);
  geom::Pose seatedGrip(int i) const;  // T_d_n centred, laid flat and slipped (pending_slip_)
  void seat(int i);                    // jaws i's grip becomes seatedGrip(i)
  void settleIfFree();
  void updateNeedlePose();

  cell::CellConfig cell_;
  SimNoise noise_;
  SimOptions options_;
  long steps_ = 0;
  std::mt19937_64 rng_slip_, rng_slack_, rng_entangle_, rng_sensor_, rng_camera_;
  std::vector<SimArm> arms_;
  std::array<geom::Pose, 3> T_w_r_true_, T_w_ee_;
  std::array<Jaw, 2> jaws_;
  double capture_tolerance_ = 0;
  // Needle.
  NeedlePlace place_ = NeedlePlace::Held;
  int holder_ = 0;
  std::array<bool, 2> holds_{true, false};
  std::array<geom::Pose, 2> T_d_n_;
  std::array<bool, 2> settle_pending_{false, false};  // captured, not yet seated
  std::array<vision::NeedleOffset, 2> pending_slip_;
  geom::Pose T_m_n_pinned_ = geom::Pose::Identity();
  geom::Pose T_w_n_ = geom::Pose::Identity();
  FabricModel fabric_;
  std::vector<Eigen::Vector3d> wall_probe_;  // the needle's arc samples (n), checked against the wall
  bool needle_in_wall_ = false;
  StitchTracker tracker_;
  ThreadModel thread_;
  SimFaults faults_;
  std::vector<SimEvent> events_;
  std::vector<std::function<void(const SimWorld&)>> observers_;
};

// The registration error of one arm: rotation by exactly `rotation` rad about a uniformly
// random axis, translation of exactly `position` m in a uniformly random direction.
geom::Pose drawRegistrationError(double position, double rotation, std::mt19937_64& rng);
// A uniformly random slip within +-translation along x_d and +-rotation about each axis.
vision::NeedleOffset drawSlip(double translation, double rotation, std::mt19937_64& rng);
// Independent generator streams from one seed (splitmix64 of seed and stream).
std::uint64_t streamSeed(unsigned seed, std::uint64_t stream);

}  // namespace stentsew::sim
