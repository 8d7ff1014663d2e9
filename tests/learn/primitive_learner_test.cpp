// The learning pipeline: on generated trials of a known path (noise, time warps, a spread
// that varies along the primitive) the learned reference reproduces the path, R is largest
// where the trials agree, the model is consistent (SPD covariances, durations = sum dt R);
// on the demonstration synthesiser's sets the learned P1 reproduces the noise-free nominal
// needle path over the piercing part (0.3 mm RMS, 1 deg RMS) and R is largest there.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include <fmt/format.h>

#include "demo/demo_fixtures.hpp"
#include "demo/io.hpp"
#include "geom/so3.hpp"
#include "learn/path_checks.hpp"
#include "learn/primitive_learner.hpp"

namespace stentsew::learn {
namespace {

using geom::Pose;

constexpr double kDeg = M_PI / 180;

// The known path: over s in [0, 1] a 30 x 20 x 10 mm sweep and a 60 deg turn about a
// tilted axis, starting from R0.
Pose truePose(double s) {
  static const Eigen::Matrix3d R0 = geom::expSO3(Eigen::Vector3d(0.3, -0.5, 1.0));
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 2).normalized();
  const Eigen::Vector3d p(0.03 * s, 0.02 * std::sin(M_PI * s), 0.01 * s * s);
  return geom::makePose(R0 * geom::expSO3(axis * (60 * kDeg) * s), p);
}

// How far a trial may deviate at phase s: wide at both ends, ~0 in the middle (0.35-0.65).
double deviationEnvelope(double s) {
  const double d = std::max(0.0, std::abs(s - 0.5) - 0.15) / 0.35;
  return d * d;
}

struct GeneratedTrials {
  std::vector<demo::PrimitiveSamples> trials;
  double duration = 0;
};

// `count` trials of the known path: duration T (1 +- spread), a monotone phase warp, a rigid
// offset scaled by the envelope (far_p m, far_r rad per axis), white measurement noise.
GeneratedTrials generate(unsigned seed, int count, double T, double warp, double far_p, double far_r,
                         double noise_p, double noise_r, double rate = 20) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1, 1);
  GeneratedTrials out;
  out.duration = T;
  for (int i = 0; i < count; ++i) {
    const double Ti = T * (1 + 0.1 * u(rng));
    const double e = warp * u(rng);
    const Eigen::Vector3d off_p(g(rng) * far_p, g(rng) * far_p, g(rng) * far_p);
    const Eigen::Vector3d off_r(g(rng) * far_r, g(rng) * far_r, g(rng) * far_r);
    demo::PrimitiveSamples s;
    s.primitive = 1;
    const int n = static_cast<int>(std::round(Ti * rate));
    for (int k = 0; k <= n; ++k) {
      const double tau = static_cast<double>(k) / n;
      const double phase = tau + e * std::sin(2 * M_PI * tau) / (2 * M_PI);
      const double w = deviationEnvelope(phase);
      Pose T_true = truePose(phase);
      const Eigen::Vector3d np(g(rng) * noise_p, g(rng) * noise_p, g(rng) * noise_p);
      const Eigen::Vector3d nr(g(rng) * noise_r, g(rng) * noise_r, g(rng) * noise_r);
      const Pose T = geom::makePose(T_true.linear() * geom::expSO3(w * off_r + nr),
                                    T_true.translation() + w * off_p + np);
      s.t.push_back(k / rate);
      s.T_ref_x.push_back(T);
    }
    out.trials.push_back(std::move(s));
  }
  return out;
}

