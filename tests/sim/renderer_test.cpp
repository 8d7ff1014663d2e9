// The renderer against independent expectations: CameraModel projections, the projected
// area of the marker's cells, ray casting against the occluder, the noise model's
// statistics and lens distortion of straight 3-D edges.
#include "sim/renderer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "cell/io.hpp"
#include "sim/scene.hpp"

namespace {

using namespace stentsew;
using Eigen::Vector2d;
using Eigen::Vector3d;

vision::CameraModel cellCamera() {
  vision::CameraModel cam;
  cam.width = 640;
  cam.height = 480;
  cam.K << 1000, 0, 319.5, 0, 1000, 239.5, 0, 0, 1;
  cam.distortion = Eigen::VectorXd::Zero(5);
  return cam;
}

const cell::CellConfig& cellConfig() {
  static const cell::CellConfig cfg =
      cell::readCellConfig(std::string(STENTSEW_SOURCE_DIR) + "/share/cell/default.yaml");
  return cfg;
}

Eigen::Matrix3d rotation(const Vector3d& rotvec) {
  if (rotvec.norm() == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(rotvec.norm(), rotvec.normalized()).toRotationMatrix();
}

// The mandrel adaptor in the camera frame with face `face` turned towards the camera by
// a random tilt up to `tilt` rad, at depth ~0.42 m, off the centre by up to `shift` m.
geom::Pose adaptorFacingCamera(std::mt19937& rng, int faces, int face, double tilt, double shift) {
  std::uniform_real_distribution<double> u(-1, 1);
  // Face i's normal is (cos a_i, sin a_i, 0) in a; turn it to -z_c.
  const double a = 2 * M_PI * face / faces;
  Eigen::Matrix3d R_a_face;  // columns: marker x, y, z of that face in a
  const Vector3d z(std::cos(a), std::sin(a), 0), y = Vector3d::UnitZ();
  R_a_face << y.cross(z), y, z;
  Eigen::Matrix3d R_c_face;  // marker z towards the camera, marker y up in the image
  R_c_face << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Matrix3d tiltR = rotation(Vector3d(u(rng), u(rng), 0.3 * u(rng)).normalized() * tilt * std::abs(u(rng)));
  const Eigen::Matrix3d R_c_a = tiltR * R_c_face * R_a_face.transpose();
  return geom::makePose(R_c_a, Vector3d(shift * u(rng), shift * u(rng), 0.42 + 0.02 * u(rng)));
}

sim::Scene mandrelAdaptorScene(const geom::Pose& T_c_a) {
  sim::Scene scene;
  scene.adaptors.push_back(sim::adaptorItem(cellConfig().mandrel_adaptor, "mandrel_adaptor", T_c_a));
  return scene;
}

// Intersection of the pixel's ray with the marker plane, in marker coordinates.
Vector2d onMarkerPlane(const vision::CameraModel& cam, const geom::Pose& T_c_mk, const Vector2d& px) {
  const Vector3d r = cam.ray(px), n = T_c_mk.linear().col(2), o = T_c_mk.translation();
  const Vector3d p = r * (n.dot(o) / n.dot(r));
  const Vector3d q = T_c_mk.inverse() * p;
  return q.head<2>();
}

// Area and centroid of a polygon (shoelace).
std::pair<double, Vector2d> polygonMoments(const std::vector<Vector2d>& poly) {
  double a = 0;
  Vector2d c = Vector2d::Zero();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vector2d& p = poly[i];
    const Vector2d& q = poly[(i + 1) % poly.size()];
    const double cr = p.x() * q.y() - q.x() * p.y();
    a += cr;
    c += (p + q) * cr;
  }
  return {0.5 * a, c / (3 * a)};
}

double bilinear(const cv::Mat& img, double u, double v) {
  const int x = static_cast<int>(std::floor(u)), y = static_cast<int>(std::floor(v));
  const double fx = u - x, fy = v - y;
  const auto at = [&](int yy, int xx) {
    return static_cast<double>(img.at<std::uint8_t>(std::clamp(yy, 0, img.rows - 1),
                                                    std::clamp(xx, 0, img.cols - 1)));
  };
  return (1 - fy) * ((1 - fx) * at(y, x) + fx * at(y, x + 1)) +
         fy * ((1 - fx) * at(y + 1, x) + fx * at(y + 1, x + 1));
}

TEST(Renderer, GroundTruthCornersAreTheCameraProjection) {
  const vision::CameraModel cam = cellCamera();
  const sim::Renderer renderer(cam);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const geom::Pose T_c_a = adaptorFacingCamera(rng, 8, trial % 8, 0.6, 0.05);
    const sim::Scene scene = mandrelAdaptorScene(T_c_a);
    const sim::Frame frame = renderer.render(scene, geom::Pose::Identity(), trial);
    ASSERT_EQ(frame.image.type(), CV_8UC1);
    ASSERT_EQ(frame.image.cols, 640);
    ASSERT_EQ(frame.image.rows, 480);
    ASSERT_EQ(frame.markers.size(), 8u);
    const vision::MarkerBody body = vision::prismMarkerBody(
        "m", "DICT_4X4_50", 8, 0.060, {0, 1, 2, 3, 4, 5, 6, 7}, 0.020);
    for (const sim::MarkerTruth& t : frame.markers) {
      const vision::BodyMarker* mk = body.find(t.id);
      ASSERT_NE(mk, nullptr);
      const auto corners = mk->corners();
      for (int i = 0; i < 4; ++i)
        EXPECT_LT((t.corners[i] - cam.project(T_c_a * corners[i])).norm(), 1e-9);
      EXPECT_LT(geom::poseError(t.T_c_marker, T_c_a * mk->T_b_mk).translation, 1e-12);
    }
    const sim::MarkerTruth* front = frame.marker(trial % 8);
    ASSERT_NE(front, nullptr);
    EXPECT_TRUE(front->facing);
    EXPECT_TRUE(front->fullyVisible());
    // The face opposite is turned away and reported invisible.
    const sim::MarkerTruth* back = frame.marker((trial % 8 + 4) % 8);
    EXPECT_FALSE(back->facing);
    EXPECT_EQ(back->visibility, 0);
  }
}

