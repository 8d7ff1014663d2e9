#pragma once
// YAML helpers shared by every reader: the `stentsew: <kind>/<version>` header, strict
// key checking, typed and range-checked values, and poses as {p: [x,y,z], q: [w,x,y,z]}.
// Every failure throws InputError naming the file and the key path (e.g. "rings[2].peaks").
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "geom/error.hpp"
#include "geom/pose.hpp"

namespace stentsew::geom {

// Loads a YAML file; a missing/unreadable file or a syntax error is an InputError
// carrying the line.
YAML::Node loadYamlFile(const std::string& path);
// The same checks on text already in memory; `file` names it in errors.
YAML::Node parseYamlText(const std::string& text, const std::string& file);

// A node together with where it came from, for error messages.
class YamlView {
 public:
  YamlView(YAML::Node node, std::string file, std::string path = "")
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

  // Checks the `stentsew:` header: same kind, version <= max_version.
  void requireHeader(const std::string& kind, int max_version) const;
  // Rejects any key not in `allowed` (the header key `stentsew` is always allowed).
  void allowKeys(std::initializer_list<const char*> allowed) const;
  void allowKeys(const std::vector<std::string>& allowed) const;

  bool has(const std::string& key) const;
  YamlView operator[](const std::string& key) const;  // required map entry
  YamlView at(std::size_t i) const;                    // sequence element
  std::size_t size() const;                             // sequence length (requires a sequence)

  double asDouble() const;
  double asDouble(double lo, double hi) const;  // inclusive range check
  int asInt(int lo, int hi) const;
  bool asBool() const;
  std::string asString() const;
  Eigen::VectorXd asVector(int n = -1) const;  // n < 0: any length
  Pose asPose() const;

  // Optional entries with defaults.
  double get(const std::string& key, double def, double lo, double hi) const;
  int get(const std::string& key, int def, int lo, int hi) const;
  std::string get(const std::string& key, const std::string& def) const;

  [[noreturn]] void fail(const std::string& problem) const;
  std::string where() const;  // key path plus line, e.g. "rings[1].z (line 14)"

 private:
  YAML::Node node_;
  std::string file_, path_;
};

void emitPose(YAML::Emitter& out, const Pose& T);
// A vector as a flow sequence [a, b, ...].
void emitVector(YAML::Emitter& out, const Eigen::VectorXd& v);
// Writes `stentsew: kind/version` as the first map entry (the emitter must be in a map).
void emitHeader(YAML::Emitter& out, const std::string& kind, int version);

}  // namespace stentsew::geom
