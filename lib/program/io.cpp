#include "program/io.hpp"

#include <fmt/core.h>
#include <openssl/evp.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "demo/io.hpp"
#include "geom/yaml_io.hpp"
#include "learn/io.hpp"
#include "plan/io.hpp"
#include "cell/io.hpp"
#include "program/timing.hpp"

namespace stentsew::program {
namespace {

namespace fs = std::filesystem;
using geom::emitVector;
using geom::YamlView;
constexpr double kDeg = 180.0 / M_PI;

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "cannot read file");
  return ss.str();
}

std::string sha256Hex(const std::string& bytes) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), md, &len, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (unsigned i = 0; i < len; ++i) {
    s += hex[md[i] >> 4];
    s += hex[md[i] & 15];
  }
  return s;
}

std::string canonical(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::path(path), ec);
  return ec ? fs::path(path).lexically_normal().string() : p.string();
}

// ---- writing ----

void emitDigest(YAML::Emitter& out, const FileDigest& d) {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "file" << YAML::Value << d.path << YAML::Key << "sha256"
      << YAML::Value << d.sha256 << YAML::EndMap;
}

const char* kindName(mesh::SlotKind k) { return mesh::toString(k); }

std::string arm(char a) { return std::string(1, a); }

// ---- reading ----

void requireHex(const YamlView& v, const std::string& s) {
  if (s.size() != 64 || s.find_first_not_of("0123456789abcdef") != std::string::npos)
    v.fail("expected 64 lowercase hex digits");
}

FileDigest readDigest(const YamlView& v, std::initializer_list<const char*> extra = {}) {
  std::vector<std::string> keys{"file", "sha256"};
  keys.insert(keys.end(), extra.begin(), extra.end());
  v.allowKeys(keys);
  FileDigest d{v["file"].asString(), v["sha256"].asString()};
  if (d.path.empty()) v["file"].fail("empty file name");
  requireHex(v["sha256"], d.sha256);
  return d;
}

char readArm(const YamlView& v) {
  const std::string s = v.asString();
  if (s != "A" && s != "B") v.fail("expected arm A or B, found '" + s + "'");
  return s[0];
}

Eigen::Vector3d readUnit(const YamlView& v) {
  const Eigen::Vector3d u = v.asVector(3);
  if (std::abs(u.norm() - 1) > 1e-6) v.fail(fmt::format("expected a unit vector, norm is {:.9g}", u.norm()));
  return u;
}

Reference readReference(const YamlView& v, int expected, int& dof) {
  v.allowKeys({"index", "tool", "frame", "arm", "anchor", "grip", "duration_demo", "duration", "steps"});
  Reference r;
  r.index = v["index"].asInt(1, 5);
  if (r.index != expected) v["index"].fail(fmt::format("expected primitive {} here (P1-P5 in order)", expected));
  r.tool = v["tool"].asString();
  if (r.tool != expectedTool(expected))
    v["tool"].fail(fmt::format("P{} moves '{}' (Table I), found '{}'", expected, expectedTool(expected), r.tool));
  r.frame = v["frame"].asString();
  if (r.frame != expectedFrame(expected))
    v["frame"].fail(fmt::format("P{} is in frame '{}' (Table I), found '{}'", expected, expectedFrame(expected), r.frame));
  r.arm = readArm(v["arm"]);
  if (r.arm != movingArm(expected))
    v["arm"].fail(fmt::format("arm {} moves in P{} (Table I), found {}", movingArm(expected), expected, r.arm));
  r.anchor = v["anchor"].asString();
  const char* anchor = r.frame == "s0" ? "slot" : r.frame == "n" ? "needle" : "needle_at_cycle_start";
  if (r.anchor != anchor) v["anchor"].fail(fmt::format("frame {} is anchored on '{}', found '{}'", r.frame, anchor, r.anchor));
  if (r.tool == "needle") r.T_d_n = v["grip"].asPose();
  else if (v.has("grip")) v["grip"].fail("only needle references have a grip");
  r.duration_demo = v["duration_demo"].asDouble(1e-6, 1e6);
  r.duration = v["duration"].asDouble(1e-6, 1e6);
  const YamlView steps = v["steps"];
  if (steps.size() < 2) steps.fail("expected at least 2 steps");
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const YamlView s = steps.at(k);
    s.allowKeys({"t", "t_demo", "R", "pose", "sigma", "q"});
    r.t.push_back(s["t"].asDouble(0, 1e6));
    r.t_demo.push_back(s["t_demo"].asDouble(0, 1e6));
    r.speed_ratio.push_back(s["R"].asDouble(1e-3, 1e3));
    if (k == 0 && r.t[0] != 0) s["t"].fail("the R-scaled time starts at 0");
    if (k > 0 && r.t[k] <= r.t[k - 1]) s["t"].fail("time stamps must increase");
    if (k > 0 && r.t_demo[k] <= r.t_demo[k - 1]) s["t_demo"].fail("time stamps must increase");
    r.T_frame_tool.push_back(s["pose"].asPose());
    const Eigen::VectorXd sig = s["sigma"].asVector(6);
    if (sig.minCoeff() < 0) s["sigma"].fail("standard deviations must be >= 0");
    r.sigma.push_back(sig);
    const Eigen::VectorXd q = s["q"].asVector(dof < 0 ? -1 : dof);
    if (q.size() < 1) s["q"].fail("expected the arm's joint angles");
    if (dof < 0) dof = static_cast<int>(q.size());
    for (int j = 0; j < q.size(); ++j)
      if (std::abs(q[j]) > 2 * M_PI) s["q"].at(j).fail(fmt::format("joint angle {:.6g} rad is beyond +-2 pi", q[j]));
    r.q_nominal.push_back(q);
  }
  const std::vector<double> integral = scaledTimes(r.t_demo, r.speed_ratio);
  for (std::size_t k = 0; k < r.t.size(); ++k)
    if (std::abs(integral[k] - r.t[k]) > 1e-6)
      steps.at(k)["t"].fail(fmt::format("{:.9g} s is not the integral of R dt ({:.9g} s)", r.t[k], integral[k]));
  if (std::abs(r.duration - r.t.back()) > 1e-6)
    v["duration"].fail(fmt::format("does not match the last step's time {:.9g} s", r.t.back()));
  if (std::abs(r.duration_demo - (r.t_demo.back() - r.t_demo.front())) > 1e-6)
    v["duration_demo"].fail("does not match the demonstrated time axis");
  return r;
}