// The darkness-weighted centroid of the marker (white level minus grey, inside the quiet
// zone) equals the area-weighted centroid of the projected black cells.
TEST(Renderer, MarkerDarknessCentroidMatchesProjectedCells) {
  const vision::CameraModel cam = cellCamera();
  const sim::Renderer renderer(cam);
  const cv::Ptr<cv::aruco::Dictionary> dict =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  std::mt19937 rng(5);
  double worst = 0;
  for (int trial = 0; trial < 8; ++trial) {
    const int face = trial % 8;
    const geom::Pose T_c_a = adaptorFacingCamera(rng, 8, face, 0.5, 0.06);
    const sim::Frame frame = renderer.render(mandrelAdaptorScene(T_c_a), geom::Pose::Identity(), 100 + trial);
    const sim::MarkerTruth& t = *frame.marker(face);
    const double L = 0.020, h = L / 2;
    cv::Mat bits;
    cv::aruco::drawMarker(dict, face, 6, bits, 1);
    // Expected: projected black cells.
    double area = 0;
    Vector2d moment = Vector2d::Zero();
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) {
        if (bits.at<std::uint8_t>(r, c)) continue;
        const double x0 = -h + c * L / 6, x1 = x0 + L / 6, y1 = h - r * L / 6, y0 = y1 - L / 6;
        std::vector<Vector2d> poly;
        for (const Vector2d& q : {Vector2d(x0, y0), Vector2d(x1, y0), Vector2d(x1, y1), Vector2d(x0, y1)})
          poly.push_back(cam.project(t.T_c_marker * Vector3d(q.x(), q.y(), 0)));
        const auto [a, cen] = polygonMoments(poly);
        area += std::abs(a);
        moment += std::abs(a) * cen;
      }
    const Vector2d expected = moment / area;
    // Measured: white level from a ring in the quiet zone, darkness inside the window.
    double white = 0, n_white = 0, weight = 0;
    Vector2d measured = Vector2d::Zero();
    std::vector<std::pair<Vector2d, double>> window;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const Vector2d m = onMarkerPlane(cam, t.T_c_marker, Vector2d(u, v));
        const double e = std::max(std::abs(m.x()), std::abs(m.y()));
        const double g = frame.image.at<std::uint8_t>(v, u);
        if (e > h + 0.0006 && e < h + 0.0014) {
          white += g;
          ++n_white;
        }
        if (e < h + 0.0014) window.push_back({Vector2d(u, v), g});
      }
    ASSERT_GT(n_white, 50);
    white /= n_white;
    for (const auto& [p, g] : window) {
      weight += white - g;
      measured += (white - g) * p;
    }
    measured /= weight;
    const double err = (measured - expected).norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.08) << "trial " << trial;
  }
  std::printf("darkness centroid vs projected cells: worst %.4f px\n", worst);
}

