#include "learn/io.hpp"

#include <fmt/core.h>
#include <openssl/evp.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "geom/yaml_io.hpp"

namespace stentsew::learn {
namespace {

using geom::emitVector;
using geom::YamlView;

constexpr int kDims = 7;  // [t, x, y, z, rx, ry, rz]

void emitMatrix(YAML::Emitter& out, const Eigen::MatrixXd& M) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < M.rows(); ++r) emitVector(out, M.row(r).transpose());
  out << YAML::EndSeq;
}

void emitPrimitive(YAML::Emitter& out, const Primitive& p) {
  out << YAML::BeginMap;
  out << YAML::Key << "index" << YAML::Value << p.index;
  out << YAML::Key << "tool" << YAML::Value << p.tool;
  out << YAML::Key << "frame" << YAML::Value << p.frame;
  out << YAML::Key << "trials" << YAML::Value << p.trials;
  out << YAML::Key << "duration_demo" << YAML::Value << p.duration_demo;
  out << YAML::Key << "duration_scaled" << YAML::Value << p.duration_scaled;
  out << YAML::Key << "mean_orientation" << YAML::Value;
  emitVector(out, geom::quaternionWxyz(p.R_mean));

  out << YAML::Key << "cross_validation" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "K" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int k : p.cv_ks) out << k;
  out << YAML::EndSeq;
  out << YAML::Key << "held_out_log_likelihood" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double l : p.cv_log_likelihood) out << l;
  out << YAML::EndSeq << YAML::EndMap;

  out << YAML::Key << "gmm" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "dimensions" << YAML::Value << YAML::Flow << YAML::BeginSeq << "t" << "x"
      << "y" << "z" << "rx" << "ry" << "rz" << YAML::EndSeq;
  out << YAML::Key << "K" << YAML::Value << p.K;
  out << YAML::Key << "components" << YAML::Value << YAML::BeginSeq;
  for (int k = 0; k < p.gmm.components(); ++k) {
    out << YAML::BeginMap;
    out << YAML::Key << "prior" << YAML::Value << p.gmm.priors[k];
    out << YAML::Key << "mean" << YAML::Value;
    emitVector(out, p.gmm.means[k]);
    out << YAML::Key << "covariance" << YAML::Value;
    emitMatrix(out, p.gmm.covariances[k]);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;

  out << YAML::Key << "trajectory" << YAML::Value << YAML::BeginSeq;
  for (std::size_t k = 0; k < p.t.size(); ++k) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "t" << YAML::Value << p.t[k];
    out << YAML::Key << "t_scaled" << YAML::Value << p.t_scaled[k];
    out << YAML::Key << "pose" << YAML::Value;
    geom::emitPose(out, p.mean[k]);
    out << YAML::Key << "R" << YAML::Value << p.speed_ratio[k];
    out << YAML::Key << "spread" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << p.translation_spread[k] << p.rotation_spread_deg[k] << YAML::EndSeq;
    out << YAML::Key << "covariance" << YAML::Value;
    emitMatrix(out, p.covariance[k]);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
}

// Symmetric (relative 1e-9) and positive definite (Cholesky succeeds).
void requireSpd(const YamlView& v, const Eigen::MatrixXd& S) {
  const double scale = std::max(S.cwiseAbs().maxCoeff(), 1e-300);
  if ((S - S.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) v.fail("covariance is not symmetric");
  Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success || S.diagonal().minCoeff() <= 0)
    v.fail("covariance is not positive definite");
}

Eigen::MatrixXd readMatrix(const YamlView& v, int n) {
  if (static_cast<int>(v.size()) != n) v.fail(fmt::format("expected {} rows, found {}", n, v.size()));
  Eigen::MatrixXd M(n, n);
  for (int r = 0; r < n; ++r) M.row(r) = v.at(r).asVector(n).transpose();
  return M;
}

