#include "exec/executor.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "exec/arm_history.hpp"
#include "exec/hand_eye_correction.hpp"
#include "exec/mandrel_keep_out.hpp"
#include "exec/needle_grip.hpp"
#include "exec/settle_verdict.hpp"
#include "exec/slot_estimate.hpp"
#include "vision/needle_model.hpp"
#include "robot/ik.hpp"
#include "robot/kinematics.hpp"

namespace stentsew::exec {

const char* toString(ExecMode m) {
  switch (m) {
    case ExecMode::Full: return "full";
    case ExecMode::NoNeedleDetection: return "no-needle-detection";
    case ExecMode::Replay: return "replay";
  }
  return "?";
}

std::optional<ExecMode> parseExecMode(const std::string& s) {
  for (ExecMode m : {ExecMode::Full, ExecMode::NoNeedleDetection, ExecMode::Replay})
    if (s == toString(m)) return m;
  return std::nullopt;
}

const char* toString(RunSummary::Status s) {
  switch (s) {
    case RunSummary::Status::Completed: return "completed";
    case RunSummary::Status::Aborted: return "aborted";
    case RunSummary::Status::Interrupted: return "interrupted";
  }
  return "?";
}

namespace {

constexpr double kDeg = 180.0 / M_PI;
constexpr int kA = 0, kB = 1, kC = 2;

// Ends the current attempt from anywhere inside it (local control flow of this file).
struct AttemptFailed {
  ExecFailure failure;
  std::string message;
};
// The needle is nowhere the executor can restore it from.
struct Unrecoverable {
  std::string message;
};
// A's way back to its home after a sewn cycle failed: the stitch is done, the run stops.
struct HomeFailed {
  AttemptFailed cause;
};

Body bodyOf(int arm) { return arm == kC ? Body::Mandrel : arm == kA ? Body::DriverA : Body::DriverB; }
char nameOf(int arm) { return "ABC"[arm]; }

// Where executed time tau falls on the reference's time axis: step k and the fraction s
// towards step k + 1 (clamped to the ends).
std::pair<std::size_t, double> locate(const std::vector<double>& t, double tau) {
  if (tau <= t.front()) return {0, 0.0};
  if (tau >= t.back()) return {t.size() - 1, 0.0};
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), tau) - t.begin()) - 1;
  return {k, (tau - t[k]) / (t[k + 1] - t[k])};
}

// The reference's mean pose at executed time tau (s from the reference's start).
geom::Pose sample(const program::Reference& r, double tau) {
  const auto [k, s] = locate(r.t, tau);
  return s == 0.0 ? r.T_frame_tool[k] : geom::interpolate(r.T_frame_tool[k], r.T_frame_tool[k + 1], s);
}

