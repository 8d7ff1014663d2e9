#include "demo/io.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "demo/demo_fixtures.hpp"
#include "geom/error.hpp"
#include "support/run_cli.hpp"
#include "support/shapes.hpp"

namespace stentsew::demo {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

// Replaces field `col` (0-based) of CSV line `line` (1-based).
std::string setField(const std::string& csv, std::size_t line, std::size_t col, const std::string& value) {
  auto v = lines(csv);
  std::vector<std::string> f;
  std::stringstream ss(v[line - 1]);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  f[col] = value;
  std::string l;
  for (std::size_t i = 0; i < f.size(); ++i) l += (i ? "," : "") + f[i];
  v[line - 1] = l;
  return join(v);
}

class DemoIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::tempDir("demo_io");
    SynthOptions o;
    o.trials = 3;
    synth_ = testing::synthSet(o);
    csv_ = trialCsv(synth_.set.trials[0]);
  }
  // Expects parsing `text` to fail at `where` with a message containing `what`.
  void expectBad(const std::string& text, const std::string& where, const std::string& what) {
    try {
      const Trial t = parseTrialCsv(text, "trial-x.csv");
      checkTrial(t, {});
      ADD_FAILURE() << "accepted; expected " << where << ": " << what;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "trial-x.csv");
      EXPECT_EQ(e.where(), where) << e.what();
      EXPECT_NE(e.problem().find(what), std::string::npos) << e.what();
    }
  }
  void writeSet(const std::string& d, int trials) {
    DemoSet s = synth_.set;
    s.trials.resize(std::size_t(trials));
    writeDemoSet(s, d);
  }
  std::string dir_, csv_;
  SynthResult synth_;
};

TEST_F(DemoIo, RoundTripIsExact) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SynthOptions o;
    o.trials = 2 + int(seed);
    o.seed = seed;
    const SynthResult r = testing::synthSet(o);
    const std::string d = dir_ + "/rt" + std::to_string(seed);
    writeDemoSet(r.set, d);
    const ReadResult back = readDemoSet(d);
    EXPECT_TRUE(back.warnings.empty());
    ASSERT_EQ(back.set.trials.size(), r.set.trials.size());
    EXPECT_TRUE(back.set.meta.synthetic);
    EXPECT_EQ(back.set.meta.generator, r.set.meta.generator);
    EXPECT_EQ(back.set.meta.camera, r.set.meta.camera);
    EXPECT_EQ(back.set.meta.rate, r.set.meta.rate);
    EXPECT_TRUE(back.set.meta.T_m_s0.isApprox(r.set.meta.T_m_s0, 1e-15));
    EXPECT_EQ(back.set.meta.needle.radius, r.set.meta.needle.radius);
    for (std::size_t k = 0; k < r.set.trials.size(); ++k) {
      const Trial &a = r.set.trials[k], &b = back.set.trials[k];
      EXPECT_EQ(fs::path(b.file).filename().string(), trialFileName(k));
      ASSERT_EQ(a.size(), b.size());
      EXPECT_EQ(a.t, b.t);
      EXPECT_EQ(a.jaw_A, b.jaw_A);
      EXPECT_EQ(a.jaw_B, b.jaw_B);
      EXPECT_EQ(a.holder, b.holder);
      for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_TRUE(a.T_c_n[i].isApprox(b.T_c_n[i], 1e-14));
        EXPECT_TRUE(a.T_c_dA[i].isApprox(b.T_c_dA[i], 1e-14));
        EXPECT_TRUE(a.T_c_dB[i].isApprox(b.T_c_dB[i], 1e-14));
        EXPECT_TRUE(a.T_c_m[i].isApprox(b.T_c_m[i], 1e-14));
      }
    }
  }
}

TEST_F(DemoIo, WritingFewerTrialsRemovesStaleOnes) {
  writeSet(dir_ + "/s", 3);
  writeSet(dir_ + "/s", 2);
  EXPECT_FALSE(fs::exists(dir_ + "/s/trial-03.csv"));
  EXPECT_EQ(readDemoSet(dir_ + "/s").set.trials.size(), 2u);
}