Primitive readPrimitive(const YamlView& v, int expected_index) {
  v.allowKeys({"index", "tool", "frame", "trials", "duration_demo", "duration_scaled",
               "mean_orientation", "cross_validation", "gmm", "trajectory"});
  Primitive p;
  p.index = v["index"].asInt(1, 5);
  if (p.index != expected_index)
    v["index"].fail(fmt::format("expected primitive {} here (primitives 1-5 in order)", expected_index));
  p.tool = v["tool"].asString();
  p.frame = v["frame"].asString();
  if (p.tool.empty()) v["tool"].fail("empty tool name");
  if (p.frame.empty()) v["frame"].fail("empty frame name");
  p.trials = v["trials"].asInt(2, 1000000);
  p.duration_demo = v["duration_demo"].asDouble(1e-6, 1e6);
  p.duration_scaled = v["duration_scaled"].asDouble(1e-6, 1e6);
  {
    const YamlView q = v["mean_orientation"];
    const Eigen::Vector4d wxyz = q.asVector(4);
    try {
      p.R_mean = geom::poseFromPQ(Eigen::Vector3d::Zero(), wxyz).linear();
    } catch (const std::invalid_argument& e) {
      q.fail(e.what());
    }
  }

  const YamlView cv = v["cross_validation"];
  cv.allowKeys({"K", "held_out_log_likelihood"});
  const YamlView ks = cv["K"], lls = cv["held_out_log_likelihood"];
  if (ks.size() != lls.size())
    lls.fail(fmt::format("expected one log-likelihood per K ({}), found {}", ks.size(), lls.size()));
  for (std::size_t i = 0; i < ks.size(); ++i) {
    p.cv_ks.push_back(ks.at(i).asInt(1, 1000));
    if (i > 0 && p.cv_ks[i] <= p.cv_ks[i - 1]) ks.at(i).fail("K values must increase");
    const YamlView l = lls.at(i);
    // -inf/NaN are not written; a K that could not be scored is left out of the list.
    p.cv_log_likelihood.push_back(l.asDouble());
  }

  const YamlView g = v["gmm"];
  g.allowKeys({"dimensions", "K", "components"});
  const YamlView dims = g["dimensions"];
  const char* expected_dims[kDims] = {"t", "x", "y", "z", "rx", "ry", "rz"};
  if (dims.size() != kDims) dims.fail("expected [t, x, y, z, rx, ry, rz]");
  for (int d = 0; d < kDims; ++d)
    if (dims.at(d).asString() != expected_dims[d])
      dims.at(d).fail(fmt::format("expected '{}' (dimensions are [t, x, y, z, rx, ry, rz])", expected_dims[d]));
  p.K = g["K"].asInt(1, 1000);
  const YamlView comps = g["components"];
  if (static_cast<int>(comps.size()) != p.K)
    comps.fail(fmt::format("expected K = {} components, found {}", p.K, comps.size()));
  Gmm& gmm = p.gmm;
  gmm.priors.resize(p.K);
  double prior_sum = 0;
  for (int k = 0; k < p.K; ++k) {
    const YamlView c = comps.at(k);
    c.allowKeys({"prior", "mean", "covariance"});
    gmm.priors[k] = c["prior"].asDouble(0, 1);
    if (gmm.priors[k] <= 0) c["prior"].fail("prior must be positive");
    prior_sum += gmm.priors[k];
    gmm.means.push_back(c["mean"].asVector(kDims));
    gmm.covariances.push_back(readMatrix(c["covariance"], kDims));
    requireSpd(c["covariance"], gmm.covariances.back());
  }
  if (std::abs(prior_sum - 1) > 1e-6)
    comps.fail(fmt::format("priors sum to {:.9g}, expected 1", prior_sum));
  gmm.priors /= prior_sum;  // the digits written
  if (!p.cv_ks.empty() && std::find(p.cv_ks.begin(), p.cv_ks.end(), p.K) == p.cv_ks.end())
    g["K"].fail("K is not one of the cross-validated values");
  try {
    gmm.validate();
  } catch (const std::invalid_argument& e) {
    g.fail(e.what());
  }

  const YamlView traj = v["trajectory"];
  const std::size_t n = traj.size();
  if (n < 2) traj.fail("expected at least 2 time steps");
  for (std::size_t k = 0; k < n; ++k) {
    const YamlView s = traj.at(k);
    s.allowKeys({"t", "t_scaled", "pose", "R", "spread", "covariance"});
    p.t.push_back(s["t"].asDouble(0, 1e6));
    p.t_scaled.push_back(s["t_scaled"].asDouble(0, 1e6));
    if (k > 0 && p.t[k] <= p.t[k - 1]) s["t"].fail("time stamps must increase");
    if (k > 0 && p.t_scaled[k] <= p.t_scaled[k - 1]) s["t_scaled"].fail("time stamps must increase");
    p.mean.push_back(s["pose"].asPose());
    p.speed_ratio.push_back(s["R"].asDouble(1e-3, 1e3));
    const Eigen::VectorXd spread = s["spread"].asVector(2);
    if (spread.minCoeff() < 0) s["spread"].fail("spreads must be >= 0");
    p.translation_spread.push_back(spread[0]);
    p.rotation_spread_deg.push_back(spread[1]);
    const Matrix6d S = readMatrix(s["covariance"], 6);
    requireSpd(s["covariance"], S);
    p.covariance.push_back(S);
  }
  if (p.t.front() != 0 || p.t_scaled.front() != 0) traj.at(0).fail("the trajectory must start at t = 0");
  if (std::abs(p.t.back() - p.duration_demo) > 1e-6 * std::max(1.0, p.duration_demo))
    v["duration_demo"].fail(fmt::format("does not match the trajectory's last time stamp {:.9g}", p.t.back()));
  if (std::abs(p.t_scaled.back() - p.duration_scaled) > 1e-6 * std::max(1.0, p.duration_scaled))
    v["duration_scaled"].fail(
        fmt::format("does not match the trajectory's last scaled time stamp {:.9g}", p.t_scaled.back()));
  return p;
}