// A jaw in front of a marker hides the part of it that ray casting says it hides.
TEST(Renderer, OccludingJawHidesMarkerAndTruthSaysSo) {
  const vision::CameraModel cam = cellCamera();
  const sim::Renderer renderer(cam);
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 6; ++trial) {
    const geom::Pose T_c_a = adaptorFacingCamera(rng, 8, 0, 0.3, 0.03);
    sim::Scene scene = mandrelAdaptorScene(T_c_a);
    const sim::MarkerTruth before =
        *renderer.render(scene, geom::Pose::Identity(), 1).marker(0);
    ASSERT_TRUE(before.fullyVisible());
    // A driver's jaws 0.1 m in front of the marker, across it, shifted sideways.
    sim::DriverItem d;
    d.name = "A";
    const Vector3d centre = before.T_c_marker.translation();
    const double shift = 0.004 * u(rng);
    d.T_r_d = geom::makePose(rotation(Vector3d(0, 0, 0.5 * u(rng))) * rotation(Vector3d(M_PI / 2, 0, 0)),
                             centre * (0.32 / centre.z()) + Vector3d(0, shift * 0.32 / centre.z(), 0));
    d.jaws.jaw_length = 0.05;
    d.jaws.tip_overhang = 0.025;
    d.opening = 0;
    d.shaft_length = 0;
    scene.drivers.push_back(d);
    const sim::Frame frame = renderer.render(scene, geom::Pose::Identity(), 1);
    const sim::MarkerTruth& t = *frame.marker(0);
    // Monte Carlo over the marker square: the ray to the point hits a jaw box?
    const geom::Pose T_d_c = d.T_r_d.inverse();
    const auto hitsJaws = [&](const Vector3d& target_c) {
      const Vector3d o = T_d_c.translation(), dir = T_d_c.linear() * target_c;
      double t0 = 0, t1 = 1;
      const double x0 = -d.jaws.jaw_length + d.jaws.tip_overhang, x1 = d.jaws.tip_overhang;
      const Vector3d lo(x0, -d.jaws.jaw_thickness, -d.jaws.jaw_width / 2),
          hi(x1, d.jaws.jaw_thickness, d.jaws.jaw_width / 2);
      for (int k = 0; k < 3; ++k) {
        double a = (lo[k] - o[k]) / dir[k], b = (hi[k] - o[k]) / dir[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
      }
      return t0 < t1;
    };
    int hidden = 0, total = 0;
    std::uniform_real_distribution<double> m(-0.01, 0.01);
    for (int i = 0; i < 20000; ++i) {
      ++total;
      if (hitsJaws(t.T_c_marker * Vector3d(m(rng), m(rng), 0))) ++hidden;
    }
    const double expected = 1.0 - static_cast<double>(hidden) / total;
    EXPECT_GT(hidden, total / 20) << "the occluder must cover part of the marker";
    EXPECT_NEAR(t.visibility, expected, 0.02) << "trial " << trial;
    EXPECT_FALSE(t.fullyVisible());
  }
}

TEST(Renderer, DeterministicForSeedAndNoiseDiffersBetweenSeeds) {
  const vision::CameraModel cam = cellCamera();
  const sim::Renderer renderer(cam);
  std::mt19937 rng(3);
  const sim::Scene scene = mandrelAdaptorScene(adaptorFacingCamera(rng, 8, 2, 0.4, 0.02));
  const cv::Mat a = renderer.render(scene, geom::Pose::Identity(), 42).image;
  const cv::Mat b = renderer.render(scene, geom::Pose::Identity(), 42).image;
  const cv::Mat c = sim::Renderer(cam).render(scene, geom::Pose::Identity(), 42).image;
  const cv::Mat d = renderer.render(scene, geom::Pose::Identity(), 43).image;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0);
  cv::Mat diff;
  cv::subtract(a, d, diff, cv::noArray(), CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(diff, mean, stddev);
  EXPECT_NEAR(mean[0], 0, 0.05);
  EXPECT_NEAR(stddev[0], 2.0 * std::sqrt(2.0), 0.3);  // two independent sigma = 2 noises
}

