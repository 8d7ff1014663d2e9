#include "sim/sim_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "geom/so3.hpp"
#include "robot/kinematics.hpp"

namespace stentsew::sim {

const char* toString(SimEvent::Kind kind) {
  switch (kind) {
    case SimEvent::Capture: return "capture";
    case SimEvent::Settle: return "settle";
    case SimEvent::ClosedEmpty: return "closed empty";
    case SimEvent::Release: return "release";
    case SimEvent::HandoverMissedDropped: return "handover missed (needle dropped)";
    case SimEvent::HandoverMissedInFabric: return "handover missed (needle left in fabric)";
    case SimEvent::Entry: return "entry";
    case SimEvent::Exit: return "exit";
    case SimEvent::Through: return "through";
    case SimEvent::Tight: return "tight";
    case SimEvent::NeedleInWall: return "needle in the mandrel's wall";
  }
  return "unknown";
}

std::uint64_t streamSeed(unsigned seed, std::uint64_t stream) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) ^ (stream * 0x9E3779B97F4A7C15ull);
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {

Eigen::Vector3d randomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  } while (v.norm() < 1e-9);
  return v.normalized();
}

enum Stream : std::uint64_t { kRegistration = 1, kRepeatability = 2, kSlip = 5, kSlack = 6,
                              kEntangle = 7, kSensor = 8, kCamera = 9 };

}  // namespace

geom::Pose drawRegistrationError(double position, double rotation, std::mt19937_64& rng) {
  const Eigen::Vector3d axis = randomUnitVector(rng);
  const Eigen::Vector3d dir = randomUnitVector(rng);
  return geom::makePose(geom::expSO3(rotation * axis), position * dir);
}

vision::NeedleOffset drawSlip(double translation, double rotation, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  vision::NeedleOffset o;
  o.tx = translation * u(rng);
  o.rx = rotation * u(rng);
  o.ry = rotation * u(rng);
  o.rz = rotation * u(rng);
  return o;
}

SimWorld::SimWorld(const cell::CellConfig& cell, const SimNoise& noise,
                   const design::DesignTruth& truth, unsigned seed, const SimOptions& options)
    : cell_(cell),
      noise_(noise),
      options_(options),
      rng_slip_(streamSeed(seed, kSlip)),
      rng_slack_(streamSeed(seed, kSlack)),
      rng_entangle_(streamSeed(seed, kEntangle)),
      rng_sensor_(streamSeed(seed, kSensor)),
      rng_camera_(streamSeed(seed, kCamera)),
      fabric_(truth),
      wall_probe_(options.needle.arcPoints(25)),
      tracker_(fabric_, options.needle),
      thread_(options.thread) {
  if (!(options_.step > 0)) throw std::invalid_argument("SimWorld: step must be > 0");
  std::mt19937_64 rng_registration(streamSeed(seed, kRegistration));
  SimArmOptions arm_options = options_.arm;
  arm_options.repeatability = noise_.arm_repeatability;
  arm_options.correlation_time = noise_.arm_correlation_time;
  for (int i = 0; i < 3; ++i) {
    const cell::Arm& a = cell_.arms[i];
    T_w_r_true_[i] = a.T_w_base * drawRegistrationError(noise_.registration_position,
                                                        noise_.registration_rotation,
                                                        rng_registration);
    const Eigen::VectorXd q0 = options_.q_initial[i].size() ? options_.q_initial[i] : a.q_home;
    arms_.emplace_back(a.model, q0, arm_options, streamSeed(seed, kRepeatability + 16 * i));
    T_w_ee_[i] = T_w_r_true_[i] * arms_[i].T_r_ee_true();
  }
  capture_tolerance_ = std::isnan(options_.capture_tolerance)
                           ? cell_.needle_drivers[0].max_opening / 2
                           : options_.capture_tolerance;
  // Driver A holds the needle, driver B is open.
  jaws_[0].opening = options_.needle.wire_diameter;
  jaws_[0].closing = true;
  jaws_[0].decided = true;
  jaws_[1].opening = cell_.needle_drivers[1].max_opening;
  T_d_n_[0] = vision::T_d_n(options_.needle, options_.initial_offset);
  T_d_n_[1] = geom::Pose::Identity();
  updateNeedlePose();
}

