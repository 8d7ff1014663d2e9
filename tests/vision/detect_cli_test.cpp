// `stentsew detect` end to end: rendered images in, YAML out, checked against the
// renderer's ground truth; every kind of bad input gives exit 3 and one line naming the
// file and the problem.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <regex>
#include <set>

#include "rendered_adaptors.hpp"
#include "support/run_cli.hpp"

namespace stentsew {
namespace {

using testing::runCli;

geom::Pose readPose(const YAML::Node& n) {
  const auto p = n["p"].as<std::vector<double>>();
  const auto q = n["q"].as<std::vector<double>>();
  return geom::poseFromPQ({p[0], p[1], p[2]}, {q[0], q[1], q[2], q[3]});
}

class DetectCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = (std::filesystem::temp_directory_path() / ("stentsew_detect_cli_" + std::to_string(getpid()))).string();
    std::filesystem::create_directories(dir_);
    // A scene with the mandrel adaptor and driver A holding a needle, both in view.
    const auto& cellc = test::defaultCell();
    sim::Scene scene;
    std::mt19937_64 rng(61);
    T_c_mandrel_ = test::randomAdaptorPose(rng, 0.45);
    T_c_mandrel_.translation() = Eigen::Vector3d(0.04, 0.03, 0.45);
    scene.adaptors.push_back(sim::adaptorItem(cellc.mandrel_adaptor, "mandrel_adaptor", T_c_mandrel_));
    const double a = 40 * M_PI / 180;
    const Eigen::Vector3d x_d(std::cos(a), 0, std::sin(a)), y_d(0, 1, 0);
    Eigen::Matrix3d R;
    R << x_d, y_d, x_d.cross(y_d);
    T_c_d_ = geom::makePose(R, Eigen::Vector3d(0.03, -0.02, 0.45));
    sim::HeldNeedle needle;
    needle.T_d_n = needle.model.T_d_n_nominal();
    sim::addDriver(scene, cellc, 0, T_c_d_, needle);
    const sim::StereoRenderer renderer(test::defaultStereo(), test::scoringOptions());
    frames_ = renderer.render(scene, geom::Pose::Identity(), 62);
    cv::imwrite(dir_ + "/left.png", frames_.left.image);
    cv::imwrite(dir_ + "/right.png", frames_.right.image);
    cv::Mat colour;
    cv::cvtColor(frames_.left.image, colour, cv::COLOR_GRAY2BGR);
    cv::imwrite(dir_ + "/left_colour.png", colour);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static std::string stereoCalib() { return std::string(STENTSEW_SOURCE_DIR) + "/share/cell/camera/stereo.yaml"; }
  static std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ + "/" + name) << text;
    return dir_ + "/" + name;
  }
  // Exit 3 and exactly one line on stderr that contains every fragment.
  static void expectInputError(const std::string& args, const std::vector<std::string>& fragments) {
    const auto r = runCli("detect " + args, dir_);
    EXPECT_EQ(r.code, 3) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const auto& f : fragments) EXPECT_NE(r.err.find(f), std::string::npos) << "'" << f << "' not in: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }

  static std::string dir_;
  static geom::Pose T_c_mandrel_, T_c_d_;
  static sim::StereoFrame frames_;
};
std::string DetectCli::dir_;
geom::Pose DetectCli::T_c_mandrel_, DetectCli::T_c_d_;
sim::StereoFrame DetectCli::frames_;