void expectConsistent(const Primitive& p, const LearnOptions& o) {
  ASSERT_GE(p.K, o.cv.k_min);
  ASSERT_LE(p.K, o.cv.k_max);
  ASSERT_EQ(p.gmm.components(), p.K);
  EXPECT_NO_THROW(p.gmm.validate());
  EXPECT_FALSE(p.cv_ks.empty());
  const std::size_t n = p.t.size();
  ASSERT_GE(n, 2u);
  ASSERT_EQ(p.mean.size(), n);
  ASSERT_EQ(p.covariance.size(), n);
  ASSERT_EQ(p.speed_ratio.size(), n);
  ASSERT_EQ(p.t_scaled.size(), n);
  EXPECT_DOUBLE_EQ(p.t.front(), 0);
  EXPECT_DOUBLE_EQ(p.t.back(), p.duration_demo);
  double scaled = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) {
      EXPECT_GT(p.t[k], p.t[k - 1]);
      EXPECT_LE(p.t[k] - p.t[k - 1], 1 / o.control_rate + 1e-12);
      scaled += (p.t[k] - p.t[k - 1]) * p.speed_ratio[k - 1];
      EXPECT_NEAR(p.t_scaled[k], scaled, 1e-12);
    }
    EXPECT_LE((p.covariance[k] - p.covariance[k].transpose()).cwiseAbs().maxCoeff(), 1e-15);
    Eigen::LLT<Matrix6d> llt(p.covariance[k]);
    EXPECT_EQ(llt.info(), Eigen::Success) << "step " << k;
    const double R = p.speed_ratio[k];
    EXPECT_TRUE(R == o.speed.slow || R == o.speed.medium || R == o.speed.fast) << R;
  }
  EXPECT_NEAR(p.duration_scaled, scaled, 1e-12);
}

TEST(KarcherMean, SymmetricPerturbationsAverageToTheCentre) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Matrix3d R0 = geom::expSO3(Eigen::Vector3d(g(rng), g(rng), g(rng)));
    std::vector<Eigen::Matrix3d> Rs;
    for (int i = 0; i < 6; ++i) {
      const Eigen::Vector3d w = 0.4 * Eigen::Vector3d(g(rng), g(rng), g(rng));
      Rs.push_back(R0 * geom::expSO3(w));
      Rs.push_back(R0 * geom::expSO3(-w));
    }
    EXPECT_LT(geom::rotationAngle(karcherMean(Rs).transpose() * R0), 1e-9);
  }
}

TEST(KarcherMean, IsTheZeroOfTheMeanLogarithm) {
  std::mt19937 rng(9);
  std::normal_distribution<double> g;
  std::vector<Eigen::Matrix3d> Rs;
  const Eigen::Matrix3d R0 = geom::expSO3(Eigen::Vector3d(2.0, -1, 0.5));
  for (int i = 0; i < 20; ++i) Rs.push_back(R0 * geom::expSO3(0.5 * Eigen::Vector3d(g(rng), g(rng), g(rng))));
  const Eigen::Matrix3d M = karcherMean(Rs);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& R : Rs) sum += geom::logSO3(M.transpose() * R);
  EXPECT_LT(sum.norm() / Rs.size(), 1e-11);
  // Not the chordal mean: for spread this wide they differ measurably.
  Eigen::Matrix3d chordal = Eigen::Matrix3d::Zero();
  for (const auto& R : Rs) chordal += R;
  EXPECT_GT(geom::rotationAngle(geom::orthonormalize(chordal).transpose() * M), 1e-6);
}

