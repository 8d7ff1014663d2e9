#include "demo/synthesiser.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>

#include "demo/io.hpp"
#include "geom/so3.hpp"

namespace stentsew::demo {

namespace {

using Eigen::Vector3d;
using geom::Pose;
using V6 = geom::Vector6d;

// Minimum-jerk (quintic) profile on [0, 1].
double smooth(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

double phaseIn(double s, double a, double b) { return std::clamp((s - a) / (b - a), 0.0, 1.0); }

Pose translation(double x, double y, double z) {
  Pose T = Pose::Identity();
  T.translation() = Vector3d(x, y, z);
  return T;
}

Pose offset(const V6& d, double w = 1.0) { return geom::poseExp(w * d); }

vision::NeedleOffset operator+(const vision::NeedleOffset& a, const vision::NeedleOffset& b) {
  return {a.tx + b.tx, a.rx + b.rx, a.ry + b.ry, a.rz + b.rz};
}

// Random numbers defined by the standard alone (std::mt19937 is specified exactly; the
// distributions of the standard library are not), so a seed gives the same files everywhere.
class Random {
 public:
  explicit Random(unsigned seed) : gen_(seed) {}
  double uniform() { return (double(gen_()) + 0.5) / 4294967296.0; }  // (0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double normal() {  // Box-Muller
    const double u1 = uniform(), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  }
  Vector3d normal3(double sigma) { return sigma * Vector3d(normal(), normal(), normal()); }
  V6 pose6(double sigma_p, double sigma_r) {
    V6 v;
    v << normal3(sigma_p), normal3(sigma_r);
    return v;
  }
  std::size_t index(std::size_t n) { return std::min<std::size_t>(n - 1, std::size_t(uniform() * double(n))); }

 private:
  std::mt19937 gen_;
};

// Per-trial variation; all zero (and durations nominal) gives the nominal demonstration.
struct TrialParams {
  std::array<double, 5> duration{};
  std::array<double, 5> warp{};
  V6 contact = V6::Zero();   // the whole stitch, in s0
  V6 far = V6::Zero();       // P1 start pose (body frame of the needle)
  V6 handover = V6::Zero();  // P3 end / P4 needle pose
  V6 detour = V6::Zero();    // P5 mid-course
  V6 end = V6::Zero();       // P5 end relative to the cycle's start pose
  V6 b_wait = V6::Zero();    // B's waiting pose in P1 and its retreat in P5
  V6 a_back = V6::Zero();    // A's retreat in P3
  vision::NeedleOffset grip, approach;  // A's grip, and its deviation when closing in P4
};

struct State {
  Pose n, dA, dB;  // in s0
};

// The nominal stitch geometry in the slot frame s0 (see synthesiser.hpp).
class StitchModel {
 public:
  StitchModel(const vision::NeedleModel& needle, double stitch_length) : needle_(needle) {
    const double r = needle.radius, half = stitch_length / 2;
    if (!(stitch_length > 0) || half >= r)
      throw std::invalid_argument("synthesiseDemos: stitch_length must be in (0, 2 * needle radius)");
    h_ = std::sqrt(r * r - half * half);
    const double theta_entry = std::atan2(-h_, -half), theta_exit = std::atan2(-h_, half);
    alpha_entry_ = theta_entry - needle.arc;                       // tip at the entry point
    const double alpha_tip_out = alpha_entry_ + (theta_exit - theta_entry);
    alpha_grasp_ = alpha_tip_out + 25 * M_PI / 180;               // tip emerged: B grasps
    alpha_pull_ = alpha_grasp_ + 10 * M_PI / 180;                 // end of P2
    alpha_out_ = alpha_tip_out + needle.arc + 15 * M_PI / 180;    // swage clear of the fabric
    N_start_ = needleAt(alpha_entry_ - 0.45);
    N_start_.translation() += Vector3d(-0.008, 0, 0.012);
    N_handover_ = needleAt(alpha_out_ + 0.7);
    N_handover_.translation() += Vector3d(0.004, 0, 0.014);
    vision::NeedleModel b = needle;
    b.grip_angle = needle.arc - 0.2;  // B holds 0.2 rad from the tip, from the other side
    T_dB_n_ = Pose(Eigen::AngleAxisd(M_PI, Vector3d::UnitY())) * b.T_d_n_nominal();
  }