TEST_F(DemoIo, HeaderWithSpacesAfterCommasIsAccepted) {
  auto v = lines(csv_);
  std::string h;
  for (char c : v[0]) h += c == ',' ? std::string(", ") : std::string(1, c);
  v[0] = h;
  const Trial t = parseTrialCsv(join(v), "trial-x.csv");
  EXPECT_EQ(t.size(), synth_.set.trials[0].size());
}

TEST_F(DemoIo, BadHeaders) {
  auto withHeader = [&](const std::string& h) {
    auto v = lines(csv_);
    v[0] = h;
    return join(v);
  };
  const std::string good = trialCsvHeader();
  expectBad(withHeader(std::string(good).replace(good.find("A_jaw"), 5, "A_grip")), "line 1", "unknown column 'A_grip'");
  expectBad(withHeader(good.substr(0, good.rfind(','))), "line 1", "missing column 'N_qz'");
  std::string swapped = good;
  swapped.replace(swapped.find("A_qx"), 4, "A_QQ").replace(swapped.find("A_qy"), 4, "A_qx").replace(swapped.find("A_QQ"), 4, "A_qy");
  expectBad(withHeader(swapped), "line 1", "column 6 is 'A_qy', expected 'A_qx'");
  expectBad(withHeader(good + ",t"), "line 1", "column 't' appears twice");
  expectBad("", "line 1", "empty file");
}

TEST_F(DemoIo, BadValuesNameTheLine) {
  expectBad(setField(csv_, 7, 3, "nan"), "line 7", "column A_z: nan is not finite");
  expectBad(setField(csv_, 9, 27, "inf"), "line 9", "column N_z: inf is not finite");
  expectBad(setField(csv_, 12, 1, "0.1x"), "line 12", "column A_x: '0.1x' is not a number");
  expectBad(setField(csv_, 5, 8, "2"), "line 5", "column A_jaw: '2', expected 0 (open) or 1 (closed)");
  expectBad(setField(csv_, 6, 24, "C"), "line 6", "column holder: 'C', expected A or B");
  auto v = lines(csv_);
  v[10] += ",0";
  expectBad(join(v), "line 11", "33 fields, expected 32");
  v = lines(csv_);
  v.insert(v.begin() + 20, "");
  expectBad(join(v), "line 21", "blank line inside the data");
}

TEST_F(DemoIo, TimeStampsMustIncrease) {
  const Trial& t = synth_.set.trials[0];
  expectBad(setField(csv_, 15, 0, fmt::format("{}", t.t[12])), "line 15", "duplicated time stamp");
  expectBad(setField(csv_, 15, 0, fmt::format("{}", t.t[10])), "line 15", "is before the previous one");
}