// A renderer resets only what its last frame drew: after frames of other scenes (the
// adaptor elsewhere, nearer, then gone) it renders a scene exactly as a fresh renderer does,
// image and marker truth.
TEST(Renderer, ReusedRendererMatchesAFreshOne) {
  const vision::CameraModel cam = cellCamera();
  std::mt19937 rng(5);
  for (bool jitter : {false, true}) {
    sim::RenderOptions o;
    o.jitter = jitter;
    const sim::Renderer reused(cam, o);
    std::vector<sim::Scene> scenes;
    for (int k = 0; k < 4; ++k) scenes.push_back(mandrelAdaptorScene(adaptorFacingCamera(rng, 8, k, 0.5, 0.04)));
    geom::Pose T_near = scenes[1].adaptors[0].T_r_a;
    T_near.translation() *= 0.6;  // covers more of the image
    scenes.push_back(mandrelAdaptorScene(T_near));
    scenes.push_back(sim::Scene{});
    scenes.push_back(scenes[0]);
    for (std::size_t k = 0; k < scenes.size(); ++k) {
      const sim::Frame a = reused.render(scenes[k], geom::Pose::Identity(), 100 + k);
      const sim::Frame b = sim::Renderer(cam, o).render(scenes[k], geom::Pose::Identity(), 100 + k);
      EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0) << k << " jitter " << jitter;
      ASSERT_EQ(a.markers.size(), b.markers.size());
      for (std::size_t m = 0; m < a.markers.size(); ++m) EXPECT_EQ(a.markers[m].visibility, b.markers[m].visibility) << k;
    }
  }
}

// On an empty, untextured scene: mean = offset + 255 gain albedo (times the gradient),
// standard deviation = sigma (plus 8-bit quantisation's 1/12).
TEST(Renderer, NoiseStatisticsFollowTheModel) {
  const vision::CameraModel cam = cellCamera();
  sim::Scene scene;
  scene.background.texture = 0;
  scene.background.albedo = 0.4;
  for (const double sigma : {1.0, 2.0, 5.0}) {
    for (const double gain : {0.8, 1.1}) {
      sim::RenderOptions opt;
      opt.noise.sigma = sigma;
      opt.noise.gain = gain;
      opt.noise.offset = 6;
      const sim::Renderer renderer(cam, opt);
      const cv::Mat img = renderer.render(scene, geom::Pose::Identity(), 9).image;
      cv::Scalar mean, stddev;
      cv::meanStdDev(img, mean, stddev);
      EXPECT_NEAR(mean[0], 6 + 255 * gain * 0.4, 0.05);
      EXPECT_NEAR(stddev[0], std::sqrt(sigma * sigma + 1.0 / 12), 0.03 * sigma);
    }
  }
  sim::RenderOptions opt;
  opt.noise.gradient = Vector2d(0.2, -0.1);
  const cv::Mat img = sim::Renderer(cam, opt).render(scene, geom::Pose::Identity(), 1).image;
  const double left = cv::mean(img.colRange(0, 20))[0], right = cv::mean(img.colRange(620, 640))[0];
  const double top = cv::mean(img.rowRange(0, 20))[0], bottom = cv::mean(img.rowRange(460, 480))[0];
  const double base = 255 * 0.4;
  EXPECT_NEAR(right - left, base * 0.2 * 620.0 / 640, 0.5);
  EXPECT_NEAR(bottom - top, -base * 0.1 * 460.0 / 480, 0.5);
}