void SimWorld::addObserver(std::function<void(const SimWorld&)> observer) {
  observers_.push_back(std::move(observer));
}

void SimWorld::advanceTo(double t) {
  while (time() < t - 1e-12) step();
}

void SimWorld::step() {
  const double dt = options_.step;
  ++steps_;
  for (int i = 0; i < 3; ++i) {
    arms_[i].step(dt);
    T_w_ee_[i] = T_w_r_true_[i] * arms_[i].T_r_ee_true();
  }
  updateNeedlePose();
  for (int i = 0; i < 2; ++i) stepJaw(i, dt);
  updateNeedlePose();

  const geom::Pose T_m_w = T_w_m().inverse();
  const StitchTracker::Event e = tracker_.update(time(), T_m_w * T_w_n_);
  const Eigen::Vector3d swage_m = T_m_w * (T_w_n_ * options_.needle.swage());
  if (e != StitchTracker::Event::None) {
    StitchRecord& r = tracker_.records().back();
    SimEvent ev;
    ev.t = time();
    ev.slot = r.slot;
    if (e == StitchTracker::Event::Entry) {
      ev.kind = SimEvent::Entry;
      std::normal_distribution<double> slack(0.0, 1.0);
      r.slack = noise_.fabric_slack * slack(rng_slack_);
    } else if (e == StitchTracker::Event::Exit) {
      ev.kind = SimEvent::Exit;
    } else {
      ev.kind = SimEvent::Through;
      std::uniform_real_distribution<double> u(0.0, 1.0);
      r.entangled = u(rng_entangle_) < noise_.entanglement_rate;
      thread_.stitchThrough(r.entry_m, r.exit_m, swage_m, r.entangled);
    }
    events_.push_back(ev);
  }
  if (thread_.update(swage_m) && !tracker_.records().empty()) {
    StitchRecord& r = tracker_.records().back();
    r.tightened = true;
    r.t_tight = time();
    SimEvent ev;
    ev.t = time();
    ev.kind = SimEvent::Tight;
    ev.slot = r.slot;
    events_.push_back(ev);
  }
  // The needle against the mandrel's wall (an episode's first step is the event).
  bool in_wall = false;
  for (const Eigen::Vector3d& p : wall_probe_) in_wall = in_wall || fabric_.inWall(T_m_w * (T_w_n_ * p));
  if (in_wall && !needle_in_wall_) {
    SimEvent ev;
    ev.t = time();
    ev.kind = SimEvent::NeedleInWall;
    ev.driver = holds(0) ? 0 : holds(1) ? 1 : -1;
    const Eigen::Vector3d tip_m = T_m_w * (T_w_n_ * options_.needle.tip());
    ev.slot = fabric_.slots().empty() ? -1 : fabric_.slots()[fabric_.nearestSlot(tip_m)].id;
    events_.push_back(ev);
  }
  needle_in_wall_ = in_wall;
  settleIfFree();
  for (const auto& o : observers_) o(*this);
}

void SimWorld::closeJaw(int i) {
  Jaw& j = jaws_.at(i);
  if (j.closing) return;
  j.closing = true;
  j.decided = false;
}

void SimWorld::openJaw(int i) {
  Jaw& j = jaws_.at(i);
  if (!j.closing) return;
  j.closing = false;
  if (holds_[i]) release(i);
}

cell::JawState SimWorld::jawState(int i) const {
  const Jaw& j = jaws_.at(i);
  const double max_opening = cell_.needle_drivers.at(i).max_opening;
  if (j.closing) {
    const double stop = holds_[i] ? options_.needle.wire_diameter : 0.0;
    return j.opening <= stop + 1e-12 ? cell::JawState::Closed : cell::JawState::Closing;
  }
  return j.opening >= max_opening - 1e-12 ? cell::JawState::Open : cell::JawState::Opening;
}

