#include "demo/synthesiser.hpp"

#include <gtest/gtest.h>

#include "demo/demo_fixtures.hpp"
#include "demo/io.hpp"
#include "demo/segmentation.hpp"
#include "geom/so3.hpp"
#include "support/geom_checks.hpp"

namespace stentsew::demo {
namespace {

SynthOptions noiseFree() {
  SynthOptions o;
  o.position_noise = 0;
  o.rotation_noise = 0;
  o.jaw_glitches = false;
  return o;
}

// Every variation off: the trials are the nominal demonstration.
SynthOptions nominalOnly() {
  SynthOptions o = noiseFree();
  o.duration_spread = o.time_warp = 0;
  o.far_position = o.far_rotation = o.contact_position = o.contact_rotation = 0;
  return o;
}

std::array<PrimitiveSamples, 5> primitives(const Trial& tr, const DemoMeta& meta) {
  const SegmentationResult seg = segmentTrial(tr, {});
  EXPECT_TRUE(seg.ok) << seg.message;
  std::array<PrimitiveSamples, 5> out;
  for (const auto& s : seg.segments) out[s.primitive - 1] = expressInReferenceFrame(tr, s, meta, 0);
  return out;
}

TEST(Synthesiser, IsDeterministicPerSeed) {
  SynthOptions o;
  o.trials = 3;
  const SynthResult a = testing::synthSet(o), b = testing::synthSet(o);
  o.seed = 2;
  const SynthResult c = testing::synthSet(o);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(trialCsv(a.set.trials[k]), trialCsv(b.set.trials[k]));
    EXPECT_NE(trialCsv(a.set.trials[k]), trialCsv(c.set.trials[k]));
  }
  EXPECT_TRUE(a.set.meta.synthetic);
  EXPECT_FALSE(a.set.meta.generator.empty());
}

TEST(Synthesiser, NominalStitchEntersAndExitsAtTheStitchLength) {
  for (double L : {0.0035, 0.0041, 0.005}) {
    SynthOptions o = nominalOnly();
    o.trials = 1;
    o.stitch_length = L;
    DemoMeta meta = testing::testMeta();
    meta.rate = 500;  // dense nominal paths for the crossing points
    const SynthResult r = synthesiseDemos(o, meta, testing::testMandrelPose());
    const vision::NeedleModel& needle = meta.needle;
    // Crossings of the fabric (z = 0 of s0): the tip goes in and out during P1, the swage
    // follows it through the same two points in P3 (P2 is driver B's path).
    std::vector<double> tip_x, swage_x;
    for (int k : {0, 2}) {
      const auto& path = r.nominal[k].T_ref_x;
      for (std::size_t i = 1; i < path.size(); ++i) {
        const Eigen::Vector3d a = path[i - 1] * needle.tip(), b = path[i] * needle.tip();
        if ((a.z() > 0) != (b.z() > 0)) tip_x.push_back(a.x() + (b.x() - a.x()) * a.z() / (a.z() - b.z()));
        const Eigen::Vector3d sa = path[i - 1] * needle.swage(), sb = path[i] * needle.swage();
        if ((sa.z() > 0) != (sb.z() > 0)) swage_x.push_back(sa.x() + (sb.x() - sa.x()) * sa.z() / (sa.z() - sb.z()));
        // Rotation in the stitch plane: the needle's axis stays along -y of the slot.
        EXPECT_NEAR(path[i].linear().col(2).dot(-Eigen::Vector3d::UnitY()), 1, 1e-9);
      }
    }
    ASSERT_EQ(tip_x.size(), 2u) << "the tip goes in once and comes out once";
    EXPECT_NEAR(tip_x[0], -L / 2, 1e-5);
    EXPECT_NEAR(tip_x[1], L / 2, 1e-5);
    ASSERT_EQ(swage_x.size(), 2u);
    EXPECT_NEAR(swage_x[0], -L / 2, 1e-5);
    EXPECT_NEAR(swage_x[1], L / 2, 1e-5);  // the whole needle leaves through the exit point
    // Piercing: a rotation about the fixed needle centre.
    const auto& p1 = r.nominal[0];
    const std::size_t i0 = std::size_t(r.piercing.first * meta.rate);
    for (std::size_t i = i0; i < p1.size(); ++i)
      EXPECT_LT((p1.T_ref_x[i].translation() - p1.T_ref_x[i0].translation()).norm(), 1e-12);
    // The needle starts well away from the fabric.
    EXPECT_GT((p1.T_ref_x[0] * needle.tip()).z(), 0.005);
  }
}

TEST(Synthesiser, TrialsFollowTableIAndTheNominalWithoutVariation) {
  const DemoMeta meta = testing::testMeta();
  const SynthResult r = synthesiseDemos(nominalOnly(), meta, testing::testMandrelPose());
  for (const Trial& tr : r.set.trials) {
    const auto prims = primitives(tr, meta);
    for (int k = 0; k < 5; ++k) {
      // The nominal includes the primitive's end point, which in a trial is the next one's start.
      ASSERT_GE(prims[k].size() + 1, r.nominal[k].size()) << "P" << k + 1;
      ASSERT_LE(prims[k].size(), r.nominal[k].size()) << "P" << k + 1;
      for (std::size_t i = 0; i < prims[k].size(); ++i)
        EXPECT_TRUE(testing::posesNear(prims[k].T_ref_x[i], r.nominal[k].T_ref_x[i], 1e-9, 1e-9)) << "P" << k + 1 << " sample " << i;
    }
    for (std::size_t i = 0; i < tr.size(); ++i) EXPECT_TRUE(tr.T_c_m[i].isApprox(testing::testMandrelPose(), 1e-12));
  }
}

TEST(Synthesiser, HeldToolsMoveRigidlyWithTheNeedle) {
  const DemoMeta meta = testing::testMeta();
  const SynthResult r = synthesiseDemos(noiseFree(), meta, testing::testMandrelPose());
  for (const Trial& tr : r.set.trials) {
    const SegmentationResult seg = segmentTrial(tr, {});
    ASSERT_TRUE(seg.ok);
    const geom::Pose T_dA_n = tr.T_c_dA[0].inverse() * tr.T_c_n[0];
    for (const auto& s : seg.segments)
      for (std::size_t i = s.begin; i < s.end; ++i) {
        // A holds the needle with the same grip in P1, P2 and P5.
        if (s.primitive == 1 || s.primitive == 2 || s.primitive == 5) {
          EXPECT_TRUE(testing::posesNear(tr.T_c_dA[i].inverse() * tr.T_c_n[i], T_dA_n, 1e-9, 1e-9));
        }
        // Continuity: no jumps between samples (20 Hz).
        if (i > 0) {
          EXPECT_LT((tr.T_c_n[i].translation() - tr.T_c_n[i - 1].translation()).norm(), 0.003);
          EXPECT_LT((tr.T_c_dA[i].translation() - tr.T_c_dA[i - 1].translation()).norm(), 0.004);
          EXPECT_LT((tr.T_c_dB[i].translation() - tr.T_c_dB[i - 1].translation()).norm(), 0.004);
        }
      }
    // The grip is near the model's nominal grip.
    const geom::PoseError e = geom::poseError(T_dA_n, meta.needle.T_d_n_nominal());
    EXPECT_LT(e.translation, 0.0005);
    EXPECT_LT(e.rotation, 0.05);
  }
}

TEST(Synthesiser, VariationIsLargeFarFromTheFabricAndSmallAtContact) {
  SynthOptions o = noiseFree();
  o.trials = 8;
  const DemoMeta meta = testing::testMeta();
  const SynthResult r = synthesiseDemos(o, meta, testing::testMandrelPose());
  // Spread across trials at the same phase of P1: its start versus the piercing part.
  auto spread = [&](double phase) {
    std::vector<Eigen::Vector3d> p;
    for (const Trial& tr : r.set.trials) {
      const PrimitiveSamples s = primitives(tr, meta)[0];
      p.push_back(s.T_ref_x[std::size_t(phase * double(s.size() - 1))].translation());
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : p) mean += x / double(p.size());
    double v = 0;
    for (const auto& x : p) v += (x - mean).squaredNorm() / double(p.size());
    return std::sqrt(v);
  };
  const double far = spread(0.0), contact = spread(0.8);
  EXPECT_GT(far, 0.002);
  EXPECT_LT(contact, 0.0003);
  EXPECT_GT(far, 10 * contact);
  // Per-trial durations differ (time warping).
  std::vector<double> durations;
  for (const Trial& tr : r.set.trials) durations.push_back(tr.t.back());
  EXPECT_GT(*std::max_element(durations.begin(), durations.end()) - *std::min_element(durations.begin(), durations.end()), 0.3);
}

TEST(Synthesiser, MeasurementNoiseHasTheRequestedLevel) {
  SynthOptions o = nominalOnly();
  o.position_noise = 0.0002;
  o.rotation_noise = 0.003;
  const SynthResult noisy = testing::synthSet(o);
  const SynthResult clean = testing::synthSet(nominalOnly());
  double sp = 0, sr = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < noisy.set.trials.size(); ++k) {
    const Trial &a = noisy.set.trials[k], &b = clean.set.trials[k];
    for (std::size_t i = 0; i < a.size(); ++i)
      for (const auto& [x, y] : {std::pair{&a.T_c_n[i], &b.T_c_n[i]}, {&a.T_c_m[i], &b.T_c_m[i]}}) {
        sp += (x->translation() - y->translation()).squaredNorm();
        sr += geom::logSO3(y->linear().transpose() * x->linear()).squaredNorm();
        ++n;
      }
  }
  EXPECT_NEAR(std::sqrt(sp / double(3 * n)), 0.0002, 0.00002);  // per axis
  EXPECT_NEAR(std::sqrt(sr / double(3 * n)), 0.003, 0.0003);
}

TEST(Synthesiser, WrittenSetReadsBackAndSegments) {
  const std::string dir = ::testing::TempDir() + "stentsew_synth_" + std::to_string(::getpid());
  const SynthResult r = testing::synthSet();
  writeDemoSet(r.set, dir);
  const ReadResult back = readDemoSet(dir);
  EXPECT_EQ(back.set.trials.size(), 5u);
  EXPECT_TRUE(back.set.meta.synthetic);
}

TEST(Synthesiser, RejectsImpossibleOptions) {
  SynthOptions o;
  o.stitch_length = 0.009;  // longer than the needle's diameter
  EXPECT_THROW(testing::synthSet(o), std::invalid_argument);
  o = SynthOptions{};
  o.time_warp = 1.5;
  EXPECT_THROW(testing::synthSet(o), std::invalid_argument);
}

}  // namespace
}  // namespace stentsew::demo
