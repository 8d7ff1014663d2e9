// primitives/1: the writer and the strict reader round-trip a hand-made set exactly (to the
// 12 digits written), and the reader rejects each kind of damage with the key and line.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <functional>
#include <random>

#include "geom/so3.hpp"
#include "learn/io.hpp"

namespace stentsew::learn {
namespace {

Eigen::MatrixXd randomSpd(int n, std::mt19937& rng, double scale) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n * n; ++i) A(i) = g(rng);
  return scale * (A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n));
}

PrimitiveSet handMadeSet(unsigned seed, int steps) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  PrimitiveSet set;
  set.demos_dir = "demos";
  set.synthetic = true;
  set.trials = {{"trial-01.csv", std::string(64, 'a')}, {"trial-02.csv", std::string(63, '0') + "f"}};
  set.excluded = {"trial-03.csv: line 7: time stamps not increasing"};
  set.seed = seed;
  set.options = {{"filter.cutoff_hz", 5.0}, {"cv.k_max", 12}, {"control_rate", 20}};
  for (int i = 0; i < 5; ++i) {
    Primitive& p = set.primitives[i];
    p.index = i + 1;
    p.tool = i == 1 ? "dB" : (i == 3 ? "dA" : "n");
    p.frame = i == 3 ? "n" : (i == 4 ? "n0" : "s0");
    p.trials = 2 + i;
    p.K = 2 + i % 3;
    for (int k = 2; k <= 6; ++k) {
      p.cv_ks.push_back(k);
      p.cv_log_likelihood.push_back(10 + g(rng));
    }
    Eigen::VectorXd pri(p.K);
    for (int k = 0; k < p.K; ++k) pri[k] = 1 + std::abs(g(rng));
    p.gmm.priors = pri / pri.sum();
    for (int k = 0; k < p.K; ++k) {
      p.gmm.means.push_back(Eigen::VectorXd::Random(7) * 0.05);
      p.gmm.covariances.push_back(randomSpd(7, rng, 1e-4 * (k + 1)));
    }
    p.R_mean = geom::expSO3(Eigen::Vector3d(g(rng), g(rng), g(rng)));
    double ts = 0;
    for (int k = 0; k < steps; ++k) {
      p.t.push_back(0.05 * k);
      if (k > 0) ts += 0.05 * p.speed_ratio.back();
      p.t_scaled.push_back(ts);
      p.mean.push_back(geom::makePose(geom::expSO3(Eigen::Vector3d(g(rng), g(rng), g(rng))),
                                      Eigen::Vector3d(g(rng), g(rng), g(rng)) * 0.01));
      p.covariance.push_back(randomSpd(6, rng, 1e-6));
      p.speed_ratio.push_back(k % 3 == 0 ? 2.0 : 0.5);
      p.translation_spread.push_back(std::abs(g(rng)) * 1e-3);
      p.rotation_spread_deg.push_back(std::abs(g(rng)) * 3);
    }
    p.duration_demo = p.t.back();
    p.duration_scaled = p.t_scaled.back();
  }
  return set;
}

void expectNear(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double rel) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  const double scale = std::max(a.cwiseAbs().maxCoeff(), 1e-300);
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), rel * scale);
}