// A big square marker's outer border is a straight 3-D edge; under strong distortion it
// is imaged where CameraModel::project puts it (found as the mid-level crossing).
TEST(Renderer, DistortedEdgesLieWhereTheCameraModelProjects) {
  vision::CameraModel cam = cellCamera();
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 3; ++trial) {
    cam.distortion.resize(5);
    cam.distortion << -0.25 + 0.05 * u(rng), 0.08 * u(rng), 0.002 * u(rng), 0.002 * u(rng), 0;
    sim::RenderOptions opt;
    opt.noise = sim::NoiseModel::none();
    opt.noise.blur_sigma = 0.7;
    const sim::Renderer renderer(cam, opt);
    // A square prism (4 faces, 0.2 m across) with a 0.16 m marker, one face to the camera.
    sim::PrismAdaptorItem item;
    item.faces = 4;
    item.across_flats = 0.16;
    item.length = 0.16;
    item.body = vision::prismMarkerBody("big", "DICT_4X4_50", 4, 0.16, {1, 2, 3, 4}, 0.12);
    Eigen::Matrix3d R_a_face;
    R_a_face << Vector3d::UnitZ().cross(Vector3d::UnitX()), Vector3d::UnitZ(), Vector3d::UnitX();
    Eigen::Matrix3d R_c_face;
    R_c_face << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    item.T_r_a = geom::makePose(rotation(Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.2 * u(rng))) * R_c_face *
                                    R_a_face.transpose(),
                                Vector3d(0.01 * u(rng), 0.01 * u(rng), 0.30));
    sim::Scene scene;
    scene.adaptors.push_back(item);
    const sim::Frame frame = renderer.render(scene, geom::Pose::Identity(), 0);
    const sim::MarkerTruth& t = *frame.marker(1);
    ASSERT_TRUE(t.facing);
    std::vector<double> errors;
    double max_bend = 0;
    const double h = 0.06;
    const Vector3d corners[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
    for (int e = 0; e < 4; ++e)
      for (int k = 1; k < 20; ++k) {
        const double s = k / 20.0;
        const Vector3d pm = (1 - s) * corners[e] + s * corners[(e + 1) % 4];
        // Outward direction in the marker plane (black border inside, white zone outside).
        const Vector3d out = pm.normalized().cwiseProduct(Vector3d(1, 1, 0));
        const Vector3d dir = (corners[(e + 1) % 4] - corners[e]).normalized();
        const Vector3d normal = (out - out.dot(dir) * dir).normalized();
        const Vector2d p = cam.project(t.T_c_marker * pm);
        if (!cam.inImage(p, 8)) continue;
        const Vector2d pn = cam.project(t.T_c_marker * (pm + 0.001 * normal));
        const Vector2d nimg = (pn - p).normalized();
        // Pinhole position, for how much the distortion moved it.
        const Vector3d pc = t.T_c_marker * pm;
        const Vector2d pin(1000 * pc.x() / pc.z() + 319.5, 1000 * pc.y() / pc.z() + 239.5);
        max_bend = std::max(max_bend, (pin - p).norm());
        const double dark = bilinear(frame.image, p.x() - 3 * nimg.x(), p.y() - 3 * nimg.y());
        const double bright = bilinear(frame.image, p.x() + 3 * nimg.x(), p.y() + 3 * nimg.y());
        const double mid = 0.5 * (dark + bright);
        double prev = dark, found = 1e9;
        for (double s2 = -3 + 0.02; s2 <= 3; s2 += 0.02) {
          const double g = bilinear(frame.image, p.x() + s2 * nimg.x(), p.y() + s2 * nimg.y());
          if (prev < mid && g >= mid) {
            found = s2 - 0.02 * (g - mid) / (g - prev);
            break;
          }
          prev = g;
        }
        errors.push_back(std::abs(found));
      }
    ASSERT_GT(errors.size(), 30u);
    std::sort(errors.begin(), errors.end());
    EXPECT_GT(max_bend, 5.0) << "the distortion must move the edges noticeably";
    EXPECT_LT(errors[errors.size() / 2], 0.08);
    EXPECT_LT(errors.back(), 0.25);
  }
}

// OpenCV's ArUco detector finds the rendered markers at the ground-truth corners.
TEST(Renderer, ArucoFindsRenderedMarkersAtTheTruth) {
  const vision::CameraModel cam = cellCamera();
  const sim::Renderer renderer(cam);
  const cv::Ptr<cv::aruco::Dictionary> dict =
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
  std::mt19937 rng(17);
  int found = 0;
  std::vector<double> errors;
  for (int trial = 0; trial < 6; ++trial) {
    const int face = trial % 8;
    const sim::Frame frame = renderer.render(
        mandrelAdaptorScene(adaptorFacingCamera(rng, 8, face, 0.4, 0.05)), geom::Pose::Identity(), trial);
    std::vector<int> ids;
    std::vector<std::vector<cv::Point2f>> corners;
    cv::aruco::detectMarkers(frame.image, dict, corners, ids, params);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const sim::MarkerTruth* t = frame.marker(ids[i]);
      ASSERT_NE(t, nullptr);
      if (!t->fullyVisible()) continue;
      ++found;
      for (int k = 0; k < 4; ++k)
        errors.push_back((Vector2d(corners[i][k].x, corners[i][k].y) - t->corners[k]).norm());
    }
    EXPECT_TRUE(std::find(ids.begin(), ids.end(), face) != ids.end());
  }
  EXPECT_GE(found, 6);
  // Unrefined contour corners sit about half a pixel inside the marker: a coarse check
  // only (the sub-pixel checks are the centroid and edge tests above).
  std::sort(errors.begin(), errors.end());
  std::printf("aruco contour corners vs truth: median %.3f px, worst %.3f px\n",
              errors[errors.size() / 2], errors.back());
  EXPECT_LT(errors[errors.size() / 2], 1.0);
  EXPECT_LT(errors.back(), 2.5);
}