void SimWorld::stepJaw(int i, double dt) {
  Jaw& j = jaws_[i];
  const double max_opening = cell_.needle_drivers[i].max_opening;
  const double rate = max_opening / options_.jaw_time;
  if (!j.closing) {
    j.opening = std::min(max_opening, j.opening + rate * dt);
    return;
  }
  const double wire = options_.needle.wire_diameter;
  if (holds_[i]) return;  // clamped on the wire
  const double next = std::max(0.0, j.opening - rate * dt);
  if (!j.decided && next <= wire) {
    j.decided = true;
    if (tryCapture(i)) {
      j.opening = wire;
      return;
    }
    SimEvent ev;
    ev.t = time();
    ev.kind = SimEvent::ClosedEmpty;
    ev.driver = i;
    events_.push_back(ev);
  }
  j.opening = next;
}

bool SimWorld::tryCapture(int i) {
  const geom::Pose T_dn = T_w_d(i).inverse() * T_w_n_;
  const vision::JawModel& jm = options_.jaws;
  // Captured when the wire's point nearest to the jaws' axis lies between the jaw faces
  // (|y| <= tolerance) and across them (|z| <= width / 2).
  const std::optional<vision::JawClosure> c = vision::closeJaws(options_.needle, jm, T_dn);
  if (!c || std::abs(c->p_d.y()) > capture_tolerance_ || std::abs(c->p_d.z()) > jm.jaw_width / 2) return false;
  const vision::NeedleOffset slip =
      drawSlip(noise_.slip_translation, noise_.slip_rotation, rng_slip_);
  const int other = 1 - i;
  holds_[i] = true;
  SimEvent ev;
  ev.t = time();
  ev.kind = SimEvent::Capture;
  ev.driver = i;
  ev.slip = slip;
  events_.push_back(ev);
  // The jaws grip the needle where it is; held elsewhere too (the other driver, the
  // fabric), it settles into them only once they alone hold it (settleIfFree).
  T_d_n_[i] = T_dn;
  pending_slip_[i] = slip;
  holder_ = i;
  place_ = NeedlePlace::Held;
  settle_pending_[i] = !(noise_.slip_at_capture || (!holds_[other] && !tracker_.inFabric()));
  if (!settle_pending_[i]) seat(i);
  return true;
}

geom::Pose SimWorld::seatedGrip(int i) const {
  const std::optional<vision::JawClosure> c =
      vision::closeJaws(options_.needle, options_.jaws, T_d_n_[i]);
  const geom::Pose seated = c ? c->T_d_n_seated : T_d_n_[i];
  return vision::offsetPose(pending_slip_[i]) * seated;
}

void SimWorld::seat(int i) {
  T_d_n_[i] = seatedGrip(i);
  updateNeedlePose();
}

void SimWorld::settleIfFree() {
  if (holder_ < 0 || !settle_pending_[holder_] || holds_[1 - holder_] || tracker_.inFabric())
    return;
  const int i = holder_;
  // The surface blocks the seating: a needle whose tail has just left the fabric waits
  // until the seated needle clears it too, by the wire's diameter (the seating moves it
  // up to ~1 mm; a tail seated onto the surface dipped back under it at the next step).
  const geom::Pose T_m_n = T_w_m().inverse() * T_w_d(i) * seatedGrip(i);
  for (const Eigen::Vector3d& p : wall_probe_)
    if (fabric_.height(T_m_n * p) < options_.needle.wire_diameter) return;
  settle_pending_[i] = false;
  seat(i);
  SimEvent ev;
  ev.t = time();
  ev.kind = SimEvent::Settle;
  ev.driver = i;
  ev.slip = pending_slip_[i];
  events_.push_back(ev);
}