  // The needle turned by alpha about its centre c = (0, 0, h), z_n = -y_s0.
  Pose needleAt(double alpha) const {
    Eigen::Matrix3d R;
    R.col(0) = Vector3d(std::cos(alpha), 0, std::sin(alpha));
    R.col(1) = Vector3d(-std::sin(alpha), 0, std::cos(alpha));
    R.col(2) = Vector3d(0, -1, 0);
    return geom::makePose(R, Vector3d(0, 0, h_));
  }

  Pose cycleStart(const TrialParams& p) const { return offset(p.contact) * N_start_ * offset(p.far); }

  static constexpr double kTouch = 0.5, kPierce = 0.55;  // P1 phases: contact, piercing starts

  // The scene at phase s in [0, 1] of a primitive.
  State at(const TrialParams& p, int primitive, double s) const {
    const Pose Ec = offset(p.contact);
    const Pose T_n_dA = vision::T_d_n(needle_, p.grip).inverse();
    const Pose T_n_dB = T_dB_n_.inverse();
    State x;
    switch (primitive) {
      case 1: {
        if (s < kTouch) {
          const double u = smooth(s / kTouch);
          x.n = Ec * geom::interpolate(N_start_, needleAt(alpha_entry_), u) * offset(p.far, (1 - u) * (1 - u));
        } else {
          x.n = Ec * needleAt(alpha_entry_ + (alpha_grasp_ - alpha_entry_) * smooth(phaseIn(s, kPierce, 1)));
        }
        x.dA = x.n * T_n_dA;
        const Pose grasp = Ec * needleAt(alpha_grasp_) * T_n_dB;
        const Pose wait = grasp * translation(-0.012, 0, 0) * offset(p.b_wait);
        x.dB = geom::interpolate(wait, grasp, smooth(phaseIn(s, 0.6, 1)));
        break;
      }
      case 2:
        x.n = Ec * needleAt(alpha_grasp_ + (alpha_pull_ - alpha_grasp_) * smooth(s));
        x.dA = x.n * T_n_dA;
        x.dB = x.n * T_n_dB;
        break;
      case 3: {
        const Pose out = Ec * needleAt(alpha_out_);
        if (s < 0.6)
          x.n = Ec * needleAt(alpha_pull_ + (alpha_out_ - alpha_pull_) * smooth(s / 0.6));
        else {
          const double u = smooth(phaseIn(s, 0.6, 1));
          x.n = geom::interpolate(out, Ec * N_handover_, u) * offset(p.handover, u * u);
        }
        x.dB = x.n * T_n_dB;
        const Pose release = Ec * needleAt(alpha_pull_) * T_n_dA;
        const Pose back = release * translation(-0.012, 0, 0.004) * offset(p.a_back);
        const Pose pre = handover(p) * approachGrip(p).inverse();
        x.dA = s < 0.4 ? geom::interpolate(release, back, smooth(s / 0.4))
                       : geom::interpolate(back, pre, smooth(phaseIn(s, 0.4, 1)));
        break;
      }
      case 4:
        x.n = handover(p);
        x.dB = x.n * T_n_dB;
        x.dA = x.n * geom::interpolate(approachGrip(p).inverse(), T_n_dA, smooth(s));
        break;
      case 5: {
        const Pose start = handover(p), target = cycleStart(p) * offset(p.end);
        const double bump = std::pow(std::sin(M_PI * s), 2);
        x.n = geom::interpolate(start, target, smooth(s)) * offset(p.detour, bump);
        x.dA = x.n * T_n_dA;
        const Pose hold = start * T_n_dB;
        x.dB = geom::interpolate(hold, hold * translation(-0.015, 0, 0) * offset(p.b_wait), smooth(s));
        break;
      }
      default: throw std::logic_error("StitchModel::at: primitive 1..5");
    }
    return x;
  }