TEST(Renderer, StereoRightImageSeesThroughTheBaseline) {
  vision::StereoCamera stereo;
  stereo.left = stereo.right = cellCamera();
  stereo.T_l_r.translation() = Vector3d(0.06, 0, 0);
  const sim::StereoRenderer renderer(stereo);
  std::mt19937 rng(2);
  const geom::Pose T_c_a = adaptorFacingCamera(rng, 8, 0, 0.3, 0.02);
  const sim::StereoFrame f = renderer.render(mandrelAdaptorScene(T_c_a), geom::Pose::Identity(), 4);
  const sim::MarkerTruth& l = *f.left.marker(0);
  const sim::MarkerTruth& r = *f.right.marker(0);
  const geom::Pose T_r_a = stereo.T_l_r.inverse() * T_c_a;
  const vision::MarkerBody body =
      vision::prismMarkerBody("m", "DICT_4X4_50", 8, 0.060, {0, 1, 2, 3, 4, 5, 6, 7}, 0.020);
  const auto corners = body.find(0)->corners();
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT((r.corners[k] - stereo.right.project(T_r_a * corners[k])).norm(), 1e-9);
    // Disparity f b / z along -u.
    const double z = (T_c_a * corners[k]).z();
    EXPECT_NEAR(l.corners[k].x() - r.corners[k].x(), 1000 * 0.06 / z, 1e-6);
  }
  EXPECT_GT(cv::norm(f.left.image, f.right.image, cv::NORM_L1), 0);
}

// The cell's driver at the sewing distance holding a needle: the needle is drawn brighter
// than the background along its projected model points, and not drawn without it.
TEST(Renderer, HeldNeedleIsDrawnAlongItsProjectedPoints) {
  const vision::CameraModel cam = cellCamera();
  const sim::Renderer renderer(cam);
  const cell::CellConfig& cfg = cellConfig();
  const geom::Pose T_c_w = cfg.camera.T_w_c.inverse();
  // Jaws at the sewing pose, x_d tilted 40 deg away from the camera.
  const Eigen::Matrix3d R_c_d = rotation(Vector3d(0, -40.0 * M_PI / 180, 0)) *
                                (Eigen::Matrix3d() << 0, 0, -1, 0, 1, 0, 1, 0, 0).finished();
  const geom::Pose T_c_d = geom::makePose(R_c_d, T_c_w * cfg.T_w_sew.translation());
  sim::Scene with, without;
  vision::NeedleModel needle;
  sim::addDriver(with, cfg, 0, T_c_d, sim::HeldNeedle{needle, vision::T_d_n(needle, {})});
  sim::addDriver(without, cfg, 0, T_c_d);
  const sim::Frame a = renderer.render(with, geom::Pose::Identity(), 1);
  const sim::Frame b = renderer.render(without, geom::Pose::Identity(), 1);
  ASSERT_EQ(a.drivers.size(), 1u);
  ASSERT_TRUE(a.drivers[0].has_needle);
  ASSERT_EQ(a.drivers[0].needle_points.size(), 10u);
  EXPECT_FALSE(b.drivers[0].has_needle);
  int brighter = 0;
  for (const Vector2d& p : a.drivers[0].needle_points) {
    EXPECT_LT(geom::poseError(a.drivers[0].T_c_d, T_c_d).translation, 1e-12);
    if (bilinear(a.image, p.x(), p.y()) > bilinear(b.image, p.x(), p.y()) + 20) ++brighter;
  }
  // Points between the jaws are hidden by them, the end points half covered.
  EXPECT_GE(brighter, 5);
  // The driver's adaptor is in view and at least two of its markers are fully visible.
  int visible = 0;
  for (const sim::MarkerTruth& m : a.markers) visible += m.fullyVisible() ? 1 : 0;
  EXPECT_GE(visible, 2);
}

