#include "demo/primitive_frames.hpp"

#include <gtest/gtest.h>

#include <random>

#include "geom/frame_graph.hpp"
#include "support/geom_checks.hpp"

namespace stentsew::demo {
namespace {

TEST(PrimitiveFrames, AgreeWithTheFrameGraph) {
  std::mt19937_64 rng(21);
  for (int rep = 0; rep < 10; ++rep) {
    DemoMeta meta;
    meta.T_m_s0 = testing::randomPose(rng, 0.05);
    Trial tr;
    for (int i = 0; i < 12; ++i)
      tr.push(0.05 * i + 1.0, testing::randomPose(rng, 0.3), true, testing::randomPose(rng, 0.3), false,
              testing::randomPose(rng, 0.3), 'A', testing::randomPose(rng, 0.3));
    const std::size_t cycle_begin = rep % 3;
    for (int p = 1; p <= 5; ++p) {
      const Segment seg{p, 3, 10};
      const PrimitiveSamples s = expressInReferenceFrame(tr, seg, meta, cycle_begin);
      EXPECT_EQ(s.primitive, p);
      ASSERT_EQ(s.size(), 7u);
      for (std::size_t k = 0; k < s.size(); ++k) {
        const std::size_t i = seg.begin + k;
        EXPECT_NEAR(s.t[k], tr.t[i] - tr.t[seg.begin], 1e-12);
        geom::FrameGraph g;  // an independent composition by frame names
        g.set("c", "m", tr.T_c_m[i]);
        g.set("m", "s0", meta.T_m_s0);
        g.set("c", "n", tr.T_c_n[i]);
        g.set("c", "dA", tr.T_c_dA[i]);
        g.set("c", "dB", tr.T_c_dB[i]);
        g.set("c", "n0", tr.T_c_n[cycle_begin]);
        const std::string ref = referenceFrame(p);
        const std::string x = movingTool(p) == "needle" ? "n" : movingTool(p) == "driver_A" ? "dA" : "dB";
        EXPECT_TRUE(testing::posesNear(s.T_ref_x[k], g.get(ref, x), 1e-12, 1e-12)) << "P" << p;
        // Mapping back to the camera frame recovers the recorded pose.
        const geom::Pose T_c_ref = g.get("c", ref);
        const geom::Pose& recorded = x == "n" ? tr.T_c_n[i] : x == "dA" ? tr.T_c_dA[i] : tr.T_c_dB[i];
        EXPECT_TRUE(testing::posesNear(T_c_ref * s.T_ref_x[k], recorded, 1e-12, 1e-12));
      }
    }
    // P5 starts at identity when its segment starts the cycle.
    const PrimitiveSamples p5 = expressInReferenceFrame(tr, {5, cycle_begin, 10}, meta, cycle_begin);
    EXPECT_TRUE(testing::posesNear(p5.T_ref_x[0], geom::Pose::Identity(), 1e-12, 1e-12));
  }
}

TEST(PrimitiveFrames, NamesFollowTheIssue) {
  const char* tools[] = {"needle", "driver_B", "needle", "driver_A", "needle"};
  const char* frames[] = {"s0", "s0", "s0", "n", "n0"};
  for (int p = 1; p <= 5; ++p) {
    EXPECT_EQ(movingTool(p), tools[p - 1]);
    EXPECT_EQ(referenceFrame(p), frames[p - 1]);
  }
  EXPECT_THROW(movingTool(6), std::invalid_argument);
  Trial tr;
  tr.push(0, geom::Pose::Identity(), true, geom::Pose::Identity(), false, geom::Pose::Identity(), 'A', geom::Pose::Identity());
  EXPECT_THROW(expressInReferenceFrame(tr, {1, 0, 2}, {}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::demo
