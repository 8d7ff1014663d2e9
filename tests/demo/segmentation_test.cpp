#include "demo/segmentation.hpp"

#include <gtest/gtest.h>

#include <random>

#include "demo/demo_fixtures.hpp"

namespace stentsew::demo {
namespace {

using testing::tableTrial;

std::vector<std::size_t> boundaries(const SegmentationResult& r) {
  std::vector<std::size_t> b;
  for (const auto& s : r.segments) b.push_back(s.begin);
  if (!r.segments.empty()) b.push_back(r.segments.back().end);
  return b;
}

TEST(Debounce, RemovesFlipsShorterThanTheDebounceTime) {
  std::vector<double> t;
  for (int i = 0; i < 40; ++i) t.push_back(0.05 * i);
  std::vector<bool> raw(40, false);
  for (int i = 20; i < 40; ++i) raw[i] = true;  // true change at sample 20
  raw[5] = true;                                 // 0.05 s glitch
  raw[10] = raw[11] = true;                      // 0.10 s glitch
  raw[21] = false;                               // bounce right after the change
  raw[30] = false;
  const std::vector<bool> d = debounce(t, raw, 0.15);
  for (int i = 0; i < 40; ++i) EXPECT_EQ(d[i], i >= 22) << "sample " << i;  // event: first persisting sample
}

TEST(Debounce, KeepsChangesThatLastTheDebounceTime) {
  std::vector<double> t;
  for (int i = 0; i < 40; ++i) t.push_back(0.05 * i);
  std::vector<bool> raw(40, false);
  for (int i = 10; i < 13; ++i) raw[i] = true;  // 0.15 s: counts
  const std::vector<bool> d = debounce(t, raw, 0.15);
  EXPECT_EQ(d, raw);
}

TEST(Segmentation, FindsTheFourEventsAndTableStatuses) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dur(0.4, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> starts{0};
    for (int k = 0; k < 4; ++k) starts.push_back(starts.back() + dur(rng));
    const double end = starts.back() + dur(rng);
    const double rate = trial % 2 ? 20 : 30;
    const Trial tr = tableTrial(starts, end, rate);
    const SegmentationResult r = segmentTrial(tr, {});
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_EQ(r.segments.size(), 5u);
    for (int k = 0; k < 5; ++k) {
      const Segment& s = r.segments[k];
      EXPECT_EQ(s.primitive, k + 1);
      EXPECT_NEAR(tr.t[s.begin], starts[k], 1 / rate + 1e-9);
      if (s.begin > 0) {
        EXPECT_LT(tr.t[s.begin - 1], starts[k]);
      }
      const PrimitiveStatus st = tableStatus(k + 1);
      for (std::size_t i = s.begin; i < s.end; ++i) {
        EXPECT_EQ(tr.jaw_A[i], st.jaw_A);
        EXPECT_EQ(tr.jaw_B[i], st.jaw_B);
        EXPECT_EQ(tr.holder[i], st.holder);
      }
    }
    EXPECT_EQ(r.segments.back().end, tr.size());
  }
}

TEST(Segmentation, TableIStatuses) {
  // The paper's Table I, row by row.
  EXPECT_TRUE(tableStatus(1).jaw_A && !tableStatus(1).jaw_B && tableStatus(1).holder == 'A');
  EXPECT_TRUE(tableStatus(2).jaw_A && tableStatus(2).jaw_B && tableStatus(2).holder == 'A');
  EXPECT_TRUE(!tableStatus(3).jaw_A && tableStatus(3).jaw_B && tableStatus(3).holder == 'B');
  EXPECT_TRUE(tableStatus(4).jaw_A && tableStatus(4).jaw_B && tableStatus(4).holder == 'B');
  EXPECT_TRUE(tableStatus(5).jaw_A && !tableStatus(5).jaw_B && tableStatus(5).holder == 'A');
}

TEST(Segmentation, GlitchesShorterThanTheDebounceDoNotChangeTheSegments) {
  std::mt19937_64 rng(11);
  const Trial clean = tableTrial({0, 2, 3, 5, 6}, 8);
  const SegmentationResult want = segmentTrial(clean, {});
  ASSERT_TRUE(want.ok);
  for (int rep = 0; rep < 30; ++rep) {
    Trial tr = clean;
    std::uniform_int_distribution<std::size_t> at(1, tr.size() - 3);
    std::vector<std::size_t> used;
    for (int g = 0; g < 4; ++g) {
      const std::size_t i = at(rng);
      // Away from the true events and from each other by more than a glitch.
      bool near = false;
      for (std::size_t b : boundaries(want)) near = near || (i + 3 > b && i < b + 3);
      for (std::size_t u : used) near = near || (i + 6 > u && i < u + 6);
      if (near) continue;
      used.push_back(i);
      auto& jaw = rng() % 2 ? tr.jaw_A : tr.jaw_B;
      const std::size_t len = 1 + rng() % 2;  // 0.05 or 0.10 s < 0.15 s
      for (std::size_t k = i; k < i + len; ++k) jaw[k] = !jaw[k];
    }
    const SegmentationResult r = segmentTrial(tr, {});
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(boundaries(r), boundaries(want));
  }
}

TEST(Segmentation, AGlitchLongerThanTheDebounceIsReported) {
  Trial tr = tableTrial({0, 2, 3, 5, 6}, 8);
  for (std::size_t i = 10; i < 14; ++i) tr.jaw_A[i] = false;  // A open for 0.2 s during P1
  const SegmentationResult r = segmentTrial(tr, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.sample, 10u);
  EXPECT_NE(r.message.find("A opens during primitive 1"), std::string::npos) << r.message;
}

TEST(Segmentation, BadSequencesAreReportedAsValues) {
  {  // starts with A open
    Trial tr = tableTrial({0, 2, 3, 5, 6}, 8);
    for (std::size_t i = 0; i < 10; ++i) tr.jaw_A[i] = false;
    const auto r = segmentTrial(tr, {});
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.sample, 0u);
    EXPECT_NE(r.message.find("must start as primitive 1"), std::string::npos) << r.message;
  }
  {  // trial ends during P4: primitive 5 missing
    const Trial tr = tableTrial({0, 2, 3, 5, 60}, 5.5);
    const auto r = segmentTrial(tr, {});
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.message.find("primitive 5 is missing"), std::string::npos) << r.message;
  }
  {  // A never re-grasps: B opens during P3
    Trial tr = tableTrial({0, 2, 3, 5, 6}, 8);
    for (std::size_t i = 100; i < tr.size(); ++i) tr.jaw_A[i] = false;
    const auto r = segmentTrial(tr, {});
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.sample, 120u);
    EXPECT_NE(r.message.find("B opens during primitive 3: expected A closes"), std::string::npos) << r.message;
  }
  {  // a second cycle starts: extra event
    Trial tr = tableTrial({0, 2, 3, 5, 6}, 8);
    for (std::size_t i = 140; i < tr.size(); ++i) tr.jaw_B[i] = true;
    const auto r = segmentTrial(tr, {});
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.sample, 140u);
    EXPECT_NE(r.message.find("after the end of the cycle"), std::string::npos) << r.message;
  }
  {  // a primitive too short to count
    const Trial tr = tableTrial({0, 2, 2.1, 5, 6}, 8);
    SegmentationOptions o;
    o.debounce_s = 0.05;
    o.min_samples = 3;
    const auto r = segmentTrial(tr, o);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.message.find("primitive 2 is missing"), std::string::npos) << r.message;
  }
  {  // holder B during P1, away from the handovers
    Trial tr = tableTrial({0, 2, 3, 5, 6}, 8);
    tr.holder[20] = 'B';
    const auto r = segmentTrial(tr, {});
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.sample, 20u);
    EXPECT_NE(r.message.find("holder B during primitive 1"), std::string::npos) << r.message;
  }
}