TEST(PrimitivesIo, RoundTripKeepsEveryField) {
  for (unsigned seed : {1u, 7u, 23u}) {
    const PrimitiveSet a = handMadeSet(seed, 5 + seed);
    const std::string text = primitivesToYaml(a);
    ASSERT_EQ(text.rfind("stentsew: primitives/1", 0), 0u);
    const PrimitiveSet b = parsePrimitives(text, "mem.yaml");
    EXPECT_EQ(b.demos_dir, a.demos_dir);
    EXPECT_EQ(b.synthetic, a.synthetic);
    ASSERT_EQ(b.trials.size(), a.trials.size());
    for (std::size_t i = 0; i < a.trials.size(); ++i) {
      EXPECT_EQ(b.trials[i].file, a.trials[i].file);
      EXPECT_EQ(b.trials[i].sha256, a.trials[i].sha256);
    }
    EXPECT_EQ(b.excluded, a.excluded);
    EXPECT_EQ(b.seed, a.seed);
    EXPECT_EQ(b.options, a.options);
    for (int i = 0; i < 5; ++i) {
      const Primitive &p = a.primitives[i], &q = b.primitives[i];
      EXPECT_EQ(q.index, p.index);
      EXPECT_EQ(q.tool, p.tool);
      EXPECT_EQ(q.frame, p.frame);
      EXPECT_EQ(q.trials, p.trials);
      EXPECT_EQ(q.K, p.K);
      EXPECT_EQ(q.cv_ks, p.cv_ks);
      expectNear(Eigen::Map<const Eigen::VectorXd>(q.cv_log_likelihood.data(), q.cv_log_likelihood.size()),
                 Eigen::Map<const Eigen::VectorXd>(p.cv_log_likelihood.data(), p.cv_log_likelihood.size()), 1e-11);
      expectNear(q.gmm.priors, p.gmm.priors, 1e-11);
      ASSERT_EQ(q.gmm.components(), p.K);
      for (int k = 0; k < p.K; ++k) {
        expectNear(q.gmm.means[k], p.gmm.means[k], 1e-11);
        expectNear(q.gmm.covariances[k], p.gmm.covariances[k], 1e-11);
      }
      expectNear(q.R_mean, p.R_mean, 1e-11);
      EXPECT_NEAR(q.duration_demo, p.duration_demo, 1e-11);
      EXPECT_NEAR(q.duration_scaled, p.duration_scaled, 1e-11);
      ASSERT_EQ(q.t.size(), p.t.size());
      for (std::size_t k = 0; k < p.t.size(); ++k) {
        EXPECT_NEAR(q.t[k], p.t[k], 1e-12);
        EXPECT_NEAR(q.t_scaled[k], p.t_scaled[k], 1e-11);
        expectNear(q.mean[k].matrix(), p.mean[k].matrix(), 1e-11);
        expectNear(q.covariance[k], p.covariance[k], 1e-11);
        EXPECT_EQ(q.speed_ratio[k], p.speed_ratio[k]);
        EXPECT_NEAR(q.translation_spread[k], p.translation_spread[k], 1e-14);
        EXPECT_NEAR(q.rotation_spread_deg[k], p.rotation_spread_deg[k], 1e-10);
      }
    }
  }
}