// Jittered sampling: a static scene rendered at 2 samples per pixel and axis quantises its
// edges the same way in every frame; jittered, the mean of frames approaches the pixel
// area integral (a 8 x 8 regular render as the reference) much closer than one regular
// frame does, while a single jittered frame is no better than a regular one.
TEST(Renderer, JitteredFramesAverageToTheAreaIntegral) {
  const vision::CameraModel cam = cellCamera();
  std::mt19937 rng(21);
  const geom::Pose T_c_a = adaptorFacingCamera(rng, 8, 0, 0.3, 0.05);
  const sim::Scene scene = mandrelAdaptorScene(T_c_a);
  auto options = [](int s, bool jitter) {
    sim::RenderOptions o;
    o.supersample = s;
    o.jitter = jitter;
    o.static_layer = false;  // the scene rests: with the layer every frame has the same samples
    o.noise = sim::NoiseModel::none();
    return o;
  };
  auto render = [&](const sim::RenderOptions& o, std::uint64_t seed) {
    cv::Mat f;
    sim::Renderer(cam, o).render(scene, geom::Pose::Identity(), seed).image.convertTo(f, CV_64F);
    return f;
  };
  const cv::Mat ref = render(options(8, false), 0);
  const cv::Mat regular = render(options(2, false), 0);
  const sim::Renderer jittered(cam, options(2, true));
  cv::Mat mean = cv::Mat::zeros(ref.size(), CV_64F), first;
  const int frames = 24;
  for (int k = 0; k < frames; ++k) {
    cv::Mat f;
    jittered.render(scene, geom::Pose::Identity(), 1000 + k).image.convertTo(f, CV_64F);
    if (k == 0) first = f.clone();
    mean += f / frames;
  }
  // Over the pixels on edges (where the reference differs from its neighbours).
  cv::Mat gx, gy, edges;
  cv::Sobel(ref, gx, CV_64F, 1, 0);
  cv::Sobel(ref, gy, CV_64F, 0, 1);
  cv::magnitude(gx, gy, edges);
  const cv::Mat mask = edges > 40;
  ASSERT_GT(cv::countNonZero(mask), 500);
  auto rms = [&](const cv::Mat& a) {
    cv::Mat d = a - ref;
    d = d.mul(d);
    return std::sqrt(cv::mean(d, mask)[0]);
  };
  const double e_regular = rms(regular), e_mean = rms(mean), e_first = rms(first);
  std::cout << "edge pixels vs 8x8 reference (grey levels RMS): regular 2x2 " << e_regular << ", one jittered frame "
            << e_first << ", mean of " << frames << " jittered frames " << e_mean << "\n";
  EXPECT_LT(e_mean, 0.5 * e_regular);
  EXPECT_GT(e_first, 0.8 * e_regular);
}

}  // namespace

// The cell's view at the sewing pose: the mandrel on robot C's flange with its axis across
// the image through the sewing point, and driver A `shift` m beside it (the jaws as in
// HeldNeedleIsDrawnAlongItsProjectedPoints, holding a needle).
sim::Scene sewingScene(const Vector3d& mandrel_shift, const Vector3d& driver_shift) {
  const cell::CellConfig& cfg = cellConfig();
  const geom::Pose T_c_w = cfg.camera.T_w_c.inverse();
  const Vector3d sew = T_c_w * cfg.T_w_sew.translation();
  const Eigen::Matrix3d R_c_m = (Eigen::Matrix3d() << 0, 0, 1, 0, 1, 0, -1, 0, 0).finished();
  const geom::Pose T_c_m = geom::makePose(R_c_m, sew + Vector3d(-0.05, 0, 0.012) + mandrel_shift);
  sim::Scene scene;
  sim::addMandrelOnFlange(scene, cfg, T_c_m * cfg.T_ee_m.inverse());
  const Eigen::Matrix3d R_c_d = rotation(Vector3d(0, -40.0 * M_PI / 180, 0)) *
                                (Eigen::Matrix3d() << 0, 0, -1, 0, 1, 0, 1, 0, 0).finished();
  vision::NeedleModel needle;
  sim::addDriver(scene, cfg, 0, geom::makePose(R_c_d, sew + Vector3d(0.01, -0.01, -0.01) + driver_shift),
                 sim::HeldNeedle{needle, vision::T_d_n(needle, {})});
  return scene;
}

