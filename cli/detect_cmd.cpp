// stentsew detect IMAGE [--right IMAGE] --calib FILE [--cell FILE] [--dictionary NAME
// --marker-length L] [--needle-holder A|B] [--annotate OUT.png]: markers, the cell's rigid
// bodies and optionally the held needle in one image (or a stereo pair), as YAML on stdout
// (`stentsew: detection/1`). Poses T_c_<x> are in the left camera (the marker entries of the
// right image: in the right camera); the marker frame is OpenCV aruco's.
#include <yaml-cpp/yaml.h>

#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "cell/io.hpp"
#include "cell/marker_bodies.hpp"
#include "commands.hpp"
#include "geom/error.hpp"
#include "geom/yaml_io.hpp"
#include "vision/io.hpp"
#include "vision/marker_detector.hpp"
#include "vision/marker_pose.hpp"
#include "vision/rigid_body_pose.hpp"
#include "vision/stereo.hpp"
#if __has_include("vision/needle_detector.hpp")
#include "vision/needle_detector.hpp"
#define STENTSEW_HAS_NEEDLE_DETECTOR 1
#endif

namespace stentsew::cli {

namespace {

struct SideMarkers {
  std::string camera;  // "left" / "right"
  const vision::CameraModel* model = nullptr;
  std::vector<vision::MarkerObservation> markers;
};

void emitCorners(YAML::Emitter& out, const std::array<Eigen::Vector2d, 4>& c) {
  out << YAML::Flow << YAML::BeginSeq;
  for (const auto& p : c) out << YAML::Flow << YAML::BeginSeq << p.x() << p.y() << YAML::EndSeq;
  out << YAML::EndSeq;
}

void emitIds(YAML::Emitter& out, const std::vector<int>& ids) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int id : ids) out << id;
  out << YAML::EndSeq;
}

cv::Point toCv(const Eigen::Vector2d& p) { return {int(std::lround(p.x() * 16)), int(std::lround(p.y() * 16))}; }

void drawAxes(cv::Mat& img, const vision::CameraModel& cam, const geom::Pose& T_c_x, double length) {
  const Eigen::Vector2d o = cam.project(T_c_x.translation());
  const cv::Scalar colours[3] = {{0, 0, 255}, {0, 200, 0}, {255, 0, 0}};
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d tip = T_c_x * (length * Eigen::Vector3d::Unit(a));
    if (tip.z() <= 0) continue;
    cv::line(img, toCv(o), toCv(cam.project(tip)), colours[a], 2, cv::LINE_AA, 4);
  }
}