TEST(LearnPrimitive, ReproducesAKnownPathAndSlowsDownWhereTrialsAgree) {
  LearnOptions o;
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    o.cv.em.seed = seed;
    const GeneratedTrials g = generate(seed, 5, 4.0, 0.3, 0.004, 0.15, 0.0001, 0.002);
    const PrimitiveFit f = learnPrimitive(1, g.trials, o);
    ASSERT_TRUE(f.ok) << f.message;
    const Primitive& p = f.primitive;
    expectConsistent(p, o);
    EXPECT_EQ(p.tool, demo::movingTool(1));
    EXPECT_EQ(p.frame, demo::referenceFrame(1));
    EXPECT_EQ(p.trials, 5);
    EXPECT_EQ(f.demos.size(), 5u);
    EXPECT_NEAR(p.duration_demo, g.duration, 0.1 * g.duration);

    // The middle part (where the trials agree, up to noise) against the truth.
    std::vector<Pose> known;
    for (double s = 0.38; s <= 0.62; s += 0.01) known.push_back(truePose(s));
    const testing::PathMatch m = testing::matchPath(known, p.t, p.mean);
    // GMR with K components is close to K linear pieces: on this path (length ~40 mm,
    // curvature up to 0.22 / mm where y bends) the chord sag kappa (L / K)^2 / 8 bounds the
    // error, plus the averaged noise and offsets (~0.1 mm).
    const double sag = 0.22e3 * std::pow(0.040 / p.K, 2) / 8;
    EXPECT_LT(m.max_position, sag + 0.0001) << "K = " << p.K;
    EXPECT_LT(m.rms_position, 0.7 * sag + 0.0001) << "K = " << p.K;
    EXPECT_LT(m.rms_rotation_deg, 1.0);
    // Before the GMM, the aligned demonstrations' mean is at the noise level.
    std::vector<Pose> aligned_mean;
    for (std::size_t j = 0; j < f.demos[0].t.size(); ++j) {
      geom::Vector6d x = geom::Vector6d::Zero();
      for (const auto& d : f.demos) x += d.x[j] / f.demos.size();
      aligned_mean.push_back(geom::makePose(p.R_mean * geom::expSO3(x.tail<3>()), x.head<3>()));
    }
    const testing::PathMatch ma = testing::matchPath(known, f.demos[0].t, aligned_mean);
    EXPECT_LT(ma.rms_position, 0.0001);
    EXPECT_LT(ma.rms_rotation_deg, 0.2);
    // Matched in order and spread over a proportionate part of the learned trajectory.
    EXPECT_GT(m.matched_t.back() - m.matched_t.front(), 0.5 * 0.24 * p.duration_demo);

    // R: the agreeing middle is slow (2); the wide ends are faster.
    double r_mid_min = INFINITY, r_end_max = 0, r_end_min = INFINITY;
    for (std::size_t k = 0; k < p.t.size(); ++k) {
      const double s = p.t[k] / p.duration_demo;
      if (s > 0.4 && s < 0.6) r_mid_min = std::min(r_mid_min, p.speed_ratio[k]);
      if (s < 0.1 || s > 0.9) {
        r_end_max = std::max(r_end_max, p.speed_ratio[k]);
        r_end_min = std::min(r_end_min, p.speed_ratio[k]);
      }
    }
    EXPECT_EQ(r_mid_min, o.speed.slow);
    EXPECT_LT(r_end_min, o.speed.slow);
    const double r_max = *std::max_element(p.speed_ratio.begin(), p.speed_ratio.end());
    EXPECT_EQ(r_max, r_mid_min);
  }
}

TEST(LearnPrimitive, SpreadsMeasureTheGeneratedVariation) {
  // Identical timing and offsets of a known size (per-axis sd far_p, full at the ends): the
  // RMS spread at the ends is about sqrt(3) far_p (8 trials: within a factor 2), and at the
  // noise level in the middle where the envelope is 0.
  LearnOptions o;
  const double far_p = 0.004;
  const GeneratedTrials g = generate(11, 8, 3.0, 0.0, far_p, 0.0, 0.00002, 0.0);
  const PrimitiveFit f = learnPrimitive(2, g.trials, o);
  ASSERT_TRUE(f.ok) << f.message;
  const Primitive& p = f.primitive;
  EXPECT_GT(p.translation_spread.front(), 0.4 * std::sqrt(3.0) * far_p);
  EXPECT_LT(p.translation_spread.front(), 2.0 * std::sqrt(3.0) * far_p);
  const std::size_t mid = p.t.size() / 2;
  // In the middle only DTW's quantisation to whole samples remains: under one sample's
  // motion (there ~31.6 mm and 60 deg over the ~60 samples of the primitive).
  const double samples = p.duration_demo * 20;
  EXPECT_LT(p.translation_spread[mid], 0.0316 / samples);
  EXPECT_LT(p.rotation_spread_deg[mid], 60 / samples);
}