TEST_F(DemoIo, QuaternionsAreRenormalisedWithinTheToleranceOnly) {
  const Trial& t = synth_.set.trials[0];
  const Eigen::Vector4d q = geom::quaternionWxyz(t.T_c_n[4].linear());
  auto scaled = [&](double s) {
    std::string c = csv_;
    for (int k = 0; k < 4; ++k) c = setField(c, 6, 28 + k, fmt::format("{}", s * q[k]));
    return c;
  };
  const Trial ok = parseTrialCsv(scaled(1.0008), "trial-x.csv");
  EXPECT_TRUE(ok.T_c_n[4].isApprox(t.T_c_n[4], 1e-12));
  EXPECT_NEAR((ok.T_c_n[4].linear().transpose() * ok.T_c_n[4].linear() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  expectBad(scaled(1.01), "line 6", "N quaternion has norm 1.01, not unit within 0.001");
  expectBad(scaled(0.5), "line 6", "N quaternion has norm 0.5");
}

TEST_F(DemoIo, JawAndHolderStatesMustFollowTableI) {
  const Trial& t = synth_.set.trials[0];
  const SegmentationResult seg = segmentTrial(t, {});
  ASSERT_TRUE(seg.ok);
  const std::size_t mid1 = (seg.segments[0].begin + seg.segments[0].end) / 2;
  {  // holder B in the middle of P1
    expectBad(setField(csv_, mid1 + 2, 24, "B"), "line " + std::to_string(mid1 + 2), "holder B during primitive 1");
  }
  {  // A opens for 0.5 s during P1 (not a glitch)
    std::string c = csv_;
    for (std::size_t i = mid1; i < mid1 + 10; ++i) c = setField(c, i + 2, 8, "0");
    expectBad(c, "line " + std::to_string(mid1 + 2), "A opens during primitive 1: expected B closes");
  }
  {  // the trial stops in P4: primitive 5 missing
    auto v = lines(csv_);
    v.resize(seg.segments[3].begin + 6);
    expectBad(join(v), "line " + std::to_string(v.size()), "primitive 5 is missing");
  }
  {  // A never re-grasps: P4 missing
    std::string c = csv_;
    for (std::size_t i = seg.segments[3].begin; i < t.size(); ++i) c = setField(c, i + 2, 8, "0");
    expectBad(c, "line " + std::to_string(seg.segments[4].begin + 2), "B opens during primitive 3: expected A closes");
  }
}

TEST_F(DemoIo, BadMeta) {
  auto bad = [&](const std::string& text, const std::string& what) {
    try {
      parseMetaYaml(text, "meta.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "meta.yaml");
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string good = metaYaml(synth_.set.meta);
  EXPECT_NO_THROW(parseMetaYaml(good, "meta.yaml"));
  bad("rate: 20\n", "missing header 'stentsew: demos/1'");
  bad("stentsew: demos/2\nrate: 20\n", "newer than this stentsew reads");
  bad(good + "colour: blue\n", "colour");
  bad("stentsew: demos/1\ncamera: x\nT_m_s0: {p: [0, 0, 0], q: [1, 0, 0, 0]}\nneedle: {radius: 0.004, arc: 3.14}\n", "rate");
  bad("stentsew: demos/1\nrate: -5\ncamera: x\nT_m_s0: {p: [0, 0, 0], q: [1, 0, 0, 0]}\nneedle: {radius: 0.004, arc: 3.14}\n", "rate");
  bad("stentsew: demos/1\nrate: 20\ncamera: x\nT_m_s0: {p: [0, 0, 0], q: [2, 0, 0, 0]}\nneedle: {radius: 0.004, arc: 3.14}\n", "T_m_s0");
  bad("stentsew: demos/1\nrate: [20\n", "line");
}

TEST_F(DemoIo, FewerThanTwoTrialsAndSkippingBadOnes) {
  const std::string one = dir_ + "/one";
  writeSet(one, 1);
  try {
    readDemoSet(one);
    ADD_FAILURE() << "one trial accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("1 usable trial(s)"), std::string::npos) << e.what();
  }

  const std::string three = dir_ + "/three";
  writeSet(three, 3);
  // Damage trial 2: a NaN on line 9.
  const std::string t2 = three + "/trial-02.csv";
  const std::string damaged = setField(testing::slurp(t2), 9, 2, "nan");
  std::ofstream(t2, std::ios::binary) << damaged;
  try {
    readDemoSet(three);
    ADD_FAILURE() << "bad trial accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), t2);
    EXPECT_EQ(e.where(), "line 9");
  }
  ReadOptions skip;
  skip.skip_bad_trials = true;
  const ReadResult r = readDemoSet(three, skip);
  EXPECT_EQ(r.set.trials.size(), 2u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("trial-02.csv: line 9"), std::string::npos) << r.warnings[0];
  // With a second bad trial fewer than 2 remain: an error even when skipping.
  const std::string t3 = three + "/trial-03.csv";
  const std::string damaged3 = setField(testing::slurp(t3), 4, 24, "X");
  std::ofstream(t3, std::ios::binary) << damaged3;
  EXPECT_THROW(readDemoSet(three, skip), InputError);
}

TEST_F(DemoIo, MissingFolderOrMeta) {
  EXPECT_THROW(readDemoSet(dir_ + "/nowhere"), InputError);
  fs::create_directories(dir_ + "/empty");
  try {
    readDemoSet(dir_ + "/empty");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("meta.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace stentsew::demo
