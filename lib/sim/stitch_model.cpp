#include "sim/stitch_model.hpp"

#include <cmath>
#include <stdexcept>

#include <cstdio>

namespace stentsew::sim {
namespace {

template <typename... Args>
std::string format(const char* pattern, Args... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, pattern, args...);
  return buffer;
}

}  // namespace


const char* toString(FailureCause cause) {
  switch (cause) {
    case FailureCause::None: return "none";
    case FailureCause::NeedleHandling: return "needle handling";
    case FailureCause::StitchStentMissing: return "stitch-stent missing";
    case FailureCause::NeedleStentTouching: return "needle-stent touching";
    case FailureCause::NeedleThreadEntangling: return "needle-thread entangling";
  }
  return "unknown";
}

const StitchRecord* scoredRecord(const std::vector<const StitchRecord*>& records) {
  for (auto it = records.rbegin(); it != records.rend(); ++it)
    if (!(*it)->withdrawn) return *it;
  return records.empty() ? nullptr : records.back();
}

StitchScore scoreStitch(const StitchRecord* scored, int punctures, bool handover_missed) {
  StitchScore s;
  s.handover_missed = handover_missed;
  s.punctures = punctures;
  s.punctured = scored != nullptr;
  if (scored) s.stitch = *scored;
  const auto fail = [&](FailureCause c, std::string detail) {
    s.success = false;
    s.cause = c;
    s.detail = std::move(detail);
    return s;
  };
  if (handover_missed) return fail(FailureCause::NeedleHandling, "a handover missed the needle");
  if (!scored) return fail(FailureCause::StitchStentMissing, "the needle never pierced the fabric");
  const StitchRecord& r = *scored;
  if (r.misses_slot)
    return fail(FailureCause::NeedleHandling,
                r.entry_in_slot ? "the needle left the slot under the fabric (hit the mandrel)"
                                : "the needle pierced the fabric outside the slot");
  if (r.withdrawn)
    return fail(FailureCause::StitchStentMissing, "the needle was withdrawn through its entry");
  if (!r.exited) return fail(FailureCause::NeedleHandling, "the needle did not come out");
  if (!r.through) return fail(FailureCause::NeedleHandling, "the needle is still in the fabric");
  if (!r.straddles)
    return fail(FailureCause::StitchStentMissing,
                format("entry and exit on the same side of the wire (%.2f mm stitch)",
                            r.size * 1e3));
  if (r.touches)
    return fail(FailureCause::NeedleStentTouching,
                format("the needle touched the wire (%.3f mm overlap)",
                            -r.wire_clearance * 1e3));
  if (r.entangled) return fail(FailureCause::NeedleThreadEntangling, "the thread entangled");
  s.success = true;
  s.cause = FailureCause::None;
  s.detail = format("stitch of %.2f mm across the wire", r.size * 1e3);
  return s;
}

std::optional<Eigen::Vector3d> pathEntry(const FabricModel& fabric, const geom::Pose& T_m_s,
                                         const std::vector<Eigen::Vector3d>& path_s) {
  for (std::size_t k = 1; k < path_s.size(); ++k) {
    const double ha = fabric.height(T_m_s * path_s[k - 1]), hb = fabric.height(T_m_s * path_s[k]);
    if (std::isfinite(ha) && std::isfinite(hb) && ha > 0 && hb <= 0)
      return path_s[k - 1] + (path_s[k] - path_s[k - 1]) * (ha / (ha - hb));
  }
  return std::nullopt;
}

StitchTracker::StitchTracker(const FabricModel& fabric, const vision::NeedleModel& needle,
                             int samples)
    : fabric_(&fabric), needle_(needle), samples_n_(needle.arcPoints(samples)) {
  if (samples < 2) throw std::invalid_argument("StitchTracker: samples < 2");
}

void StitchTracker::checkBody(StitchRecord& r, const std::vector<Eigen::Vector3d>& pts,
                              const std::vector<double>& heights) {
  const int slot = fabric_->slotIndex(r.slot);
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (heights[k] < 0 && heights[k] > -fabric_->wall() && !fabric_->inSlotHole(slot, pts[k]))
      r.misses_slot = true;
  const SlotSite& site = fabric_->slots()[slot];
  if (site.wire.size() < 2) return;
  const double clearance =
      fabric_->wireDistance(slot, pts) - site.wire_radius - needle_.wire_diameter / 2;
  r.wire_clearance = std::min(r.wire_clearance, clearance);
  if (clearance < 0) r.touches = true;
}