  // The tool a primitive learns, in its reference frame (primitive_frames.hpp).
  Pose inReference(const TrialParams& p, int primitive, const State& x) const {
    switch (primitive) {
      case 1: case 3: return x.n;
      case 2: return x.dB;
      case 4: return x.n.inverse() * x.dA;
      default: return cycleStart(p).inverse() * x.n;
    }
  }

 private:
  Pose handover(const TrialParams& p) const { return offset(p.contact) * N_handover_ * offset(p.handover); }
  Pose approachGrip(const TrialParams& p) const {
    const vision::NeedleOffset settle{0.0008, 0.0, 0.08, 0.12};  // m, rad: A closes off its final grip
    return vision::T_d_n(needle_, p.grip + settle + p.approach);
  }

  vision::NeedleModel needle_;
  double h_ = 0, alpha_entry_ = 0, alpha_grasp_ = 0, alpha_pull_ = 0, alpha_out_ = 0;
  Pose N_start_, N_handover_, T_dB_n_;
};

double warpPhase(double tau, double e) { return std::clamp(tau + e * std::sin(2 * M_PI * tau) / (2 * M_PI), 0.0, 1.0); }

TrialParams drawTrial(Random& rng, const SynthOptions& o) {
  TrialParams p;
  for (int k = 0; k < 5; ++k) {
    p.duration[k] = o.durations[k] * rng.uniform(1 - o.duration_spread, 1 + o.duration_spread);
    p.warp[k] = rng.uniform(-o.time_warp, o.time_warp);
  }
  p.contact = rng.pose6(o.contact_position, o.contact_rotation);
  p.far = rng.pose6(o.far_position, o.far_rotation);
  p.handover = rng.pose6(o.far_position, o.far_rotation);
  p.detour = rng.pose6(o.far_position, o.far_rotation / 2);
  p.end = rng.pose6(o.far_position / 6, o.far_rotation / 6);
  p.b_wait = rng.pose6(o.far_position, o.far_rotation);
  p.a_back = rng.pose6(o.far_position, o.far_rotation);
  const double gp = o.contact_position, gr = o.contact_rotation;
  p.grip = {gp * rng.normal(), gr * rng.normal(), gr * rng.normal(), gr * rng.normal()};
  p.approach = {o.far_position / 6 * rng.normal(), o.far_rotation / 6 * rng.normal(),
                o.far_rotation / 4 * rng.normal(), o.far_rotation / 4 * rng.normal()};
  return p;
}

Pose noisy(Random& rng, const Pose& T, const SynthOptions& o) {
  Pose out = T * geom::makePose(geom::expSO3(rng.normal3(o.rotation_noise)), Vector3d::Zero());
  out.translation() += rng.normal3(o.position_noise);
  return out;
}

// Short spurious flips of a jaw signal away from the true events, and one bounce right after
// a true event; each shorter than 0.1 s (below the segmenter's default debounce of 0.15 s).
void addGlitches(Random& rng, Trial& tr, const std::vector<std::size_t>& events, double rate) {
  const std::size_t n = tr.size();
  const std::size_t len_max = std::size_t(std::floor(0.1 * rate + 1e-9));
  if (len_max == 0 || n < 10) return;
  const double clear = 0.5;  // s, from any event, any other glitch and the trial's ends
  std::vector<std::size_t> placed;
  for (int g = 0, tries = 0; g < 3 && tries < 100; ++tries) {
    const std::size_t i = 1 + rng.index(n - 2 - len_max);
    const std::size_t len = 1 + rng.index(len_max);
    bool ok = tr.t[i] > clear && tr.t[i + len] < tr.t.back() - clear;
    for (std::size_t e : events) ok = ok && std::abs(tr.t[i] - tr.t[e]) > clear;
    for (std::size_t e : placed) ok = ok && std::abs(tr.t[i] - tr.t[e]) > clear;
    if (!ok) continue;
    placed.push_back(i);
    auto& jaw = rng.uniform() < 0.5 ? tr.jaw_A : tr.jaw_B;
    for (std::size_t k = i; k < i + len; ++k) jaw[k] = !jaw[k];
    ++g;
  }
  const std::size_t e = events[rng.index(events.size())];
  if (e + 2 < n) {
    auto& jaw = tr.jaw_A[e] != tr.jaw_A[e - 1] ? tr.jaw_A : tr.jaw_B;
    jaw[e + 1] = !jaw[e + 1];
  }
}

}  // namespace

SynthResult synthesiseDemos(const SynthOptions& o, const DemoMeta& meta, const Pose& T_c_m0) {
  if (o.trials < 1) throw std::invalid_argument("synthesiseDemos: trials must be >= 1");
  if (!(meta.rate > 0)) throw std::invalid_argument("synthesiseDemos: rate must be positive");
  for (double d : o.durations)
    if (!(d > 0)) throw std::invalid_argument("synthesiseDemos: durations must be positive");
  if (!(o.duration_spread >= 0 && o.duration_spread < 1) || !(o.time_warp >= 0 && o.time_warp < 1))
    throw std::invalid_argument("synthesiseDemos: duration_spread and time_warp must be in [0, 1)");
  const StitchModel model(meta.needle, o.stitch_length);
  const Pose T_c_s0 = T_c_m0 * meta.T_m_s0;
  Random rng(o.seed);
  Random glitch_rng(o.seed ^ 0x9e3779b9u);  // separate, so glitches leave the poses unchanged

  SynthResult out;
  out.set.meta = meta;
  out.set.meta.synthetic = true;
  if (out.set.meta.generator.empty())
    out.set.meta.generator = "stentsew::demo::synthesiseDemos (seed " + std::to_string(o.seed) + ")";

  TrialParams nominal;
  nominal.duration = o.durations;
  for (int k = 1; k <= 5; ++k) {
    const double D = o.durations[k - 1];
    const std::size_t n = std::size_t(std::lround(D * meta.rate)) + 1;
    PrimitiveSamples& ps = out.nominal[k - 1];
    ps.primitive = k;
    for (std::size_t j = 0; j < n; ++j) {
      const double s = double(j) / double(n - 1);
      ps.t.push_back(s * D);
      ps.T_ref_x.push_back(model.inReference(nominal, k, model.at(nominal, k, s)));
    }
  }
  out.piercing = {StitchModel::kTouch * o.durations[0], o.durations[0]};

  for (int trial = 0; trial < o.trials; ++trial) {
    const TrialParams p = drawTrial(rng, o);
    std::array<double, 6> start{};
    for (int k = 0; k < 5; ++k) start[k + 1] = start[k] + p.duration[k];
    Trial tr;
    tr.file = trialFileName(std::size_t(trial));
    std::vector<std::size_t> events;
    int last = 1;
    for (std::size_t i = 0;; ++i) {
      const double t = double(i) / meta.rate;
      if (t > start[5] + 1e-9) break;
      int k = 1;
      while (k < 5 && t >= start[k] - 1e-12) ++k;
      if (k != last) events.push_back(i);
      last = k;
      const double s = warpPhase((t - start[k - 1]) / p.duration[k - 1], p.warp[k - 1]);
      const State x = model.at(p, k, s);
      const PrimitiveStatus st = tableStatus(k);
      tr.push(t, noisy(rng, T_c_s0 * x.dA, o), st.jaw_A, noisy(rng, T_c_s0 * x.dB, o), st.jaw_B,
              noisy(rng, T_c_m0, o), st.holder, noisy(rng, T_c_s0 * x.n, o));
    }
    if (o.jaw_glitches && events.size() == 4) addGlitches(glitch_rng, tr, events, meta.rate);
    out.set.trials.push_back(std::move(tr));
  }
  return out;
}

}  // namespace stentsew::demo
