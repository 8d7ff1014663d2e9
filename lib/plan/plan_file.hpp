#pragma once
// The content of a plan file (`stentsew: plan/1`) exactly as written: what the later
// stages (compile) read back. A Plan (plan.hpp) holds the planner's full working state
// (radius profiles, per-vertex data, the whole sampled trajectory); its file keeps the
// summary below, so reading a plan gives a PlanFile, and writing a Plan goes through one
// (planToYaml(p) == planFileToYaml(toPlanFile(p)), io.hpp).
// Frames and units as in the file: the mandrel frame m, SI units (m, rad, s).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "geom/pose.hpp"
#include "mesh/slot_detection.hpp"
#include "plan/plan.hpp"

namespace stentsew::plan {

struct PlanFile {
  std::string file;  // where it was read from (empty when made in memory)
  MeshSource source;

  struct Mandrel {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the axis at the mesh's low end, m
    Eigen::Vector3d direction = Eigen::Vector3d::UnitZ(), reference = Eigen::Vector3d::UnitX();
    bool straight = true;
    std::vector<Eigen::Vector3d> centreline;  // bent mandrels only, every ~5 mm, m
    double length = 0;                        // m
    double outer_diameter_min = 0, outer_diameter_max = 0;  // m
  } mandrel;

  struct Ring {
    int id = 0;
    double h_centre = 0, amplitude = 0, groove_depth = 0;  // m, h from the low end
    int peaks = 0;
    std::vector<Eigen::Vector3d> groove_path_m;
  };
  std::vector<Ring> rings;

  struct Slot {
    int id = 0, ring = -1;
    mesh::SlotKind kind = mesh::SlotKind::Peak;
    geom::Pose T_m_s = geom::Pose::Identity();
    Eigen::Vector2d size = Eigen::Vector2d::Zero();  // length, width, m
  };
  std::vector<Slot> slots;  // by id (0..n-1)
  std::vector<int> sequence;

  struct CrossCheckSummary {
    std::string reference;
    bool agrees = false;
    int matched = 0, missing = 0, extra = 0, out_of_tolerance = 0;
    double max_origin_error = 0, max_normal_error = 0, max_axis_error = 0;  // m, rad, rad
    std::vector<std::string> disagreements;
  };
  std::optional<CrossCheckSummary> cross_check;

  // Robot C's delivery of each slot (present when the plan was made with a cell).
  struct Delivery {
    int slot = -1;
    Eigen::VectorXd q, margins;  // rad
    double min_margin = 0;       // rad
    std::string limiting_joint;
    double manipulability = 0;
    double position_error = 0, rotation_error = 0;  // m, rad (FK residual)
    double t_arrive = 0;                            // s from the trajectory's start
    bool rewind = false;
    std::string note;
    // The trajectory from the previous stop to this slot: times relative to t_offset.
    std::vector<double> segment_t;
    double segment_t_offset = 0;
    std::vector<Eigen::VectorXd> segment_q;
  };
  struct MandrelTrajectory {
    std::string robot = "C";
    std::string cell;  // the cell file the plan was made for, as given
    std::vector<std::string> joint_names;
    double required_margin = 0;  // rad
    double cycle_time = 0;       // s
    Eigen::VectorXd q_start;     // rad
    std::vector<std::string> notes;
    std::vector<Delivery> deliveries;  // in sewing order
  };
  std::optional<MandrelTrajectory> mandrel_trajectory;

  std::vector<std::string> warnings;

  const Slot* slot(int id) const {
    for (const auto& s : slots)
      if (s.id == id) return &s;
    return nullptr;
  }
  const Delivery* delivery(int slot_id) const {
    if (!mandrel_trajectory) return nullptr;
    for (const auto& d : mandrel_trajectory->deliveries)
      if (d.slot == slot_id) return &d;
    return nullptr;
  }
};

}  // namespace stentsew::plan
