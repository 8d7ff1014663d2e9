#pragma once
// Fixtures for the program tests: a sewing plan of a design's truth slots on the default
// cell (robot C's delivery planned as `stentsew plan` does), demonstrations synthesised at
// the cell's sewing pose (written as a demos/ folder), and primitives made by hand from the
// synthesiser's noise-free nominal paths (what a perfect learner would return), written
// with learn's writer. Everything is deterministic.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "cell/io.hpp"
#include "demo/io.hpp"
#include "demo/primitive_frames.hpp"
#include "demo/synthesiser.hpp"
#include "learn/io.hpp"
#include "plan/delivery.hpp"
#include "plan/io.hpp"
#include "program/io.hpp"
#include "support/plan_fixtures.hpp"
#include "support/shapes.hpp"

namespace stentsew::testing {

inline std::string defaultCellFile() { return std::string(STENTSEW_SOURCE_DIR) + "/share/cell/default.yaml"; }

inline void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// The plan of design `name` (truth slots, ring by ring) with robot C's delivery in `cell_file`.
inline plan::Plan truthPlan(const std::string& name, const std::string& cell_file, std::size_t max_slots = 0) {
  plan::Plan p;
  p.source = {"designs/" + name + ".stl", std::string(64, 'a'), "binary STL", "mm", 3, 1, {}};
  p.detection.slots = truthSlots(name);
  if (max_slots > 0 && p.detection.slots.size() > max_slots) p.detection.slots.resize(max_slots);
  p.detection.axis.h_max = 0.09;
  p.detection.axis.r_outer = {0.022};
  for (const auto& s : p.detection.slots) {
    p.sequence.push_back(s.id);
    while (static_cast<int>(p.detection.rings.size()) <= s.ring) {
      mesh::DetectedRing r;
      r.id = static_cast<int>(p.detection.rings.size());
      r.peaks = 5;
      p.detection.rings.push_back(r);
    }
  }
  const plan::DeliveryProblem problem = deliveryProblem(cell_file);
  const cell::CellConfig c = cell::readCellConfig(cell_file);
  p.delivery = plan::planDelivery(p.detection.slots, problem);
  p.cell_file = cell_file;
  for (const auto& j : c.armC().model.joints) p.joint_names.push_back(j.name);
  p.joint_lower = c.armC().model.limits().lower;
  p.joint_upper = c.armC().model.limits().upper;
  p.required_margin = plan::DeliveryOptions{}.min_margin;
  return p;
}

// Synthesised demonstrations on slot s0 = T_m_s0 with the mandrel placed so that s0 is at
// the cell's sewing pose, displaced by `T_sew_s0` (identity: exactly at it).
inline demo::SynthResult synthDemos(const cell::CellConfig& cell, const geom::Pose& T_m_s0,
                                    const geom::Pose& T_sew_s0 = geom::Pose::Identity(), unsigned seed = 1) {
  demo::DemoMeta meta;
  meta.camera = "camera/stereo.yaml";
  meta.T_m_s0 = T_m_s0;
  meta.synthetic = true;
  meta.generator = "program tests";
  const geom::Pose T_c_sew = cell.camera.T_w_c.inverse() * cell.T_w_sew;
  demo::SynthOptions o;
  o.seed = seed;
  o.trials = 3;
  return demo::synthesiseDemos(o, meta, T_c_sew * T_sew_s0 * T_m_s0.inverse());
}

// Primitives from the synthesiser's nominal paths, R alternating 1 / 2 by blocks of 5 steps.
inline learn::PrimitiveSet handMadePrimitives(const demo::SynthResult& synth, const std::string& demos_dir) {
  learn::PrimitiveSet set;
  set.demos_dir = demos_dir;
  set.synthetic = true;
  for (const auto& t : synth.set.trials) set.trials.push_back({t.file, std::string(64, '0')});
  for (int i = 0; i < 5; ++i) {
    const demo::PrimitiveSamples& s = synth.nominal[i];
    learn::Primitive& p = set.primitives[i];
    p.index = i + 1;
    p.tool = demo::movingTool(i + 1);
    p.frame = demo::referenceFrame(i + 1);
    p.trials = 3;
    p.K = 1;
    p.cv_ks = {1};
    p.cv_log_likelihood = {0.0};
    p.gmm.priors = Eigen::VectorXd::Ones(1);
    p.gmm.means = {Eigen::VectorXd::Zero(7)};
    p.gmm.covariances = {Eigen::MatrixXd::Identity(7, 7) * 1e-4};
    double ts = 0;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const double R = (k / 5) % 2 == 0 ? 1.0 : 2.0;
      if (k > 0) ts += p.speed_ratio.back() * (s.t[k] - s.t[k - 1]);
      p.t.push_back(s.t[k] - s.t.front());
      p.t_scaled.push_back(ts);
      p.mean.push_back(s.T_ref_x[k]);
      p.covariance.push_back(learn::Matrix6d::Identity() * 1e-8);
      p.translation_spread.push_back(1e-4);
      p.rotation_spread_deg.push_back(0.1);
      p.speed_ratio.push_back(R);
    }
    p.duration_demo = p.t.back();
    p.duration_scaled = p.t_scaled.back();
  }
  return set;
}