PrimitiveSet readSet(const YamlView& top) {
  top.requireHeader("primitives", 1);
  top.allowKeys({"units", "source", "seed", "options", "primitives"});
  PrimitiveSet set;
  const YamlView src = top["source"];
  src.allowKeys({"demos", "synthetic", "trials", "excluded"});
  set.demos_dir = src["demos"].asString();
  set.synthetic = src["synthetic"].asBool();
  const YamlView trials = src["trials"];
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const YamlView t = trials.at(i);
    t.allowKeys({"file", "sha256"});
    TrialSource ts{t["file"].asString(), t["sha256"].asString()};
    if (ts.sha256.size() != 64 || ts.sha256.find_first_not_of("0123456789abcdef") != std::string::npos)
      t["sha256"].fail("expected 64 lowercase hex digits");
    set.trials.push_back(ts);
  }
  if (set.trials.size() < 2) trials.fail("expected at least 2 trials");
  if (src.has("excluded")) {
    const YamlView ex = src["excluded"];
    for (std::size_t i = 0; i < ex.size(); ++i) set.excluded.push_back(ex.at(i).asString());
  }
  const double seed = top["seed"].asDouble(0, 4294967295.0);
  if (seed != std::floor(seed)) top["seed"].fail("expected an integer");
  set.seed = static_cast<unsigned>(seed);
  const YamlView opts = top["options"];
  if (!opts.node().IsMap()) opts.fail("expected a map of option values");
  for (const auto& kv : opts.node()) {
    const std::string key = kv.first.as<std::string>("");
    set.options.emplace_back(key, opts[key].asDouble());
  }
  const YamlView prims = top["primitives"];
  if (prims.size() != 5) prims.fail(fmt::format("expected 5 primitives, found {}", prims.size()));
  for (int i = 0; i < 5; ++i) set.primitives[i] = readPrimitive(prims.at(i), i + 1);
  return set;
}