StitchTracker::Event StitchTracker::update(double t, const geom::Pose& T_m_n) {
  const Eigen::Vector3d tip = T_m_n * needle_.tip();
  const double h_tip = fabric_->height(tip);
  Event event = Event::None;
  // The body only matters near the fabric: the tip within a needle diameter of it.
  const bool near = std::isfinite(h_tip) && h_tip < 2 * needle_.radius + 0.002;
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> heights;
  bool any_below = false;
  if (near || state_ != State::Clear) {
    pts.reserve(samples_n_.size());
    for (const auto& p : samples_n_) {
      pts.push_back(T_m_n * p);
      heights.push_back(fabric_->height(pts.back()));
      any_below = any_below || heights.back() < 0;
    }
  }
  in_fabric_ = any_below;
  switch (state_) {
    case State::Clear:
      if (have_prev_ && prev_height_ >= 0 && h_tip < 0 && std::isfinite(prev_height_)) {
        StitchRecord r;
        const double s = prev_height_ / (prev_height_ - h_tip);
        r.entry_m = prev_tip_ + s * (tip - prev_tip_);
        // The tip going in again through the hole it was withdrawn from (a tip that touched
        // the fabric, came back up, then pierced): the same puncture.
        if (!records_.empty() && records_.back().withdrawn &&
            (records_.back().entry_m - r.entry_m).norm() <= needle_.wire_diameter) {
          StitchRecord& back = records_.back();
          back.withdrawn = back.exited = false;
          state_ = State::TipIn;
          checkBody(back, pts, heights);
          break;
        }
        r.t_entry = t;
        int best = -1;
        for (int i = 0; i < static_cast<int>(fabric_->slots().size()) && best < 0; ++i)
          if (fabric_->inSlotHole(i, r.entry_m) &&
              (fabric_->slots()[i].T_m_s.translation() - r.entry_m).norm() < 0.02)
            best = i;
        r.entry_in_slot = best >= 0;
        if (best < 0) best = fabric_->nearestSlot(r.entry_m);
        if (best < 0) break;  // a fabric without slots: nothing to score
        r.slot = fabric_->slots()[best].id;
        r.misses_slot = !r.entry_in_slot;
        records_.push_back(r);
        state_ = State::TipIn;
        event = Event::Entry;
        checkBody(records_.back(), pts, heights);
      }
      break;
    case State::TipIn: {
      StitchRecord& r = records_.back();
      checkBody(r, pts, heights);
      if (h_tip >= 0) {
        const double s = prev_height_ / (prev_height_ - h_tip);
        r.exit_m = prev_tip_ + s * (tip - prev_tip_);
        r.t_exit = t;
        r.exited = true;
        if ((r.exit_m - r.entry_m).norm() <= needle_.wire_diameter) {
          r.withdrawn = true;
          state_ = State::Clear;
          event = Event::Exit;
          break;
        }
        const int slot = fabric_->slotIndex(r.slot);
        r.straddles = fabric_->wireSide(slot, r.entry_m) != fabric_->wireSide(slot, r.exit_m);
        r.geometric_size = fabric_->surfaceDistance(r.entry_m, r.exit_m);
        r.size = r.geometric_size + r.slack;
        state_ = State::TipOut;
        event = Event::Exit;
      }
      break;
    }
    case State::TipOut: {
      StitchRecord& r = records_.back();
      if (any_below) {
        checkBody(r, pts, heights);
        // The tip going back under the fabric while the needle is still through it (it came
        // out early, P1's path being shallow there): the stitch goes on, and its exit is
        // where the tip comes out next.
        if (prev_height_ >= 0 && h_tip < 0) {
          state_ = State::TipIn;
          ++r.rebites;
        }
      } else {
        r.through = true;
        r.t_through = t;
        state_ = State::Clear;
        event = Event::Through;
      }
      break;
    }
  }
  prev_tip_ = tip;
  prev_height_ = h_tip;
  have_prev_ = true;
  return event;
}

}  // namespace stentsew::sim