TEST(LearnPrimitive, GmmIsInTheFileUnitsAndItsRegressionMatchesTheTrajectory) {
  LearnOptions o;
  const GeneratedTrials g = generate(5, 5, 3.0, 0.2, 0.003, 0.1, 0.0001, 0.002);
  const PrimitiveFit f = learnPrimitive(3, g.trials, o);
  ASSERT_TRUE(f.ok) << f.message;
  const Primitive& p = f.primitive;
  // Component time means lie inside the data's time support: the primitive plus the boundary
  // reflection (0.1 of the duration at each end); positions inside the data's range.
  for (int k = 0; k < p.K; ++k) {
    EXPECT_GE(p.gmm.means[k][0], -0.1 * p.duration_demo);
    EXPECT_LE(p.gmm.means[k][0], 1.1 * p.duration_demo);
    EXPECT_LT(p.gmm.means[k].segment<3>(1).norm(), 0.06);
  }
  // GMR of the written GMM gives the written trajectory.
  const Gmr gmr(p.gmm);
  for (std::size_t k = 0; k < p.t.size(); k += 7) {
    const GmrPoint q = gmr.at(p.t[k]);
    EXPECT_LT((q.mean.head<3>() - p.mean[k].translation()).norm(), 1e-12);
    EXPECT_LT(geom::rotationAngle((p.R_mean * geom::expSO3(q.mean.tail<3>())).transpose() * p.mean[k].linear()),
              1e-9);
    EXPECT_LT((q.covariance - p.covariance[k]).cwiseAbs().maxCoeff(), 1e-15);
  }
  // The held-out log-likelihood of the chosen K is the best one.
  const auto best = std::max_element(p.cv_log_likelihood.begin(), p.cv_log_likelihood.end());
  EXPECT_EQ(p.cv_ks[best - p.cv_log_likelihood.begin()], p.K);
}

TEST(LearnPrimitive, ResultDoesNotDependOnTheUnitsOfTheFrameOrigin) {
  // Moving the reference frame's origin by 1 m shifts the reference by 1 m and nothing else
  // (standardisation keeps EM from seeing the offset).
  LearnOptions o;
  GeneratedTrials g = generate(8, 5, 3.0, 0.2, 0.003, 0.1, 0.0001, 0.002);
  const PrimitiveFit a = learnPrimitive(1, g.trials, o);
  const Eigen::Vector3d shift(1.0, -0.5, 0.25);
  for (auto& t : g.trials)
    for (auto& T : t.T_ref_x) T.translation() += shift;
  const PrimitiveFit b = learnPrimitive(1, g.trials, o);
  ASSERT_TRUE(a.ok && b.ok);
  ASSERT_EQ(a.primitive.K, b.primitive.K);
  ASSERT_EQ(a.primitive.t.size(), b.primitive.t.size());
  for (std::size_t k = 0; k < a.primitive.t.size(); ++k) {
    EXPECT_LT((b.primitive.mean[k].translation() - a.primitive.mean[k].translation() - shift).norm(), 1e-7);
    EXPECT_EQ(a.primitive.speed_ratio[k], b.primitive.speed_ratio[k]);
  }
}

// The synthesiser's P1 against the learned P1 over the piercing part (nominal time
// [t0, t1] = [0.5 D1, D1], the end included):
//  - path: every nominal pose matched to the nearest learned pose (blind to timing);
//  - timed, against the nominal: the learned pose at t against the nominal at the same
//    normalised time t / D (D the learned, D1 the nominal duration);
//  - timed, against the data: the learned pose at t against the mean of the aligned
//    demonstrations at t (what GMR should reproduce, independent of the GMM);
//  - the final pose against the nominal final pose (an overshoot shows here);
// and R over the matched part is the largest of the primitive.
struct TimedError {
  double rms_position = 0, rms_rotation_deg = 0;
};
struct P1Check {
  testing::PathMatch match;
  TimedError timed_nominal, timed_data;
  double r_piercing_min = INFINITY, r_outside_min = INFINITY, r_max = 0;
  double piercing_begin = 0, piercing_end = 0;  // learned time of the matches
  geom::PoseError end;
};

Pose atTime(const std::vector<double>& t, const std::vector<Pose>& T, double tq) {
  const std::size_t j = std::clamp<std::size_t>(std::upper_bound(t.begin(), t.end(), tq) - t.begin(), 1, t.size() - 1);
  return geom::interpolate(T[j - 1], T[j], std::clamp((tq - t[j - 1]) / (t[j] - t[j - 1]), 0.0, 1.0));
}