Eigen::VectorXd sampleJoints(const program::Reference& r, double tau) {
  const auto [k, s] = locate(r.t, tau);
  return s == 0.0 ? r.q_nominal[k] : Eigen::VectorXd((1 - s) * r.q_nominal[k] + s * r.q_nominal[k + 1]);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

struct Executor::Impl {
  const program::Program& prog;
  const cell::CellConfig& cell;
  cell::Drivers& drv;
  ExecOptions opt;
  bool use_vision;
  std::unique_ptr<CellVision> vision;
  std::array<ArmHistory, 3> hist;
  std::array<HandEyeCorrection, 3> corr;
  std::array<geom::Pose, 3> T_ee_body, T_ee_tool;
  std::array<cell::ArmState, 3> state;
  std::array<std::optional<Eigen::VectorXd>, 3> q_cmd;
  std::array<std::optional<geom::Pose>, 3> target;  // the tool's last servoed target (c)
  long last_seq = -1;
  bool vision_paused = false;  // joint-space transits: no frames fetched (nor rendered)
  double vision_resumed = 0;   // s, when servoing last resumed
  const RunCallbacks* cb = nullptr;
  AttemptRecord* rec = nullptr;
  vision::NeedleModel needle;  // the needle the program's grips were learned with
  std::vector<Eigen::Vector3d> needle_probe;  // its arc's samples (n), checked against the mandrel
  bool mandrel_known = false;                  // a delivery has measured the mandrel (slot.T_c_m())
  std::string phase;           // what the attempt is doing (for failure messages)
  // A's grip as expected from its last grasp (P4 seats the needle anew), carried from
  // stitch to stitch; unset: the program's P1 grip.
  std::optional<geom::Pose> grip_A;
  // B's grip since it last closed (P2): the needle as it lay when B closed on it. A needle
  // that A clamps too, or that passes through the fabric, is not dragged into B's jaws
  // (closedGrip): B holds it so through P3, and it seats only once B alone holds it clear
  // of the fabric.
  geom::Pose grip_B = geom::Pose::Identity();
  // The slot as measured (slot_estimate.hpp) and as the primitives use it (the sewing pose
  // in replay).
  SlotEstimate slot;
  geom::Pose T_c_si = geom::Pose::Identity();
  // The mandrel with its adaptor as cylinders in m (mandrel_keep_out.hpp; needleClears,
  // presentationClearance).
  std::vector<geom::Cylinder> mandrel_keep_out;

  Impl(const program::Program& p, const cell::CellConfig& c, cell::Drivers& d, ExecOptions o)
      : prog(p), cell(c), drv(d), opt(std::move(o)), use_vision(opt.mode != ExecMode::Replay) {
    const geom::Pose T_c_w = cell.camera.T_w_c.inverse();
    for (int i = 0; i < 3; ++i)
      corr[i] = HandEyeCorrection(T_c_w * cell.arms[i].T_w_base, opt.correction_min_gain, opt.correction_gate,
                                  i == kC ? 0.0 : opt.driver_rigid_weight);
    T_ee_body[kC] = cell.mandrel_adaptor.T_ee_adaptor;
    T_ee_tool[kC] = cell.T_ee_m;
    slot = SlotEstimate(T_ee_body[kC], T_ee_tool[kC],
                        {opt.slot_gate_position, opt.slot_gate_rotation, opt.slot_rotation_from_encoders,
                         opt.slot_position_from_encoders});
    needle_probe = needle.arcPoints(12);
    mandrel_keep_out = mandrelKeepOut(prog, cell.mandrel_adaptor, T_ee_tool[kC].inverse() * T_ee_body[kC]);
    for (int i = 0; i < 2; ++i) {
      T_ee_body[i] = cell.needle_drivers[i].adaptor.T_ee_adaptor;
      T_ee_tool[i] = cell.needle_drivers[i].T_ee_d;
    }
    if (use_vision) {
      if (!drv.camera) throw std::invalid_argument("the cell has no camera; only --mode replay runs without one");
      vision = std::make_unique<CellVision>(cell, drv.camera->calibration(), opt.vision);
    }
  }

  double now() const { return drv.clock->now(); }

  // A trace sample's common part: what the attempt is doing and the slot as measured.
  TraceSample traceSample(int arm, double t) const {
    TraceSample ts;
    ts.t = t;
    ts.phase = phase;
    ts.arm = arm;
    ts.slot = rec ? rec->slot : -1;
    ts.T_c_si = T_c_si;
    return ts;
  }

  void check(const cell::Status& s) {
    if (!s.ok() && s.fault != cell::FaultKind::LostFrame)
      throw AttemptFailed{ExecFailure::DriverFault, fmt::format("{}: {}: {}", s.device, cell::toString(s.fault), s.message)};
  }

  // One control period: the clock, the arms' states, the newest camera frame.
  void tick(double t_until) {
    drv.clock->sleepUntil(t_until);
    if (cb && cb->stop_requested && cb->stop_requested())
      throw AttemptFailed{ExecFailure::Interrupted, "stop requested (signal)"};
    for (int i = 0; i < 3; ++i) {
      check(drv.arms[i]->state(state[i]));
      hist[i].add(state[i].t, state[i].q);
    }
    if (!use_vision || vision_paused) return;
    cell::StereoFrame f;
    const cell::Status s = drv.camera->nextFrame(last_seq, 0.0, f);
    if (s.fault == cell::FaultKind::Timeout) return;
    check(s);
    if (f.sequence <= last_seq) return;
    last_seq = f.sequence;
    const FrameObservation obs = vision->process(f);
    // The flanges of the arms seen, at the frame's exposure time (nominal FK of the joints
    // measured then).
    std::array<std::optional<geom::Pose>, 3> T_r_ee_seen;
    for (int i = 0; i < 3; ++i)
      if (obs.bodies[static_cast<int>(bodyOf(i))].found)
        if (const std::optional<Eigen::VectorXd> q = hist[i].at(f.t_exposure))
          T_r_ee_seen[i] = robot::forwardKinematics(cell.arms[i].model, *q);
    if (const BodyObservation& m = obs.bodies[static_cast<int>(Body::Mandrel)]; m.found)
      if (slot.add(m.T_c_b_frame, T_r_ee_seen[kC], corr[kC])) T_c_si = slot.T_c_s();
    for (int i = 0; i < 3; ++i) {
      const BodyObservation& b = obs.bodies[static_cast<int>(bodyOf(i))];
      if (!b.found) continue;
      if (cb && cb->trace) {
        TraceSample ts = traceSample(i, f.t_exposure);
        ts.kind = TraceSample::Observation;
        ts.T_c_tool_target = b.T_c_b_frame * T_ee_body[i].inverse() * T_ee_tool[i];
        cb->trace(ts);
      }
      if (!T_r_ee_seen[i]) continue;
      // The frame's own estimate: the filter's, at the exposure time, lags in every
      // acceleration of the arm; E's running mean does the smoothing.
      corr[i].addObservation(b.T_c_b_frame, *T_r_ee_seen[i], T_ee_body[i],
                             T_ee_body[i].inverse() * T_ee_tool[i]);
    }
  }

  void wait(double duration) {
    const double t_end = now() + duration;
    while (now() < t_end - 1e-9) tick(std::min(t_end, now() + opt.control_period));
  }

  // The tool (jaws d, or the mandrel m) as the camera sees it now (filter prediction).
  std::optional<geom::Pose> seenTool(int arm) const {
    if (!vision) return std::nullopt;
    const std::optional<geom::Pose> T_c_b = vision->pose(bodyOf(arm), now());
    if (!T_c_b) return std::nullopt;
    return *T_c_b * T_ee_body[arm].inverse() * T_ee_tool[arm];
  }

  geom::Pose seenOrFail(int arm) const {
    if (const auto T = seenTool(arm)) return *T;
    throw AttemptFailed{ExecFailure::TrackingLost, fmt::format("arm {}'s adaptor is not tracked", nameOf(arm))};
  }

  void requireTracking(int arm) {
    if (!use_vision) return;
    const double since = now() - std::max(vision->lastSeen(bodyOf(arm)), vision_resumed);
    if (since > prog.tolerances.tracking_timeout)
      throw AttemptFailed{ExecFailure::TrackingLost,
                          fmt::format("arm {}'s adaptor not seen for {:.2f} s (timeout {:.2f} s)", nameOf(arm), since,
                                      prog.tolerances.tracking_timeout)};
  }

  Eigen::VectorXd seed(int arm) const { return q_cmd[arm] ? *q_cmd[arm] : state[arm].q; }

  // The joints that put the arm's tool at T_c_tool by its correction, searched from q_start
  // (`max_starts` starts, `limit_margin_deg` inside every joint limit).
  robot::IkResult toolIk(int arm, const geom::Pose& T_c_tool, const Eigen::VectorXd& q_start, int max_starts,
                         double limit_margin_deg) const {
    robot::IkOptions ik;
    ik.max_starts = max_starts;
    ik.limit_margin = limit_margin_deg / kDeg;
    return robot::solveIk(cell.arms[arm].model, corr[arm].flangeFor(T_c_tool, T_ee_tool[arm]), q_start, ik);
  }

  // Streams the joint set-point that puts the arm's tool at T_c_tool (look-and-move).
  void commandTool(int arm, const geom::Pose& T_c_tool, double duration, const Eigen::VectorXd* q_hint = nullptr) {
    robot::IkResult r = toolIk(arm, T_c_tool, q_hint ? *q_hint : seed(arm), 2, 0.5);
    if (!r.ok() && q_hint) r = toolIk(arm, T_c_tool, seed(arm), 2, 0.5);
    if (!r.ok())
      throw AttemptFailed{ExecFailure::Unreachable,
                          fmt::format("arm {}: {} ({:.2f} mm, {:.2f} deg from the target)", nameOf(arm), r.message,
                                      1e3 * r.position_error, r.rotation_error * kDeg)};
    commandJoints(arm, r.q, duration);
    target[arm] = T_c_tool;
  }

  void commandJoints(int arm, const Eigen::VectorXd& q, double duration) {
    check(drv.arms[arm]->commandJoints(q, duration));
    q_cmd[arm] = q;
  }

  // Stops fetching camera frames (none are rendered in the simulated cell) for a move the
  // camera is not needed in: the arms go open loop through their correction E, which
  // persists. Returns which bodies were seen then (resumeVision waits for them again).
  std::array<bool, 3> pauseVision() {
    std::array<bool, 3> was_seen{};
    if (!use_vision) return was_seen;
    vision_paused = true;
    for (int b = 0; b < 3; ++b) was_seen[b] = now() - vision->lastSeen(static_cast<Body>(b)) < 0.5;
    return was_seen;
  }

  // Frames again after pauseVision: `moved`'s filter restarts, and the bodies seen before
  // the pause (and `moved`) are waited for, at most 0.5 s. `wait` false: the flag alone (an
  // attempt that failed during the pause; its restore servoes from fresh frames).
  void resumeVision(int moved, const std::array<bool, 3>& was_seen, bool wait = true) {
    if (!vision_paused) return;
    vision_paused = false;
    vision_resumed = now();
    vision->resetFilter(bodyOf(moved));
    if (!wait) return;
    const double t_max = now() + 0.5;
    auto pending = [&] {
      for (int b = 0; b < 3; ++b)
        if ((was_seen[b] || b == static_cast<int>(bodyOf(moved))) && vision->lastSeen(static_cast<Body>(b)) < vision_resumed)
          return true;
      return false;
    };
    while (pending() && now() < t_max) tick(now() + opt.control_period);
  }

  // Runs `move` with the camera paused (ExecOptions `pause`), then resumes it; within an
  // enclosing pause, `move` alone (the enclosing one resumes).
  template <class Move>
  void withVisionPaused(int arm, bool pause, Move&& move) {
    if (!pause || vision_paused) {
      move();
      return;
    }
    const std::array<bool, 3> was_seen = pauseVision();
    try {
      move();
    } catch (...) {
      resumeVision(arm, was_seen, false);
      throw;
    }
    resumeVision(arm, was_seen);
  }

  // Where `arm`'s correction puts its tool with the arm at q (camera frame).
  geom::Pose predictedTool(int arm, const Eigen::VectorXd& q) const {
    return corr[arm].predict(robot::forwardKinematics(cell.arms[arm].model, q), T_ee_tool[arm]);
  }

  // The least distance (m, negative inside) of the needle held at T_d_n in `arm`'s jaws
  // from the mandrel's keep-out (mandrel_keep_out) with the arm at q, by its correction, and
  // the mandrel at T_c_m.
  double needleDistance(int arm, const Eigen::VectorXd& q, const geom::Pose& T_d_n, const geom::Pose& T_c_m) const {
    const geom::Pose T_m_n = T_c_m.inverse() * predictedTool(arm, q) * T_d_n;
    double d = INFINITY;
    for (const Eigen::Vector3d& p : needle_probe) {
      const Eigen::Vector3d x = T_m_n * p;
      for (const geom::Cylinder& k : mandrel_keep_out) d = std::min(d, k.distance(x));
    }
    return d;
  }
  // The mandrel as the slot measured it at the last delivery; before the first, where C's
  // correction puts it.
  geom::Pose mandrelPose() const {
    if (mandrel_known) return slot.T_c_m();
    return predictedTool(kC, state[kC].q);
  }
  // Whether it clears the mandrel by transit_clearance, the mandrel at T_c_m (default:
  // mandrelPose()).
  bool needleClears(int arm, const Eigen::VectorXd& q, const geom::Pose& T_d_n) const {
    return needleClearsAt(arm, q, T_d_n, mandrelPose());
  }
  bool needleClearsAt(int arm, const Eigen::VectorXd& q, const geom::Pose& T_d_n, const geom::Pose& T_c_m) const {
    return needleDistance(arm, q, T_d_n, T_c_m) >= opt.transit_clearance;
  }
  // Steps of at most 0.5 deg of the largest joint's travel from q0 to q1, at least `least`:
  // how finely a joint path is checked against the mandrel.
  static int clearanceSteps(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, int least) {
    return std::max(least, static_cast<int>(std::ceil((q1 - q0).cwiseAbs().maxCoeff() / (0.5 / kDeg))));
  }
  // The same along a transit's joint path from q0 to q1 (as transit moves). A path that
  // starts nearer than transit_clearance (the needle drawn back from a failed pull) clears
  // when it comes no nearer than it starts.
  bool pathClears(int arm, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const geom::Pose& T_d_n) const {
    const geom::Pose T_c_m = mandrelPose();
    const double need = std::min(opt.transit_clearance, needleDistance(arm, q0, T_d_n, T_c_m));
    const int n = clearanceSteps(q0, q1, 8);
    for (int k = 1; k <= n; ++k) {
      const double s = static_cast<double>(k) / n, h = s * s * (3 - 2 * s);
      if (needleDistance(arm, q0 + h * (q1 - q0), T_d_n, T_c_m) < need) return false;
    }
    return true;
  }

  // Detour waypoints near the arm at q holding the needle at T_d_n: the tool moved by each
  // of transit_detours towards the camera, radially away from the mandrel's axis (its
  // keep-out's nearest cylinder, as measured), and half-way between the two directions.
  // Unreachable ones are unset.
  std::vector<std::optional<Eigen::VectorXd>> detourWaypoints(int arm, const Eigen::VectorXd& q,
                                                              const geom::Pose& T_d_n) const {
    const geom::Pose T_c_tool = predictedTool(arm, q);
    const geom::Pose T_c_m = mandrelPose();
    const Eigen::Vector3d x_m = T_c_m.inverse() * (T_c_tool * T_d_n.translation());
    const geom::Cylinder* nearest = nullptr;
    for (const geom::Cylinder& k : mandrel_keep_out)
      if (!nearest || k.distance(x_m) < nearest->distance(x_m)) nearest = &k;
    const Eigen::Vector3d up(0, 0, -1);
    Eigen::Vector3d radial = up;
    if (nearest) {
      const Eigen::Vector3d r = T_c_m.linear() * (x_m - nearest->closestOnAxis(x_m));
      if (r.norm() > 1e-6) radial = r.normalized();
    }
    std::vector<std::optional<Eigen::VectorXd>> out;
    for (const double step : opt.transit_detours)
      for (const Eigen::Vector3d& dir : {up, radial, Eigen::Vector3d((up + radial).normalized())}) {
        geom::Pose T = T_c_tool;
        T.translation() += step * dir;
        const robot::IkResult r = toolIk(arm, T, q, 16, 1.0);
        out.push_back(r.ok() ? std::optional<Eigen::VectorXd>(r.q) : std::nullopt);
      }
    return out;
  }

  // A route for a transit from q0 to q holding the needle at T_d_n that clears the mandrel:
  // the waypoints between (none: the straight joint path clears); unset when none is found.
  // Tried in order: the straight path, then by each of transit_detours, nearest first, a
  // waypoint near the start, near the end, or both (detourWaypoints), the two lifted
  // towards the camera first (a wrist turning at the end of the driver swings the needle
  // through a wide arc: the turn is made up there).
  std::optional<std::vector<Eigen::VectorXd>> clearRoute(int arm, const Eigen::VectorXd& q0, const Eigen::VectorXd& q,
                                                         const geom::Pose& T_d_n) const {
    if (pathClears(arm, q0, q, T_d_n)) return std::vector<Eigen::VectorXd>{};
    const auto w0 = detourWaypoints(arm, q0, T_d_n), w1 = detourWaypoints(arm, q, T_d_n);
    const int kinds = 3;
    // (i, j): the kinds of waypoint near the start and the end, 0 for none.
    std::vector<std::pair<int, int>> order{{1, 1}};
    for (int i = 0; i <= kinds; ++i)
      for (int j = 0; j <= kinds; ++j)
        if ((i || j) && !(i == 1 && j == 1)) order.emplace_back(i, j);
    for (std::size_t l = 0; l < opt.transit_detours.size(); ++l)
      for (const auto& [i, j] : order) {
        const std::optional<Eigen::VectorXd> a = i ? w0[l * kinds + i - 1] : q0, b = j ? w1[l * kinds + j - 1] : q;
        if (!a || !b) continue;
        if ((i && !pathClears(arm, q0, *a, T_d_n)) || !pathClears(arm, *a, *b, T_d_n) ||
            (j && !pathClears(arm, *b, q, T_d_n)))
          continue;
        std::vector<Eigen::VectorXd> route;
        if (i) route.push_back(*a);
        if (j) route.push_back(*b);
        return route;
      }
    return std::nullopt;
  }

  // Where A can wait holding the needle: its home, then its home lifted towards the camera by
  // each of transit_detours (on design A's second ring the mandrel's adaptor stands at A's
  // home), the reachable ones.
  std::vector<Eigen::VectorXd> waitingPosesA() const {
    const Eigen::VectorXd& q_home = cell.arms[kA].q_home;
    std::vector<Eigen::VectorXd> out{q_home};
    const geom::Pose T_c_home = predictedTool(kA, q_home);
    for (const double lift : opt.transit_detours) {
      geom::Pose T = T_c_home;
      T.translation().z() -= lift;
      if (const robot::IkResult r = toolIk(kA, T, q_home, 16, 1.0); r.ok()) out.push_back(r.q);
    }
    return out;
  }

  // A, holding the needle at T_dA_n, to the first of its waiting poses where `clears` holds
  // and a route to it clears the mandrel (default: the needle clear of the mandrel as
  // measured); its home when there is none.
  void toWaitingPoseA(const geom::Pose& T_dA_n, const std::function<bool(const Eigen::VectorXd&)>& clears = {}) {
    if (use_vision)
      for (const Eigen::VectorXd& q : waitingPosesA())
        if (clears ? clears(q) : needleClears(kA, q, T_dA_n))
          if (const auto route = clearRoute(kA, seed(kA), q, T_dA_n)) {
            for (const Eigen::VectorXd& w : *route) transitDirect(kA, w);
            transitDirect(kA, q);
            return;
          }
    transit(kA, cell.arms[kA].q_home, &T_dA_n);
  }

  // A joint-space transit. `T_d_n`: the arm holds the needle so; where the straight joint
  // path would take it into the mandrel, the transit goes by way of a clearRoute (straight
  // when there is none).
  void transit(int arm, const Eigen::VectorXd& q, const geom::Pose* T_d_n = nullptr) {
    if (T_d_n && use_vision)
      if (const auto route = clearRoute(arm, seed(arm), q, *T_d_n))
        for (const Eigen::VectorXd& w : *route) transitDirect(arm, w);
    transitDirect(arm, q);
  }

  // Joint-space move (not servoed), then waits until the arm has stopped.
  void transitDirect(int arm, const Eigen::VectorXd& q) {
    const Eigen::VectorXd q0 = seed(arm);
    target[arm].reset();
    const double dmax = (q - q0).cwiseAbs().maxCoeff();
    const double T = std::max(opt.min_transit, dmax / opt.transit_speed);
    withVisionPaused(arm, opt.pause_vision_in_transit, [&] {
      const double t0 = now();
      for (double t = opt.control_period; t < T + 1e-9; t += opt.control_period) {
        const double s = std::min(1.0, t / T);
        const double h = s * s * (3 - 2 * s);  // smooth start and stop
        commandJoints(arm, q0 + h * (q - q0), opt.control_period);
        tick(t0 + t);
      }
      commandJoints(arm, q, opt.control_period);
      const double t_end = now() + opt.settle_timeout;
      do tick(now() + opt.control_period);
      while (state[arm].moving && now() < t_end);
    });
  }

  // Transit to where the tool must be (through the correction and IK), then settle.
  // `linear`: within linear_range of where the tool is seen, the move is a servoed straight
  // line instead (the tool's origin on the line, its orientation interpolated about it,
  // staying on the arm's current IK branch): a joint-space move that turns the wrist swings
  // a needle at the end of the driver through a wide arc (B, between the slot and where it
  // shows the needle, into the mandrel's side).
  void transitToTool(int arm, const geom::Pose& T_c_tool, const Eigen::VectorXd* q_hint, double tol_p, double tol_r,
                     bool linear = false, const geom::Pose* T_d_n = nullptr) {
    if (use_vision && linear)
      if (const std::optional<geom::Pose> from = seenTool(arm);
          from && (from->translation() - T_c_tool.translation()).norm() < opt.linear_range) {
        const geom::PoseError d = geom::poseError(*from, T_c_tool);
        const double T = std::max({opt.approach_time, d.translation / opt.linear_speed, d.rotation / opt.linear_turn_rate});
        // In free space, as a joint-space transit is: an adaptor lost on the way (a grazing
        // face, the other driver in front: B going back above P3's end lost it on design B's
        // slot 6 and design C's slot 4, seed 8, whose run then stopped) does not end it; the
        // settle at its end needs it seen.
        moveLinear(arm, *from, T_c_tool, T, false);
        settle(arm, T_c_tool, tol_p, tol_r, ExecFailure::ServoNotConverged, opt.loose_factor);
        return;
      }
    const robot::IkResult r = toolIk(arm, T_c_tool, q_hint ? *q_hint : seed(arm), 16, 1.0);
    if (!r.ok())
      throw AttemptFailed{ExecFailure::Unreachable, fmt::format("arm {}: transit target: {}", nameOf(arm), r.message)};
    transit(arm, r.q, T_d_n);
    // The motion that follows is servoed: a transit that ends a little off is carried on with.
    if (use_vision) settle(arm, T_c_tool, tol_p, tol_r, ExecFailure::ServoNotConverged, opt.loose_factor);
  }

  // The tool seen at T_c_tool as the executor's own estimates place it (none before the
  // correction has samples): a driver commanded with the run's rigid fit (weight w_rigid
  // > 0), the view blended with where that fit and the joints put it; robot C, the mandrel
  // as the slot estimate maps every view (orientation from C's encoders and the run's mean
  // hand-eye rotation, position half from them): the stitch is sewn in the slot measured
  // that way, so a delivery is judged by it too (design A, seed 7, slot 9: C seen 1.02 mm,
  // 0.43 deg off, 0.004 mm by its joints, and the stitch was not sewn).
  std::optional<geom::Pose> fusedTool(int arm, const geom::Pose& T_c_tool, double w_rigid) const {
    if (corr[arm].samples() == 0) return std::nullopt;
    const geom::Pose T_r_ee = robot::forwardKinematics(cell.arms[arm].model, state[arm].q);
    if (w_rigid > 0) return geom::interpolate(T_c_tool, corr[arm].predictRigid(T_r_ee, T_ee_tool[arm]), w_rigid);
    if (arm == kC) return slot.mandrel(T_c_tool * T_ee_tool[kC].inverse() * T_ee_body[kC], T_r_ee, corr[kC]);
    return std::nullopt;
  }

  // Holds the target, servoing, until the tool is seen within tolerance; returns the error.
  double settle(int arm, const geom::Pose& T_c_tool, double tol_p, double tol_r,
                ExecFailure failure = ExecFailure::ServoNotConverged, double soft_factor = 0) {
    if (!use_vision) {
      const double t_end = now() + opt.settle_timeout;
      do tick(now() + opt.control_period);
      while (state[arm].moving && now() < t_end);
      return 0;
    }
    const double t_end = now() + opt.settle_timeout;
    geom::PoseError e{INFINITY, INFINITY};
    // Converged when the median error over the last settle_frames camera frames is within
    // tolerance (single frames scatter by about the tolerance).
    // The views' errors and, for an arm commanded with the run's rigid fit, the fused ones
    // (settle_verdict.hpp), over the last settle_frames frames.
    std::vector<double> ep, er, fp, fr;
    const auto push = [&](std::vector<double>& v, double x) {
      v.push_back(x);
      if (static_cast<int>(v.size()) > opt.settle_frames) v.erase(v.begin());
    };
    const double w_rigid = corr[arm].rigidWeight();
    long seq = last_seq;
    while (true) {
      commandTool(arm, T_c_tool, opt.control_period);
      tick(now() + opt.control_period);
      requireTracking(arm);
      const auto seen = seenTool(arm);
      if (seen && last_seq != seq) {
        seq = last_seq;
        const geom::PoseError f = geom::poseError(*seen, T_c_tool);
        push(ep, f.translation);
        push(er, f.rotation);
        if (const std::optional<geom::Pose> fused = fusedTool(arm, *seen, w_rigid)) {
          const geom::PoseError g = geom::poseError(*fused, T_c_tool);
          push(fp, g.translation);
          push(fr, g.rotation);
        }
        if (static_cast<int>(ep.size()) == opt.settle_frames) {
          e = {median(ep), median(er)};
          SettleState st;
          st.seen = e;
          if (settleVerdict(st, {tol_p, tol_r}) == SettleVerdict::Converged) return e.translation;
        }
      }
      if (now() >= t_end) {
        // Where the arm's own kinematics (with the correction) put the tool: tells a servo that
        // cannot reach (commanded vs measured joints) from a seen pose that disagrees.
        const geom::PoseError ek = geom::poseError(predictedTool(arm, state[arm].q), T_c_tool);
        SettleState st;
        st.seen = e;
        if (static_cast<int>(fp.size()) == opt.settle_frames) st.fused = {median(fp), median(fr)};
        st.kinematic = ek;
        st.correction_samples = corr[arm].samples();
        st.rejected_in_a_row = corr[arm].rejectedInARow();
        st.timed_out = true;
        const SettleVerdict v = settleVerdict(
            st, {tol_p, tol_r, soft_factor, opt.correction_gate.min_samples, opt.settle_frames});
        if (v == SettleVerdict::CarriedOn) return e.translation;
        if (v == SettleVerdict::ByKinematics) return ek.translation;
        if (v == SettleVerdict::ByFusion) return st.fused.translation;
        const std::string fused = std::isfinite(st.fused.translation)
                                      ? fmt::format(", {:.3f} mm, {:.2f} deg fused with {}", 1e3 * st.fused.translation,
                                                    st.fused.rotation * kDeg, arm == kC ? "its encoders" : "the run's fit")
                                      : "";
        throw AttemptFailed{failure, fmt::format("arm {} did not converge: seen {:.3f} mm, {:.2f} deg from its target, "
                                                 "{:.3f} mm by its joints{} (tolerance {:.3f} mm, {:.2f} deg)",
                                                 nameOf(arm), 1e3 * e.translation, e.rotation * kDeg,
                                                 1e3 * ek.translation, fused, 1e3 * tol_p, tol_r * kDeg)};
      }
    }
  }

  // Follows a reference: the tool's camera pose from the reference pose at each period.
  // `T_d_n`: the grip a needle reference is mapped through (traced only).
  // `blend`: the reference starts where the tool's last target was, the difference to the
  // mapped reference fading out (smoothly, in the tool's frame) over the whole reference: a
  // free-space reference whose frame puts its start elsewhere than the tool is (P5, in the
  // needle's frame at the cycle's start, begins where the hand-over left A).
  // `end_factor`: the settle at the end within this x the servo tolerance.
  template <class Map>
  void follow(int arm, const program::Reference& ref, Map map_ref, const geom::Pose* T_d_n = nullptr,
              bool blend = false, double end_factor = 1) {
    geom::Pose D0 = geom::Pose::Identity();
    if (blend && target[arm] && opt.mode != ExecMode::Replay) D0 = map_ref(ref.T_frame_tool.front()).inverse() * *target[arm];
    const auto map = [&](const geom::Pose& T, double tau) {
      if (!blend) return geom::Pose(map_ref(T));
      const double s = std::clamp(tau / std::max(ref.duration, 1e-9), 0.0, 1.0);
      return geom::Pose(map_ref(T) * geom::interpolate(D0, geom::Pose::Identity(), s * s * (3 - 2 * s)));
    };
    const double t0 = now();
    for (double tau = 0; tau < ref.duration + 1e-9; tau += opt.control_period) {
      if (cb && cb->trace) {
        TraceSample ts = traceSample(arm, now());
        ts.T_c_tool_target = map(sample(ref, tau), tau);
        if (T_d_n) ts.T_d_n = *T_d_n, ts.needle_reference = true;
        cb->trace(ts);
      }
      if (opt.mode == ExecMode::Replay) {
        commandJoints(arm, sampleJoints(ref, tau + opt.control_period + opt.arm_lag), opt.control_period);
      } else {
        const double ahead = tau + opt.control_period + opt.arm_lag;
        commandTool(arm, map(sample(ref, ahead), ahead), opt.control_period);
        requireTracking(arm);
      }
      tick(t0 + tau + opt.control_period);
    }
    const geom::Pose end = map(ref.T_frame_tool.back(), ref.duration);
    const double err = opt.mode == ExecMode::Replay
                           ? settle(arm, end, 0, 0)
                           : settle(arm, end, end_factor * prog.tolerances.servo_position,
                                    end_factor * prog.tolerances.servo_rotation, ExecFailure::ServoNotConverged,
                                    opt.loose_factor);
    rec->servo_position_error.push_back(err);
  }

  void jaw(int driver, bool close) {
    cell::NeedleDriver& d = *drv.needle_drivers[driver];
    check(close ? d.close() : d.open());
    const double t_end = now() + opt.jaw_timeout;
    while (true) {
      tick(now() + opt.control_period);
      cell::JawState s;
      check(d.state(s));
      if (s == (close ? cell::JawState::Closed : cell::JawState::Open)) return;
      if (now() > t_end)
        throw AttemptFailed{ExecFailure::DriverFault,
                            fmt::format("needle driver {} did not report {} within {:.2f} s", nameOf(driver),
                                        close ? "closed" : "open", opt.jaw_timeout)};
    }
  }

  cell::JawState jawState(int driver) {
    cell::JawState s = cell::JawState::Open;
    check(drv.needle_drivers[driver]->state(s));
    return s;
  }

  // The needle in a driver's jaws, from needle_frames new frames (median of the found
  // offsets). Returns the grip T_d_n, or nullopt when it is not there.
  // `narrow`: search only this box's half-widths about the expected grip (else the
  // detector's range about the nominal one). The detector's offsets turn the needle about
  // the grip point but cannot slide the wire through the jaws along the arc (a grasp aimed
  // at a needle whose in-plane rotation was misjudged closes on another point of the arc),
  // so a narrow search also tries grip angles grip_slide and 2 grip_slide either side of
  // the expected one in the first frame and keeps the one whose detection scores best.
  std::optional<geom::Pose> detectGrip(int driver, const geom::Pose& T_d_n_expected, int after_primitive,
                                       const vision::NeedleSearchRange* narrow = nullptr) {
    std::vector<GripSearch> searches{gripSearch(needle, T_d_n_expected)};
    if (narrow)
      for (double k : {-2.0, -1.0, 1.0, 2.0})
        searches.push_back(gripSearchAt(needle, T_d_n_expected, searches[0].model.grip_angle + k * opt.grip_slide));
    const auto boxFor = [&](const GripSearch& c) {
      std::optional<vision::NeedleSearchRange> box;
      if (narrow) box = *narrow, box->centre = c.expected;
      return box;
    };
    const Body body = driver == kA ? Body::DriverA : Body::DriverB;
    int chosen = searches.size() == 1 ? 0 : -1;
    std::vector<vision::NeedleDetection> found;
    int tried = 0;
    const double t_end = now() + 2.0;
    long seq = last_seq;
    while (tried < opt.needle_frames && now() < t_end) {
      tick(now() + opt.control_period);
      if (last_seq == seq) continue;
      seq = last_seq;
      vision::NeedleDetection d;
      if (chosen < 0) {
        double best = -INFINITY;
        for (std::size_t k = 0; k < searches.size(); ++k) {
          const auto box = boxFor(searches[k]);
          vision::NeedleDetection dk = vision->detectNeedle(body, searches[k].model, opt.jaws, box ? &*box : nullptr);
          if (dk.status == vision::NeedleStatus::NotInView) break;
          const double score = dk.objective + (dk.status == vision::NeedleStatus::Found ? 1.0 : 0.0);
          if (score > best) best = score, d = dk, chosen = static_cast<int>(k);
        }
        if (chosen < 0) continue;  // the jaws' pose is not known in this frame
      } else {
        const auto box = boxFor(searches[chosen]);
        d = vision->detectNeedle(body, searches[chosen].model, opt.jaws, box ? &*box : nullptr);
        if (d.status == vision::NeedleStatus::NotInView) continue;
      }
      ++tried;
      if (d.status == vision::NeedleStatus::Found) found.push_back(d);
    }
    GripRecord g;
    g.after_primitive = after_primitive;
    g.driver = nameOf(driver);
    if (chosen < 0 || 2 * static_cast<int>(found.size()) < std::max(tried, 1)) {
      rec->grips.push_back(g);
      return std::nullopt;
    }
    const GripSearch& search = searches[chosen];
    std::vector<double> tx, rx, ry, rz, sc;
    for (const auto& d : found) {
      tx.push_back(d.offset.tx), rx.push_back(d.offset.rx), ry.push_back(d.offset.ry), rz.push_back(d.offset.rz);
      sc.push_back(d.score);
    }
    const vision::NeedleOffset o{median(tx), median(rx), median(ry), median(rz)};
    const geom::Pose T = gripFromDetection(search, vision::T_d_n(search.model, o));
    const geom::PoseError e = geom::poseError(T, T_d_n_expected);
    g.found = true;
    g.tx = o.tx - search.expected.tx, g.rx = o.rx - search.expected.rx;
    g.ry = o.ry - search.expected.ry, g.rz = o.rz - search.expected.rz;
    g.deviation_position = e.translation;
    g.deviation_rotation = e.rotation;
    g.score = median(sc);
    rec->grips.push_back(g);
    return T;
  }

  // Where a driver shows its needle to the camera: the jaws' axis x_d tilted by
  // present_tilt from the optical axis (away from the camera), pointing from the arm's base
  // towards the sewing pose in the image, y_d in the plane of x_d and the optical axis; the
  // jaws present_offset beside the sewing pose towards the arm and present_lift nearer the
  // camera. The needle's plane (perpendicular to x_d at the nominal grip) is then seen at
  // present_tilt from face-on and the adaptor's markers at 90 deg - present_tilt or less;
  // at the sewing pose itself the camera looks along the needle's plane (edge-on).
  // `lateral`: moved this far across (horizontally, perpendicular to the offset); `farther`:
  // present_offset and present_lift grown by 1 cm and 2 cm.
  geom::Pose presentation(int arm, double lateral, bool farther, double tilt_change = 0) const {
    const Eigen::Vector3d z(0, 0, 1);
    // Beside the mandrel, towards the arm's base, so that the table is behind the needle;
    // the jaws pointing from the arm towards the sewing pose.
    const Eigen::Vector3d sew = T_c_sew().translation();
    Eigen::Vector3d side = cell.camera.T_w_c.inverse() * cell.arms[arm].T_w_base.translation() - sew;
    side.z() = 0;
    side = side.norm() > 1e-6 ? Eigen::Vector3d(side.normalized()) : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d dir = -side;
    const double a = opt.present_tilt + tilt_change;
    const Eigen::Vector3d x = std::cos(a) * z + std::sin(a) * dir;
    const Eigen::Vector3d e1 = -std::sin(a) * z + std::cos(a) * dir;
    const Eigen::Vector3d y = -e1;
    Eigen::Matrix3d R;
    R << x, y, x.cross(y);
    const double offset = opt.present_offset + (farther ? 0.01 : 0.0), lift = opt.present_lift + (farther ? 0.02 : 0.0);
    return geom::makePose(R, sew + offset * side + lateral * z.cross(side) - lift * z);
  }

  // How clearly the needle, held with grip T_d_n by jaws at T_c_d, stands against the
  // background: the image distance (px, left camera) of the needle's centre from the
  // silhouettes of the mandrel with its adaptor (mandrel_keep_out, as measured now, each
  // part as wide as the widest: the adaptor's markers and the mandrel's edges near its
  // outline clutter the background too; with the mandrel's own radius the puncture trials'
  // error rose from 0.17 to 0.26 mm) and of the other driver (its adaptor and shaft), less
  // the needle's projected radius. Markers and the mandrel's edges behind the wire hide it
  // from the detector.
  double presentationClearance(int driver, const geom::Pose& T_c_d, const geom::Pose& T_d_n) const {
    const vision::CameraModel& cam = vision->camera().left;
    const double f = cam.K(0, 0);
    const Eigen::Vector3d n_c = T_c_d * T_d_n.translation();
    if (n_c.z() <= 1e-3) return -INFINITY;
    const Eigen::Vector2d p = cam.project(n_c);
    const double needle_px = f * needle.radius / n_c.z();
    double clearance = INFINITY;
    const auto capsule = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
      if (a.z() <= 1e-3 || b.z() <= 1e-3) return;
      const Eigen::Vector2d pa = cam.project(a), pb = cam.project(b);
      const Eigen::Vector2d ab = pb - pa;
      const double s = ab.squaredNorm() > 1e-9 ? std::clamp((p - pa).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const double r_px = f * radius / std::min(a.z(), b.z());
      clearance = std::min(clearance, (pa + s * ab - p).norm() - r_px - needle_px);
    };
    double widest = 0;
    for (const geom::Cylinder& k : mandrel_keep_out) widest = std::max(widest, k.radius);
    for (const geom::Cylinder& k : mandrel_keep_out) capsule(slot.T_c_m() * k.a, slot.T_c_m() * k.b, 1.1 * widest);
    const int other = 1 - driver;
    if (const auto T_c_b = vision->pose(bodyOf(other), now())) {
      const cell::PrismAdaptor& oa = cell.needle_drivers[other].adaptor;
      const Eigen::Vector3d centre = T_c_b->translation();
      capsule(centre, centre, 0.75 * std::max(oa.across_flats, oa.length));
      capsule(centre, (*T_c_b * T_ee_body[other].inverse() * T_ee_tool[other]).translation(), 0.004);
    }
    return clearance;
  }

  // Shows the needle at a presentation pose and detects it; a second place when the first
  // shows none (or loses the adaptor). The places are ranked by presentationClearance: the
  // first in order of preference that is clear by present_clearance px, else the clearest.
  // `near_expected`: the expected grip is a measured or predicted one, so the search is
  // first confined to ExecOptions::grip_box about it (a false optimum elsewhere in the
  // detector's wide range cannot win), then widened when the needle is not found there.
  std::optional<geom::Pose> presentAndDetect(int driver, const geom::Pose& expected, int after_primitive,
                                             bool near_expected) {
    struct Place {
      geom::Pose T_c_d;
      double clearance;
      double lateral;
      bool farther;
    };
    std::vector<Place> places;
    for (bool farther : {false, true})
      for (double lateral : {0.0, 0.02, -0.02, 0.04, -0.04}) {
        const geom::Pose T = presentation(driver, lateral, farther);
        places.push_back({T, presentationClearance(driver, T, expected), lateral, farther});
      }
    std::stable_sort(places.begin(), places.end(), [&](const Place& a, const Place& b) {
      const bool ca = a.clearance >= opt.present_clearance, cb = b.clearance >= opt.present_clearance;
      return ca != cb ? ca : (!ca && a.clearance > b.clearance);
    });
    const auto showAt = [&](const geom::Pose& T_c_d) {
      transitToTool(driver, T_c_d, nullptr, 3 * prog.tolerances.servo_position, 3 * prog.tolerances.servo_rotation,
                    driver == kB, &expected);
    };
    // At most two places where the needle was looked for, and four reached or not (an
    // adaptor hidden or a servo that does not converge at one place: the next).
    int shown = 0, visited = 0;
    for (std::size_t k = 0; k < places.size() && shown < 2 && visited < 4; ++k) {
      const bool last = k + 1 == places.size();
      try {
        showAt(places[k].T_c_d);
      } catch (const AttemptFailed& f) {
        if (f.failure == ExecFailure::Unreachable && !last) continue;
        ++visited;
        if (last || visited == 4 || (f.failure != ExecFailure::TrackingLost && f.failure != ExecFailure::ServoNotConverged))
          throw;
        continue;
      }
      ++visited;
      ++shown;
      std::optional<geom::Pose> T;
      if (near_expected) T = detectGrip(driver, expected, after_primitive, &opt.grip_box);
      if (!T) T = detectGrip(driver, expected, after_primitive);
      if (!T) continue;
      // A before P1 (the needle free of the fabric): the same place again with the needle's
      // plane turned present_second_tilt towards face-on: what the detector gets wrong from
      // one view (the in-plane angle above all) is in part that view's own. The second
      // search is confined about the first view's grip; the mean of the two is kept, the
      // first alone when the second view is not had. Not B after P3: the thread runs through
      // the fabric to its needle, and the tilted jaws swung it into the mandrel (10 of 36
      // stitches of design D ended with the thread held at the pull).
      if (!opt.present_second_view || driver != kA || after_primitive != 0) return T;
      std::optional<geom::Pose> T2;
      try {
        showAt(presentation(driver, places[k].lateral, places[k].farther, opt.present_second_tilt));
        T2 = detectGrip(driver, *T, after_primitive, &opt.grip_box);
      } catch (const AttemptFailed& f) {
        if (f.failure != ExecFailure::Unreachable && f.failure != ExecFailure::TrackingLost &&
            f.failure != ExecFailure::ServoNotConverged)
          throw;
      }
      return T2 ? geom::interpolate(*T, *T2, 0.5) : T;
    }
    return std::nullopt;
  }

  // The grip a primitive executes with: detected (Full: the driver presents the needle to
  // the camera, then goes back to `resume`) or the program's (the other modes).
  // After a hand-over (`handover`) a grip farther from the expected one than the program's
  // needle tolerance means a bad hand-over; before P1 any grip the detector finds (within its
  // search range) is adapted to.
  geom::Pose grip(int driver, const geom::Pose& expected, int after_primitive, const char* when, bool handover,
                  bool near_expected) {
    if (opt.mode != ExecMode::Full) return expected;
    // Lift the needle clear of the fabric and the mandrel first (servoed, straight up).
    // A before P1 holds the needle clear of them already (at its home, or where the last
    // pull left it): losing its adaptor there or seeing it off (lifted towards the camera,
    // its faces can all be grazing: 4 of 18 puncture trials lost it lifted from its home,
    // and one attempt saw it 2.5 mm off while its joints were on target) leaves the
    // presentation to the joint-space transit. Any other driver (B after P3: the needle just
    // drawn out of the fabric, its thread through it) that loses its adaptor in the lift
    // finishes it through its correction, open loop (E is good to ~0.1 mm, the path is
    // clear), and the presentation follows (design C on seed 8 lost B there, then again in
    // the restore, and the run stopped).
    if (const std::optional<geom::Pose> seen = seenTool(driver)) {
      geom::Pose lifted = *seen;
      lifted.translation().z() -= opt.present_lift;
      try {
        approach(driver, *seen, lifted, false);
      } catch (const AttemptFailed& f) {
        if (f.failure != ExecFailure::TrackingLost && f.failure != ExecFailure::ServoNotConverged) throw;
        if (driver != kA || after_primitive != 0) {
          commandTool(driver, lifted, opt.approach_time);
          wait(opt.approach_time);
        }
      }
    }
    const std::optional<geom::Pose> T = presentAndDetect(driver, expected, after_primitive, near_expected);
    if (!T)
      throw AttemptFailed{ExecFailure::NeedleNotFound,
                          fmt::format("{}: no needle detected in driver {}'s jaws", when, nameOf(driver))};
    if (!handover) return *T;
    const program::Tolerances& tol = prog.tolerances;
    const vision::GripDeviation g = vision::gripDeviation(*T, expected);
    const bool split = tol.needle_slide > 0;
    const geom::PoseError e = split ? g.residual : geom::poseError(*T, expected);
    if (e.translation > tol.needle_position || e.rotation > tol.needle_rotation)
      throw AttemptFailed{ExecFailure::NeedleOffGrip,
                          fmt::format("{}: the needle in driver {} is {:.2f} mm, {:.1f} deg from the expected grip{} "
                                      "(tolerance {:.2f} mm, {:.1f} deg)",
                                      when, nameOf(driver), 1e3 * e.translation, e.rotation * kDeg,
                                      split ? fmt::format(" besides a {:.1f} deg slide along the arc", g.slide * kDeg) : "",
                                      1e3 * tol.needle_position, tol.needle_rotation * kDeg)};
    if (split && std::abs(g.slide) > tol.needle_slide)
      throw AttemptFailed{ExecFailure::NeedleOffGrip,
                          fmt::format("{}: the needle in driver {} slid {:.1f} deg along its arc from the expected grip "
                                      "(tolerance {:.1f} deg)",
                                      when, nameOf(driver), g.slide * kDeg, tol.needle_slide * kDeg)};
    return *T;
  }

  geom::Pose T_c_sew() const { return prog.cell.T_c_sew; }

  // Where C's transit to st's slot ends: the mandrel where C's correction puts it at the
  // plan's q_C (~12 mm from the target with the default registration error), in the
  // configuration the servo that follows would settle its redundancy in for that pose:
  // q_C re-solved through the correction, as commandTool solves it, until the redundancy's
  // objective moves it no more (robot::IkOptions: towards the joint ranges' centres). From
  // the plan's q_C the servo's first set-points swung C's elbow along its self-motion by
  // 0.54, 0.32, 0.21, 0.14 rad in successive 20 ms periods (design A, seed 8, slot 20),
  // the mandrel off its path in between: through the needle A held at home. The look-and-
  // move does the last ~12 mm, its views along them keeping C's correction current:
  // transited to the target itself, C began its settle at design D's slots 20 and 21 (seed
  // 7) 1.3-1.4 mm off, past the correction's gate, and slot 21's did not converge.
  Eigen::VectorXd deliveryConfiguration(const program::Stitch& st) const {
    Eigen::VectorXd q = st.q_C;
    if (!use_vision) return q;
    const geom::Pose T_c_m_plan = predictedTool(kC, st.q_C);
    for (int k = 0; k < opt.delivery_settle_solves; ++k) {
      const robot::IkResult r = toolIk(kC, T_c_m_plan, q, 1, 0.5);
      if (!r.ok()) break;
      const double step = (r.q - q).cwiseAbs().maxCoeff();
      q = r.q;
      if (step < 1e-3) break;
    }
    return q;
  }

  // Robot C's configurations on its way to st's slot, ending at q_end (deliver's joint path
  // and transits), as finely as clearanceSteps.
  std::vector<Eigen::VectorXd> deliveryPath(const program::Stitch& st, const Eigen::VectorXd& q_end) const {
    std::vector<Eigen::VectorXd> out{state[kC].q};
    const auto to = [&](const Eigen::VectorXd& q) {
      const Eigen::VectorXd q0 = out.back();
      const int n = clearanceSteps(q0, q, 1);
      for (int k = 1; k <= n; ++k) out.push_back(q0 + (static_cast<double>(k) / n) * (q - q0));
    };
    for (const Eigen::VectorXd& q : st.q_path) to(q);
    to(q_end);
    return out;
  }

  // Before C moves the mandrel to st's slot: where the mandrel's way (as C's correction
  // predicts it) would come within transit_clearance of the needle A holds, A first goes to
  // a waiting pose clear of it.
  void standAsideForDelivery(const program::Stitch& st, const Eigen::VectorXd& q_C) {
    if (!use_vision || jawState(kA) != cell::JawState::Closed) return;
    const geom::Pose T_dA_n = expectedGripA();
    const std::vector<Eigen::VectorXd> path = deliveryPath(st, q_C);
    const auto clears = [&](const Eigen::VectorXd& q_A) {
      for (const Eigen::VectorXd& q_C : path)
        if (!needleClearsAt(kA, q_A, T_dA_n, predictedTool(kC, q_C))) return false;
      return true;
    };
    if (clears(state[kA].q)) return;
    const std::string was = phase;
    phase = "A stands aside for the delivery";
    toWaitingPoseA(T_dA_n, clears);
    phase = was;
  }

  // 1. Delivery (eq. 8). Returns the measured slot pose T_c_si.
  geom::Pose deliver(const program::Stitch& st) {
    const Eigen::VectorXd q_C = deliveryConfiguration(st);
    standAsideForDelivery(st, q_C);
    // C's joint path and transit go open loop, the camera paused (as in any transit).
    withVisionPaused(kC, opt.pause_vision_in_transit, [&] {
      if (!st.q_path.empty()) {
        // The path starts where the previous stitch left C; after a retry, a resume or a
        // restore C may be elsewhere: it goes to the path's start first (no joint jump).
        if ((st.q_path.front() - state[kC].q).cwiseAbs().maxCoeff() > 1e-3) transit(kC, st.q_path.front());
        for (std::size_t k = 1; k < st.q_path.size(); ++k) {
          commandJoints(kC, st.q_path[k], st.t[k] - st.t[k - 1]);
          tick(now() + (st.t[k] - st.t[k - 1]));
        }
      }
      transit(kC, q_C);
    });
    if (!use_vision) return T_c_si = T_c_sew();
    const geom::Pose T_c_m_target = st.T_c_m;
    settle(kC, T_c_m_target, prog.tolerances.delivery_position, prog.tolerances.delivery_rotation,
           ExecFailure::DeliveryNotConverged, opt.delivery_soft_factor);
    // C stands still: its joints now are those of the filtered pose.
    mandrel_known = true;
    slot.start(st.T_m_s, seenOrFail(kC) * T_ee_tool[kC].inverse() * T_ee_body[kC],
               robot::forwardKinematics(cell.arms[kC].model, state[kC].q), corr[kC]);
    T_c_si = slot.T_c_s();
    const geom::PoseError e = geom::poseError(T_c_si, T_c_sew());
    rec->delivery_position_error = e.translation;
    rec->delivery_rotation_error = e.rotation;
    return T_c_si;
  }

  geom::Pose expectedGripA() const { return grip_A.value_or(prog.cycle[0].T_d_n); }

  geom::Pose backedOff(const geom::Pose& T_c_d) const {
    geom::Pose T = T_c_d;
    T.translation() -= opt.approach_distance * T_c_d.linear().col(0);
    return T;
  }

  // To a tool pose near the mandrel holding the needle: a joint-space move between distant
  // poses may sweep the needle through the mandrel, so the tool transits to a pose
  // transit_lift above T_c_tool (towards the camera) and comes down from there in a
  // servoed straight line. `precise`: settle there within the servo tolerance (else
  // loose_factor x it).
  // Precondition: use_vision (the servoed modes).
  void transitFromAbove(int arm, const geom::Pose& T_c_tool, const Eigen::VectorXd* q_hint, bool precise,
                        bool linear = false, const geom::Pose* T_d_n = nullptr) {
    geom::Pose above = T_c_tool;
    above.translation().z() -= opt.transit_lift;
    transitToTool(arm, above, q_hint, 3 * prog.tolerances.servo_position, 3 * prog.tolerances.servo_rotation, linear,
                  T_d_n);
    approach(arm, above, T_c_tool, precise);
  }

  // The tool servoed along the straight line from `from` to `to` in `duration` s (smooth
  // start and stop), without a settle. `require_tracking`: a tracking timeout ends it (else
  // the line goes on through the correction while the adaptor is unseen, as a transit).
  void moveLinear(int arm, const geom::Pose& from, const geom::Pose& to, double duration,
                  bool require_tracking = true) {
    const double t0 = now();
    for (double t = opt.control_period; t < duration + 1e-9; t += opt.control_period) {
      const double s = std::min(1.0, (t + opt.arm_lag) / duration);
      commandTool(arm, geom::interpolate(from, to, s * s * (3 - 2 * s)), opt.control_period);
      if (require_tracking) requireTracking(arm);
      tick(t0 + t);
    }
  }

  // A servoed straight-line approach of a driver from its current target to T_c_d.
  // `precise`: to a grasp (the servo tolerance); otherwise away from one (loose_factor x it).
  void approach(int arm, const geom::Pose& from, const geom::Pose& to, bool precise = true) {
    if (!use_vision) return;
    moveLinear(arm, from, to, opt.approach_time);
    // A grasp still captures the wire a little off (the jaws' capture range is ~1 mm).
    const double f = precise ? 1.0 : opt.loose_factor;
    settle(arm, to, f * prog.tolerances.servo_position, f * prog.tolerances.servo_rotation,
           ExecFailure::ServoNotConverged, precise ? opt.loose_factor : 1.5);
  }

  // P4 and the hand-over to A: A approaches the needle held by B (seen at T_c_n), follows
  // P4 in the needle frame and closes; B opens and backs off.
  void graspFromB(const geom::Pose& T_c_n_P4) {
    const auto& P = prog.cycle;
    const geom::Pose T_c_dA_P4 = T_c_n_P4 * P[3].T_frame_tool.front();
    phase = "A approaches the needle";
    if (opt.mode == ExecMode::Replay)
      transit(kA, P[3].q_nominal.front());
    else {
      transitToTool(kA, backedOff(T_c_dA_P4), &P[3].q_nominal.front(), 3 * prog.tolerances.servo_position,
                    3 * prog.tolerances.servo_rotation);
      approach(kA, backedOff(T_c_dA_P4), T_c_dA_P4);
    }
    phase = "P4";
    follow(kA, P[3], [&](const geom::Pose& T_n_dA) { return geom::Pose(T_c_n_P4 * T_n_dA); });
    jaw(kA, true);
    // Seated once B lets go (just below): the grip the next P1's detection expects.
    grip_A = closedGrip(needle, opt.jaws, P[3].T_frame_tool.back().inverse(), false);
    phase = "B releases the needle";
    jaw(kB, false);
    if (use_vision) {
      const geom::Pose T_c_dB = seenTool(kB).value_or(T_c_n_P4);
      approach(kB, T_c_dB, backedOff(T_c_dB), false);
    }
  }

  void attempt(const program::Stitch& st) {
    const auto& P = prog.cycle;
    // 1. Slot delivery.
    phase = "delivery";
    slot.stop();
    deliver(st);
    if (use_vision) wait(opt.vision_warmup);

    // 2. P1: the needle in A, in the slot frame.
    phase = "needle in A before P1";
    geom::Pose T_dA_n = expectedGripA();
    const geom::Pose T_c_n_P1_start = T_c_si * P[0].T_frame_tool.front();
    if (opt.mode == ExecMode::Replay) {
      transit(kA, P[0].q_nominal.front());
    } else {
      // The needle is shown to the camera on the way from A's home (clear of the mandrel).
      if (opt.mode == ExecMode::Full) T_dA_n = grip(kA, T_dA_n, 0, "before P1", false, grip_A.has_value());
      transitFromAbove(kA, T_c_n_P1_start * T_dA_n.inverse(), &P[0].q_nominal.front(), true, false, &T_dA_n);
    }
    const geom::Pose T_c_n0 = T_c_n_P1_start;  // the needle at the cycle's start, as executed
    // B waits open, backed off from P2's start.
    phase = "B to its waiting pose";
    if (jawState(kB) != cell::JawState::Open) jaw(kB, false);
    const geom::Pose T_c_dB_P2 = T_c_si * P[1].T_frame_tool.front();
    if (opt.mode == ExecMode::Replay)
      transit(kB, P[1].q_nominal.front());
    else
      transitToTool(kB, backedOff(T_c_dB_P2), &P[1].q_nominal.front(), 3 * prog.tolerances.servo_position,
                    3 * prog.tolerances.servo_rotation);
    phase = "P1";
    follow(kA, P[0], [&](const geom::Pose& T_s_n) { return geom::Pose(T_c_si * T_s_n * T_dA_n.inverse()); }, &T_dA_n);
    if (opt.puncture_only) {
      phase = "withdrawing the needle";
      // The puncture task: withdraw along P1 reversed, and stop there.
      program::Reference back = P[0];
      std::reverse(back.T_frame_tool.begin(), back.T_frame_tool.end());
      std::reverse(back.q_nominal.begin(), back.q_nominal.end());
      follow(kA, back, [&](const geom::Pose& T_s_n) { return geom::Pose(T_c_si * T_s_n * T_dA_n.inverse()); });
      transit(kB, cell.arms[kB].q_home);
      rec->completed = true;
      homeA(&T_dA_n);
      return;
    }

    // 3. B grasps, P2 (driver B in the slot frame), A opens and backs off, P3.
    phase = "B grasps the needle";
    approach(kB, backedOff(T_c_dB_P2), T_c_dB_P2);
    jaw(kB, true);
    grip_B = closedGrip(needle, opt.jaws, P[1].T_frame_tool.front().inverse() * P[0].T_frame_tool.back(), true);
    phase = "P2";
    follow(kB, P[1], [&](const geom::Pose& T_s_dB) { return geom::Pose(T_c_si * T_s_dB); });
    phase = "A releases the needle";
    jaw(kA, false);
    geom::Pose T_c_dA_release = use_vision ? seenTool(kA).value_or(T_c_si) : T_c_si;
    if (use_vision) {
      const geom::Pose away = backedOff(T_c_dA_release);
      approach(kA, T_c_dA_release, away, false);
    }
    // The needle is in the fabric: B's grip cannot be shown to the camera before P3.
    // B closed on the needle where P1 left it and holds it as it lay (with the seated grip
    // P3's closest pass came 0.03-0.05 mm nearer the wire than P1's on average, designs A
    // and C on seed 7; as it lies, 0.025 mm farther and 0.005 mm nearer).
    const geom::Pose T_dB_n = grip_B;
    phase = "P3";
    follow(kB, P[2], [&](const geom::Pose& T_s_n) { return geom::Pose(T_c_si * T_s_n * T_dB_n.inverse()); }, &T_dB_n);

    // 4. P4: driver A in the needle frame (the needle held by B, as seen now).
    phase = "needle in B after P3";
    geom::Pose T_c_n_P4 = T_c_si * P[2].T_frame_tool.back();
    // Clear of the fabric the needle has seated in B's jaws (and slipped).
    const geom::Pose T_dB_n_seated = closedGrip(needle, opt.jaws, T_dB_n, false);
    if (use_vision) {
      const geom::Pose T_c_dB_P3_end = seenTool(kB).value_or(T_c_n_P4 * T_dB_n.inverse());
      if (opt.mode == ExecMode::Full) {
        const geom::Pose g = grip(kB, T_dB_n_seated, 3, "after P3 (hand-over to B)", true, true);
        // Back to where P3 ended; the needle there is B's pose times the detected grip.
        // (Loosely: the needle's frame for P4 is measured where B stops.)
        phase = "B back to P3's end";
        transitFromAbove(kB, T_c_dB_P3_end, &P[2].q_nominal.back(), false, true, &g);
        T_c_n_P4 = seenOrFail(kB) * g;
      } else {
        T_c_n_P4 = T_c_dB_P3_end * T_dB_n_seated;
      }
    }
    graspFromB(T_c_n_P4);
    phase = "needle in A after P4";
    // P5 carries the needle through free space back to the cycle's start with the expected
    // grip: the grip is detected again before the next P1, where it matters.
    const geom::Pose T_dA_n5 = expectedGripA();
    phase = "P5";
    // It ends in free space, where the pull starts: held loosely there (nothing is grasped
    // or pierced; the precise settle took ~1 s of frames per stitch).
    follow(kA, P[4], [&](const geom::Pose& T_n0_n) { return geom::Pose(T_c_n0 * T_n0_n * T_dA_n5.inverse()); }, &T_dA_n5,
           true, opt.loose_factor);

    // 5. Tension.
    phase = "tension";
    tension(T_c_si, T_c_n0 * P[4].T_frame_tool.back() * T_dA_n5.inverse());
    rec->completed = true;
    homeA(&T_dA_n5);
  }

  // A completed attempt ends where the next starts: A at its home with the needle (in the
  // attempt's time, so that what this move does is the attempt's).
  void homeA(const geom::Pose* T_dA_n) {
    phase = "A back to its home";
    try {
      if (T_dA_n)
        toWaitingPoseA(*T_dA_n);
      else
        transit(kA, cell.arms[kA].q_home);
    } catch (const AttemptFailed& f) {
      throw HomeFailed{f};
    }
  }

  // The pull goes open loop through A's correction (its target in c fixed by the slot's
  // last measurement); the force sensor ends it.
  void tension(const geom::Pose& T_c_slot, const geom::Pose& T_c_dA_start) {
    const program::TensionStep& ts = prog.tension;
    const Eigen::Vector3d dir_c = T_c_slot.linear() * ts.direction_s;
    const double T = ts.max_travel / ts.speed;
    bool reached = false;
    withVisionPaused(kA, opt.pause_vision_in_tension, [&] {
      const double t0 = now();
      for (double t = opt.control_period; t < T + 1e-9 && !reached; t += opt.control_period) {
        geom::Pose target = T_c_dA_start;
        target.pretranslate(dir_c * ts.speed * t);
        if (opt.mode == ExecMode::Replay) {
          const Eigen::VectorXd q = seed(kA);
          // Replay has no camera: the pull is made in the nominal base frame.
          commandTool(kA, target, opt.control_period, &q);
        } else {
          commandTool(kA, target, opt.control_period);
        }
        tick(t0 + t);
        cell::Wrench w;
        check(drv.force_sensor->read(w));
        const double f = w.force.norm();
        rec->tension_force = f;
        rec->tension_travel = ts.speed * t;
        if (f > ts.force_limit)
          throw AttemptFailed{ExecFailure::TensionOutOfRange,
                              fmt::format("thread tension {:.2f} N above the limit {:.2f} N after {:.1f} mm", f,
                                          ts.force_limit, 1e3 * ts.speed * t)};
        reached = f >= ts.threshold;
      }
    });
    if (reached) return;
    throw AttemptFailed{ExecFailure::TensionOutOfRange,
                        fmt::format("thread tension {:.2f} N below the threshold {:.2f} N after the maximum travel "
                                    "{:.1f} mm",
                                    rec->tension_force, ts.threshold, 1e3 * ts.max_travel)};
  }

  // The cycle's initial state: B open and home, A holding the needle at its home.
  // Back to the cycle's initial state (A holding the needle, B open, both at home). A needle
  // held by B alone is handed back to A the way P4 does it; a needle no driver holds cannot
  // be restored.
  // Until every arm and needle driver answers again (a short outage), at most
  // device_recovery_timeout; then their faults are the restore's.
  void awaitDevices() {
    const double t_end = now() + opt.device_recovery_timeout;
    while (true) {
      bool ok = true;
      cell::ArmState a;
      cell::JawState j;
      for (int i = 0; i < 3 && ok; ++i) ok = drv.arms[i]->state(a).ok();
      for (int i = 0; i < 2 && ok; ++i) ok = drv.needle_drivers[i]->state(j).ok();
      if (ok || now() >= t_end) return;
      drv.clock->sleepUntil(now() + opt.control_period);
      if (cb && cb->stop_requested && cb->stop_requested()) return;
    }
  }

  void restore() {
    phase = "restoring the cycle's initial state";
    awaitDevices();
    const cell::JawState a = jawState(kA), b = jawState(kB);
    const bool a_closed = a == cell::JawState::Closed || a == cell::JawState::Closing;
    const bool b_closed = b == cell::JawState::Closed || b == cell::JawState::Closing;
    if (!a_closed && !b_closed) throw Unrecoverable{"neither driver holds the needle: it cannot be restored"};
    if (b_closed && !a_closed) {
      phase = "handing the needle back to A";
      geom::Pose g = closedGrip(needle, opt.jaws, grip_B, false);
      if (opt.mode == ExecMode::Full) {
        const auto found = presentAndDetect(kB, g, 3, true);
        if (!found) throw Unrecoverable{"the needle is in neither driver after the failed attempt"};
        g = *found;
        // Where B hands over: where P3 ends, in the sewing pose's frame.
        transitFromAbove(kB, T_c_sew() * prog.cycle[2].T_frame_tool.back() * g.inverse(), &prog.cycle[2].q_nominal.back(),
                         true, true, &g);
      }
      const geom::Pose T_c_n = use_vision ? geom::Pose(seenOrFail(kB) * g)
                                          : geom::Pose(T_c_sew() * prog.cycle[2].T_frame_tool.back());
      graspFromB(T_c_n);
    } else if (b_closed) {
      jaw(kB, false);  // both hold it: A keeps it
      if (use_vision)
        if (const auto T_c_dB = seenTool(kB)) approach(kB, *T_c_dB, backedOff(*T_c_dB), false);
    }
    transit(kB, cell.arms[kB].q_home);
    geom::Pose T_dA_n = expectedGripA();
    if (opt.mode == ExecMode::Full) {
      // The needle must be in A now.
      const std::optional<geom::Pose> found = presentAndDetect(kA, T_dA_n, 0, grip_A.has_value());
      if (!found) throw Unrecoverable{"the needle is not in driver A after the failed attempt: it cannot be restored"};
      T_dA_n = *found;
    }
    toWaitingPoseA(T_dA_n);
  }

  void stopArms() {
    for (int i = 0; i < 3; ++i) {
      cell::ArmState s;
      if (drv.arms[i]->state(s).ok()) drv.arms[i]->commandJoints(s.q, opt.control_period);
    }
  }

  RunSummary run(std::size_t first, std::size_t count, const RunCallbacks& callbacks) {
    cb = &callbacks;
    RunSummary summary;
    for (int i = 0; i < 3; ++i) check(drv.arms[i]->state(state[i]));
    const std::size_t n = prog.stitches.size();
    const std::size_t end = first >= n ? first : first + std::min(count, n - first);
    for (std::size_t s = first; s < end; ++s) {
      const program::Stitch& st = prog.stitches[s];
      StitchOutcome out;
      out.stitch = st.index;
      out.slot = st.slot;
      bool done = false, stop = false, abort = false;
      std::optional<AttemptFailed> home_failed;
      for (int a = 0; a <= prog.recovery.retries && !done && !stop && !abort; ++a) {
        AttemptRecord r;
        r.stitch = st.index;
        r.slot = st.slot;
        r.attempt = a;
        rec = &r;
        r.t_begin = now();
        try {
          attempt(st);
          done = true;
        } catch (const AttemptFailed& f) {
          r.failure = f.failure;
          r.message = phase + ": " + f.message;
          if (f.failure == ExecFailure::Interrupted) stop = true;
        } catch (const HomeFailed& h) {
          done = true;
          home_failed = h.cause;
        }
        if (!done && !stop) {
          try {
            restore();
          } catch (const Unrecoverable& u) {
            abort = true;
            summary.message = fmt::format("stitch {} (slot {}): {}", st.index + 1, st.slot, u.message);
          } catch (const AttemptFailed& f) {
            abort = true;
            if (f.failure == ExecFailure::Interrupted) stop = true;
            summary.message = fmt::format("stitch {} (slot {}): restoring the initial state failed: {}", st.index + 1,
                                          st.slot, f.message);
          }
        }
        // The attempt's time is what it moved, its restore (or A's way home) included: the
        // attempts of a run abut, and whatever the cell did is some attempt's.
        r.t_end = now();
        if (callbacks.scorer) r.score = callbacks.scorer->score(st, r.t_begin, r.t_end);
        rec = nullptr;
        if (stop) {
          stopArms();
          summary.status = RunSummary::Status::Interrupted;
          summary.message = fmt::format("interrupted during stitch {} (slot {})", st.index + 1, st.slot);
          // The unfinished stitch is neither journaled nor reported: a resumed run sews it.
          return summary;
        }
        out.attempts.push_back(r);
        if (callbacks.attempt_finished) callbacks.attempt_finished(r);
      }
      if (done) {
        out.result = StitchOutcome::Result::Done;
      } else if (abort || prog.recovery.on_failure == program::RecoveryPolicy::OnFailure::Abort) {
        out.result = StitchOutcome::Result::Aborted;
        if (summary.message.empty())
          summary.message = fmt::format("stitch {} (slot {}) failed {} time(s); the recovery policy aborts", st.index + 1,
                                        st.slot, out.attempts.size());
        abort = true;
      } else {
        out.result = StitchOutcome::Result::Skipped;
      }
      summary.stitches.push_back(out);
      if (callbacks.stitch_finished) callbacks.stitch_finished(out);
      if (abort) {
        stopArms();
        summary.status = RunSummary::Status::Aborted;
        return summary;
      }
      if (home_failed) {
        summary.status = home_failed->failure == ExecFailure::Interrupted ? RunSummary::Status::Interrupted
                                                                           : RunSummary::Status::Aborted;
        summary.message = home_failed->message;
        stopArms();
        return summary;
      }
    }
    return summary;
  }
};

Executor::Executor(const program::Program& program, const cell::CellConfig& cell, cell::Drivers& drivers,
                   ExecOptions options)
    : impl_(std::make_unique<Impl>(program, cell, drivers, std::move(options))) {}
Executor::~Executor() = default;

RunSummary Executor::run(std::size_t first, std::size_t count, const RunCallbacks& callbacks) {
  return impl_->run(first, count, callbacks);
}

}  // namespace stentsew::exec