Run addDetectCommand(CLI::App& app) {
  struct Args {
    std::string image, right, calib, cell, dictionary, holder, annotate;
    double marker_length = 0;
  };
  auto a = std::make_shared<Args>();
  app.add_option("IMAGE", a->image, "Image (left camera of a stereo pair); colour is converted to grey")->required();
  app.add_option("--right", a->right, "Right camera's image (needs a stereo calibration)");
  app.add_option("--calib", a->calib,
                 "Calibration: stentsew camera/1 stereo file, OpenCV FileStorage or ROS camera_info YAML")
      ->required();
  app.add_option("--cell", a->cell, "Cell description (stentsew: cell/1) whose adaptors are the rigid bodies; default: the built-in cell");
  app.add_option("--dictionary", a->dictionary, "ArUco dictionary to detect (default: the cell's), e.g. DICT_4X4_50");
  app.add_option("--marker-length", a->marker_length, "Edge length (m) of markers not on a cell adaptor")
      ->check(CLI::PositiveNumber);
  app.add_option("--needle-holder", a->holder, "Also detect the needle held by driver A or B")
      ->check(CLI::IsMember({"A", "B"}));
  app.add_option("--annotate", a->annotate, "Write the image with what was found drawn on it (PNG)");
  return [a](const Console& con) {
    const std::string cell_path = a->cell.empty() ? cell::defaultCellPath() : a->cell;
    const cell::CellConfig cellc = cell::readCellConfig(cell_path);
    const std::vector<vision::MarkerBody> bodies = cell::markerBodies(cellc);

    const bool stereo_file = vision::isStereoFile(a->calib);
    if (!a->right.empty() && !stereo_file)
      throw InputError(a->calib, "", "--right needs a stereo calibration (stentsew: camera/1)");
    const vision::StereoCamera cams = vision::readStereoOrMono(a->calib);

    std::vector<std::string> dictionaries;
    if (!a->dictionary.empty()) {
      if (vision::arucoDictionaryId(a->dictionary) < 0)
        throw InputError("", "--dictionary", "unknown ArUco dictionary '" + a->dictionary +
                                                 "' (expected e.g. DICT_4X4_50)");
      dictionaries.push_back(a->dictionary);
    } else {
      for (const auto& b : bodies)
        if (std::find(dictionaries.begin(), dictionaries.end(), b.dictionary) == dictionaries.end())
          dictionaries.push_back(b.dictionary);
    }

    const cv::Mat left = vision::readImage(a->image, cams.left);
    cv::Mat right;
    if (!a->right.empty()) right = vision::readImage(a->right, cams.right);

    // Detection per image and dictionary (markers of other dictionaries are ignored).
    std::vector<SideMarkers> sides{{"left", &cams.left, {}}};
    if (!right.empty()) sides.push_back({"right", &cams.right, {}});
    std::map<std::string, std::array<std::vector<vision::MarkerObservation>, 2>> by_dictionary;
    for (const auto& d : dictionaries) {
      for (std::size_t s = 0; s < sides.size(); ++s) {
        const vision::MarkerDetector det(d, {}, sides[s].model);
        auto found = det.detect(s == 0 ? left : right);
        by_dictionary[d][s] = found;
        sides[s].markers.insert(sides[s].markers.end(), found.begin(), found.end());
      }
    }
    const auto lengthOf = [&](int id) -> double {
      for (const auto& b : bodies)
        if (std::find(dictionaries.begin(), dictionaries.end(), b.dictionary) != dictionaries.end())
          if (const auto* m = b.find(id)) return m->length;
      return a->marker_length;
    };

    YAML::Emitter out;
    out.SetDoublePrecision(9);
    out << YAML::BeginMap;
    geom::emitHeader(out, "detection", 1);
    out << YAML::Key << "image" << YAML::Value << a->image;
    if (!a->right.empty()) out << YAML::Key << "right_image" << YAML::Value << a->right;
    out << YAML::Key << "calibration" << YAML::Value << a->calib;
    out << YAML::Key << "cell" << YAML::Value << cell_path;
    out << YAML::Key << "units" << YAML::Value << "m, px; T_c_x: pose of x in the camera (OpenCV frame)";
    out << YAML::Key << "markers" << YAML::Value << YAML::BeginSeq;
    std::vector<std::pair<int, vision::MarkerPose>> left_poses;
    for (std::size_t s = 0; s < sides.size(); ++s)
      for (const auto& m : sides[s].markers) {
        out << YAML::BeginMap;
        out << YAML::Key << "id" << YAML::Value << m.id;
        out << YAML::Key << "camera" << YAML::Value << sides[s].camera;
        out << YAML::Key << "corners" << YAML::Value;
        emitCorners(out, m.corners);
        const double L = lengthOf(m.id);
        if (L > 0) {
          const vision::MarkerPose p = vision::estimateMarkerPose(m, L, *sides[s].model);
          if (p.ok) {
            out << YAML::Key << "length" << YAML::Value << L;
            out << YAML::Key << "T_c_marker" << YAML::Value;
            geom::emitPose(out, p.T_c_mk);
            out << YAML::Key << "reprojection_px" << YAML::Value << p.reprojection_rms;
            out << YAML::Key << "ambiguous" << YAML::Value << p.ambiguous;
            if (s == 0) left_poses.emplace_back(m.id, p);
          }
        } else {
          out << YAML::Key << "pose" << YAML::Value << "unknown length (not on a cell adaptor; give --marker-length)";
        }
        out << YAML::EndMap;
      }
    out << YAML::EndSeq;

    out << YAML::Key << "bodies" << YAML::Value << YAML::BeginSeq;
    std::map<std::string, vision::BodyPose> body_poses;
    for (const auto& b : bodies) {
      if (!by_dictionary.count(b.dictionary)) continue;
      const auto& obs = by_dictionary[b.dictionary];
      const vision::BodyPose p = sides.size() == 2 ? vision::estimateBodyPoseStereo(b, obs[0], obs[1], cams)
                                                   : vision::estimateBodyPose(b, obs[0], cams.left);
      body_poses[b.name] = p;
      out << YAML::BeginMap;
      out << YAML::Key << "name" << YAML::Value << b.name;
      out << YAML::Key << "found" << YAML::Value << p.ok;
      if (p.ok) {
        out << YAML::Key << "T_c_body" << YAML::Value;
        geom::emitPose(out, p.T_c_b);
        out << YAML::Key << "reprojection_px" << YAML::Value << p.reprojection_rms;
      } else {
        out << YAML::Key << "message" << YAML::Value << p.message;
      }
      out << YAML::Key << "markers_used" << YAML::Value;
      emitIds(out, p.markers_used);
      out << YAML::Key << "markers_rejected" << YAML::Value;
      emitIds(out, p.markers_rejected);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;

    std::vector<Eigen::Vector2d> needle_px;
    if (!a->holder.empty()) {
      const int index = a->holder == "A" ? 0 : 1;
      const std::string name = "driver_" + a->holder;
      out << YAML::Key << "needle" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "holder" << YAML::Value << a->holder;
      const auto it = body_poses.find(name);
      if (it == body_poses.end() || !it->second.ok) {
        out << YAML::Key << "status" << YAML::Value << "no_driver_pose";
        out << YAML::Key << "message" << YAML::Value
            << (it == body_poses.end() ? "driver's markers not searched" : it->second.message);
      } else {
        const geom::Pose T_c_d = it->second.T_c_b * cell::T_adaptor_d(cellc.needle_drivers[index]);
        out << YAML::Key << "T_c_d" << YAML::Value;
        geom::emitPose(out, T_c_d);
#ifdef STENTSEW_HAS_NEEDLE_DETECTOR
        std::vector<vision::NeedleView> views{{left, cams.left, T_c_d}};
        if (!right.empty()) views.push_back({right, cams.right, cams.T_l_r.inverse() * T_c_d});
        const vision::NeedleModel needle;
        const vision::NeedleDetection nd = vision::detectNeedle(views, needle, vision::JawModel{});
        out << YAML::Key << "status" << YAML::Value << vision::toString(nd.status);
        if (!nd.message.empty()) out << YAML::Key << "message" << YAML::Value << nd.message;
        out << YAML::Key << "score" << YAML::Value << nd.score;
        out << YAML::Key << "contrast" << YAML::Value << nd.contrast;
        if (nd.status == vision::NeedleStatus::Found) {
          out << YAML::Key << "T_d_n" << YAML::Value;
          geom::emitPose(out, nd.T_d_n);
          out << YAML::Key << "T_c_n" << YAML::Value;
          geom::emitPose(out, T_c_d * nd.T_d_n);
          out << YAML::Key << "offset" << YAML::Value << YAML::BeginMap;
          out << YAML::Key << "tx" << YAML::Value << nd.offset.tx << YAML::Key << "rx" << YAML::Value
              << nd.offset.rx << YAML::Key << "ry" << YAML::Value << nd.offset.ry << YAML::Key << "rz"
              << YAML::Value << nd.offset.rz << YAML::EndMap;
          for (const auto& p : needle.arcPoints(20)) {
            const Eigen::Vector3d q = T_c_d * nd.T_d_n * p;
            if (q.z() > 0) needle_px.push_back(cams.left.project(q));
          }
        }
#else
        out << YAML::Key << "status" << YAML::Value << "unavailable";
        out << YAML::Key << "message" << YAML::Value << "this build has no needle detector";
#endif
      }
      out << YAML::EndMap;
    }
    out << YAML::EndMap;

    if (!a->annotate.empty()) {
      cv::Mat img;
      cv::cvtColor(left, img, cv::COLOR_GRAY2BGR);
      for (const auto& m : sides[0].markers) {
        for (int k = 0; k < 4; ++k)
          cv::line(img, toCv(m.corners[k]), toCv(m.corners[(k + 1) % 4]), k == 0 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 255, 255), 1, cv::LINE_AA, 4);
        const Eigen::Vector2d c = 0.25 * (m.corners[0] + m.corners[1] + m.corners[2] + m.corners[3]);
        cv::putText(img, std::to_string(m.id), cv::Point(int(c.x()) - 6, int(c.y()) + 4), cv::FONT_HERSHEY_SIMPLEX,
                    0.4, cv::Scalar(255, 0, 255), 1, cv::LINE_AA);
      }
      for (const auto& [id, p] : left_poses) drawAxes(img, cams.left, p.T_c_mk, 0.5 * lengthOf(id));
      for (const auto& [name, p] : body_poses)
        if (p.ok) {
          drawAxes(img, cams.left, p.T_c_b, 0.03);
          const Eigen::Vector2d o = cams.left.project(p.T_c_b.translation());
          cv::putText(img, name, cv::Point(int(o.x()) + 4, int(o.y()) - 4), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                      cv::Scalar(0, 255, 0), 1, cv::LINE_AA);
        }
      for (std::size_t i = 1; i < needle_px.size(); ++i)
        cv::line(img, toCv(needle_px[i - 1]), toCv(needle_px[i]), cv::Scalar(255, 128, 0), 1, cv::LINE_AA, 4);
      std::vector<uchar> png;
      if (!cv::imencode(".png", img, png)) throw InputError(a->annotate, "", "cannot encode the annotated image");
      AtomicFiles files;
      files.add(a->annotate, std::string(png.begin(), png.end()));
      files.commit();
    }
    con.info("{}\n", out.c_str());
    return 0;
  };
}

const Registration registration{"detect", "Markers, rigid bodies and the held needle in camera images (YAML)", 50,
                                addDetectCommand};

}  // namespace

}  // namespace stentsew::cli