double positive(const YamlView& v, double hi) {
  const double x = v.asDouble(0, hi);
  if (x <= 0) v.fail("must be > 0");
  return x;
}

Program readProgramView(const YamlView& top) {
  top.requireHeader("program", 1);
  top.allowKeys({"units", "sources", "sewing_pose", "T_d_n_nominal", "joint_margin", "demonstrated_stitch", "mandrel",
                 "cycle", "tolerances", "recovery", "reach", "stitches"});
  Program p;
  if (top["units"].asString() != "SI (m, rad, s, N)") top["units"].fail("expected 'SI (m, rad, s, N)'");
  const YamlView src = top["sources"];
  src.allowKeys({"plan", "primitives", "cell"});
  p.plan = readDigest(src["plan"]);
  p.primitives = readDigest(src["primitives"]);
  p.cell.file = readDigest(src["cell"], {"referenced"});
  const YamlView refs = src["cell"]["referenced"];
  for (std::size_t i = 0; i < refs.size(); ++i) p.cell.referenced.push_back(readDigest(refs.at(i)));

  const YamlView sp = top["sewing_pose"];
  sp.allowKeys({"T_c_sew", "T_c_s0_demo", "demo_deviation"});
  p.cell.T_c_sew = sp["T_c_sew"].asPose();
  p.T_c_s0_demo = sp["T_c_s0_demo"].asPose();
  const Eigen::VectorXd dev = sp["demo_deviation"].asVector(2);
  if (dev.minCoeff() < 0) sp["demo_deviation"].fail("deviations must be >= 0");
  p.demo_slot_position_error = dev[0];
  p.demo_slot_rotation_error = dev[1];
  p.T_d_n_nominal = top["T_d_n_nominal"].asPose();
  p.joint_margin = top["joint_margin"].asDouble(0, M_PI / 4);
  if (top.has("demonstrated_stitch")) {
    const YamlView ds = top["demonstrated_stitch"];
    ds.allowKeys({"size", "sd", "trials"});
    p.demonstrated_stitch.size = ds["size"].asDouble(1e-4, 0.05);
    p.demonstrated_stitch.sd = ds["sd"].asDouble(0, 0.05);
    const double n = ds["trials"].asDouble(1, 1e6);
    if (n != std::floor(n)) ds["trials"].fail("expected an integer");
    p.demonstrated_stitch.trials = static_cast<int>(n);
  }

  if (top.has("mandrel")) {
    const YamlView md = top["mandrel"];
    md.allowKeys({"point", "direction", "length", "outer_diameter", "centreline"});
    p.mandrel.known = true;
    p.mandrel.point = md["point"].asVector(3);
    if (p.mandrel.point.norm() > 1.0)
      md["point"].fail(fmt::format("{:.0f} mm from the mandrel frame's origin: expected metres", 1e3 * p.mandrel.point.norm()));
    p.mandrel.direction = readUnit(md["direction"]);
    p.mandrel.length = positive(md["length"], 1.0);
    p.mandrel.outer_diameter = positive(md["outer_diameter"], 0.5);
    if (md.has("centreline")) {
      const YamlView cl = md["centreline"];
      for (std::size_t i = 0; i < cl.size(); ++i) p.mandrel.centreline.push_back(cl.at(i).asVector(3));
    }
  }

  const YamlView cy = top["cycle"];
  cy.allowKeys({"duration_demo", "duration", "initial_state", "primitives", "gripper_events", "tension", "depth_margin",
                "needle_circle"});
  p.depth_margin = cy.has("depth_margin") ? cy["depth_margin"].asDouble(0, 1e-3) : 0.0;
  if (cy.has("needle_circle")) {
    const YamlView nc = cy["needle_circle"];
    nc.allowKeys({"centre", "axis"});
    p.needle_circle.applied = true;
    p.needle_circle.centre_s0 = nc["centre"].asVector(3);
    if (p.needle_circle.centre_s0.norm() > 0.05)
      nc["centre"].fail(fmt::format("{:.1f} mm from the slot: expected the needle's circle at the slot",
                                    1e3 * p.needle_circle.centre_s0.norm()));
    p.needle_circle.axis_s0 = readUnit(nc["axis"]);
  }
  const YamlView init = cy["initial_state"];
  init.allowKeys({"A", "B", "needle"});
  if (init["A"].asString() != "closed") init["A"].fail("the cycle starts with driver A closed on the needle (Table I)");
  if (init["B"].asString() != "open") init["B"].fail("the cycle starts with driver B open (Table I)");
  if (init["needle"].asString() != "A") init["needle"].fail("the cycle starts with the needle in driver A (Table I)");
  const YamlView prims = cy["primitives"];
  if (prims.size() != 5) prims.fail(fmt::format("expected 5 primitives, found {}", prims.size()));
  std::array<int, 2> dof{-1, -1};
  for (int i = 0; i < 5; ++i) {
    const char a = movingArm(i + 1);
    p.cycle[i] = readReference(prims.at(i), i + 1, dof[a == 'A' ? 0 : 1]);
    p.cycle_duration_demo += p.cycle[i].duration_demo;
    p.cycle_duration += p.cycle[i].duration;
  }
  if (std::abs(cy["duration_demo"].asDouble(0, 1e7) - p.cycle_duration_demo) > 1e-6)
    cy["duration_demo"].fail(fmt::format("is not the sum of the primitives' ({:.9g} s)", p.cycle_duration_demo));
  if (std::abs(cy["duration"].asDouble(0, 1e7) - p.cycle_duration) > 1e-6)
    cy["duration"].fail(fmt::format("is not the sum of the primitives' ({:.9g} s)", p.cycle_duration));
  const YamlView ev = cy["gripper_events"];
  const std::vector<GripperEvent> expected = tableIGripperEvents();
  if (ev.size() != expected.size()) ev.fail(fmt::format("expected the {} events of Table I", expected.size()));
  for (std::size_t i = 0; i < ev.size(); ++i) {
    const YamlView e = ev.at(i);
    e.allowKeys({"after", "driver", "action"});
    GripperEvent g;
    g.after_primitive = e["after"].asInt(1, 5);
    g.driver = readArm(e["driver"]);
    const std::string action = e["action"].asString();
    if (action != "open" && action != "close") e["action"].fail("expected open or close, found '" + action + "'");
    g.close = action == "close";
    const GripperEvent& x = expected[i];
    if (g.after_primitive != x.after_primitive || g.driver != x.driver || g.close != x.close)
      e.fail(fmt::format("Table I has driver {} {} after P{} here", x.driver, x.close ? "close" : "open", x.after_primitive));
    p.gripper_events.push_back(g);
  }
  const YamlView tn = cy["tension"];
  tn.allowKeys({"arm", "direction_s", "threshold", "force_limit", "max_travel", "speed"});
  p.tension.arm = readArm(tn["arm"]);
  if (p.tension.arm != 'A') tn["arm"].fail("robot A pulls the thread");
  p.tension.direction_s = readUnit(tn["direction_s"]);
  p.tension.threshold = positive(tn["threshold"], 1000);
  p.tension.force_limit = positive(tn["force_limit"], 10000);
  if (p.tension.force_limit <= p.tension.threshold) tn["force_limit"].fail("must exceed the threshold");
  p.tension.max_travel = positive(tn["max_travel"], 1.0);
  p.tension.speed = positive(tn["speed"], 0.5);

  const YamlView tol = top["tolerances"];
  tol.allowKeys({"needle_position", "needle_rotation", "servo_position", "servo_rotation", "delivery_position",
                 "delivery_rotation", "tracking_timeout", "needle_slide"});
  Tolerances& t = p.tolerances;
  t.needle_position = positive(tol["needle_position"], 0.05);
  t.needle_rotation = positive(tol["needle_rotation"], M_PI);
  t.servo_position = positive(tol["servo_position"], 0.05);
  t.servo_rotation = positive(tol["servo_rotation"], M_PI);
  t.delivery_position = positive(tol["delivery_position"], 0.05);
  t.delivery_rotation = positive(tol["delivery_rotation"], M_PI);
  t.tracking_timeout = positive(tol["tracking_timeout"], 60);
  t.needle_slide = tol.has("needle_slide") ? positive(tol["needle_slide"], M_PI) : 0.0;

  const YamlView rec = top["recovery"];
  rec.allowKeys({"restore", "retries", "on_failure"});
  if (rec["restore"].asString() != "cycle_initial_state")
    rec["restore"].fail("expected cycle_initial_state (a failed attempt restores the cycle's initial state)");
  p.recovery.retries = rec["retries"].asInt(0, 100);
  const std::string of = rec["on_failure"].asString();
  if (of == "skip") p.recovery.on_failure = RecoveryPolicy::OnFailure::Skip;
  else if (of == "abort") p.recovery.on_failure = RecoveryPolicy::OnFailure::Abort;
  else rec["on_failure"].fail("expected skip or abort, found '" + of + "'");

  const YamlView reach = top["reach"];
  for (std::size_t i = 0; i < reach.size(); ++i) {
    const YamlView r = reach.at(i);
    r.allowKeys({"arm", "min_margin", "primitive", "step", "joint"});
    ReachMargin m;
    m.arm = readArm(r["arm"]);
    m.min_margin = r["min_margin"].asDouble(0, 2 * M_PI);
    m.primitive = r["primitive"].asInt(0, 5);
    m.step = static_cast<std::size_t>(r["step"].asInt(0, 1000000000));
    m.joint = r["joint"].asString();
    p.reach.push_back(m);
  }

  const YamlView st = top["stitches"];
  if (st.size() < 1) st.fail("expected at least one stitch");
  int dof_c = -1;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const YamlView s = st.at(i);
    s.allowKeys({"index", "slot", "cycle", "delivery"});
    Stitch x;
    x.index = s["index"].asInt(0, 1000000);
    if (x.index != static_cast<int>(i)) s["index"].fail(fmt::format("expected stitch {} (stitches in sewing order)", i));
    const YamlView sl = s["slot"];
    sl.allowKeys({"id", "ring", "kind", "T_m_s"});
    x.slot = sl["id"].asInt(0, 1000000);
    for (const auto& prev : p.stitches)
      if (prev.slot == x.slot) sl["id"].fail(fmt::format("slot {} is sewn twice (stitch {})", x.slot, prev.index));
    x.ring = sl["ring"].asInt(-1, 1000000);
    const std::string kind = sl["kind"].asString();
    if (kind == "peak") x.kind = mesh::SlotKind::Peak;
    else if (kind == "mid") x.kind = mesh::SlotKind::Mid;
    else sl["kind"].fail("expected peak or mid, found '" + kind + "'");
    x.T_m_s = sl["T_m_s"].asPose();
    const YamlView c = s["cycle"];
    if (c.size() != 5) c.fail("expected [1, 2, 3, 4, 5]: every stitch executes the whole cycle");
    for (int k = 0; k < 5; ++k)
      if (c.at(k).asInt(1, 5) != k + 1) c.at(k).fail("expected [1, 2, 3, 4, 5]: the primitives in order");
    const YamlView d = s["delivery"];
    d.allowKeys({"T_c_m", "q", "t_offset", "t", "q_path", "rewind", "note"});
    x.T_c_m = d["T_c_m"].asPose();
    const geom::PoseError e8 = geom::poseError(x.T_c_m, p.cell.T_c_sew * x.T_m_s.inverse());
    if (e8.translation > 1e-9 || e8.rotation > 1e-9)
      d["T_c_m"].fail(fmt::format("is not T_c_sew * inverse(T_m_s) (eq. 8): {:.3g} m, {:.3g} rad off", e8.translation,
                                  e8.rotation));
    x.q_C = d["q"].asVector(dof_c);
    if (dof_c < 0) dof_c = static_cast<int>(x.q_C.size());
    x.t_offset = d["t_offset"].asDouble(0, 1e7);
    const YamlView ts = d["t"], qs = d["q_path"];
    if (ts.size() < 1) ts.fail("expected at least one time stamp");
    if (qs.size() != ts.size())
      qs.fail(fmt::format("expected one configuration per time stamp ({}), found {}", ts.size(), qs.size()));
    for (std::size_t k = 0; k < ts.size(); ++k) {
      x.t.push_back(ts.at(k).asDouble(0, 1e7));
      if (k == 0 && x.t[0] != 0) ts.at(0).fail("delivery times start at 0 (relative to t_offset)");
      if (k > 0 && x.t[k] <= x.t[k - 1]) ts.at(k).fail("time stamps must increase");
      x.q_path.push_back(qs.at(k).asVector(dof_c));
    }
    if ((x.q_path.back() - x.q_C).cwiseAbs().maxCoeff() > 1e-9)
      qs.at(qs.size() - 1).fail("the delivery path does not end at q");
    x.rewind = d["rewind"].asBool();
    x.note = d.get("note", std::string());
    p.stitches.push_back(std::move(x));
  }
  return p;
}

}  // namespace

