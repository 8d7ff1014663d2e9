#include "geom/yaml_io.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace stentsew::geom {

YAML::Node loadYamlFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "cannot read file");
  return parseYamlText(ss.str(), path);
}

YAML::Node parseYamlText(const std::string& text, const std::string& file) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file, "line " + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  if (!n.IsDefined() || n.IsNull()) throw InputError(file, "", "file is empty");
  if (!n.IsMap()) throw InputError(file, "", "expected a YAML map at the top level");
  return n;
}

std::string YamlView::where() const {
  std::string w = path_.empty() ? std::string("(top level)") : path_;
  const YAML::Mark m = node_.Mark();
  if (m.line >= 0 && node_.IsDefined()) w += " (line " + std::to_string(m.line + 1) + ")";
  return w;
}

void YamlView::fail(const std::string& problem) const { throw InputError(file_, where(), problem); }

void YamlView::requireHeader(const std::string& kind, int max_version) const {
  if (!node_.IsMap() || !node_["stentsew"])
    fail("missing header 'stentsew: " + kind + "/" + std::to_string(max_version) + "'");
  const std::string h = node_["stentsew"].as<std::string>("");
  const auto slash = h.find('/');
  const std::string k = h.substr(0, slash);
  if (k != kind) fail("expected a '" + kind + "' file, found 'stentsew: " + h + "'");
  int v = 0;
  try {
    v = slash == std::string::npos ? -1 : std::stoi(h.substr(slash + 1));
  } catch (const std::exception&) {
    v = -1;
  }
  if (v < 1) fail("bad version in 'stentsew: " + h + "' (expected " + kind + "/<n>)");
  if (v > max_version)
    fail("'" + h + "' is newer than this stentsew reads (" + kind + "/" +
         std::to_string(max_version) + ")");
}

void YamlView::allowKeys(std::initializer_list<const char*> allowed) const {
  allowKeys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlView::allowKeys(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) fail("expected a map");
  const std::set<std::string> ok(allowed.begin(), allowed.end());
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>("");
    if (key == "stentsew" && path_.empty()) continue;
    if (!ok.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      YamlView(kv.first, file_, path_.empty() ? key : path_ + "." + key)
          .fail("unknown key '" + key + "' (allowed: " + list + ")");
    }
  }
}

bool YamlView::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YamlView YamlView::operator[](const std::string& key) const {
  const std::string p = path_.empty() ? key : path_ + "." + key;
  if (!node_.IsMap()) fail("expected a map");
  if (!node_[key]) {
    throw InputError(file_, where(), "missing required key '" + p + "'");
  }
  return YamlView(node_[key], file_, p);
}

YamlView YamlView::at(std::size_t i) const {
  if (!node_.IsSequence()) fail("expected a list");
  if (i >= node_.size()) fail("index out of range");
  return YamlView(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
}

std::size_t YamlView::size() const {
  if (!node_.IsSequence()) fail("expected a list");
  return node_.size();
}

double YamlView::asDouble() const {
  if (!node_.IsScalar()) fail("expected a number");
  double v = 0;
  try {
    v = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected a number, found '" + node_.as<std::string>("") + "'");
  }
  if (!std::isfinite(v)) fail("value must be finite");
  return v;
}

double YamlView::asDouble(double lo, double hi) const {
  const double v = asDouble();
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "value " << v << " out of range [" << lo << ", " << hi << "]";
    fail(os.str());
  }
  return v;
}

int YamlView::asInt(int lo, int hi) const {
  if (!node_.IsScalar()) fail("expected an integer");
  long long v = 0;
  try {
    v = node_.as<long long>();
  } catch (const YAML::Exception&) {
    fail("expected an integer, found '" + node_.as<std::string>("") + "'");
  }
  if (v < lo || v > hi)
    fail("value " + std::to_string(v) + " out of range [" + std::to_string(lo) + ", " +
         std::to_string(hi) + "]");
  return static_cast<int>(v);
}

bool YamlView::asBool() const {
  if (!node_.IsScalar()) fail("expected true or false");
  try {
    return node_.as<bool>();
  } catch (const YAML::Exception&) {
    fail("expected true or false, found '" + node_.as<std::string>("") + "'");
  }
}

std::string YamlView::asString() const {
  if (!node_.IsScalar()) fail("expected a string");
  return node_.as<std::string>();
}

Eigen::VectorXd YamlView::asVector(int n) const {
  if (!node_.IsSequence()) fail("expected a list of numbers");
  if (n >= 0 && static_cast<int>(node_.size()) != n)
    fail("expected " + std::to_string(n) + " numbers, found " + std::to_string(node_.size()));
  Eigen::VectorXd v(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i) v[i] = at(i).asDouble();
  return v;
}

Pose YamlView::asPose() const {
  allowKeys({"p", "q"});
  const Eigen::Vector3d p = (*this)["p"].asVector(3);
  const Eigen::Vector4d q = (*this)["q"].asVector(4);
  try {
    return poseFromPQ(p, q);
  } catch (const std::invalid_argument& e) {
    (*this)["q"].fail(e.what());
  }
}

double YamlView::get(const std::string& key, double def, double lo, double hi) const {
  return has(key) ? (*this)[key].asDouble(lo, hi) : def;
}
int YamlView::get(const std::string& key, int def, int lo, int hi) const {
  return has(key) ? (*this)[key].asInt(lo, hi) : def;
}
std::string YamlView::get(const std::string& key, const std::string& def) const {
  return has(key) ? (*this)[key].asString() : def;
}

void emitPose(YAML::Emitter& out, const Pose& T) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector4d q = quaternionWxyz(T.linear());
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "p" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) out << p[i];
  out << YAML::EndSeq;
  out << YAML::Key << "q" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 4; ++i) out << q[i];
  out << YAML::EndSeq << YAML::EndMap;
}

void emitVector(YAML::Emitter& out, const Eigen::VectorXd& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < v.size(); ++i) out << v[i];
  out << YAML::EndSeq;
}

void emitHeader(YAML::Emitter& out, const std::string& kind, int version) {
  out << YAML::Key << "stentsew" << YAML::Value << (kind + "/" + std::to_string(version));
}

}  // namespace stentsew::geom
