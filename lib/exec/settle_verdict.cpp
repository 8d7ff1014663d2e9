#include "exec/settle_verdict.hpp"

namespace stentsew::exec {

SettleVerdict settleVerdict(const SettleState& s, const SettleTolerance& tol) {
  const auto within = [&](const geom::PoseError& e, double f) {
    return e.translation <= f * tol.position && e.rotation <= f * tol.rotation;
  };
  if (within(s.seen, 1.0)) return SettleVerdict::Converged;
  if (!s.timed_out) return SettleVerdict::Waiting;
  if (tol.soft_factor > 0 && within(s.seen, tol.soft_factor)) return SettleVerdict::CarriedOn;
  if (s.correction_samples >= tol.min_samples && s.rejected_in_a_row >= tol.settle_frames &&
      within(s.kinematic, 1.0))
    return SettleVerdict::ByKinematics;
  if (s.correction_samples >= tol.min_samples && within(s.fused, tol.soft_factor > 0 ? tol.soft_factor : 1.0))
    return SettleVerdict::ByFusion;
  return SettleVerdict::NotConverged;
}

}  // namespace stentsew::exec