std::string sha256File(const std::string& path) { return sha256Hex(readBytes(path)); }

CellUsed describeCell(const cell::CellConfig& cell) {
  CellUsed c;
  c.file = {cell.file, sha256File(cell.file)};
  std::vector<std::string> files;
  for (const auto& a : cell.arms)
    for (const std::string& f : {a.urdf, a.limits_file})
      if (std::find(files.begin(), files.end(), f) == files.end()) files.push_back(f);
  if (std::find(files.begin(), files.end(), cell.camera.calibration) == files.end())
    files.push_back(cell.camera.calibration);
  // Recorded relative to the cell file's folder, as the cell file names them.
  const fs::path base = fs::path(cell.file).parent_path();
  for (const auto& f : files) {
    const std::string rel = fs::path(f).lexically_relative(base).string();
    c.referenced.push_back({rel.empty() ? f : rel, sha256File(f)});
  }
  c.T_c_sew = cell.camera.T_w_c.inverse() * cell.T_w_sew;
  return c;
}

DemoSlotPoses loadDemoSlotPoses(const learn::PrimitiveSet& set, const std::string& primitives_file,
                                const std::string& demos_dir) {
  std::string dir = demos_dir;
  if (dir.empty()) {
    const fs::path rec(set.demos_dir);
    const fs::path beside = fs::path(primitives_file).parent_path() / rec;
    if (rec.is_absolute()) dir = rec.string();
    else if (fs::exists(beside / "meta.yaml")) dir = beside.lexically_normal().string();
    else if (fs::exists(rec / "meta.yaml")) dir = rec.string();
    else
      throw InputError(primitives_file, "source.demos",
                       fmt::format("the demonstrations '{}' are not found (beside the primitives file or in the "
                                   "working directory); compile needs them for the demonstrated slot pose: give --demos DIR",
                                   set.demos_dir));
  }
  const std::string meta_file = (fs::path(dir) / "meta.yaml").string();
  const demo::DemoMeta meta = demo::parseMetaYaml(readBytes(meta_file), meta_file);
  DemoSlotPoses d;
  d.dir = dir;
  d.needle = meta.needle;
  std::vector<demo::Trial> trials;
  for (std::size_t i = 0; i < set.trials.size(); ++i) {
    const std::string file = (fs::path(dir) / set.trials[i].file).string();
    if (!fs::exists(file))
      throw InputError(primitives_file, fmt::format("source.trials[{}]", i),
                       fmt::format("trial '{}' is not in {}", set.trials[i].file, dir));
    const std::string bytes = readBytes(file);
    const std::string sha = sha256Hex(bytes);
    if (sha != set.trials[i].sha256)
      throw InputError(file, "", fmt::format("sha256 {} differs from {} recorded in {}: the demonstrations changed "
                                             "since the primitives were learned", sha, set.trials[i].sha256, primitives_file));
    const demo::Trial trial = demo::parseTrialCsv(bytes, file);
    if (trial.size() == 0) throw InputError(file, "", "no samples");
    d.trials.push_back(set.trials[i].file);
    // The mandrel is static during a recording: its mean pose over the trial.
    d.T_c_s0.push_back(geom::meanPose(trial.T_c_m) * meta.T_m_s0);
    trials.push_back(std::move(trial));
  }
  d.stitch = demo::measureDemonstratedStitch(trials, meta);
  return d;
}

