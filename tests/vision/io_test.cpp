#include "vision/io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "geom/error.hpp"

namespace stentsew::vision {
namespace {

class VisionIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("stentsew_vision_io_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

// The error is an InputError whose message names the file and contains `what`.
template <class F>
void expectInputError(F f, const std::string& file, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error for " << file << " (expected '" << what << "')";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

CameraModel randomCamera(std::mt19937& rng, int n_coeffs) {
  std::uniform_real_distribution<double> u(-1, 1);
  CameraModel c;
  c.width = 640 + 16 * static_cast<int>(4 * (u(rng) + 1));
  c.height = 480;
  c.K << 900 + 200 * u(rng), 0.5 * u(rng), c.width / 2.0 + 5 * u(rng), 0, 900 + 200 * u(rng),
      c.height / 2.0 + 5 * u(rng), 0, 0, 1;
  c.distortion = Eigen::VectorXd(n_coeffs);
  for (int i = 0; i < n_coeffs; ++i) c.distortion[i] = 0.1 * u(rng);
  return c;
}

void expectSame(const CameraModel& a, const CameraModel& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_LT((a.K - b.K).norm(), 1e-9);
  ASSERT_EQ(a.distortion.size(), b.distortion.size());
  EXPECT_LT((a.distortion - b.distortion).norm(), 1e-12);
}

// Files written by OpenCV's own cv::FileStorage are read back exactly.
TEST_F(VisionIo, ReadsOpenCvFileStorage) {
  std::mt19937 rng(11);
  for (int n : {4, 5, 8, 12}) {
    const CameraModel c = randomCamera(rng, n);
    const std::string p = path("opencv" + std::to_string(n) + ".yaml");
    {
      cv::FileStorage fs(p, cv::FileStorage::WRITE);
      fs << "image_width" << c.width << "image_height" << c.height << "camera_matrix" << c.cvK()
         << "distortion_coefficients" << c.cvDistortion() << "avg_reprojection_error" << 0.21;
    }
    expectSame(readOpenCvCalibration(p), c);
    expectSame(readCameraCalibration(p), c);
    EXPECT_FALSE(isStereoFile(p));
  }
}

std::string rosOst(const CameraModel& c, const std::string& model) {
  std::ostringstream s;
  s.precision(17);
  s << "image_width: " << c.width << "\nimage_height: " << c.height << "\ncamera_name: narrow_stereo\n"
    << "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [";
  for (int i = 0; i < 9; ++i) s << (i ? ", " : "") << c.K(i / 3, i % 3);
  s << "]\ndistortion_model: " << model << "\ndistortion_coefficients:\n  rows: 1\n  cols: "
    << c.distortion.size() << "\n  data: [";
  for (int i = 0; i < c.distortion.size(); ++i) s << (i ? ", " : "") << c.distortion[i];
  s << "]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";
  return s.str();
}

std::string rosCameraInfo(const CameraModel& c, const std::string& model) {
  std::ostringstream s;
  s.precision(17);
  s << "header:\n  frame_id: camera\nheight: " << c.height << "\nwidth: " << c.width
    << "\ndistortion_model: " << model << "\nD: [";
  for (int i = 0; i < c.distortion.size(); ++i) s << (i ? ", " : "") << c.distortion[i];
  s << "]\nK: [";
  for (int i = 0; i < 9; ++i) s << (i ? ", " : "") << c.K(i / 3, i % 3);
  s << "]\nR: [1, 0, 0, 0, 1, 0, 0, 0, 1]\nbinning_x: 0\n";
  return s.str();
}

TEST_F(VisionIo, ReadsRosCalibrationAndCameraInfo) {
  std::mt19937 rng(12);
  for (const auto& [model, n] : {std::pair<std::string, int>{"plumb_bob", 5}, {"rational_polynomial", 8}}) {
    const CameraModel c = randomCamera(rng, n);
    const std::string ost = write("ost_" + model + ".yaml", rosOst(c, model));
    const std::string info = write("info_" + model + ".yaml", rosCameraInfo(c, model));
    expectSame(readRosCameraInfo(ost), c);
    expectSame(readRosCameraInfo(info), c);
    expectSame(readCameraCalibration(ost), c);
    expectSame(readCameraCalibration(info), c);
  }
}

TEST_F(VisionIo, ReadsTheCellsStereoCamera) {
  const std::string p = std::string(STENTSEW_SOURCE_DIR) + "/share/cell/camera/stereo.yaml";
  EXPECT_TRUE(isStereoFile(p));
  const StereoCamera s = readStereoCalibration(p);
  EXPECT_EQ(s.left.width, 640);
  EXPECT_EQ(s.left.height, 480);
  EXPECT_EQ(s.right.width, 640);
  EXPECT_DOUBLE_EQ(s.rate, 20);
  EXPECT_GT(s.T_l_r.translation().norm(), 0.01);
  EXPECT_GT(s.left.K(0, 0), 0);
  expectSame(readCameraCalibration(p), s.left);
}

TEST_F(VisionIo, BadCalibrationsNameFileAndKey) {
  std::mt19937 rng(13);
  const CameraModel c = randomCamera(rng, 5);
  const std::string ost = rosOst(c, "plumb_bob");
  const auto without = [&](const std::string& key) {
    std::istringstream in(ost);
    std::string line, out;
    bool skipping = false;
    while (std::getline(in, line)) {
      if (line.rfind(key + ":", 0) == 0) skipping = true;
      else if (!line.empty() && line[0] != ' ') skipping = false;
      if (!skipping) out += line + "\n";
    }
    return out;
  };
  for (const std::string key : {"camera_matrix", "distortion_coefficients", "image_width", "image_height"}) {
    const std::string f = write("missing_" + key + ".yaml", without(key));
    expectInputError([&] { readRosCameraInfo(f); }, f, key);
    expectInputError([&] { readCameraCalibration(f); }, f, key);
  }
  std::string bad = ost;
  bad.replace(bad.find("plumb_bob"), 9, "equidistant");
  const std::string f1 = write("fisheye.yaml", bad);
  expectInputError([&] { readCameraCalibration(f1); }, f1, "unsupported distortion model");
  const std::string f2 = write("cols.yaml", rosCameraInfo(c, "plumb_bob").replace(
                                                rosCameraInfo(c, "plumb_bob").find("D: ["), 4, "D: [1, 2, 3, "));
  expectInputError([&] { readCameraCalibration(f2); }, f2, "distortion");
  CameraModel neg = c;
  neg.K(0, 0) = -5;
  const std::string f3 = write("neg.yaml", rosOst(neg, "plumb_bob"));
  expectInputError([&] { readCameraCalibration(f3); }, f3, "focal");
  const std::string f4 = write("syntax.yaml", "image_width: [640\n");
  expectInputError([&] { readCameraCalibration(f4); }, f4, "line");
  const std::string f5 = path("does_not_exist.yaml");
  expectInputError([&] { readCameraCalibration(f5); }, f5, "cannot open");
  const std::string f6 = write("stereo.yaml", "stentsew: camera/1\nwidth: 640\nheight: 480\nrate: 20\n"
                                              "left: {K: [[1000, 0, 320], [0, 1000, 240], [0, 0, 1]], distortion: [0, 0, 0, 0]}\n"
                                              "T_left_right: {p: [0.06, 0, 0], q: [1, 0, 0, 0]}\n");
  expectInputError([&] { readStereoCalibration(f6); }, f6, "right");
  const std::string f7 = write("stereo7.yaml", "stentsew: camera/1\nwidth: 640\nheight: 480\nrate: 20\n"
                                               "left: {K: [[1000, 0, 320], [0, 1000, 240], [0, 0, 1]], distortion: [0, 0, 0, 0]}\n"
                                               "right: {K: [[1000, 0, 320], [0, 1000, 240], [0, 0, 1]], distortion: [0, 0, 0, 0, 0, 0, 0]}\n"
                                               "T_left_right: {p: [0.06, 0, 0], q: [1, 0, 0, 0]}\n");
  expectInputError([&] { readStereoCalibration(f7); }, f7, "right.distortion");
}

TEST_F(VisionIo, ReadImageConvertsAndChecks) {
  CameraModel cam;
  cam.width = 64;
  cam.height = 48;
  cv::Mat grey(48, 64, CV_8UC1), colour(48, 64, CV_8UC3);
  cv::randu(grey, 0, 255);
  cv::randu(colour, 0, 255);
  const std::string g = path("grey.png"), c = path("colour.png"), w = path("wrong.png"), d = path("deep.png");
  cv::imwrite(g, grey);
  cv::imwrite(c, colour);
  cv::imwrite(w, cv::Mat(47, 64, CV_8UC1, cv::Scalar(3)));
  cv::Mat deep;
  grey.convertTo(deep, CV_16U, 257);
  cv::imwrite(d, deep);
  EXPECT_EQ(cv::norm(readImage(g, cam), grey, cv::NORM_INF), 0);
  cv::Mat expected;
  cv::cvtColor(colour, expected, cv::COLOR_BGR2GRAY);
  const cv::Mat got = readImage(c, cam);
  EXPECT_EQ(got.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0);
  EXPECT_LE(cv::norm(readImage(d, cam), grey, cv::NORM_INF), 1);
  expectInputError([&] { readImage(w, cam); }, w, "64 x 47 px but the calibration is 64 x 48");
  const std::string e = write("empty.png", "");
  expectInputError([&] { readImage(e, cam); }, e, "cannot read image");
  const std::string t = write("text.png", "not an image at all");
  expectInputError([&] { readImage(t, cam); }, t, "cannot read image");
  expectInputError([&] { readImage(path("missing.png"), cam); }, path("missing.png"), "cannot read image");
}

}  // namespace
}  // namespace stentsew::vision