TEST_F(DetectCli, StereoPairAgainstTruth) {
  const std::string annotated = dir_ + "/annotated.png";
  const auto r = runCli("detect " + dir_ + "/left.png --right " + dir_ + "/right.png --calib " + stereoCalib() +
                            " --needle-holder A --annotate " + annotated,
                        dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const YAML::Node y = YAML::Load(r.out);
  EXPECT_EQ(y["stentsew"].as<std::string>(), "detection/1");
  // Markers: every fully visible marker of the left image within 60 deg of frontal is
  // reported, with corners within 0.3 px and its pose; nothing that is not there.
  std::set<int> reported;
  for (const auto& m : y["markers"]) {
    if (m["camera"].as<std::string>() != "left") continue;
    const int id = m["id"].as<int>();
    reported.insert(id);
    const sim::MarkerTruth* t = frames_.left.marker(id);
    ASSERT_NE(t, nullptr) << id;
    EXPECT_GT(t->visibility, 0);
    if (!t->fullyVisible() || test::viewAngle(t->T_c_marker) > 60 * M_PI / 180) continue;
    const auto c = m["corners"].as<std::vector<std::vector<double>>>();
    for (int k = 0; k < 4; ++k) EXPECT_LT((Eigen::Vector2d(c[k][0], c[k][1]) - t->corners[k]).norm(), 0.3);
    EXPECT_LT(geom::poseError(readPose(m["T_c_marker"]), t->T_c_marker).translation, 2e-3);
  }
  for (const auto& t : frames_.left.markers) {
    if (t.fullyVisible() && test::viewAngle(t.T_c_marker) < 60 * M_PI / 180) {
      EXPECT_TRUE(reported.count(t.id)) << t.id;
    }
  }
  // Bodies: the mandrel adaptor and driver A found where they are; driver B absent.
  std::map<std::string, YAML::Node> bodies;
  for (const auto& b : y["bodies"]) bodies[b["name"].as<std::string>()] = YAML::Node(b);
  ASSERT_EQ(bodies.size(), 3u);
  ASSERT_TRUE(bodies["mandrel_adaptor"]["found"].as<bool>());
  EXPECT_LT(geom::poseError(readPose(bodies["mandrel_adaptor"]["T_c_body"]), T_c_mandrel_).translation, 0.3e-3);
  ASSERT_TRUE(bodies["driver_A"]["found"].as<bool>());
  EXPECT_FALSE(bodies["driver_B"]["found"].as<bool>());
  EXPECT_FALSE(bodies["driver_A"]["markers_used"].as<std::vector<int>>().empty());
  // Needle: the jaw frame from driver A's adaptor through the cell file's T_ee_adaptor and T_ee_d.
  const YAML::Node n = y["needle"];
  ASSERT_TRUE(n) << r.out;
  EXPECT_EQ(n["holder"].as<std::string>(), "A");
  ASSERT_TRUE(n["T_c_d"]) << r.out;
  const auto e = geom::poseError(readPose(n["T_c_d"]), T_c_d_);
  // 0.1 m from the adaptor to the jaws: 1 deg of adaptor rotation moves d by 1.7 mm.
  EXPECT_LT(e.translation, 2e-3) << r.out;
  EXPECT_LT(e.rotation, 1 * M_PI / 180);
  EXPECT_TRUE(n["status"]);
  // The annotated image: a colour PNG of the camera's size.
  const cv::Mat a = cv::imread(annotated, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.cols, 640);
  EXPECT_EQ(a.rows, 480);
  EXPECT_EQ(a.channels(), 3);
}

// One image with an OpenCV FileStorage calibration, colour input converted, a foreign
// marker length for ids outside the cell.
TEST_F(DetectCli, MonoColourWithOpenCvCalibration) {
  const std::string calib = dir_ + "/opencv.yaml";
  {
    const auto& cam = test::defaultStereo().left;
    cv::FileStorage fs(calib, cv::FileStorage::WRITE);
    fs << "image_width" << cam.width << "image_height" << cam.height << "camera_matrix" << cam.cvK()
       << "distortion_coefficients" << cam.cvDistortion();
  }
  const auto grey = runCli("detect " + dir_ + "/left.png --calib " + calib, dir_);
  const auto colour = runCli("detect " + dir_ + "/left_colour.png --calib " + calib, dir_);
  ASSERT_EQ(grey.code, 0) << grey.err;
  ASSERT_EQ(colour.code, 0) << colour.err;
  const YAML::Node g = YAML::Load(grey.out), c = YAML::Load(colour.out);
  EXPECT_EQ(YAML::Dump(g["markers"]), YAML::Dump(c["markers"]));
  EXPECT_EQ(YAML::Dump(g["bodies"]), YAML::Dump(c["bodies"]));
  bool mandrel = false;
  for (const auto& b : g["bodies"])
    if (b["name"].as<std::string>() == "mandrel_adaptor") {
      mandrel = b["found"].as<bool>();
      if (mandrel) {
        EXPECT_LT(geom::poseError(readPose(b["T_c_body"]), T_c_mandrel_).translation, 0.5e-3);
      }
    }
  EXPECT_TRUE(mandrel);
}

TEST_F(DetectCli, BadInputs) {
  const std::string calib = " --calib " + stereoCalib();
  const std::string left = dir_ + "/left.png";
  expectInputError(dir_ + "/missing.png" + calib, {dir_ + "/missing.png", "cannot read image"});
  expectInputError(write("empty.png", "") + calib, {"empty.png", "cannot read image"});
  cv::imwrite(dir_ + "/small.png", cv::Mat(240, 320, CV_8UC1, cv::Scalar(100)));
  expectInputError(dir_ + "/small.png" + calib, {"small.png", "320 x 240 px but the calibration is 640 x 480"});
  expectInputError(left + " --right " + dir_ + "/small.png" + calib, {"small.png", "320 x 240"});
  const std::string nokey = write("nokey.yaml", "image_width: 640\nimage_height: 480\ndistortion_coefficients: [0, 0, 0, 0, 0]\n");
  expectInputError(left + " --calib " + nokey, {"nokey.yaml", "camera_matrix"});
  expectInputError(left + " --right " + left + " --calib " + write("mono.yaml",
      "image_width: 640\nimage_height: 480\ncamera_matrix: [1000, 0, 319.5, 0, 1000, 239.5, 0, 0, 1]\n"
      "distortion_coefficients: [0, 0, 0, 0, 0]\n"), {"mono.yaml", "stereo calibration"});
  expectInputError(left + calib + " --dictionary DICT_9X9_7", {"--dictionary", "unknown ArUco dictionary 'DICT_9X9_7'"});
  // A cell whose driver B reuses a mandrel adaptor id.
  std::ifstream in(test::defaultCellFile());
  std::string cellText((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string share = std::string(STENTSEW_SOURCE_DIR) + "/share/";
  cellText = std::regex_replace(cellText, std::regex("\\.\\./robots/"), share + "robots/");
  cellText = std::regex_replace(cellText, std::regex("calibration: camera/"), "calibration: " + share + "cell/camera/");
  const std::string collide = std::regex_replace(cellText, std::regex("ids: \\[20, 21, 22"), "ids: [20, 3, 22");
  ASSERT_NE(collide, cellText);
  const std::string cellFile = write("collide.yaml", collide);
  expectInputError(left + calib + " --cell " + cellFile,
                   {"collide.yaml", "needle_drivers.B.adaptor.markers.ids[1]", "marker id 3", "mandrel_adaptor"});
  const std::string badDict = write("baddict.yaml", std::regex_replace(cellText, std::regex("dictionary: DICT_4X4_50, ids: \\[10"),
                                                                       "dictionary: DICT_4X4_77, ids: [10"));
  expectInputError(left + calib + " --cell " + badDict, {"baddict.yaml", "needle_drivers.A.adaptor.markers.dictionary", "DICT_4X4_77"});
  // The annotation cannot be written: nothing is half-written, exit 3.
  expectInputError(left + calib + " --annotate " + dir_ + "/no/such/dir/out.png", {"out.png"});
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/no/such/dir/out.png"));
  // Usage errors: exit 2.
  EXPECT_EQ(runCli("detect " + left, dir_).code, 2);
  EXPECT_EQ(runCli("detect " + left + calib + " --needle-holder C", dir_).code, 2);
  EXPECT_EQ(runCli("detect " + left + calib + " --marker-length -1", dir_).code, 2);
}

}  // namespace
}  // namespace stentsew