P1Check checkP1(const demo::SynthResult& nominal, const Primitive& p1, const std::vector<AlignedDemo>& demos) {
  const demo::PrimitiveSamples& nom = nominal.nominal[0];
  const double D1 = nom.t.back();
  std::vector<Pose> piercing;
  for (std::size_t j = 0; j < nom.size(); ++j)
    if (nom.t[j] >= nominal.piercing.first && nom.t[j] <= nominal.piercing.second) piercing.push_back(nom.T_ref_x[j]);
  P1Check c;
  c.match = testing::matchPath(piercing, p1.t, p1.mean);
  c.end = geom::poseError(p1.mean.back(), nom.T_ref_x.back());
  c.piercing_begin = *std::min_element(c.match.matched_t.begin(), c.match.matched_t.end());
  c.piercing_end = *std::max_element(c.match.matched_t.begin(), c.match.matched_t.end());
  // The aligned demonstrations' mean (chart average) on their common time axis.
  std::vector<Pose> data_mean;
  for (std::size_t j = 0; j < demos.front().t.size(); ++j) {
    geom::Vector6d x = geom::Vector6d::Zero();
    for (const auto& d : demos) x += d.x[j] / static_cast<double>(demos.size());
    data_mean.push_back(geom::makePose(p1.R_mean * geom::expSO3(x.tail<3>()), x.head<3>()));
  }
  double np = 0, nr = 0, dp = 0, dr = 0;
  int count = 0;
  for (std::size_t k = 0; k < p1.t.size(); ++k) {
    const double u = p1.t[k] / p1.duration_demo;
    if (u < nominal.piercing.first / D1 || u > nominal.piercing.second / D1 + 1e-12) continue;
    const geom::PoseError en = geom::poseError(p1.mean[k], atTime(nom.t, nom.T_ref_x, u * D1));
    const geom::PoseError ed = geom::poseError(p1.mean[k], atTime(demos.front().t, data_mean, p1.t[k]));
    np += en.translation * en.translation;
    nr += en.rotation * en.rotation;
    dp += ed.translation * ed.translation;
    dr += ed.rotation * ed.rotation;
    ++count;
  }
  c.timed_nominal = {std::sqrt(np / count), std::sqrt(nr / count) / kDeg};
  c.timed_data = {std::sqrt(dp / count), std::sqrt(dr / count) / kDeg};
  for (std::size_t k = 0; k < p1.t.size(); ++k) {
    const double R = p1.speed_ratio[k];
    c.r_max = std::max(c.r_max, R);
    if (p1.t[k] >= c.piercing_begin && p1.t[k] <= c.piercing_end)
      c.r_piercing_min = std::min(c.r_piercing_min, R);
    else
      c.r_outside_min = std::min(c.r_outside_min, R);
  }
  return c;
}

// `timed_nominal`: whether the demonstrations' mean timing is the nominal one (no per-trial
// phase warp; only durations scaled), so that the timed comparison with the nominal applies.
// With warps, the mean of a few trials' warps is not zero, the data's timing differs from the
// nominal's (degrees mid-piercing), and the timed comparison is made against the data.
void expectP1Reproduced(const P1Check& c, const Primitive& p1, double nominal_piercing_s, double nominal_p1_s,
                        bool timed_nominal) {
  EXPECT_LT(c.match.rms_position, 0.0003) << "max " << c.match.max_position;
  EXPECT_LT(c.match.rms_rotation_deg, 1.0) << "max " << c.match.max_rotation_deg;
  // The matches cover a part of the learned P1 proportionate to the piercing's share.
  EXPECT_GT(c.piercing_end - c.piercing_begin, 0.6 * nominal_piercing_s / nominal_p1_s * p1.duration_demo);
  EXPECT_LT(c.timed_data.rms_position, 0.0003);
  EXPECT_LT(c.timed_data.rms_rotation_deg, 1.0);
  if (timed_nominal) {
    EXPECT_LT(c.timed_nominal.rms_position, 0.0003);
    EXPECT_LT(c.timed_nominal.rms_rotation_deg, 1.0);
  }
  // The end pose: no overshoot past the demonstrated end (the aligned trials end within
  // ~0.2 deg of the nominal end).
  EXPECT_LT(c.end.translation, 0.0003);
  EXPECT_LT(c.end.rotation / kDeg, 1.0);
  EXPECT_EQ(c.r_piercing_min, c.r_max) << "R is largest (slowest) over the piercing";
  EXPECT_LT(c.r_outside_min, c.r_max) << "and smaller somewhere else";
}