// A folder with demos/ (the synthesised trials) and primitives.yaml whose trial digests are
// those of the written trials.
inline void writeDemosAndPrimitives(const demo::SynthResult& synth, const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir + "/demos");
  demo::writeDemoSet(synth.set, dir + "/demos");
  learn::PrimitiveSet set = handMadePrimitives(synth, "demos");
  for (auto& t : set.trials) t.sha256 = program::sha256File(dir + "/demos/" + t.file);
  writeText(dir + "/primitives.yaml", learn::primitivesToYaml(set));
}

}  // namespace stentsew::testing

namespace stentsew::testing {

// The default cell's text with its relative paths made absolute, so a variant can be
// written anywhere.
inline std::string defaultCellText() {
  std::ifstream in(defaultCellFile(), std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  const std::string share = std::string(STENTSEW_SOURCE_DIR) + "/share/";
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"../robots/", share + "robots/"},
                                 {"calibration: camera/", "calibration: " + share + "cell/camera/"}}) {
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
      s.replace(at, from.size(), to);
  }
  return s;
}

// Replaces the first occurrence of `from` (which must occur) in `text`.
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("'" + from + "' not in the text");
  return text.replace(at, from.size(), to);
}

}  // namespace stentsew::testing

namespace stentsew::testing {

// The default cell with the sewing arms' bases `y` from the centre (the default is 0.75 m).
inline std::string sewingArmsAt(double y) {
  std::string s = defaultCellText();
  s = replaced(s, "T_w_base: {p: [0.0, -0.75, 0.0]", "T_w_base: {p: [0.0, -" + std::to_string(y) + ", 0.0]");
  s = replaced(s, "T_w_base: {p: [0.0, 0.75, 0.0]", "T_w_base: {p: [0.0, " + std::to_string(y) + ", 0.0]");
  return s;
}

}  // namespace stentsew::testing

namespace stentsew::testing {

// Design A, with demonstrations at the sewing pose, on the default cell (sewing arms 0.75 m
// from the centre; at 0.62 m their wrists come too close to their shoulders for the
// synthesised demonstrations' horizontal jaws: joint 4 would fold beyond its 120 degrees).
// Built once.
constexpr double kArmDistance = 0.75;

struct DesignAFixture {
  std::string cell_file;
  cell::CellConfig cell;
  plan::Plan plan;
  demo::SynthResult synth;
  std::string dir;
  program::CompileInputs inputs;
};

inline const DesignAFixture& designAFixture() {
  static const DesignAFixture f = [] {
    DesignAFixture x;
    x.dir = tempDir("program_compile");
    x.cell_file = x.dir + "/cell.yaml";
    writeText(x.cell_file, sewingArmsAt(kArmDistance));
    x.cell = cell::readCellConfig(x.cell_file);
    x.plan = truthPlan("A", x.cell_file);
    x.synth = synthDemos(x.cell, x.plan.detection.slots.front().T_m_s);
    writeDemosAndPrimitives(x.synth, x.dir);
    writeText(x.dir + "/A.plan.yaml", plan::planToYaml(x.plan));
    x.inputs = program::loadCompileInputs(x.dir + "/A.plan.yaml", x.dir + "/primitives.yaml", x.cell_file);
    return x;
  }();
  return f;
}

}  // namespace stentsew::testing
