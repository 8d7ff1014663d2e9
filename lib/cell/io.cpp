#include "cell/io.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "geom/yaml_io.hpp"
#include "robot/io.hpp"
#include "vision/marker_detector.hpp"

namespace stentsew::cell {
namespace {

using geom::YamlView;

std::string resolve(const YamlView& v, const std::string& cell_file) {
  const std::string rel = v.asString();
  std::filesystem::path p(rel);
  if (p.is_relative()) p = std::filesystem::path(cell_file).parent_path() / p;
  if (!std::filesystem::exists(p)) v.fail("file '" + p.string() + "' does not exist");
  return p.lexically_normal().string();
}

MarkerSet readMarkers(const YamlView& v, int faces) {
  v.allowKeys({"dictionary", "ids", "size"});
  MarkerSet m;
  m.dictionary = v["dictionary"].asString();
  if (vision::arucoDictionaryId(m.dictionary) < 0)
    v["dictionary"].fail("unknown ArUco dictionary '" + m.dictionary + "' (expected e.g. DICT_4X4_50)");
  const YamlView ids = v["ids"];
  if (static_cast<int>(ids.size()) != faces)
    ids.fail("expected one marker id per face (" + std::to_string(faces) + "), found " +
             std::to_string(ids.size()));
  for (std::size_t i = 0; i < ids.size(); ++i) m.ids.push_back(ids.at(i).asInt(0, 999));
  m.size = v["size"].asDouble(1e-3, 0.2);
  return m;
}

PrismAdaptor readAdaptor(const YamlView& v, std::initializer_list<const char*> extra = {}) {
  std::vector<std::string> keys{"faces", "across_flats", "length", "T_ee_adaptor", "markers"};
  keys.insert(keys.end(), extra.begin(), extra.end());
  v.allowKeys(keys);
  PrismAdaptor a;
  a.faces = v["faces"].asInt(3, 16);
  a.across_flats = v["across_flats"].asDouble(0.005, 0.5);
  a.length = v["length"].asDouble(0.005, 0.5);
  a.T_ee_adaptor = v["T_ee_adaptor"].asPose();
  a.markers = readMarkers(v["markers"], a.faces);
  const double face_width = a.across_flats * std::tan(M_PI / a.faces);
  if (a.markers.size > std::min(face_width, a.length))
    v["markers"]["size"].fail("marker does not fit on a face (" + std::to_string(face_width) +
                              " x " + std::to_string(a.length) + " m)");
  return a;
}

Arm readArm(const YamlView& v, const std::string& name, const std::string& file) {
  v.allowKeys({"urdf", "limits", "base_link", "tip_link", "T_w_base", "q_home"});
  Arm a;
  a.name = name;
  a.urdf = resolve(v["urdf"], file);
  a.limits_file = resolve(v["limits"], file);
  a.base_link = v["base_link"].asString();
  a.tip_link = v["tip_link"].asString();
  a.T_w_base = v["T_w_base"].asPose();
  a.model = robot::loadRobotModel(a.urdf, a.base_link, a.tip_link);
  robot::loadJointLimits(a.limits_file, a.model);
  const YamlView qh = v["q_home"];
  a.q_home = qh.asVector(a.model.dof());
  for (int i = 0; i < a.model.dof(); ++i) {
    const auto& j = a.model.joints[i];
    if (a.q_home[i] < j.lower || a.q_home[i] > j.upper)
      qh.at(i).fail("joint " + j.name + " home " + std::to_string(a.q_home[i]) +
                    " rad is outside its limits [" + std::to_string(j.lower) + ", " +
                    std::to_string(j.upper) + "]");
  }
  return a;
}

void checkCalibration(const std::string& path) {
  const YamlView c(geom::loadYamlFile(path), path);
  c.requireHeader("camera", 1);
  c.allowKeys({"width", "height", "rate", "left", "right", "T_left_right"});
  c["width"].asInt(16, 100000);
  c["height"].asInt(16, 100000);
  c["rate"].asDouble(0.1, 10000);
  for (const char* side : {"left", "right"}) {
    const YamlView s = c[side];
    s.allowKeys({"K", "distortion"});
    const YamlView K = s["K"];
    if (K.size() != 3) K.fail("expected a 3 x 3 matrix");
    for (std::size_t i = 0; i < 3; ++i) K.at(i).asVector(3);
    if (K.at(0).at(0).asDouble() <= 0 || K.at(1).at(1).asDouble() <= 0)
      K.fail("focal lengths must be positive");
    const std::size_t nd = s["distortion"].size();
    if (nd != 4 && nd != 5 && nd != 8) s["distortion"].fail("expected 4, 5 or 8 coefficients");
    s["distortion"].asVector();
  }
  c["T_left_right"].asPose();
}

// Marker ids must identify one face of one adaptor: an id on two faces (of one adaptor or
// of two) with the same dictionary would make the detector assign it arbitrarily.
void checkMarkerIds(const YamlView& top, const CellConfig& c) {
  struct Owner {
    std::string key;
    const MarkerSet* markers;
  };
  const std::vector<Owner> owners{{"mandrel_adaptor", &c.mandrel_adaptor.markers},
                                  {"needle_drivers.A.adaptor", &c.needle_drivers[0].adaptor.markers},
                                  {"needle_drivers.B.adaptor", &c.needle_drivers[1].adaptor.markers}};
  const auto view = [&](const std::string& key) {
    YamlView v = top;
    std::size_t start = 0;
    while (start < key.size()) {
      const std::size_t dot = key.find('.', start);
      v = v[key.substr(start, dot == std::string::npos ? std::string::npos : dot - start)];
      start = dot == std::string::npos ? key.size() : dot + 1;
    }
    return v["markers"]["ids"];
  };
  for (std::size_t a = 0; a < owners.size(); ++a)
    for (std::size_t i = 0; i < owners[a].markers->ids.size(); ++i)
      for (std::size_t b = 0; b <= a; ++b) {
        if (owners[a].markers->dictionary != owners[b].markers->dictionary) continue;
        const auto& ids = owners[b].markers->ids;
        const std::size_t end = b == a ? i : ids.size();
        for (std::size_t j = 0; j < end; ++j)
          if (ids[j] == owners[a].markers->ids[i])
            view(owners[a].key).at(i).fail("marker id " + std::to_string(ids[j]) + " (" +
                                           owners[a].markers->dictionary + ") is also on " +
                                           owners[b].key + " face " + std::to_string(j));
      }
}

}  // namespace

geom::FrameGraph CellConfig::fixedFrames() const {
  geom::FrameGraph g;
  g.set("w", "r_A", arms[0].T_w_base);
  g.set("w", "r_B", arms[1].T_w_base);
  g.set("w", "r_C", arms[2].T_w_base);
  g.set("w", "c", camera.T_w_c);
  g.set("w", "sew", T_w_sew);
  return g;
}

CellConfig readCellConfig(const std::string& path) {
  const YamlView top(geom::loadYamlFile(path), path);
  top.requireHeader("cell", 1);
  top.allowKeys({"arms", "sewing_pose", "camera", "mandrel_adaptor", "force_sensor", "needle_drivers", "drivers"});
  CellConfig c;
  c.file = path;
  c.drivers = top.get("drivers", std::string("sim"));
  if (c.drivers.empty()) top["drivers"].fail("empty driver set name (expected e.g. sim)");
  const YamlView arms = top["arms"];
  arms.allowKeys({"A", "B", "C"});
  const char* names[3] = {"A", "B", "C"};
  for (int i = 0; i < 3; ++i) c.arms[i] = readArm(arms[names[i]], names[i], path);

  const YamlView sew = top["sewing_pose"];
  sew.allowKeys({"T_w_sew"});
  c.T_w_sew = sew["T_w_sew"].asPose();

  const YamlView cam = top["camera"];
  cam.allowKeys({"T_w_c", "calibration"});
  c.camera.T_w_c = cam["T_w_c"].asPose();
  c.camera.calibration = resolve(cam["calibration"], path);
  checkCalibration(c.camera.calibration);
  {
    const YamlView cal(geom::loadYamlFile(c.camera.calibration), c.camera.calibration);
    c.camera.width = cal["width"].asInt(16, 100000);
    c.camera.height = cal["height"].asInt(16, 100000);
    c.camera.rate = cal["rate"].asDouble(0.1, 10000);
  }

  const YamlView ma = top["mandrel_adaptor"];
  c.mandrel_adaptor = readAdaptor(ma, {"T_ee_m"});
  c.T_ee_m = ma["T_ee_m"].asPose();

  const YamlView fs = top["force_sensor"];
  fs.allowKeys({"model", "range", "T_ee_f", "tension_threshold"});
  c.force_sensor.model = fs["model"].asString();
  c.force_sensor.range = fs["range"].asDouble(1.0, 10000.0);
  c.force_sensor.T_ee_f = fs["T_ee_f"].asPose();
  c.force_sensor.tension_threshold = fs["tension_threshold"].asDouble(0.01, c.force_sensor.range);

  const YamlView nd = top["needle_drivers"];
  nd.allowKeys({"A", "B"});
  for (int i = 0; i < 2; ++i) {
    const YamlView d = nd[names[i]];
    d.allowKeys({"T_ee_d", "max_opening", "adaptor"});
    c.needle_drivers[i].T_ee_d = d["T_ee_d"].asPose();
    c.needle_drivers[i].max_opening = d["max_opening"].asDouble(1e-4, 0.05);
    c.needle_drivers[i].adaptor = readAdaptor(d["adaptor"]);
  }
  checkMarkerIds(top, c);
  return c;
}

std::string defaultCellPath() {
  if (const char* env = std::getenv("STENTSEW_SHARE")) return std::string(env) + "/cell/default.yaml";
  return std::string(STENTSEW_SHARE_DIR) + "/cell/default.yaml";
}

}  // namespace stentsew::cell