CompileInputs loadCompileInputs(const std::string& plan_file, const std::string& primitives_file,
                                const std::string& cell_file, const std::string& demos_dir) {
  CompileInputs in;
  in.plan = plan::readPlan(plan_file);
  in.primitives = learn::readPrimitives(primitives_file);
  in.cell = cell::readCellConfig(cell_file);
  in.demos = loadDemoSlotPoses(in.primitives, primitives_file, demos_dir);
  in.plan_digest = {plan_file, sha256File(plan_file)};
  in.primitives_digest = {primitives_file, sha256File(primitives_file)};
  in.cell_used = describeCell(in.cell);
  in.cell_used.file.path = cell_file;
  if (in.plan.mandrel_trajectory) {
    // The plan records the cell path as given to `plan`, relative to where it ran; try it
    // as is and against the plan file's folder.
    const std::string rec = in.plan.mandrel_trajectory->cell;
    const std::string here = canonical(cell_file);
    in.plan_cell_matches = canonical(rec) == here ||
                           (fs::path(rec).is_relative() &&
                            canonical((fs::path(plan_file).parent_path() / rec).string()) == here);
  }
  return in;
}

std::string programToYaml(const Program& p) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  geom::emitHeader(out, "program", 1);
  out << YAML::Key << "units" << YAML::Value << "SI (m, rad, s, N)";
  out << YAML::Key << "sources" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "plan" << YAML::Value;
  emitDigest(out, p.plan);
  out << YAML::Key << "primitives" << YAML::Value;
  emitDigest(out, p.primitives);
  out << YAML::Key << "cell" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "file" << YAML::Value << p.cell.file.path;
  out << YAML::Key << "sha256" << YAML::Value << p.cell.file.sha256;
  out << YAML::Key << "referenced" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : p.cell.referenced) emitDigest(out, r);
  out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;

  out << YAML::Key << "sewing_pose" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "T_c_sew" << YAML::Value;
  geom::emitPose(out, p.cell.T_c_sew);
  out << YAML::Key << "T_c_s0_demo" << YAML::Value;
  geom::emitPose(out, p.T_c_s0_demo);
  out << YAML::Key << "demo_deviation" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.demo_slot_position_error
      << p.demo_slot_rotation_error << YAML::EndSeq;
  out << YAML::EndMap;
  out << YAML::Key << "T_d_n_nominal" << YAML::Value;
  geom::emitPose(out, p.T_d_n_nominal);
  out << YAML::Key << "joint_margin" << YAML::Value << p.joint_margin;
  if (p.demonstrated_stitch.trials > 0)
    out << YAML::Key << "demonstrated_stitch" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "size"
        << YAML::Value << p.demonstrated_stitch.size << YAML::Key << "sd" << YAML::Value << p.demonstrated_stitch.sd
        << YAML::Key << "trials" << YAML::Value << p.demonstrated_stitch.trials << YAML::EndMap;
  if (p.mandrel.known) {
    out << YAML::Key << "mandrel" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "point" << YAML::Value;
    emitVector(out, p.mandrel.point);
    out << YAML::Key << "direction" << YAML::Value;
    emitVector(out, p.mandrel.direction);
    out << YAML::Key << "length" << YAML::Value << p.mandrel.length;
    out << YAML::Key << "outer_diameter" << YAML::Value << p.mandrel.outer_diameter;
    if (!p.mandrel.centreline.empty()) {
      out << YAML::Key << "centreline" << YAML::Value << YAML::BeginSeq;
      for (const Eigen::Vector3d& c : p.mandrel.centreline) emitVector(out, c);
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }

  out << YAML::Key << "cycle" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "duration_demo" << YAML::Value << p.cycle_duration_demo;
  out << YAML::Key << "duration" << YAML::Value << p.cycle_duration;
  if (p.depth_margin > 0) out << YAML::Key << "depth_margin" << YAML::Value << p.depth_margin;
  if (p.needle_circle.applied) {
    out << YAML::Key << "needle_circle" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "centre"
        << YAML::Value;
    emitVector(out, p.needle_circle.centre_s0);
    out << YAML::Key << "axis" << YAML::Value;
    emitVector(out, p.needle_circle.axis_s0);
    out << YAML::EndMap;
  }
  out << YAML::Key << "initial_state" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "A"
      << YAML::Value << "closed" << YAML::Key << "B" << YAML::Value << "open" << YAML::Key << "needle"
      << YAML::Value << "A" << YAML::EndMap;
  out << YAML::Key << "primitives" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : p.cycle) {
    out << YAML::BeginMap;
    out << YAML::Key << "index" << YAML::Value << r.index;
    out << YAML::Key << "tool" << YAML::Value << r.tool;
    out << YAML::Key << "frame" << YAML::Value << r.frame;
    out << YAML::Key << "arm" << YAML::Value << arm(r.arm);
    out << YAML::Key << "anchor" << YAML::Value << r.anchor;
    if (r.tool == "needle") {
      out << YAML::Key << "grip" << YAML::Value;
      geom::emitPose(out, r.T_d_n);
    }
    out << YAML::Key << "duration_demo" << YAML::Value << r.duration_demo;
    out << YAML::Key << "duration" << YAML::Value << r.duration;
    out << YAML::Key << "steps" << YAML::Value << YAML::BeginSeq;
    for (std::size_t k = 0; k < r.size(); ++k) {
      out << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "t" << YAML::Value << r.t[k];
      out << YAML::Key << "t_demo" << YAML::Value << r.t_demo[k];
      out << YAML::Key << "R" << YAML::Value << r.speed_ratio[k];
      out << YAML::Key << "pose" << YAML::Value;
      geom::emitPose(out, r.T_frame_tool[k]);
      out << YAML::Key << "sigma" << YAML::Value;
      emitVector(out, r.sigma[k]);
      out << YAML::Key << "q" << YAML::Value;
      emitVector(out, r.q_nominal[k]);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "gripper_events" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : p.gripper_events)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "after" << YAML::Value << e.after_primitive << YAML::Key
        << "driver" << YAML::Value << arm(e.driver) << YAML::Key << "action" << YAML::Value
        << (e.close ? "close" : "open") << YAML::EndMap;
  out << YAML::EndSeq;
  const TensionStep& ts = p.tension;
  out << YAML::Key << "tension" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "arm" << YAML::Value << arm(ts.arm);
  out << YAML::Key << "direction_s" << YAML::Value;
  emitVector(out, ts.direction_s);
  out << YAML::Key << "threshold" << YAML::Value << ts.threshold;
  out << YAML::Key << "force_limit" << YAML::Value << ts.force_limit;
  out << YAML::Key << "max_travel" << YAML::Value << ts.max_travel;
  out << YAML::Key << "speed" << YAML::Value << ts.speed;
  out << YAML::EndMap << YAML::EndMap;

  const Tolerances& t = p.tolerances;
  out << YAML::Key << "tolerances" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "needle_position" << YAML::Value << t.needle_position;
  out << YAML::Key << "needle_rotation" << YAML::Value << t.needle_rotation;
  out << YAML::Key << "servo_position" << YAML::Value << t.servo_position;
  out << YAML::Key << "servo_rotation" << YAML::Value << t.servo_rotation;
  out << YAML::Key << "delivery_position" << YAML::Value << t.delivery_position;
  out << YAML::Key << "delivery_rotation" << YAML::Value << t.delivery_rotation;
  out << YAML::Key << "tracking_timeout" << YAML::Value << t.tracking_timeout;
  if (t.needle_slide > 0) out << YAML::Key << "needle_slide" << YAML::Value << t.needle_slide;
  out << YAML::EndMap;
  out << YAML::Key << "recovery" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "restore" << YAML::Value << "cycle_initial_state";
  out << YAML::Key << "retries" << YAML::Value << p.recovery.retries;
  out << YAML::Key << "on_failure" << YAML::Value << toString(p.recovery.on_failure);
  out << YAML::EndMap;
  out << YAML::Key << "reach" << YAML::Value << YAML::BeginSeq;
  for (const auto& r : p.reach)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "arm" << YAML::Value << arm(r.arm) << YAML::Key
        << "min_margin" << YAML::Value << r.min_margin << YAML::Key << "primitive" << YAML::Value << r.primitive
        << YAML::Key << "step" << YAML::Value << r.step << YAML::Key << "joint" << YAML::Value << r.joint
        << YAML::EndMap;
  out << YAML::EndSeq;

  out << YAML::Key << "stitches" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : p.stitches) {
    out << YAML::BeginMap;
    out << YAML::Key << "index" << YAML::Value << s.index;
    out << YAML::Key << "slot" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << s.slot;
    out << YAML::Key << "ring" << YAML::Value << s.ring;
    out << YAML::Key << "kind" << YAML::Value << kindName(s.kind);
    out << YAML::Key << "T_m_s" << YAML::Value;
    geom::emitPose(out, s.T_m_s);
    out << YAML::EndMap;
    out << YAML::Key << "cycle" << YAML::Value << YAML::Flow << std::vector<int>{1, 2, 3, 4, 5};
    out << YAML::Key << "delivery" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "T_c_m" << YAML::Value;
    geom::emitPose(out, s.T_c_m);
    out << YAML::Key << "q" << YAML::Value;
    emitVector(out, s.q_C);
    out << YAML::Key << "t_offset" << YAML::Value << s.t_offset;
    out << YAML::Key << "t" << YAML::Value << YAML::Flow << s.t;
    out << YAML::Key << "q_path" << YAML::Value << YAML::BeginSeq;
    for (const auto& q : s.q_path) emitVector(out, q);
    out << YAML::EndSeq;
    out << YAML::Key << "rewind" << YAML::Value << s.rewind;
    if (!s.note.empty()) out << YAML::Key << "note" << YAML::Value << s.note;
    out << YAML::EndMap << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Program readProgram(const std::string& path) { return readProgramView(YamlView(geom::loadYamlFile(path), path)); }

Program parseProgram(const std::string& yaml_text, const std::string& name) {
  const YAML::Node n = geom::parseYamlText(yaml_text, name);
  return readProgramView(YamlView(n, name));
}

std::vector<std::string> verifyProgramDigests(const Program& p, const std::string& cell_file) {
  std::vector<std::string> bad;
  auto check = [&](const std::string& file, const std::string& recorded) {
    std::string actual;
    try {
      actual = sha256File(file);
    } catch (const InputError& e) {
      bad.push_back(std::string(e.what()));
      return;
    }
    if (actual != recorded)
      bad.push_back(fmt::format("{}: sha256 {} differs from the program's {}", file, actual, recorded));
  };
  check(cell_file, p.cell.file.sha256);
  const fs::path base = fs::path(cell_file).parent_path();
  for (const auto& r : p.cell.referenced)
    check(fs::path(r.path).is_absolute() ? r.path : (base / r.path).lexically_normal().string(), r.sha256);
  return bad;
}

void requireProgramDigests(const Program& p, const std::string& program_file, const std::string& cell_file) {
  const std::vector<std::string> bad = verifyProgramDigests(p, cell_file);
  if (!bad.empty())
    throw InputError(program_file, "sources.cell",
                     "the program was compiled for another cell configuration: " + bad.front());
}

void printCompileSummary(std::ostream& os, const Program& p) {
  os << fmt::format("{} stitches; cycle {:.2f} s demonstrated -> {:.2f} s after R "
                    "({:.1f} min of sewing, mandrel moves excluded)\n",
                    p.stitches.size(), p.cycle_duration_demo, p.cycle_duration,
                    p.cycle_duration * p.stitches.size() / 60);
  os << fmt::format("{:>2}  {:<9} {:<5} {:>3}  {:>7} {:>7}  {:>6}\n", "P", "tool", "frame", "arm", "T demo", "T x R",
                    "steps");
  for (const auto& r : p.cycle)
    os << fmt::format("{:>2}  {:<9} {:<5} {:>3}  {:>6.2f}s {:>6.2f}s  {:>6}\n", r.index, r.tool, r.frame, r.arm,
                      r.duration_demo, r.duration, r.size());
  os << fmt::format("demonstration slot {:.2f} mm, {:.2f} deg from the sewing pose\n", 1e3 * p.demo_slot_position_error,
                    p.demo_slot_rotation_error * kDeg);
  if (p.demonstrated_stitch.trials > 0)
    os << fmt::format("demonstrated stitch {:.2f} +- {:.2f} mm ({} trials){}\n", 1e3 * p.demonstrated_stitch.size,
                      1e3 * p.demonstrated_stitch.sd, p.demonstrated_stitch.trials,
                      p.depth_margin > 0 ? fmt::format("; P1-P3 {:.2f} mm deeper", 1e3 * p.depth_margin) : "");
  if (p.needle_circle.applied)
    os << fmt::format("in the fabric the needle turns about its axis through ({:.3f}, {:.3f}, {:.3f}) mm in s0\n",
                      1e3 * p.needle_circle.centre_s0.x(), 1e3 * p.needle_circle.centre_s0.y(),
                      1e3 * p.needle_circle.centre_s0.z());
  for (const auto& r : p.reach)
    os << fmt::format("arm {}: least joint-limit margin {:.1f} deg ({} at {} step {}; required {:.1f} deg)\n", r.arm,
                      r.min_margin * kDeg, r.joint, r.primitive == 0 ? std::string("tension pull") : fmt::format("P{}", r.primitive),
                      r.step, p.joint_margin * kDeg);
  os << fmt::format("tension: arm A pulls to {:.1f} N (limit {:.1f} N), at most {:.0f} mm; recovery: {} retries, then {}\n",
                    p.tension.threshold, p.tension.force_limit, 1e3 * p.tension.max_travel, p.recovery.retries,
                    toString(p.recovery.on_failure));
}

}  // namespace stentsew::program