// The static layer changes nothing a render shows (regular samples): while the mandrel
// rests and the driver moves, after the mandrel moved and rests again, and when the driver
// stops, every image and marker visibility is that of a renderer drawing everything anew.
TEST(Renderer, StaticLayerDrawsWhatARendererWithoutItDraws) {
  const vision::CameraModel cam = cellCamera();
  sim::RenderOptions layered, anew;
  anew.static_layer = false;
  const sim::Renderer a(cam, layered), b(cam, anew);
  Vector3d mandrel = Vector3d::Zero(), driver = Vector3d::Zero();
  for (int k = 0; k < 14; ++k) {
    if (k < 10) driver += Vector3d(0.0004, 0.0003, -0.0002);  // a servo step per frame
    if (k == 6) mandrel += Vector3d(0.001, -0.0005, 0.0003);  // delivered elsewhere
    const sim::Scene scene = sewingScene(mandrel, driver);
    const sim::Frame fa = a.render(scene, geom::Pose::Identity(), 50 + k);
    const sim::Frame fb = b.render(scene, geom::Pose::Identity(), 50 + k);
    EXPECT_EQ(cv::norm(fa.image, fb.image, cv::NORM_INF), 0) << "frame " << k;
    ASSERT_EQ(fa.markers.size(), fb.markers.size());
    int seen = 0;
    for (std::size_t m = 0; m < fa.markers.size(); ++m) {
      EXPECT_EQ(fa.markers[m].visibility, fb.markers[m].visibility) << "frame " << k << " marker " << m;
      seen += fa.markers[m].visibility > 0.5 ? 1 : 0;
    }
    EXPECT_GE(seen, 3) << "frame " << k;  // markers of both adaptors are in view
  }
}

// Jittered samples: items at rest are drawn once, so a scene at rest renders the same image
// (no noise) once its items have stood still for still_renders renders, where a renderer
// without the layer samples every frame elsewhere; an item that moves is drawn anew.
TEST(Renderer, StaticLayerKeepsTheSamplesOfItemsAtRest) {
  const vision::CameraModel cam = cellCamera();
  sim::RenderOptions layered;
  layered.jitter = true;
  layered.noise = sim::NoiseModel::none();
  sim::RenderOptions anew = layered;
  anew.static_layer = false;
  const sim::Renderer a(cam, layered), b(cam, anew);
  const sim::Scene rest = sewingScene(Vector3d::Zero(), Vector3d::Zero());
  std::vector<cv::Mat> ia, ib;
  for (int k = 0; k < 5; ++k) {
    ia.push_back(a.render(rest, geom::Pose::Identity(), 10 + k).image);
    ib.push_back(b.render(rest, geom::Pose::Identity(), 10 + k).image);
  }
  const int joined = layered.still_renders - 1;  // the first render drawn from the layer
  EXPECT_GT(cv::norm(ia[joined - 1], ia[joined], cv::NORM_L1), 0);
  for (int k = joined + 1; k < 5; ++k) EXPECT_EQ(cv::norm(ia[k], ia[joined], cv::NORM_INF), 0) << k;
  for (int k = 1; k < 5; ++k) EXPECT_GT(cv::norm(ib[k], ib[k - 1], cv::NORM_L1), 0) << k;
  // The driver moves on (0.5 mm per frame, its first move redraws the layer without it):
  // its pixels change, and only they; a renderer without the layer changes the samples of
  // the whole mandrel (its weave) as well.
  cv::Mat pa, pb, da, db;
  for (int k = 1; k <= 3; ++k) {
    const sim::Scene moved = sewingScene(Vector3d::Zero(), Vector3d(0.0005 * k, 0, 0));
    const cv::Mat fa = a.render(moved, geom::Pose::Identity(), 20 + k).image;
    const cv::Mat fb = b.render(moved, geom::Pose::Identity(), 20 + k).image;
    if (k == 3) {
      cv::absdiff(fa, pa, da);
      cv::absdiff(fb, pb, db);
    }
    pa = fa, pb = fb;
  }
  EXPECT_GT(cv::countNonZero(da > 20), 50);
  EXPECT_LT(cv::countNonZero(da), cv::countNonZero(db) / 2);
}
