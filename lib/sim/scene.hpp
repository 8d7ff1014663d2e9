#pragma once
// What the renderer draws: the cell's visible objects, each at a pose in a common reference
// frame r (the world w, or a camera frame). Plain data; sizes in m, poses T_r_<item>.
//
// - PrismAdaptorItem: a marker prism (vision/marker_body.hpp's frame a), grey plastic, one
//   ArUco marker with a white quiet zone per side face, closed by its end caps.
// - MandrelItem: a cylinder along +z_m from z = 0 (the mandrel frame m of the cell file)
//   covered by fabric between fabric_begin and fabric_end.
// - DriverItem: a needle driver's two jaws and its shaft in the jaw frame d
//   (vision/needle_model.hpp), optionally holding a needle at T_d_n.
#include <optional>
#include <string>
#include <vector>

#include "cell/cell_config.hpp"
#include "geom/pose.hpp"
#include "vision/marker_body.hpp"
#include "vision/needle_model.hpp"

namespace stentsew::sim {

struct PrismAdaptorItem {
  vision::MarkerBody body;  // its markers' frames give the faces (prismMarkerBody)
  int faces = 0;
  double across_flats = 0;  // m
  double length = 0;        // m, along z_a
  geom::Pose T_r_a = geom::Pose::Identity();
  double plastic_albedo = 0.55;  // the prism's grey plastic
};

struct MandrelItem {
  double radius = 0.012;  // m
  double length = 0.10;   // m, along z_m from its end face at z = 0
  double fabric_begin = 0.01, fabric_end = 0.09;  // m along z_m; fabric covers this band
  geom::Pose T_r_m = geom::Pose::Identity();
  double mandrel_albedo = 0.45, fabric_albedo = 0.78;
};

struct HeldNeedle {
  vision::NeedleModel model;
  geom::Pose T_d_n = geom::Pose::Identity();
};

struct DriverItem {
  std::string name;  // e.g. "A"
  vision::JawModel jaws;
  geom::Pose T_r_d = geom::Pose::Identity();
  double opening = 0;         // m, gap between the jaw faces (the wire diameter when holding)
  double shaft_length = 0.09; // m, the shaft behind the jaws (towards the adaptor)
  std::optional<HeldNeedle> needle;
  double jaw_albedo = 0.35;
};

// Light: ambient plus one directional light fixed to the camera (a ring light beside the
// lens): direction towards the light in the camera frame.
struct Lighting {
  Eigen::Vector3d towards_light_c{0.25, -0.35, -1.0};
  double ambient = 0.35, diffuse = 0.65;
};

// Where no object is hit: a table-like background of mean albedo `albedo` with a smooth
// texture of relative amplitude `texture` (fixed pattern for `pattern_seed`, in pixels).
struct Background {
  double albedo = 0.28;
  double texture = 0.25;
  unsigned pattern_seed = 7;
  bool operator==(const Background& o) const {
    return albedo == o.albedo && texture == o.texture && pattern_seed == o.pattern_seed;
  }
};

struct Scene {
  std::vector<PrismAdaptorItem> adaptors;
  std::vector<MandrelItem> mandrels;
  std::vector<DriverItem> drivers;
  Lighting lighting;
  Background background;
};

// A prism item from the cell file's adaptor description (markers from prismMarkerBody).
PrismAdaptorItem adaptorItem(const cell::PrismAdaptor& adaptor, std::string name,
                             const geom::Pose& T_r_a);

// The cell's needle driver `index` (0 = A, 1 = B) with its jaw frame at T_r_d: the jaws,
// the shaft back to the driver's adaptor (named "driver_A" / "driver_B") at
// T_r_d * T_ee_d^-1 * T_ee_adaptor; the jaws closed on the wire when a needle is held,
// `open_gap` apart otherwise.
void addDriver(Scene& scene, const cell::CellConfig& cell, int index, const geom::Pose& T_r_d,
               std::optional<HeldNeedle> needle = std::nullopt, double open_gap = 0.002);

// The mandrel adaptor ("mandrel_adaptor") and the mandrel on robot C's flange at T_r_ee.
void addMandrelOnFlange(Scene& scene, const cell::CellConfig& cell, const geom::Pose& T_r_ee,
                        MandrelItem mandrel = {});

}  // namespace stentsew::sim
