#include "vision/io.hpp"

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "geom/yaml_io.hpp"

namespace stentsew::vision {
namespace {

using geom::YamlView;

// Loads a YAML file; OpenCV's `%YAML:1.0` directive (not YAML 1.2 syntax) is blanked so
// line numbers stay right.
YAML::Node loadCalibrationYaml(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot open calibration file");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.rfind("%YAML", 0) == 0) text[0] = '#';
  try {
    YAML::Node n = YAML::Load(text);
    if (!n.IsDefined() || n.IsNull()) throw InputError(file, "", "calibration file is empty");
    if (!n.IsMap()) throw InputError(file, "", "expected a YAML map at the top level");
    return n;
  } catch (const YAML::Exception& e) {
    throw InputError(file, "line " + std::to_string(e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
}

// A matrix given as an OpenCV/ROS matrix node {rows, cols, data}, a flat list or a list
// of rows. rows/cols < 0: any. Returns it row-major.
Eigen::MatrixXd readMatrix(const YamlView& v, int rows, int cols) {
  Eigen::MatrixXd M;
  if (v.node().IsMap()) {
    const int r = v["rows"].asInt(1, 100), c = v["cols"].asInt(1, 100);
    const YamlView data = v["data"];
    if (static_cast<int>(data.size()) != r * c)
      data.fail("expected rows * cols = " + std::to_string(r * c) + " values, found " +
                std::to_string(data.size()));
    M.resize(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = data.at(i * c + j).asDouble();
  } else if (v.node().IsSequence() && v.size() > 0 && v.at(0).node().IsSequence()) {
    const int r = static_cast<int>(v.size()), c = static_cast<int>(v.at(0).size());
    M.resize(r, c);
    for (int i = 0; i < r; ++i) M.row(i) = v.at(i).asVector(c).transpose();
  } else {
    const Eigen::VectorXd flat = v.asVector();
    if (rows > 0 && cols > 0 && flat.size() == rows * cols) {
      M.resize(rows, cols);
      for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) M(i, j) = flat[i * cols + j];
    } else {
      M = flat.transpose();
    }
  }
  if ((rows > 0 && M.rows() != rows) || (cols > 0 && M.cols() != cols))
    v.fail("expected a " + std::to_string(rows) + " x " + std::to_string(cols) + " matrix, found " +
           std::to_string(M.rows()) + " x " + std::to_string(M.cols()));
  return M;
}

Eigen::Matrix3d readK(const YamlView& v) {
  const Eigen::Matrix3d K = readMatrix(v, 3, 3);
  if (!K.allFinite() || K(0, 0) <= 0 || K(1, 1) <= 0)
    v.fail("camera matrix needs positive focal lengths");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
    v.fail("camera matrix must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]");
  return K;
}

Eigen::VectorXd readDistortion(const YamlView& v) {
  const Eigen::MatrixXd D = readMatrix(v, -1, -1);
  if (D.rows() != 1 && D.cols() != 1) v.fail("expected a vector of distortion coefficients");
  Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(D.data(), D.size());
  if (d.size() == 0) d = Eigen::VectorXd::Zero(5);
  if (d.size() == 14) v.fail("the tilted distortion model (14 coefficients) is not supported");
  if (d.size() != 4 && d.size() != 5 && d.size() != 8 && d.size() != 12)
    v.fail("expected 4, 5, 8 or 12 distortion coefficients, found " + std::to_string(d.size()));
  if (!d.allFinite()) v.fail("distortion coefficients must be finite");
  return d;
}

void checkPrincipalPoint(const YamlView& v, const CameraModel& c) {
  if (c.K(0, 2) < 0 || c.K(0, 2) > c.width || c.K(1, 2) < 0 || c.K(1, 2) > c.height)
    v.fail("principal point lies outside the " + std::to_string(c.width) + " x " +
           std::to_string(c.height) + " image");
}

const char* firstKey(const YamlView& v, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (v.has(k)) return k;
  return nullptr;
}

YamlView required(const YamlView& v, std::initializer_list<const char*> keys) {
  if (const char* k = firstKey(v, keys)) return v[k];
  std::string list;
  for (const char* k : keys) list += (list.empty() ? "" : " or ") + std::string(k);
  v.fail("missing required key " + list);
}

enum class Format { OpenCv, Ros, Stereo };

Format detect(const YAML::Node& n) {
  if (n["stentsew"]) return Format::Stereo;
  if (n["K"] || n["k"] || n["distortion_model"] || n["camera_name"]) return Format::Ros;
  return Format::OpenCv;
}

CameraModel readOpenCv(const YamlView& top) {
  CameraModel c;
  c.width = top["image_width"].asInt(1, 100000);
  c.height = top["image_height"].asInt(1, 100000);
  c.K = readK(top["camera_matrix"]);
  c.distortion = readDistortion(top["distortion_coefficients"]);
  checkPrincipalPoint(top["camera_matrix"], c);
  return c;
}

CameraModel readRos(const YamlView& top) {
  CameraModel c;
  c.width = required(top, {"image_width", "width"}).asInt(1, 100000);
  c.height = required(top, {"image_height", "height"}).asInt(1, 100000);
  const YamlView K = required(top, {"camera_matrix", "K", "k"});
  c.K = readK(K);
  c.distortion = readDistortion(required(top, {"distortion_coefficients", "D", "d"}));
  if (top.has("distortion_model")) {
    const YamlView m = top["distortion_model"];
    const std::string model = m.asString();
    const auto n = c.distortion.size();
    if (model == "plumb_bob") {
      if (n != 5 && n != 4) m.fail("plumb_bob needs 5 coefficients, found " + std::to_string(n));
    } else if (model == "rational_polynomial") {
      if (n != 8) m.fail("rational_polynomial needs 8 coefficients, found " + std::to_string(n));
    } else {
      m.fail("unsupported distortion model '" + model + "' (plumb_bob or rational_polynomial)");
    }
  }
  checkPrincipalPoint(K, c);
  return c;
}

StereoCamera readStereo(const YamlView& top) {
  top.requireHeader("camera", 1);
  top.allowKeys({"width", "height", "rate", "left", "right", "T_left_right"});
  StereoCamera s;
  const int w = top["width"].asInt(16, 100000), h = top["height"].asInt(16, 100000);
  s.rate = top["rate"].asDouble(0.1, 10000);
  for (const char* side : {"left", "right"}) {
    const YamlView v = top[side];
    v.allowKeys({"K", "distortion"});
    CameraModel& c = side[0] == 'l' ? s.left : s.right;
    c.width = w;
    c.height = h;
    c.K = readK(v["K"]);
    c.distortion = readDistortion(v["distortion"]);
    checkPrincipalPoint(v["K"], c);
  }
  s.T_l_r = top["T_left_right"].asPose();
  if (s.T_l_r.translation().norm() < 1e-3)
    top["T_left_right"].fail("stereo baseline must be at least 1 mm");
  return s;
}

}  // namespace

CameraModel readOpenCvCalibration(const std::string& file) {
  return readOpenCv(YamlView(loadCalibrationYaml(file), file));
}

CameraModel readRosCameraInfo(const std::string& file) {
  return readRos(YamlView(loadCalibrationYaml(file), file));
}

StereoCamera readStereoCalibration(const std::string& file) {
  return readStereo(YamlView(loadCalibrationYaml(file), file));
}

bool isStereoFile(const std::string& file) {
  return detect(loadCalibrationYaml(file)) == Format::Stereo;
}

CameraModel readCameraCalibration(const std::string& file) { return readStereoOrMono(file).left; }

StereoCamera readStereoOrMono(const std::string& file) {
  const YamlView top(loadCalibrationYaml(file), file);
  switch (detect(top.node())) {
    case Format::Stereo:
      return readStereo(top);
    case Format::Ros: {
      StereoCamera s;
      s.left = s.right = readRos(top);
      return s;
    }
    case Format::OpenCv:
    default: {
      StereoCamera s;
      s.left = s.right = readOpenCv(top);
      return s;
    }
  }
}

cv::Mat readImage(const std::string& file, const CameraModel& camera) {
  cv::Mat img;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec) || !std::ifstream(file).good())
    throw InputError(file, "", "cannot read image (missing, empty or not an image)");
  try {
    img = cv::imread(file, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty()) throw InputError(file, "", "cannot read image (missing, empty or not an image)");
  if (img.cols != camera.width || img.rows != camera.height)
    throw InputError(file, "", "image is " + std::to_string(img.cols) + " x " + std::to_string(img.rows) +
                                   " px but the calibration is " + std::to_string(camera.width) +
                                   " x " + std::to_string(camera.height) + " px");
  if (img.depth() == CV_16U) img.convertTo(img, CV_8U, 1.0 / 257);
  else if (img.depth() != CV_8U)
    throw InputError(file, "", "unsupported pixel type (expected 8- or 16-bit)");
  cv::Mat grey;
  switch (img.channels()) {
    case 1: grey = img; break;
    case 3: cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(img, grey, cv::COLOR_BGRA2GRAY); break;
    default: throw InputError(file, "", "unsupported channel count " + std::to_string(img.channels()));
  }
  return grey;
}

}  // namespace stentsew::vision