void SimWorld::release(int i) {
  holds_[i] = false;
  settle_pending_[i] = false;
  SimEvent ev;
  ev.t = time();
  ev.driver = i;
  ev.kind = SimEvent::Release;
  events_.push_back(ev);
  const int other = 1 - i;
  if (holds_[other]) {
    if (holder_ == i) {
      T_d_n_[other] = T_w_d(other).inverse() * T_w_n_;
      holder_ = other;
    }
    return;
  }
  holder_ = -1;
  if (tracker_.inFabric()) {
    place_ = NeedlePlace::InFabric;
    T_m_n_pinned_ = T_w_m().inverse() * T_w_n_;
    ev.kind = SimEvent::HandoverMissedInFabric;
  } else {
    place_ = NeedlePlace::Free;
    T_w_n_.translation().z() = 0;  // on the table
    ev.kind = SimEvent::HandoverMissedDropped;
  }
  events_.push_back(ev);
}

void SimWorld::updateNeedlePose() {
  if (place_ == NeedlePlace::Held && holder_ >= 0)
    T_w_n_ = T_w_d(holder_) * T_d_n_[holder_];
  else if (place_ == NeedlePlace::InFabric)
    T_w_n_ = T_w_m() * T_m_n_pinned_;
}

void SimWorld::placeNeedleFree(const geom::Pose& T_w_n) {
  holds_ = {false, false};
  settle_pending_ = {false, false};
  holder_ = -1;
  place_ = NeedlePlace::Free;
  T_w_n_ = T_w_n;
}

void SimWorld::placeNeedleOnMandrel(const geom::Pose& T_m_n) {
  holds_ = {false, false};
  settle_pending_ = {false, false};
  holder_ = -1;
  place_ = NeedlePlace::InFabric;
  T_m_n_pinned_ = T_m_n;
  updateNeedlePose();
}

geom::Pose SimWorld::T_d_n(int driver) const {
  if (!holds_.at(driver)) throw std::logic_error("SimWorld::T_d_n: the driver does not hold the needle");
  if (driver == holder_) return T_d_n_[driver];
  return T_w_d(driver).inverse() * T_w_n_;
}

cell::Wrench SimWorld::sensorWrench() const {
  cell::Wrench w;
  w.t = time();
  if (thread_.tension() <= 0) return w;
  const geom::Pose T_w_f = T_w_ee_[2] * cell_.force_sensor.T_ee_f;
  const geom::Pose T_f_m = T_w_f.inverse() * T_w_m();
  w.force = T_f_m.linear() * thread_.force_m();
  w.torque = (T_f_m * thread_.contact_m()).cross(w.force);
  return w;
}

StitchScore SimWorld::scoreAttempt(double t_begin, double t_end) const {
  std::vector<const StitchRecord*> in_attempt;
  for (const auto& r : tracker_.records())
    if (r.t_entry >= t_begin && r.t_entry <= t_end) in_attempt.push_back(&r);
  bool missed = false;
  for (const auto& e : events_)
    if (e.t >= t_begin && e.t <= t_end &&
        (e.kind == SimEvent::HandoverMissedDropped || e.kind == SimEvent::HandoverMissedInFabric))
      missed = true;
  // A stitch pierced in a slot is the attempt's, before a poke elsewhere in the window (the
  // needle swung into the graft on the way back); that poke fails the attempt by its event.
  std::vector<const StitchRecord*> in_slot;
  for (const StitchRecord* r : in_attempt)
    if (r->entry_in_slot) in_slot.push_back(r);
  StitchScore s = scoreStitch(scoredRecord(in_slot.empty() ? in_attempt : in_slot),
                              static_cast<int>(in_attempt.size()), missed);
  if (missed) return s;
  for (const auto& e : events_)
    if (e.t >= t_begin && e.t <= t_end && e.kind == SimEvent::NeedleInWall) {
      s.success = false;
      s.cause = FailureCause::NeedleHandling;
      char detail[128];
      std::snprintf(detail, sizeof detail, "the needle went into the mandrel's wall outside the slots (t = %.2f s, near slot %d)",
                    e.t, e.slot);
      s.detail = detail;
      break;
    }
  return s;
}

}  // namespace stentsew::sim