TEST(Segmentation, HolderMayLagTheJawEventWithinTheTolerance) {
  Trial tr = tableTrial({0, 2, 3, 5, 6}, 8);
  tr.holder[60] = tr.holder[61] = 'A';  // P3 starts at sample 60; handover 0.1 s late
  EXPECT_TRUE(segmentTrial(tr, {}).ok);
  for (std::size_t i = 62; i <= 64; ++i) tr.holder[i] = 'A';  // 0.2 s late: beyond the tolerance
  const auto r = segmentTrial(tr, {});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.sample, 64u);
}

TEST(Segmentation, SynthesisedGlitchesAreRemoved) {
  demo::SynthOptions o;
  o.trials = 6;
  o.seed = 5;
  const SynthResult glitchy = testing::synthSet(o);
  o.jaw_glitches = false;
  const SynthResult clean = testing::synthSet(o);
  int flips = 0;
  for (int i = 0; i < o.trials; ++i) {
    const Trial &g = glitchy.set.trials[i], &c = clean.set.trials[i];
    for (std::size_t k = 0; k < g.size(); ++k) flips += (g.jaw_A[k] != c.jaw_A[k]) + (g.jaw_B[k] != c.jaw_B[k]);
    const auto rg = segmentTrial(g, {}), rc = segmentTrial(c, {});
    ASSERT_TRUE(rg.ok) << rg.message;
    ASSERT_TRUE(rc.ok) << rc.message;
    for (int k = 0; k < 5; ++k) {
      // A bounce right after an event delays it by at most two samples.
      EXPECT_GE(rg.segments[k].begin, rc.segments[k].begin);
      EXPECT_LE(rg.segments[k].begin, rc.segments[k].begin + 2);
    }
  }
  EXPECT_GE(flips, 3 * o.trials);  // the glitches are there in the raw signal
}

}  // namespace
}  // namespace stentsew::demo
