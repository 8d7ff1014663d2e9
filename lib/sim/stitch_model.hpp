#pragma once
// Stitches as the simulator sees them (ground truth, for scoring only): the needle's tip is
// tracked against the fabric (fabric_model.hpp) in the mandrel frame m, every world step.
//
//  - entry: the tip passes below the fabric (height > 0 -> < 0); the point is interpolated
//    linearly in height between the two steps. The stitch belongs to the slot whose hole
//    contains the entry point, else to the nearest slot (and then misses the slot).
//  - while any part of the needle is below the fabric: every arc sample below the fabric
//    must lie in the slot's hole (inside the wall elsewhere = the needle would hit the
//    mandrel: misses_slot); the needle's arc (a polyline of samples) must keep
//    wire_radius + needle_radius from the slot's wire centreline (else touches).
//  - exit: the tip comes back above the fabric; through: the whole needle is above it (the
//    thread now runs through the stitch).
//  - size = the entry-exit distance along the fabric + the fabric's slack (drawn per stitch
//    by the world from the noise model); straddles = entry and exit on opposite sides of
//    the wire.
// Scoring (the paper's Section IV failure causes, first that applies):
//  1. needle handling: a handover missed (the needle released by its only holder), the
//     needle driven into the mandrel (misses_slot; at any time of the attempt, its moves
//     between the stitches included: SimWorld's NeedleInWall), or the needle left in the
//     fabric;
//  2. stitch-stent missing: no puncture, or entry and exit on the same side of the wire;
//  3. needle-stent touching: the needle came within touching distance of the wire;
//  4. needle-thread entangling: the thread entangled in the stitch.
#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "geom/pose.hpp"
#include "sim/fabric_model.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::sim {

struct StitchRecord {
  int slot = -1;  // slot id
  double t_entry = std::numeric_limits<double>::quiet_NaN();
  double t_exit = std::numeric_limits<double>::quiet_NaN();
  double t_through = std::numeric_limits<double>::quiet_NaN();
  double t_tight = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d entry_m = Eigen::Vector3d::Zero(), exit_m = Eigen::Vector3d::Zero();
  bool exited = false, through = false;
  // The tip came back out through its own entry hole (within a wire diameter of it): no
  // stitch, unless the tip goes in again there (the record then continues).
  bool withdrawn = false;
  // The tip went back under the fabric after an exit while the needle was still through it
  // (each time): the record goes on, entry kept, exit the last one.
  int rebites = 0;
  bool entry_in_slot = false;
  bool misses_slot = false;
  bool touches = false;
  double wire_clearance = std::numeric_limits<double>::infinity();  // m, min over the stitch
  bool straddles = false;
  double geometric_size = 0;  // m, along the fabric
  double slack = 0;           // m, the fabric's contribution
  double size = 0;            // m, geometric_size + slack
  bool entangled = false;
  bool tightened = false;     // the thread was pulled tight around the wire
};

enum class FailureCause { None, NeedleHandling, StitchStentMissing, NeedleStentTouching,
                          NeedleThreadEntangling };
const char* toString(FailureCause cause);  // "none", "needle handling", ...

struct StitchScore {
  bool success = false;
  FailureCause cause = FailureCause::None;
  std::string detail;      // one line: what happened
  bool punctured = false;  // a stitch record exists
  bool handover_missed = false;
  int punctures = 0;       // stitch records in the attempt
  StitchRecord stitch;     // the attempt's scored stitch (scoredRecord; default when none)
};

// The record an attempt is scored by, of its records in order: the last one not withdrawn
// through its entry (a later poke in and out of the fabric, as the puncture task's
// withdrawal along P1 reversed makes near the entry, does not undo a stitch), else the last
// one; nullptr when there is none.
const StitchRecord* scoredRecord(const std::vector<const StitchRecord*>& records);

// The score of an attempt from its scored stitch record (nullptr: no puncture) and whether a
// handover was missed in it.
StitchScore scoreStitch(const StitchRecord* scored, int punctures, bool handover_missed);

// Where a tip path (points in a frame s, placed on the mandrel by T_m_s) first passes below
// the fabric (height > 0 -> <= 0, interpolated linearly in height as StitchTracker's entry
// is), in frame s; nullopt when it never does. The fabric curves away from a slot frame's
// x-y plane (on design A's 22 mm radius by 0.1 mm 2 mm round from the slot's centre), so a
// reference's intended entry is this point, not where its path crosses z_s = 0.
std::optional<Eigen::Vector3d> pathEntry(const FabricModel& fabric, const geom::Pose& T_m_s,
                                         const std::vector<Eigen::Vector3d>& path_s);

class StitchTracker {
 public:
  enum class Event { None, Entry, Exit, Through };
  // `samples` >= 2 points along the needle's arc.
  StitchTracker(const FabricModel& fabric, const vision::NeedleModel& needle, int samples = 25);

  // The needle's pose in m at time t.
  Event update(double t, const geom::Pose& T_m_n);
  // Part of the needle is below the fabric.
  bool inFabric() const { return in_fabric_; }
  bool active() const { return state_ != State::Clear; }
  std::vector<StitchRecord>& records() { return records_; }
  const std::vector<StitchRecord>& records() const { return records_; }

 private:
  enum class State { Clear, TipIn, TipOut };
  void checkBody(StitchRecord& r, const std::vector<Eigen::Vector3d>& pts,
                 const std::vector<double>& heights);

  const FabricModel* fabric_;
  vision::NeedleModel needle_;
  std::vector<Eigen::Vector3d> samples_n_;
  State state_ = State::Clear;
  bool in_fabric_ = false;
  bool have_prev_ = false;
  Eigen::Vector3d prev_tip_ = Eigen::Vector3d::Zero();
  double prev_height_ = 0;
  std::vector<StitchRecord> records_;
};

}  // namespace stentsew::sim
