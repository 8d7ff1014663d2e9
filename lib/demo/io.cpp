#include "demo/io.hpp"

#include <fmt/core.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "geom/error.hpp"
#include "geom/yaml_io.hpp"

namespace stentsew::demo {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string>& columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> v{"t"};
    const auto pose = [&](const std::string& p) {
      for (const char* s : {"_x", "_y", "_z", "_qw", "_qx", "_qy", "_qz"}) v.push_back(p + s);
    };
    pose("A");
    v.push_back("A_jaw");
    pose("B");
    v.push_back("B_jaw");
    pose("M");
    v.push_back("holder");
    pose("N");
    return v;
  }();
  return c;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string lineRef(std::size_t line) { return "line " + std::to_string(line); }

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "cannot read file");
  return ss.str();
}

void checkHeader(const std::vector<std::string>& got, const std::string& file) {
  const auto& want = columns();
  const std::set<std::string> known(want.begin(), want.end());
  std::set<std::string> seen;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!known.count(got[i]))
      throw InputError(file, "line 1", fmt::format("unknown column '{}' (column {})", got[i], i + 1));
    if (!seen.insert(got[i]).second)
      throw InputError(file, "line 1", fmt::format("column '{}' appears twice", got[i]));
  }
  for (const auto& w : want)
    if (!seen.count(w)) throw InputError(file, "line 1", fmt::format("missing column '{}'", w));
  for (std::size_t i = 0; i < want.size(); ++i)
    if (got[i] != want[i])
      throw InputError(file, "line 1", fmt::format("column {} is '{}', expected '{}' (the order of "
                                                   "DESIGN.md: {})", i + 1, got[i], want[i],
                                                   trialCsvHeader()));
}

}  // namespace

std::string trialCsvHeader() {
  std::string h;
  for (const auto& c : columns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::string trialFileName(std::size_t index) { return fmt::format("trial-{:02d}.csv", index + 1); }

Trial parseTrialCsv(const std::string& text, const std::string& file, const ReadOptions& options) {
  Trial tr;
  tr.file = file;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || trim(line).empty())
    throw InputError(file, "line 1", "empty file: expected the header " + trialCsvHeader());
  checkHeader(splitFields(line), file);
  const std::size_t ncol = columns().size();
  std::size_t lineno = 1;
  bool blank_seen = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = lineRef(lineno);
    if (trim(line).empty()) {
      blank_seen = true;
      continue;
    }
    if (blank_seen) throw InputError(file, lineRef(lineno - 1), "blank line inside the data");
    const std::vector<std::string> f = splitFields(line);
    if (f.size() != ncol)
      throw InputError(file, where, fmt::format("{} fields, expected {}", f.size(), ncol));
    double v[64];
    for (std::size_t c = 0; c < ncol; ++c) {
      if (columns()[c] == "holder") continue;
      const char* s = f[c].c_str();
      char* end = nullptr;
      errno = 0;
      v[c] = std::strtod(s, &end);
      if (f[c].empty() || end != s + f[c].size() || errno == ERANGE)
        throw InputError(file, where, fmt::format("column {}: '{}' is not a number", columns()[c], f[c]));
      if (!std::isfinite(v[c]))
        throw InputError(file, where, fmt::format("column {}: {} is not finite", columns()[c], f[c]));
    }
    const double t = v[0];
    if (!tr.t.empty() && t == tr.t.back())
      throw InputError(file, where, fmt::format("duplicated time stamp t = {}", t));
    if (!tr.t.empty() && t < tr.t.back())
      throw InputError(file, where, fmt::format("time stamp t = {} is before the previous one ({}); "
                                                "time must increase", t, tr.t.back()));
    auto jaw = [&](std::size_t c) {
      if (f[c] != "0" && f[c] != "1")
        throw InputError(file, where, fmt::format("column {}: '{}', expected 0 (open) or 1 (closed)",
                                                  columns()[c], f[c]));
      return f[c] == "1";
    };
    auto pose = [&](std::size_t c, const char* name) {
      const Eigen::Vector3d p(v[c], v[c + 1], v[c + 2]);
      Eigen::Vector4d q(v[c + 3], v[c + 4], v[c + 5], v[c + 6]);
      const double norm = q.norm();
      if (std::abs(norm - 1) > options.quaternion_tolerance)
        throw InputError(file, where, fmt::format("{} quaternion has norm {:.6g}, not unit within {}",
                                                  name, norm, options.quaternion_tolerance));
      q /= norm;
      return geom::makePose(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix(), p);
    };
    const std::string& holder = f[24];
    if (holder != "A" && holder != "B")
      throw InputError(file, where, fmt::format("column holder: '{}', expected A or B", holder));
    tr.push(t, pose(1, "A"), jaw(8), pose(9, "B"), jaw(16), pose(17, "M"), holder[0], pose(25, "N"));
  }
  if (tr.size() < 2) throw InputError(file, lineRef(lineno), "fewer than 2 samples");
  return tr;
}

void checkTrial(const Trial& trial, const SegmentationOptions& options) {
  const SegmentationResult r = segmentTrial(trial, options);
  if (!r.ok) throw InputError(trial.file, lineRef(r.sample + 2), r.message);
}