void printP1(const std::string& what, const P1Check& c, const Primitive& p1) {
  std::printf("%s: P1 K = %d; piercing path RMS %.3f mm, %.3f deg; timed vs nominal %.3f mm, %.3f deg; timed vs "
              "data %.3f mm, %.3f deg; end %.3f mm, %.3f deg; R piercing %g, elsewhere down to %g\n",
              what.c_str(), p1.K, 1e3 * c.match.rms_position, c.match.rms_rotation_deg,
              1e3 * c.timed_nominal.rms_position, c.timed_nominal.rms_rotation_deg, 1e3 * c.timed_data.rms_position,
              c.timed_data.rms_rotation_deg, 1e3 * c.end.translation, c.end.rotation / kDeg, c.r_piercing_min,
              c.r_outside_min);
}

TEST(LearnPrimitives, ShippedDemonstrationsReproduceTheNominalPiercing) {
  const std::string dir = std::string(STENTSEW_SOURCE_DIR) + "/demos";
  const demo::ReadResult read = demo::readDemoSet(dir);
  ASSERT_TRUE(read.set.meta.synthetic) << "the shipped demonstrations are synthetic";
  const LearnResult r = learnPrimitives(read.set, LearnOptions{});
  ASSERT_TRUE(r.ok) << r.message;
  for (const auto& p : r.primitives) expectConsistent(p, LearnOptions{});
  // The nominal (noise-free, no per-trial variation) path: the synthesiser with its
  // documented defaults; it depends neither on the seed nor on the mandrel's camera pose.
  const demo::SynthOptions defaults;
  const demo::SynthResult nominal = demo::synthesiseDemos(defaults, read.set.meta, testing::testMandrelPose());
  const Primitive& p1 = r.primitives[0];
  EXPECT_NEAR(p1.duration_demo, defaults.durations[0], defaults.duration_spread * defaults.durations[0]);
  const P1Check c = checkP1(nominal, p1, r.demos[0]);
  // The shipped set's mean timing happens to be close to the nominal one: timed too.
  expectP1Reproduced(c, p1, nominal.piercing.second - nominal.piercing.first, defaults.durations[0], true);
  printP1("shipped demos", c, p1);
}

TEST(LearnPrimitives, FreshSynthesisedSetsReproduceTheNominalPiercing) {
  struct Case {
    unsigned seed;
    int trials;
    double noise_scale;
    bool warp;
  };
  for (const Case& k : {Case{7, 5, 1.0, true}, Case{7, 5, 1.5, true}, Case{21, 8, 2.0, true}, Case{3, 5, 1.5, true},
                        Case{11, 5, 2.0, true}, Case{7, 5, 1.5, false}, Case{13, 5, 2.0, false}}) {
    const std::string what = fmt::format("seed {}, {} trials, noise x{:.1f}{}", k.seed, k.trials, k.noise_scale,
                                         k.warp ? "" : ", no phase warp");
    SCOPED_TRACE(what);
    demo::SynthOptions o;
    o.seed = k.seed;
    o.trials = k.trials;
    o.position_noise *= k.noise_scale;
    o.rotation_noise *= k.noise_scale;
    if (k.noise_scale > 1) o.far_position *= 1.3;
    if (!k.warp) o.time_warp = 0;
    const demo::SynthResult s = testing::synthSet(o);
    LearnOptions lo;
    lo.cv.em.seed = k.seed;
    const LearnResult r = learnPrimitives(s.set, lo);
    ASSERT_TRUE(r.ok) << r.message;
    for (const auto& p : r.primitives) {
      expectConsistent(p, lo);
      EXPECT_EQ(p.trials, k.trials);
    }
    const P1Check c = checkP1(s, r.primitives[0], r.demos[0]);
    expectP1Reproduced(c, r.primitives[0], s.piercing.second - s.piercing.first, o.durations[0], !k.warp);
    printP1(what, c, r.primitives[0]);
  }
}

}  // namespace
}  // namespace stentsew::learn