std::string range(const std::vector<double>& v, double scale, const char* fmt_one) {
  if (v.empty()) return "-";
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return fmt::format(fmt::runtime(fmt_one), *lo * scale) + "-" +
         fmt::format(fmt::runtime(fmt_one), *hi * scale);
}

}  // namespace

std::string primitivesToYaml(const PrimitiveSet& set) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  geom::emitHeader(out, "primitives", 1);
  out << YAML::Key << "units" << YAML::Value << "SI (m, rad, s); spread: [m, deg]";
  out << YAML::Key << "source" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "demos" << YAML::Value << set.demos_dir;
  out << YAML::Key << "synthetic" << YAML::Value << set.synthetic;
  out << YAML::Key << "trials" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : set.trials)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "file" << YAML::Value << t.file << YAML::Key
        << "sha256" << YAML::Value << t.sha256 << YAML::EndMap;
  out << YAML::EndSeq;
  out << YAML::Key << "excluded" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : set.excluded) out << e;
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "seed" << YAML::Value << set.seed;
  out << YAML::Key << "options" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : set.options) out << YAML::Key << k << YAML::Value << v;
  out << YAML::EndMap;
  out << YAML::Key << "primitives" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : set.primitives) emitPrimitive(out, p);
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

PrimitiveSet readPrimitives(const std::string& path) {
  return readSet(YamlView(geom::loadYamlFile(path), path));
}

PrimitiveSet parsePrimitives(const std::string& yaml_text, const std::string& name) {
  const YAML::Node n = geom::parseYamlText(yaml_text, name);
  return readSet(YamlView(n, name));
}

std::string sha256OfFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "", "cannot read file");
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), md, &len, EVP_sha256(), nullptr);
  std::string hex;
  for (unsigned int i = 0; i < len; ++i) hex += fmt::format("{:02x}", md[i]);
  return hex;
}

void printLearnSummary(std::ostream& out, const PrimitiveSet& set) {
  out << fmt::format("learned 5 primitives from {} trial(s) of {}{}\n", set.trials.size(), set.demos_dir,
                     set.synthetic ? " (synthetic demonstrations)" : "");
  out << fmt::format("{:>2}  {:<9} {:<5} {:>2}  {:>12}  {:>7} {:>7}  {:>13}  {:>11}  {:>7}\n", "P",
                     "tool", "frame", "K", "CV loglik", "T demo", "T x R", "spread mm", "spread deg",
                     "R");
  for (const auto& p : set.primitives) {
    double best = -INFINITY;
    for (std::size_t i = 0; i < p.cv_ks.size(); ++i)
      if (p.cv_ks[i] == p.K) best = p.cv_log_likelihood[i];
    out << fmt::format("{:>2}  {:<9} {:<5} {:>2}  {:>12.3f}  {:>6.2f}s {:>6.2f}s  {:>13}  {:>11}  {:>7}\n",
                       p.index, p.tool, p.frame, p.K, best, p.duration_demo, p.duration_scaled,
                       range(p.translation_spread, 1e3, "{:.2f}"),
                       range(p.rotation_spread_deg, 1, "{:.1f}"), range(p.speed_ratio, 1, "{:g}"));
  }
  out << "held-out log-likelihood per K (nats per sample of [t, x, y, z, rx, ry, rz]):\n";
  for (const auto& p : set.primitives) {
    std::string row = fmt::format("  P{}:", p.index);
    for (std::size_t i = 0; i < p.cv_ks.size(); ++i)
      row += fmt::format(" K={}{} {:.2f}", p.cv_ks[i], p.cv_ks[i] == p.K ? "*" : "", p.cv_log_likelihood[i]);
    out << row << "\n";
  }
}

}  // namespace stentsew::learn
