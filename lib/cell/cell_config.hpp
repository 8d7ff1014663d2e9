#pragma once
// The cell description (`stentsew: cell/1`, share/cell/default.yaml): three arms with
// their robot models and base poses in the world frame w, the stereo camera, the mandrel
// adaptor and T_ee_m, the needle drivers with their adaptors, the force sensor and the
// sewing pose T_w_sew. Plain data, SI units; read by cell/io.hpp.
#include <array>
#include <string>
#include <vector>

#include "geom/frame_graph.hpp"
#include "geom/pose.hpp"
#include "robot/robot_model.hpp"

namespace stentsew::cell {

struct MarkerSet {
  std::string dictionary;  // OpenCV ArUco dictionary name, e.g. DICT_4X4_50
  std::vector<int> ids;    // one per adaptor face, face i first
  double size = 0;         // m, marker edge length
};

// A regular prism carrying one marker per face, coaxial with the flange.
struct PrismAdaptor {
  int faces = 0;
  double across_flats = 0;  // m
  double length = 0;        // m
  geom::Pose T_ee_adaptor;  // adaptor centre on the flange
  MarkerSet markers;
};

struct Arm {
  std::string name;  // "A", "B", "C"
  std::string urdf, limits_file, base_link, tip_link;  // paths resolved against the cell file
  geom::Pose T_w_base;
  robot::RobotModel model;  // with acceleration and jerk limits set
  Eigen::VectorXd q_home;   // rad
};

struct NeedleDriverConfig {
  geom::Pose T_ee_d;  // jaw frame d on the flange
  double max_opening = 0;  // m
  PrismAdaptor adaptor;
};

struct ForceSensorConfig {
  std::string model;
  double range = 0;  // N
  geom::Pose T_ee_f;
  double tension_threshold = 0;  // N
};

struct Camera {
  geom::Pose T_w_c;
  std::string calibration;  // path, resolved
  int width = 0, height = 0;
  double rate = 0;  // frames/s
};

struct CellConfig {
  std::string file;
  // Which drivers run this cell (`drivers:`, default "sim": the built-in simulated cell);
  // `run` looks the name up among the driver sets the executable was built with.
  std::string drivers = "sim";
  std::array<Arm, 3> arms;  // A, B, C
  geom::Pose T_w_sew;
  Camera camera;
  PrismAdaptor mandrel_adaptor;
  geom::Pose T_ee_m;  // mandrel frame on C's flange
  ForceSensorConfig force_sensor;
  std::array<NeedleDriverConfig, 2> needle_drivers;  // A, B

  const Arm& armA() const { return arms[0]; }
  const Arm& armB() const { return arms[1]; }
  const Arm& armC() const { return arms[2]; }
  // The fixed frames by name: w, r_A, r_B, r_C, c, sew.
  geom::FrameGraph fixedFrames() const;
};

}  // namespace stentsew::cell
