#pragma once
// The suture thread from its anchor on the graft to the needle's swage, in the mandrel
// frame m (m, N). The thread is inextensible up to an elastic stretch (axial stiffness EA)
// and runs in straight segments between the points where it is held by the fabric:
//   anchor -> [entry_k -> exit_k of the stitch being made, once the needle is through] -> swage.
// It has `free_length` of thread between the anchor and the swage (the slack a sewer
// leaves; renewed after each stitch is locked), so its tension is
//   T = EA * max(0, path - L) / L,  path = the polyline's length,
// with L = free_length, or, when the thread entangles in the stitch (a knot forms as the
// needle pulls it through), L = path_at_through + entangled_fraction * (free_length -
// path_at_through): the knot stops the thread before the loop closes on the wire.
// Stitch states: a stitch is tight when T reached tight_tension without entanglement; once
// T reached tight_tension (tight or knotted) and fell back below release_tension (the pull
// ended), it is locked: its exit becomes the new anchor. The first stitch's entry is the
// initial anchor (the thread's knotted tail), so before the first stitch there is no
// tension. The force on the mandrel is T along the thread's last segment, applied at the
// last held point (the stitch's exit or the anchor), towards the swage.
#include <Eigen/Core>
#include <optional>

namespace stentsew::sim {

struct ThreadOptions {
  double free_length = 0.08;       // m
  double stiffness = 200.0;        // N, EA (a braided polyester 4-0 suture)
  double tight_tension = 0.5;      // N
  double release_tension = 0.05;   // N
  double entangled_fraction = 0.5;
};

class ThreadModel {
 public:
  explicit ThreadModel(const ThreadOptions& options = {}) : options_(options) {}

  // The needle has come through a stitch (StitchTracker's Through event).
  void stitchThrough(const Eigen::Vector3d& entry_m, const Eigen::Vector3d& exit_m,
                     const Eigen::Vector3d& swage_m, bool entangled);
  // Updates the tension for the swage's position; returns true when the pending stitch
  // became tight in this update.
  bool update(const Eigen::Vector3d& swage_m);

  double tension() const { return tension_; }     // N
  double pathLength() const { return path_; }     // m
  bool pending() const { return pending_.has_value(); }  // a stitch not yet locked
  // The force the thread applies to the mandrel, in m, and where (only when tension > 0).
  Eigen::Vector3d force_m() const { return force_; }
  Eigen::Vector3d contact_m() const { return contact_; }
  const std::optional<Eigen::Vector3d>& anchor() const { return anchor_; }
  const ThreadOptions& options() const { return options_; }

 private:
  struct Pending {
    Eigen::Vector3d entry, exit;
    double length = 0;  // L for this stitch
    bool entangled = false;
    bool reached = false;  // T reached tight_tension
  };
  ThreadOptions options_;
  std::optional<Eigen::Vector3d> anchor_;
  std::optional<Pending> pending_;
  double tension_ = 0, path_ = 0;
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero(), contact_ = Eigen::Vector3d::Zero();
};

}  // namespace stentsew::sim
