#include "sim/io.hpp"

#include <cstdio>
#include <filesystem>

#include "cell/io.hpp"
#include "geom/yaml_io.hpp"

namespace stentsew::sim {
namespace {

using geom::YamlView;

SimNoise readNoise(const YamlView& root) {
  root.requireHeader("sim-noise", 1);
  root.allowKeys({"registration", "arm", "camera", "needle_slip", "fabric", "thread",
                  "force_sensor"});
  SimNoise n;
  const auto section = [&](const char* key, std::initializer_list<const char*> keys,
                           auto&& read) {
    if (!root.has(key)) return;
    const YamlView v = root[key];
    if (!v.node().IsMap()) v.fail("expected a map");
    v.allowKeys(keys);
    read(v);
  };
  section("registration", {"position", "rotation"}, [&](const YamlView& v) {
    n.registration_position = v.get("position", n.registration_position, 0.0, 0.05);
    n.registration_rotation = v.get("rotation", n.registration_rotation, 0.0, 0.5);
  });
  section("arm", {"repeatability", "correlation_time"}, [&](const YamlView& v) {
    n.arm_repeatability = v.get("repeatability", n.arm_repeatability, 0.0, 0.01);
    n.arm_correlation_time = v.get("correlation_time", n.arm_correlation_time, 1e-3, 100.0);
  });
  section("camera", {"latency", "frame_drop_rate", "image_noise_sigma", "blur_sigma"},
          [&](const YamlView& v) {
            n.camera_latency = v.get("latency", n.camera_latency, 0.0, 1.0);
            n.frame_drop_rate = v.get("frame_drop_rate", n.frame_drop_rate, 0.0, 0.9);
            n.image_noise_sigma = v.get("image_noise_sigma", n.image_noise_sigma, 0.0, 50.0);
            n.image_blur_sigma = v.get("blur_sigma", n.image_blur_sigma, 0.0, 10.0);
          });
  section("needle_slip", {"translation", "rotation", "realised"}, [&](const YamlView& v) {
    n.slip_translation = v.get("translation", n.slip_translation, 0.0, 0.005);
    n.slip_rotation = v.get("rotation", n.slip_rotation, 0.0, 0.5);
    if (v.has("realised")) {
      const std::string when = v["realised"].asString();
      if (when != "free" && when != "capture")
        v["realised"].fail("expected 'free' or 'capture' (found '" + when + "')");
      n.slip_at_capture = when == "capture";
    }
  });
  section("fabric", {"slack"}, [&](const YamlView& v) {
    n.fabric_slack = v.get("slack", n.fabric_slack, 0.0, 0.005);
  });
  section("thread", {"entanglement_rate"}, [&](const YamlView& v) {
    n.entanglement_rate = v.get("entanglement_rate", n.entanglement_rate, 0.0, 1.0);
  });
  section("force_sensor", {"force_sigma", "torque_sigma"}, [&](const YamlView& v) {
    n.force_sigma = v.get("force_sigma", n.force_sigma, 0.0, 10.0);
    n.torque_sigma = v.get("torque_sigma", n.torque_sigma, 0.0, 1.0);
  });
  return n;
}

FaultWindow readWindow(const YamlView& v) {
  const Eigen::VectorXd w = v.asVector(2);
  if (w[0] < 0) v.fail("a window [from, until] must start at t >= 0 s");
  if (!(w[0] < w[1])) {
    char found[96];
    std::snprintf(found, sizeof found, "[%g, %g]", w[0], w[1]);
    v.fail(std::string("a window [from, until] must have from < until (found ") + found + ")");
  }
  FaultWindow f;
  f.from = w[0];
  f.until = w[1];
  return f;
}

std::string list(const std::string& names) {
  std::string s;
  for (char c : names) s += (s.empty() ? "" : ", ") + std::string(1, c);
  return s;
}

// A map from device names ("A", "B", ...) to values read by `read(view, index)`.
template <class Read>
void readPerDevice(const YamlView& root, const char* key, const char* names, const char* what, Read&& read) {
  if (!root.has(key)) return;
  const YamlView v = root[key];
  if (!v.node().IsMap()) v.fail(std::string("expected a map from ") + what + " names (" + names + ") to values");
  const std::string valid(names);
  for (const auto& kv : v.node()) {
    const std::string name = kv.first.as<std::string>("");
    const std::size_t i = name.size() == 1 ? valid.find(name[0]) : std::string::npos;
    if (i == std::string::npos)
      throw InputError(v.file(), v.path() + "." + name + " (line " + std::to_string(kv.first.Mark().line + 1) + ")",
                       "unknown " + std::string(what) + " '" + name + "' (expected one of " + list(valid) + ")");
    read(v[name], static_cast<int>(i));
  }
}

SimFaults readFaults(const YamlView& root) {
  root.requireHeader("sim-faults", 1);
  root.allowKeys({"arm_unresponsive", "arm_refuse_commands", "needle_driver_unresponsive", "force_unresponsive",
                  "force_spike", "camera_dropout", "occlusions"});
  SimFaults f;
  readPerDevice(root, "arm_unresponsive", "ABC", "arm",
                [&](const YamlView& v, int i) { f.arm_unresponsive[i] = readWindow(v); });
  readPerDevice(root, "arm_refuse_commands", "ABC", "arm",
                [&](const YamlView& v, int i) { f.arm_refuse_commands[i] = v.asInt(0, 1000000); });
  readPerDevice(root, "needle_driver_unresponsive", "AB", "needle driver",
                [&](const YamlView& v, int i) { f.needle_driver_unresponsive[i] = readWindow(v); });
  if (root.has("force_unresponsive")) f.force_unresponsive = readWindow(root["force_unresponsive"]);
  if (root.has("force_spike")) {
    const YamlView v = root["force_spike"];
    if (!v.node().IsMap()) v.fail("expected a map {window: [from, until], force: [fx, fy, fz]}");
    v.allowKeys({"window", "force"});
    f.force_spike = readWindow(v["window"]);
    if (v.has("force")) f.spike_force = v["force"].asVector(3);
  }
  if (root.has("camera_dropout")) f.camera_dropout = readWindow(root["camera_dropout"]);
  if (root.has("occlusions")) {
    const YamlView occlusions = root["occlusions"];
    for (std::size_t k = 0; k < occlusions.size(); ++k) {
      const YamlView o = occlusions.at(k);
      if (!o.node().IsMap()) o.fail("expected a map {markers: [ids], window: [from, until]}");
      o.allowKeys({"markers", "window"});
      SimFaults::Occlusion occ;
      const YamlView ids = o["markers"];
      for (std::size_t j = 0; j < ids.size(); ++j) occ.marker_ids.push_back(ids.at(j).asInt(0, 1 << 20));
      if (occ.marker_ids.empty()) ids.fail("expected at least one marker id");
      occ.window = readWindow(o["window"]);
      f.occlusions.push_back(std::move(occ));
    }
  }
  return f;
}

}  // namespace

SimFaults readSimFaults(const std::string& path) {
  return readFaults(YamlView(geom::loadYamlFile(path), path));
}

SimFaults parseSimFaults(const std::string& yaml_text, const std::string& file) {
  const YAML::Node node = geom::parseYamlText(yaml_text, file);
  return readFaults(YamlView(node, file));
}

SimNoise readSimNoise(const std::string& path) {
  return readNoise(YamlView(geom::loadYamlFile(path), path));
}

SimNoise parseSimNoise(const std::string& yaml_text, const std::string& file) {
  const YAML::Node node = geom::parseYamlText(yaml_text, file);
  return readNoise(YamlView(node, file));
}

std::string defaultSimNoisePath() {
  const std::filesystem::path cell(cell::defaultCellPath());
  return (cell.parent_path().parent_path() / "sim" / "noise.yaml").lexically_normal().string();
}

}  // namespace stentsew::sim
