#include "sim/io.hpp"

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
  section("needle_slip", {"translation", "rotation"}, [&](const YamlView& v) {
    n.slip_translation = v.get("translation", n.slip_translation, 0.0, 0.005);
    n.slip_rotation = v.get("rotation", n.slip_rotation, 0.0, 0.5);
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

}  // namespace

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
