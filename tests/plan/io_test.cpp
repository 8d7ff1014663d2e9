#include "plan/io.hpp"

#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <functional>

#include "geom/error.hpp"
#include "plan/delivery.hpp"
#include "support/geom_checks.hpp"
#include "support/plan_fixtures.hpp"
#include "support/ring_slots.hpp"

namespace stentsew::plan {
namespace {

// A plan of `rings` rings of 4 x `peaks` slots with robot C's delivery on the default cell.
Plan makePlan(int peaks, int rings, bool bent, bool cross_check) {
  Plan p;
  p.source = {"mandrel.stl", std::string(64, 'c'), "binary STL", "mm", 1234, 2460, {"dropped 2 duplicate faces"}};
  for (int r = 0; r < rings; ++r) {
    const auto ring = testing::ringSlots(0.015, 0.03 + 0.03 * r, peaks, 0.6, r, r * 4 * peaks);
    p.detection.slots.insert(p.detection.slots.end(), ring.begin(), ring.end());
    mesh::DetectedRing dr;
    dr.id = r;
    dr.h_centre = 0.03 + 0.03 * r;
    dr.amplitude = 0.012;
    dr.peaks = peaks;
    dr.depth = 4e-4;
    dr.path_m = {Eigen::Vector3d(0.015, 0, dr.h_centre), Eigen::Vector3d(0, 0.015, dr.h_centre + 0.006)};
    p.detection.rings.push_back(dr);
  }
  for (const auto& s : p.detection.slots) p.sequence.push_back(s.id);
  auto& ax = p.detection.axis;
  ax.h_min = -0.001;
  ax.h_max = 0.1;
  ax.r_outer = {0.0148, 0.0152};
  if (bent) {
    ax.h_bins = {0.0, 0.05, 0.1};
    ax.centre_u = {0.0, 0.0005, 0.002};
    ax.centre_v = {0.0, 0.0, 0.0};
  }
  p.detection.warnings = {"a warning"};
  if (cross_check) {
    CrossCheck cc;
    cc.reference_name = "A.truth.yaml";
    cc.matched = static_cast<int>(p.detection.slots.size());
    cc.max_origin_error = 1e-5;
    cc.disagreements = {"slot 3: normal off by 0.6 deg"};
    cc.out_of_tolerance = 1;
    p.cross_check = cc;
  }
  const DeliveryProblem problem = testing::deliveryProblem();
  p.delivery = planDelivery(p.detection.slots, problem);
  p.cell_file = "share/cell/default.yaml";
  for (const auto& j : problem.robot.joints) p.joint_names.push_back(j.name);
  p.required_margin = DeliveryOptions{}.min_margin;
  return p;
}

TEST(PlanIo, RoundTripKeepsEveryField) {
  for (const auto& [peaks, rings, bent, cc] :
       {std::tuple<int, int, bool, bool>{1, 1, false, false}, {2, 2, true, true}}) {
    const Plan p = makePlan(peaks, rings, bent, cc);
    ASSERT_TRUE(p.delivery->ok()) << p.delivery->message;
    const std::string text = planToYaml(p);
    const PlanFile f = parsePlan(text, "mem.yaml");
    // Writing what was read gives the same file, byte for byte.
    EXPECT_EQ(planFileToYaml(f), text);
    const PlanFile e = toPlanFile(p);
    EXPECT_EQ(f.source.sha256, e.source.sha256);
    EXPECT_EQ(f.source.repairs, e.source.repairs);
    EXPECT_EQ(f.source.faces, 2460u);
    EXPECT_EQ(f.mandrel.straight, !bent);
    EXPECT_EQ(f.mandrel.centreline.size(), e.mandrel.centreline.size());
    ASSERT_EQ(f.slots.size(), p.detection.slots.size());
    for (std::size_t i = 0; i < f.slots.size(); ++i) {
      EXPECT_EQ(f.slots[i].id, p.detection.slots[i].id);
      EXPECT_EQ(f.slots[i].ring, p.detection.slots[i].ring);
      EXPECT_EQ(f.slots[i].kind, p.detection.slots[i].kind);
      EXPECT_TRUE(testing::posesNear(f.slots[i].T_m_s, p.detection.slots[i].T_m_s, 1e-11, 1e-10));
    }
    EXPECT_EQ(f.sequence, p.sequence);
    EXPECT_EQ(f.cross_check.has_value(), cc);
    ASSERT_TRUE(f.mandrel_trajectory);
    const auto& mt = *f.mandrel_trajectory;
    EXPECT_EQ(mt.cell, "share/cell/default.yaml");
    ASSERT_EQ(mt.deliveries.size(), p.delivery->deliveries.size());
    for (std::size_t i = 0; i < mt.deliveries.size(); ++i) {
      const SlotDelivery& d = p.delivery->deliveries[i];
      EXPECT_EQ(mt.deliveries[i].slot, d.slot);
      EXPECT_LT((mt.deliveries[i].q - d.q).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_NEAR(mt.deliveries[i].t_arrive, d.t_arrive, 1e-9);
      EXPECT_EQ(mt.deliveries[i].segment_q.size(), d.segment_end - d.segment_begin + 1);
      // The segment is the trajectory's samples from the previous stop to this one.
      for (std::size_t k = 0; k < mt.deliveries[i].segment_q.size(); ++k)
        EXPECT_LT((mt.deliveries[i].segment_q[k] - p.delivery->trajectory.q[d.segment_begin + k]).cwiseAbs().maxCoeff(), 1e-10);
    }
    EXPECT_EQ(f.warnings, p.detection.warnings);
  }
}

// Each kind of bad input is refused with the key path.
TEST(PlanIo, RejectsBadPlans) {
  const std::string text = planToYaml(makePlan(1, 1, false, false));
  auto expectError = [&](const std::function<void(YAML::Node&)>& damage, const std::string& where) {
    YAML::Node n = YAML::Load(text);
    damage(n);
    YAML::Emitter e;
    e << n;
    try {
      parsePlan(e.c_str(), "bad.yaml");
      ADD_FAILURE() << "accepted: " << where;
    } catch (const InputError& err) {
      EXPECT_EQ(err.file(), "bad.yaml");
      EXPECT_NE(err.where().find(where), std::string::npos) << err.what();
    }
  };
  expectError([](YAML::Node& n) { n["stentsew"] = "plan/2"; }, "(top level)");
  expectError([](YAML::Node& n) { n["stentsew"] = "design/1"; }, "(top level)");
  expectError([](YAML::Node& n) { n["extra"] = 1; }, "extra");
  expectError([](YAML::Node& n) { n.remove("sequence"); }, "");
  expectError([](YAML::Node& n) { n["source"]["sha256"] = "xyz"; }, "source.sha256");
  expectError([](YAML::Node& n) { n["mandrel"]["axis"]["direction"][0] = 0.5; }, "mandrel.axis.direction");
  expectError([](YAML::Node& n) { n["slots"][1]["id"] = 7; }, "slots[1].id");
  expectError([](YAML::Node& n) { n["slots"][0]["kind"] = "valley"; }, "slots[0].kind");
  expectError([](YAML::Node& n) { n["slots"][0]["T_m_s"]["q"][0] = 3.0; }, "slots[0].T_m_s.q");
  expectError([](YAML::Node& n) { n["slots"][0]["size"][1] = -0.002; }, "slots[0].size");
  expectError([](YAML::Node& n) { n["sequence"][1] = n["sequence"][0].as<int>(); }, "sequence[1]");
  expectError([](YAML::Node& n) { n["sequence"][0] = 99; }, "sequence[0]");
  expectError([](YAML::Node& n) { n["mandrel_trajectory"]["deliveries"][0]["slot"] = 3; },
              "mandrel_trajectory.deliveries[0].slot");
  expectError([](YAML::Node& n) { n["mandrel_trajectory"]["deliveries"][1]["q"].push_back(0.0); },
              "mandrel_trajectory.deliveries[1].q");
  expectError([](YAML::Node& n) { n["mandrel_trajectory"]["deliveries"][2]["segment"]["t"][2] = 0.0; },
              "mandrel_trajectory.deliveries[2].segment.t[2]");
  expectError([](YAML::Node& n) { n["mandrel_trajectory"]["deliveries"][0]["limiting_joint"] = "elbow"; },
              "mandrel_trajectory.deliveries[0].limiting_joint");
  expectError([](YAML::Node& n) { n["mandrel_trajectory"]["robot"] = "A"; }, "mandrel_trajectory.robot");
  EXPECT_THROW(parsePlan("stentsew: plan/1\nslots: [\n", "syntax.yaml"), InputError);
  EXPECT_THROW(readPlan("/nonexistent/plan.yaml"), InputError);
}

}  // namespace
}  // namespace stentsew::plan