// Edits the emitted YAML and expects the reader to reject it with `expected` in the message
// (and the line, when `with_line`).
void expectRejected(const std::function<void(YAML::Node&)>& damage, const std::string& expected,
                    bool with_line = true) {
  YAML::Node n = YAML::Load(primitivesToYaml(handMadeSet(3, 6)));
  damage(n);
  const std::string text = YAML::Dump(n);
  try {
    parsePrimitives(text, "damaged.yaml");
    ADD_FAILURE() << "accepted; expected an error containing '" << expected << "'";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("damaged.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg;
    if (with_line) {
      EXPECT_NE(msg.find("(line "), std::string::npos) << msg;
    }
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

TEST(PrimitivesIo, RejectsAnotherKindOrANewerVersion) {
  expectRejected([](YAML::Node& n) { n["stentsew"] = "plan/1"; }, "expected a 'primitives' file");
  expectRejected([](YAML::Node& n) { n["stentsew"] = "primitives/2"; }, "newer");
  expectRejected([](YAML::Node& n) { n.remove("stentsew"); }, "missing header");
}

TEST(PrimitivesIo, RejectsMissingAndUnknownKeys) {
  expectRejected([](YAML::Node& n) { n["primitives"][2].remove("gmm"); }, "missing required key 'primitives[2].gmm'");
  expectRejected([](YAML::Node& n) { n["primitives"][0]["trajectory"][3].remove("covariance"); },
                 "primitives[0].trajectory[3].covariance");
  expectRejected([](YAML::Node& n) { n["primitives"][1]["gmm"]["weights"] = 1; }, "unknown key 'weights'");
  expectRejected([](YAML::Node& n) { n["source"].remove("trials"); }, "source.trials");
}

TEST(PrimitivesIo, RejectsBadCovariances) {
  expectRejected([](YAML::Node& n) { n["primitives"][0]["gmm"]["components"][1]["covariance"][0][3] = 5.0; },
                 "primitives[0].gmm.components[1].covariance");  // asymmetric
  expectRejected(
      [](YAML::Node& n) {
        YAML::Node c = n["primitives"][4]["gmm"]["components"][0]["covariance"];
        for (int r = 0; r < 7; ++r)
          for (int s = 0; s < 7; ++s) c[r][s] = (r == s ? (r == 2 ? -1e-4 : 1e-4) : 0.0);
      },
      "not positive definite");
  expectRejected(
      [](YAML::Node& n) {
        YAML::Node c = n["primitives"][3]["trajectory"][2]["covariance"];
        for (int r = 0; r < 6; ++r)
          for (int s = 0; s < 6; ++s) c[r][s] = 1e-6;  // rank 1
      },
      "primitives[3].trajectory[2].covariance");
  expectRejected([](YAML::Node& n) { n["primitives"][3]["trajectory"][2]["covariance"][5] = YAML::Load("[1, 2]"); },
                 "expected 6 numbers");
}

TEST(PrimitivesIo, RejectsInconsistentModels) {
  expectRejected([](YAML::Node& n) { n["primitives"][0]["gmm"]["K"] = 7; }, "expected K = 7 components");
  expectRejected([](YAML::Node& n) { n["primitives"][0]["gmm"]["components"][0]["prior"] = 0.999; },
                 "priors sum to");
  expectRejected([](YAML::Node& n) { n["primitives"][0]["gmm"]["components"][0]["mean"] = YAML::Load("[1, 2, 3]"); },
                 "expected 7 numbers");
  expectRejected([](YAML::Node& n) { n["primitives"][1]["gmm"]["dimensions"][4] = "alpha"; }, "expected 'rx'");
  expectRejected([](YAML::Node& n) { n["primitives"][1]["cross_validation"]["K"] = YAML::Load("[2, 3]"); },
                 "expected one log-likelihood per K");
  expectRejected([](YAML::Node& n) { n["primitives"][1]["index"] = 3; }, "expected primitive 2");
  expectRejected([](YAML::Node& n) { n["primitives"].remove(4); }, "expected 5 primitives");
}

TEST(PrimitivesIo, RejectsBadTrajectories) {
  expectRejected([](YAML::Node& n) { n["primitives"][2]["trajectory"][3]["t"] = 0.1; }, "time stamps must increase");
  expectRejected([](YAML::Node& n) { n["primitives"][2]["trajectory"][3]["R"] = 0.0; }, "out of range");
  expectRejected([](YAML::Node& n) { n["primitives"][2]["trajectory"][1]["spread"] = YAML::Load("[-1, 2]"); },
                 "spreads must be >= 0");
  expectRejected([](YAML::Node& n) { n["primitives"][2]["duration_demo"] = 9.0; }, "does not match");
  expectRejected([](YAML::Node& n) { n["primitives"][2]["trajectory"][0]["pose"]["q"] = YAML::Load("[2, 0, 0, 0]"); },
                 "primitives[2].trajectory[0].pose.q");
  expectRejected([](YAML::Node& n) { n["primitives"][2]["trajectory"][1]["t"] = ".nan"; }, "finite");
  expectRejected([](YAML::Node& n) { n["source"]["trials"][0]["sha256"] = "xyz"; }, "64 lowercase hex");
}

}  // namespace
}  // namespace stentsew::learn
