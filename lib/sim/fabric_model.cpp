#include "sim/fabric_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace stentsew::sim {

double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double eps = 1e-18;
  double s = 0, t = 0;
  if (a <= eps && e <= eps) return r.norm();
  if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).norm();
}

FabricModel::FabricModel(const design::DesignTruth& truth, double wire_window) {
  const auto& m = truth.mandrel;
  if (m.profile.size() < 2) throw std::invalid_argument("FabricModel: profile needs 2 points");
  length_ = m.length;
  wall_ = m.wall;
  for (const auto& p : m.profile) {
    profile_z_.push_back(p.z);
    profile_r_.push_back(p.diameter / 2);
  }
  for (const auto& ts : truth.slots) {
    SlotSite s;
    s.id = ts.id;
    s.ring = ts.ring;
    s.T_m_s = ts.T_m_s;
    s.size = ts.size;
    if (ts.ring >= 0 && ts.ring < static_cast<int>(truth.rings.size())) {
      const auto& ring = truth.rings[ts.ring];
      s.wire_radius = ring.spec.wire_diameter / 2;
      const auto& w = ring.wire_m;
      const Eigen::Vector3d c = ts.T_m_s.translation();
      // The window's points in polyline order (the polyline is closed around the axis),
      // thinned to segments of >= 0.25 mm, its last point kept.
      const int n = static_cast<int>(w.size());
      const auto inside = [&](int k) { return (w[((k % n) + n) % n] - c).norm() <= wire_window; };
      int start = -1;
      for (int k = 0; k < n && start < 0; ++k)
        if (inside(k) && !inside(k - 1)) start = k;
      if (start >= 0) {
        int last = start;
        for (int j = 0; j < n && inside(start + j); ++j) {
          last = (start + j) % n;
          if (s.wire.empty() || (w[last] - s.wire.back()).norm() >= 0.00025) s.wire.push_back(w[last]);
        }
        if ((s.wire.back() - w[last]).norm() > 0) s.wire.push_back(w[last]);
        // The wire lies on the fabric: centreline at R(z) + wire radius.
        for (Eigen::Vector3d& p : s.wire) {
          const double r = std::hypot(p.x(), p.y());
          const double scale = (radius(p.z()) + s.wire_radius) / r;
          p.x() *= scale;
          p.y() *= scale;
        }
      }
    }
    slots_.push_back(std::move(s));
  }
}

double FabricModel::radius(double z) const {
  z = std::clamp(z, profile_z_.front(), profile_z_.back());
  const auto it = std::upper_bound(profile_z_.begin(), profile_z_.end(), z);
  const std::size_t k = std::min<std::size_t>(
      std::max<std::ptrdiff_t>(it - profile_z_.begin(), 1), profile_z_.size() - 1);
  const double z0 = profile_z_[k - 1], z1 = profile_z_[k];
  const double s = z1 > z0 ? (z - z0) / (z1 - z0) : 0.0;
  return profile_r_[k - 1] + s * (profile_r_[k] - profile_r_[k - 1]);
}

double FabricModel::height(const Eigen::Vector3d& p) const {
  if (p.z() < 0 || p.z() > length_) return std::numeric_limits<double>::infinity();
  return std::hypot(p.x(), p.y()) - radius(p.z());
}

bool FabricModel::inWall(const Eigen::Vector3d& p) const {
  const double h = height(p);
  if (!(h < 0 && h > -wall_)) return false;
  for (int i = 0; i < static_cast<int>(slots_.size()); ++i)
    if (inSlotHole(i, p)) return false;
  return true;
}

int FabricModel::slotIndex(int id) const {
  for (int i = 0; i < static_cast<int>(slots_.size()); ++i)
    if (slots_[i].id == id) return i;
  return -1;
}

int FabricModel::nearestSlot(const Eigen::Vector3d& p, double* distance) const {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(slots_.size()); ++i) {
    const double d = (slots_[i].T_m_s.translation() - p).norm();
    if (d < best_d) best_d = d, best = i;
  }
  if (distance) *distance = best_d;
  return best;
}

Eigen::Vector2d FabricModel::slotCoordinates(int i, const Eigen::Vector3d& p) const {
  const geom::Pose& T = slots_.at(i).T_m_s;
  const Eigen::Vector3d d = T.linear().transpose() * (p - T.translation());
  return d.head<2>();
}

bool FabricModel::inSlotHole(int i, const Eigen::Vector3d& p) const {
  const Eigen::Vector2d ab = slotCoordinates(i, p);
  const Eigen::Vector2d& size = slots_.at(i).size;
  return std::abs(ab.x()) <= size.x() / 2 && std::abs(ab.y()) <= size.y() / 2;
}

namespace {

// Nearest point of a polyline: segment index and the point.
int nearestSegment(const std::vector<Eigen::Vector3d>& w, const Eigen::Vector3d& p,
                   Eigen::Vector3d* nearest) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < w.size(); ++k) {
    const Eigen::Vector3d d = w[k + 1] - w[k];
    const double s = std::clamp((p - w[k]).dot(d) / std::max(d.squaredNorm(), 1e-30), 0.0, 1.0);
    const Eigen::Vector3d q = w[k] + s * d;
    const double dist = (p - q).norm();
    if (dist < best_d) best_d = dist, best = static_cast<int>(k), *nearest = q;
  }
  return best;
}

}  // namespace

double FabricModel::wireDistance(int i, const Eigen::Vector3d& p) const {
  const auto& w = slots_.at(i).wire;
  Eigen::Vector3d q;
  if (nearestSegment(w, p, &q) < 0) return std::numeric_limits<double>::infinity();
  return (p - q).norm();
}

int FabricModel::wireSide(int i, const Eigen::Vector3d& p) const {
  const auto& w = slots_.at(i).wire;
  Eigen::Vector3d q;
  const int k = nearestSegment(w, p, &q);
  if (k < 0) return 0;
  const Eigen::Vector3d t = (w[k + 1] - w[k]).normalized();
  const Eigen::Vector3d n = Eigen::Vector3d(q.x(), q.y(), 0).normalized();
  return (p - q).dot(n.cross(t)) >= 0 ? 1 : -1;
}

double FabricModel::wireDistance(int i, const std::vector<Eigen::Vector3d>& poly) const {
  const auto& w = slots_.at(i).wire;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a + 1 < poly.size(); ++a)
    for (std::size_t b = 0; b + 1 < w.size(); ++b)
      best = std::min(best, segmentDistance(poly[a], poly[a + 1], w[b], w[b + 1]));
  return best;
}

double FabricModel::surfaceDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const double R = radius((a.z() + b.z()) / 2);
  double dtheta = std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x());
  dtheta = std::remainder(dtheta, 2 * M_PI);
  return std::hypot(R * dtheta, b.z() - a.z());
}

}  // namespace stentsew::sim