DemoMeta parseMetaYaml(const std::string& text, const std::string& file) {
  const YAML::Node node = geom::parseYamlText(text, file);
  const geom::YamlView y(node, file);
  y.requireHeader("demos", 1);
  y.allowKeys({"rate", "camera", "T_m_s0", "needle", "synthetic", "generator"});
  DemoMeta m;
  m.rate = y["rate"].asDouble(1e-3, 1e4);
  m.camera = y["camera"].asString();
  m.T_m_s0 = y["T_m_s0"].asPose();
  const geom::YamlView n = y["needle"];
  n.allowKeys({"radius", "arc", "wire_diameter", "grip_angle"});
  m.needle.radius = n["radius"].asDouble(1e-4, 0.1);
  m.needle.arc = n["arc"].asDouble(0.1, 2 * M_PI);
  m.needle.wire_diameter = n.get("wire_diameter", m.needle.wire_diameter, 1e-5, 0.01);
  m.needle.grip_angle = n.get("grip_angle", m.needle.grip_angle, 0.0, m.needle.arc);
  if (y.has("synthetic")) m.synthetic = y["synthetic"].asBool();
  m.generator = y.get("generator", std::string());
  return m;
}

ReadResult readDemoSet(const std::string& dir, const ReadOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "not a directory of demonstrations");
  const std::string meta_path = (fs::path(dir) / "meta.yaml").string();
  if (!fs::exists(meta_path, ec)) throw InputError(meta_path, "", "missing (every demonstration folder has a meta.yaml)");
  ReadResult r;
  r.set.dir = dir;
  r.set.meta = parseMetaYaml(readFile(meta_path), meta_path);

  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("trial-", 0) == 0 && e.path().extension() == ".csv")
      files.push_back(e.path().string());
  }
  if (ec) throw InputError(dir, "", "cannot list: " + ec.message());
  std::sort(files.begin(), files.end());
  for (const auto& path : files) {
    try {
      Trial t = parseTrialCsv(readFile(path), path, options);
      checkTrial(t, options.segmentation);
      r.set.trials.push_back(std::move(t));
    } catch (const InputError& e) {
      if (!options.skip_bad_trials) throw;
      r.warnings.push_back(std::string(e.what()) + " (trial excluded)");
    }
  }
  if (r.set.trials.size() < 2)
    throw InputError(dir, "", fmt::format("{} usable trial(s) (trial-*.csv){}; at least 2 are needed",
                                          r.set.trials.size(),
                                          r.warnings.empty() ? "" : fmt::format(" after excluding {}", r.warnings.size())));
  return r;
}

std::string trialCsv(const Trial& trial) {
  std::string s = trialCsvHeader() + "\n";
  auto pose = [&](const geom::Pose& T) {
    const Eigen::Vector4d q = geom::quaternionWxyz(T.linear());
    const Eigen::Vector3d& p = T.translation();
    s += fmt::format(",{},{},{},{},{},{},{}", p.x(), p.y(), p.z(), q[0], q[1], q[2], q[3]);
  };
  for (std::size_t i = 0; i < trial.size(); ++i) {
    s += fmt::format("{}", trial.t[i]);
    pose(trial.T_c_dA[i]);
    s += trial.jaw_A[i] ? ",1" : ",0";
    pose(trial.T_c_dB[i]);
    s += trial.jaw_B[i] ? ",1" : ",0";
    pose(trial.T_c_m[i]);
    s += std::string(",") + trial.holder[i];
    pose(trial.T_c_n[i]);
    s += "\n";
  }
  return s;
}

std::string metaYaml(const DemoMeta& meta) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  geom::emitHeader(out, "demos", 1);
  out << YAML::Key << "rate" << YAML::Value << meta.rate << YAML::Comment("Hz, camera frame rate");
  out << YAML::Key << "camera" << YAML::Value << meta.camera;
  out << YAML::Key << "T_m_s0" << YAML::Value;
  geom::emitPose(out, meta.T_m_s0);
  out << YAML::Comment("slot s0 in the mandrel frame");
  out << YAML::Key << "needle" << YAML::Value << YAML::Flow << YAML::BeginMap
      << YAML::Key << "radius" << YAML::Value << meta.needle.radius
      << YAML::Key << "arc" << YAML::Value << meta.needle.arc
      << YAML::Key << "wire_diameter" << YAML::Value << meta.needle.wire_diameter
      << YAML::Key << "grip_angle" << YAML::Value << meta.needle.grip_angle << YAML::EndMap;
  out << YAML::Key << "synthetic" << YAML::Value << meta.synthetic;
  if (meta.synthetic) out << YAML::Comment("produced by the demonstration synthesiser, not recorded");
  if (!meta.generator.empty()) out << YAML::Key << "generator" << YAML::Value << meta.generator;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void writeDemoSet(const DemoSet& set, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "", "cannot create directory: " + ec.message());
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back((fs::path(dir) / "meta.yaml").string(), metaYaml(set.meta));
  std::set<std::string> names;
  for (std::size_t i = 0; i < set.trials.size(); ++i) {
    names.insert(trialFileName(i));
    files.emplace_back((fs::path(dir) / trialFileName(i)).string(), trialCsv(set.trials[i]));
  }
  std::vector<std::string> temps;
  auto cleanup = [&] {
    for (const auto& t : temps) fs::remove(t, ec);
  };
  for (const auto& [path, content] : files) {
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    temps.push_back(tmp);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.close();
    if (!out) {
      cleanup();
      throw InputError(path, "", std::string("cannot write: ") + std::strerror(errno));
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    fs::rename(temps[i], files[i].first, ec);
    if (ec) {
      cleanup();
      throw InputError(files[i].first, "", "cannot write: " + ec.message());
    }
  }
  // The folder holds exactly this set: stale trials of an earlier, larger set go.
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("trial-", 0) == 0 && e.path().extension() == ".csv" && !names.count(name))
      fs::remove(e.path(), ec);
  }
}

}  // namespace stentsew::demo
