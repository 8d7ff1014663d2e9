#include "sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <limits>
#include <map>
#include <random>
#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <type_traits>

#include "sim/normal_table.hpp"

namespace stentsew::sim {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Albedos of the printed marker.
constexpr float kWhite = 0.85f, kBlack = 0.06f;

enum class Shade : std::uint8_t { Plain, Marker, Fabric, Metal };
enum class NormalKind : std::uint8_t { Flat, Cylinder, Torus };

// A planar convex polygon in the camera frame with its own 2-D frame (o, ex, ey) in which
// textures are looked up; n is its outward normal.
struct Facet {
  std::vector<Vector3d> pts;  // camera frame
  Vector3d o, ex, ey, n;
  std::vector<Eigen::Vector3d> half;  // a x + b y + c >= 0 inside, in local coords
  bool cull = true;                   // closed solid: drawn only when facing the camera
  Shade shade = Shade::Plain;
  float albedo = 0.5f, specular = 0, shininess = 1;
  // Marker faces: marker index in the frame's truth, its half edge, the quiet zone's half
  // edge and its bit image (cells x cells, 0 black / 255 white).
  int marker = -1;
  double half_L = 0, half_q = 0;
  const cv::Mat* bits = nullptr;
  // Fabric: the band of local x covered by fabric and the texture offset along local y.
  double fabric_lo = 0, fabric_hi = 0, tex_y0 = 0;
  float fabric_albedo = 0;
  // Smooth shading normals: a cylinder (axis point and direction) or a torus tube (centre,
  // axis and the radius of its centre circle).
  NormalKind normal_kind = NormalKind::Flat;
  Vector3d axis_o = Vector3d::Zero(), axis_d = Vector3d::UnitZ();
  double torus_R = 0;
  // Cylinder facets: the distance from the axis to the facet's plane, whose local y runs
  // round the axis, so the surface normal at local (a, b) is along cyl_r n + b ey.
  double cyl_r = 0;
};

// x^k for the highlight: by squaring when k is a small whole number (the scene's
// shininesses), std::pow otherwise.
inline double highlight(double x, float k) {
  const int n = static_cast<int>(k);
  if (n != k || n < 0 || n > 64) return std::pow(x, k);
  double r = 1, b = x;
  for (int e = n; e > 0; e >>= 1, b *= b)
    if (e & 1) r *= b;
  return r;
}

void setFrame(Facet& f, const Vector3d& o, const Vector3d& ex, const Vector3d& ey,
              const Vector3d& n) {
  f.o = o;
  f.ex = ex;
  f.ey = ey;
  f.n = n;
  std::vector<Vector2d> poly;
  for (const Vector3d& p : f.pts) poly.emplace_back((p - o).dot(ex), (p - o).dot(ey));
  double area = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vector2d& a = poly[i];
    const Vector2d& b = poly[(i + 1) % poly.size()];
    area += a.x() * b.y() - b.x() * a.y();
  }
  const double sign = area >= 0 ? 1 : -1;
  f.half.clear();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vector2d& a = poly[i];
    const Vector2d& b = poly[(i + 1) % poly.size()];
    const double dx = b.x() - a.x(), dy = b.y() - a.y();
    f.half.emplace_back(sign * -dy, sign * dx, sign * (dy * a.x() - dx * a.y()));
  }
}

// A facet through the points (camera frame), its normal turned towards `outward`.
Facet makeFacet(std::vector<Vector3d> pts, const Vector3d& outward) {
  Facet f;
  f.pts = std::move(pts);
  Vector3d n = Vector3d::Zero();  // Newell's normal
  for (std::size_t i = 0; i < f.pts.size(); ++i) {
    const Vector3d& a = f.pts[i];
    const Vector3d& b = f.pts[(i + 1) % f.pts.size()];
    n += Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                  (a.x() - b.x()) * (a.y() + b.y()));
  }
  n.normalize();
  if (n.dot(outward) < 0) n = -n;
  const Vector3d ex = (f.pts[1] - f.pts[0]).normalized();
  setFrame(f, f.pts[0], ex, n.cross(ex), n);
  return f;
}

// Scene -> facets in the camera frame.
struct Builder {
  const geom::Pose& T_c_r;
  std::vector<Facet>& facets;

  void box(const geom::Pose& T_c_b, const Vector3d& lo, const Vector3d& hi, Shade shade,
           float albedo, float spec, float shin) {
    const Vector3d centre = T_c_b * (0.5 * (lo + hi));
    const auto corner = [&](int i) {
      return T_c_b * Vector3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                              i & 4 ? hi.z() : lo.z());
    };
    static const int faces[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                    {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
    for (const auto& q : faces) {
      std::vector<Vector3d> pts{corner(q[0]), corner(q[1]), corner(q[2]), corner(q[3])};
      const Vector3d mid = 0.25 * (pts[0] + pts[1] + pts[2] + pts[3]);
      Facet f = makeFacet(pts, mid - centre);
      f.shade = shade;
      f.albedo = albedo;
      f.specular = spec;
      f.shininess = shin;
      facets.push_back(std::move(f));
    }
  }

  // A cylinder of `sides` flat facets along +z of T_c_y from z0 to z1, with end caps;
  // local facet frame: x along the axis (x = z of the cylinder), y along the circumference.
  std::size_t cylinder(const geom::Pose& T_c_y, double radius, double z0, double z1, int sides,
                       Shade shade, float albedo, float spec, float shin) {
    const std::size_t first = facets.size();
    const Vector3d axis = T_c_y.linear().col(2), origin = T_c_y.translation();
    const double step = 2 * M_PI / sides;
    const auto rim = [&](double a, double z) {
      return T_c_y * Vector3d(radius * std::cos(a), radius * std::sin(a), z);
    };
    for (int k = 0; k < sides; ++k) {
      const double a0 = k * step, a1 = (k + 1) * step, am = (k + 0.5) * step;
      Facet f = makeFacet({rim(a0, z0), rim(a1, z0), rim(a1, z1), rim(a0, z1)},
                          T_c_y.linear() * Vector3d(std::cos(am), std::sin(am), 0));
      const Vector3d o = T_c_y * Vector3d(radius * std::cos(step / 2) * std::cos(am),
                                          radius * std::cos(step / 2) * std::sin(am), 0);
      setFrame(f, o, axis, T_c_y.linear() * Vector3d(-std::sin(am), std::cos(am), 0), f.n);
      f.tex_y0 = radius * am;
      f.shade = shade;
      f.albedo = albedo;
      f.specular = spec;
      f.shininess = shin;
      f.normal_kind = NormalKind::Cylinder;
      f.cyl_r = radius * std::cos(step / 2);
      f.axis_o = origin;
      f.axis_d = axis;
      facets.push_back(std::move(f));
    }
    for (const double z : {z0, z1}) {
      std::vector<Vector3d> pts;
      for (int k = 0; k < sides; ++k) pts.push_back(rim(k * step, z));
      Facet f = makeFacet(pts, z == z0 ? -axis : axis);
      f.shade = shade == Shade::Fabric ? Shade::Plain : shade;
      f.albedo = albedo;
      f.specular = spec;
      f.shininess = shin;
      facets.push_back(std::move(f));
    }
    return first;
  }

  void adaptor(const PrismAdaptorItem& item, const std::vector<cv::Mat>& bits,
               int first_marker) {
    const geom::Pose T_c_a = T_c_r * item.T_r_a;
    const int n = item.faces;
    const double R = 0.5 * item.across_flats / std::cos(M_PI / n);
    const double w = item.across_flats * std::tan(M_PI / n), h = item.length;
    for (int i = 0; i < n; ++i) {
      const vision::BodyMarker& mk = item.body.markers[i];
      const geom::Pose T_c_mk = T_c_a * mk.T_b_mk;
      const Vector3d o = T_c_mk.translation(), ex = T_c_mk.linear().col(0),
                     ey = T_c_mk.linear().col(1), nz = T_c_mk.linear().col(2);
      Facet f = makeFacet({o + ex * (-w / 2) + ey * (-h / 2), o + ex * (w / 2) + ey * (-h / 2),
                           o + ex * (w / 2) + ey * (h / 2), o + ex * (-w / 2) + ey * (h / 2)},
                          nz);
      setFrame(f, o, ex, ey, nz);
      f.shade = Shade::Marker;
      f.albedo = static_cast<float>(item.plastic_albedo);
      f.marker = first_marker + i;
      f.half_L = mk.length / 2;
      const int cells = bits[i].rows;
      // A white quiet zone one cell wide, leaving at least 0.5 mm of plastic at the edges.
      f.half_q = std::min({mk.length / 2 * (cells + 2.0) / cells, w / 2 - 0.0005, h / 2 - 0.0005});
      f.half_q = std::max(f.half_q, f.half_L);
      f.bits = &bits[i];
      facets.push_back(std::move(f));
    }
    for (const double z : {-h / 2, h / 2}) {
      std::vector<Vector3d> pts;
      for (int k = 0; k < n; ++k) {
        const double a = (k + 0.5) * 2 * M_PI / n;
        pts.push_back(T_c_a * Vector3d(R * std::cos(a), R * std::sin(a), z));
      }
      Facet f = makeFacet(pts, T_c_a.linear().col(2) * (z > 0 ? 1 : -1));
      f.albedo = static_cast<float>(item.plastic_albedo);
      facets.push_back(std::move(f));
    }
  }

  void mandrel(const MandrelItem& item) {
    const std::size_t first = cylinder(T_c_r * item.T_r_m, item.radius, 0, item.length, 96,
                                       Shade::Fabric, static_cast<float>(item.mandrel_albedo),
                                       0, 1);
    for (std::size_t i = first; i < facets.size(); ++i) {
      facets[i].fabric_lo = item.fabric_begin;
      facets[i].fabric_hi = item.fabric_end;
      facets[i].fabric_albedo = static_cast<float>(item.fabric_albedo);
    }
  }

  void driver(const DriverItem& item) {
    const geom::Pose T_c_d = T_c_r * item.T_r_d;
    const vision::JawModel& j = item.jaws;
    const double x0 = -j.jaw_length + j.tip_overhang, x1 = j.tip_overhang;
    const double g = item.opening / 2, a = item.jaw_albedo;
    box(T_c_d, {x0, g, -j.jaw_width / 2}, {x1, g + j.jaw_thickness, j.jaw_width / 2},
        Shade::Metal, a, 0.25f, 12);
    box(T_c_d, {x0, -g - j.jaw_thickness, -j.jaw_width / 2}, {x1, -g, j.jaw_width / 2},
        Shade::Metal, a, 0.25f, 12);
    // The shaft: a cylinder along -x_d behind the jaws.
    geom::Pose T_d_y = geom::Pose::Identity();
    T_d_y.linear() << 0, 0, -1, 0, 1, 0, 1, 0, 0;  // z_y = -x_d
    T_d_y.translation() = Vector3d(x0, 0, 0);
    cylinder(T_c_d * T_d_y, j.shaft_radius, 0, item.shaft_length, 32, Shade::Metal, a, 0.3f,
             10);
    if (item.needle) needle(T_c_d * item.needle->T_d_n, item.needle->model);
  }

  // The needle: a tube of the wire's diameter along the arc (segments x sides facets, each
  // an isosceles trapezoid, so planar), shaded with the torus' normals.
  void needle(const geom::Pose& T_c_n, const vision::NeedleModel& m) {
    const int segments = 36, sides = 8;
    const double r = m.wire_diameter / 2;
    const auto surface = [&](double phi, double theta) {
      const Vector3d radial(std::cos(phi), std::sin(phi), 0);
      return T_c_n * (m.radius * radial + r * (std::cos(theta) * radial +
                                               std::sin(theta) * Vector3d::UnitZ()));
    };
    for (int s = 0; s < segments; ++s) {
      const double p0 = m.arc * s / segments, p1 = m.arc * (s + 1) / segments;
      for (int k = 0; k < sides; ++k) {
        const double t0 = 2 * M_PI * k / sides, t1 = 2 * M_PI * (k + 1) / sides;
        const double pm = 0.5 * (p0 + p1), tm = 0.5 * (t0 + t1);
        const Vector3d out = T_c_n.linear() *
                             (std::cos(tm) * Vector3d(std::cos(pm), std::sin(pm), 0) +
                              std::sin(tm) * Vector3d::UnitZ());
        Facet f = makeFacet({surface(p0, t0), surface(p1, t0), surface(p1, t1), surface(p0, t1)},
                            out);
        f.shade = Shade::Metal;
        f.albedo = 0.85f;
        f.specular = 0.6f;
        f.shininess = 24;
        f.normal_kind = NormalKind::Torus;
        f.axis_o = T_c_n.translation();
        f.axis_d = T_c_n.linear().col(2);
        f.torus_R = m.radius;
        facets.push_back(std::move(f));
      }
    }
  }
};

cv::aruco::PREDEFINED_DICTIONARY_NAME dictionaryId(const std::string& name) {
  using namespace cv::aruco;
  static const std::map<std::string, PREDEFINED_DICTIONARY_NAME> names = {
      {"DICT_4X4_50", DICT_4X4_50},       {"DICT_4X4_100", DICT_4X4_100},
      {"DICT_4X4_250", DICT_4X4_250},     {"DICT_4X4_1000", DICT_4X4_1000},
      {"DICT_5X5_50", DICT_5X5_50},       {"DICT_5X5_100", DICT_5X5_100},
      {"DICT_5X5_250", DICT_5X5_250},     {"DICT_5X5_1000", DICT_5X5_1000},
      {"DICT_6X6_50", DICT_6X6_50},       {"DICT_6X6_100", DICT_6X6_100},
      {"DICT_6X6_250", DICT_6X6_250},     {"DICT_6X6_1000", DICT_6X6_1000},
      {"DICT_7X7_50", DICT_7X7_50},       {"DICT_7X7_100", DICT_7X7_100},
      {"DICT_7X7_250", DICT_7X7_250},     {"DICT_7X7_1000", DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL}};
  const auto it = names.find(name);
  if (it == names.end()) throw std::invalid_argument("renderer: unknown ArUco dictionary " + name);
  return it->second;
}

// The marker's image with one pixel per cell (black border included).
cv::Mat markerBits(const std::string& dictionary, int id) {
  const cv::Ptr<cv::aruco::Dictionary> dict =
      cv::aruco::getPredefinedDictionary(dictionaryId(dictionary));
  if (id < 0 || id >= dict->bytesList.rows)
    throw std::invalid_argument("renderer: marker id " + std::to_string(id) + " not in " +
                                dictionary);
  cv::Mat img;
  cv::aruco::drawMarker(dict, id, dict->markerSize + 2, img, 1);
  return img;
}

// A smooth fabric weave, relative albedo around 1, period 1 mm.
float weave(double x, double y) {
  const double px = x * 2000, py = y * 2000;  // half-millimetre threads
  const int ix = static_cast<int>(std::floor(px)), iy = static_cast<int>(std::floor(py));
  const double fx = px - ix, fy = py - iy;
  const bool over = ((ix + iy) & 1) != 0;
  // sin(pi u) on [0, 1] by Bhaskara's rational approximation (within 0.0017).
  const double u = over ? fy : fx, q = u * (1 - u);
  const double thread = 16 * q / (5 - 4 * q);
  return static_cast<float>(0.9 + 0.15 * thread);
}

// Whether two renders draw an item alike: the same geometry and appearance, the pose
// within `tol` (m; per rotation-matrix entry).
bool nearPose(const geom::Pose& a, const geom::Pose& b, double tol) {
  return (a.translation() - b.translation()).cwiseAbs().maxCoeff() <= tol &&
         (a.linear() - b.linear()).cwiseAbs().maxCoeff() <= tol;
}

bool drawnAlike(const PrismAdaptorItem& a, const PrismAdaptorItem& b, double tol) {
  if (a.body.name != b.body.name || a.body.dictionary != b.body.dictionary || a.faces != b.faces ||
      a.across_flats != b.across_flats || a.length != b.length || a.plastic_albedo != b.plastic_albedo ||
      a.body.markers.size() != b.body.markers.size())
    return false;
  for (std::size_t i = 0; i < a.body.markers.size(); ++i)
    if (a.body.markers[i].id != b.body.markers[i].id || a.body.markers[i].length != b.body.markers[i].length ||
        !nearPose(a.body.markers[i].T_b_mk, b.body.markers[i].T_b_mk, 0))
      return false;
  return nearPose(a.T_r_a, b.T_r_a, tol);
}

bool drawnAlike(const MandrelItem& a, const MandrelItem& b, double tol) {
  return a.radius == b.radius && a.length == b.length && a.fabric_begin == b.fabric_begin &&
         a.fabric_end == b.fabric_end && a.mandrel_albedo == b.mandrel_albedo &&
         a.fabric_albedo == b.fabric_albedo && nearPose(a.T_r_m, b.T_r_m, tol);
}

bool drawnAlike(const DriverItem& a, const DriverItem& b, double tol) {
  const vision::JawModel &ja = a.jaws, &jb = b.jaws;
  if (ja.jaw_length != jb.jaw_length || ja.tip_overhang != jb.tip_overhang || ja.jaw_width != jb.jaw_width ||
      ja.jaw_thickness != jb.jaw_thickness || ja.shaft_radius != jb.shaft_radius || a.opening != b.opening ||
      a.shaft_length != b.shaft_length || a.jaw_albedo != b.jaw_albedo || a.needle.has_value() != b.needle.has_value())
    return false;
  if (a.needle) {
    const vision::NeedleModel &na = a.needle->model, &nb = b.needle->model;
    if (na.radius != nb.radius || na.arc != nb.arc || na.wire_diameter != nb.wire_diameter ||
        !nearPose(a.needle->T_d_n, b.needle->T_d_n, tol))
      return false;
  }
  return nearPose(a.T_r_d, b.T_r_d, tol);
}

// Item i of the order adaptors, mandrels, drivers drawn alike in both scenes (of one layout).
bool drawnAlike(const Scene& a, const Scene& b, std::size_t i, double tol) {
  if (i < a.adaptors.size()) return drawnAlike(a.adaptors[i], b.adaptors[i], tol);
  i -= a.adaptors.size();
  if (i < a.mandrels.size()) return drawnAlike(a.mandrels[i], b.mandrels[i], tol);
  return drawnAlike(a.drivers[i - a.mandrels.size()], b.drivers[i - a.mandrels.size()], tol);
}

// The same items in the same order, lit and backed alike.
bool sameLayout(const Scene& a, const Scene& b) {
  return a.adaptors.size() == b.adaptors.size() && a.mandrels.size() == b.mandrels.size() &&
         a.drivers.size() == b.drivers.size() && a.lighting.towards_light_c == b.lighting.towards_light_c &&
         a.lighting.ambient == b.lighting.ambient && a.lighting.diffuse == b.lighting.diffuse &&
         a.background == b.background;
}

}  // namespace

const MarkerTruth* Frame::marker(int id) const {
  for (const MarkerTruth& m : markers)
    if (m.id == id) return &m;
  return nullptr;
}

PrismAdaptorItem adaptorItem(const cell::PrismAdaptor& adaptor, std::string name,
                             const geom::Pose& T_r_a) {
  PrismAdaptorItem item;
  item.body = vision::prismMarkerBody(std::move(name), adaptor.markers.dictionary, adaptor.faces,
                                      adaptor.across_flats, adaptor.markers.ids,
                                      adaptor.markers.size);
  item.faces = adaptor.faces;
  item.across_flats = adaptor.across_flats;
  item.length = adaptor.length;
  item.T_r_a = T_r_a;
  return item;
}

// Canvas geometry, resampling maps, background and buffers, made once per camera.
constexpr int kJitterTile = 97;  // samples; prime, so the tile's period matches no image structure

struct Renderer::Cache {
  int s = 1;
  int W = 0, H = 0;          // canvas size in samples
  double u0 = 0, v0 = 0;     // undistorted pixel of the canvas' origin offset
  bool distorted = false;
  cv::Mat map_x, map_y;      // output sub-sample -> canvas sample (CV_32F), when distorted
  cv::Mat in_image;          // canvas sample inside the output image (CV_8U), when distorted
  cv::Mat illumination;      // output resolution, CV_32F: gain x gradient x vignetting
  Background bg_params;
  cv::Mat background;        // canvas, CV_32F radiance
  std::map<std::pair<std::string, int>, cv::Mat> bits;
  // Per-render buffers.
  cv::Mat radiance, depth, owner;  // CV_32F, CV_32F, CV_32S
  cv::Mat resampled, image;        // CV_32F: the canvas through the lens; at the output size
  // Per canvas row, the columns [lo, hi] the last render may have drawn over its base (the
  // static layer, or the background without one; lo > hi: none): only they are reset for
  // the next one. Empty: reset everything.
  std::vector<int> drawn_lo, drawn_hi;
  // The static layer: the background with the `layered` items (adaptors, mandrels, drivers
  // in that order) drawn as in `layer_scene`, seen from layer_T_r_c. `still`: per item, the
  // renders in a row it has stood still in (against prev_scene, the last render's).
  bool layer_on = false;
  cv::Mat layer_radiance, layer_depth, layer_owner;
  std::vector<char> layered;
  Scene layer_scene, prev_scene;
  geom::Pose layer_T_r_c, prev_T_r_c;
  bool have_prev = false;
  std::vector<int> still;

  // Canvas sample (I, J) <-> undistorted pixel; normalised ray coordinates.
  // A tile of sample offsets within their cells, in samples (uniform in [-0.5, 0.5)),
  // kJitterTile^2 CV_32FC2, laid over the canvas from a random place per render; empty
  // without jitter.
  cv::Mat jitter;
  int jitter_i0 = 0, jitter_j0 = 0;
  double canvasToU(double I) const { return (I + 0.5) / s - 0.5 + u0; }
  double canvasToV(double J) const { return (J + 0.5) / s - 0.5 + v0; }
  double uToCanvas(double u) const { return (u - u0 + 0.5) * s - 0.5; }
  double vToCanvas(double v) const { return (v - v0 + 0.5) * s - 0.5; }
};

Renderer::Renderer(vision::CameraModel camera, RenderOptions options)
    : camera_(std::move(camera)), options_(options), cache_(std::make_unique<Cache>()) {
  if (camera_.width <= 0 || camera_.height <= 0 || options_.supersample < 1)
    throw std::invalid_argument("Renderer: needs a camera size and supersample >= 1");
  Cache& c = *cache_;
  const int s = c.s = options_.supersample;
  const int w = camera_.width, h = camera_.height;
  c.distorted = camera_.distortion.size() > 0 && camera_.distortion.cwiseAbs().maxCoeff() > 0;
  const Eigen::Matrix3d& K = camera_.K;
  const auto undistortedPixel = [&](double u, double v) {
    const Vector2d x = camera_.undistortPixel({u, v});
    return Vector2d(K(0, 0) * x.x() + K(0, 1) * x.y() + K(0, 2), K(1, 1) * x.y() + K(1, 2));
  };
  if (!c.distorted) {
    c.W = w * s;
    c.H = h * s;
  } else {
    double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
    const int steps = 200;
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      for (const Vector2d& p :
           {Vector2d(-0.5 + t * w, -0.5), Vector2d(-0.5 + t * w, h - 0.5),
            Vector2d(-0.5, -0.5 + t * h), Vector2d(w - 0.5, -0.5 + t * h)}) {
        const Vector2d q = undistortedPixel(p.x(), p.y());
        umin = std::min(umin, q.x());
        umax = std::max(umax, q.x());
        vmin = std::min(vmin, q.y());
        vmax = std::max(vmax, q.y());
      }
    }
    // Barrel distortion maps the border's middle points farthest in; the canvas covers
    // the whole undistorted preimage of the image plus a margin.
    umin = std::min(umin, -0.5);
    vmin = std::min(vmin, -0.5);
    umax = std::max(umax, w - 0.5);
    vmax = std::max(vmax, h - 0.5);
    if (!std::isfinite(umin + umax + vmin + vmax) || umax - umin > 3.0 * w ||
        vmax - vmin > 3.0 * h)
      throw std::invalid_argument("Renderer: the lens distortion is too strong to resample");
    c.u0 = std::floor(umin) - 2;
    c.v0 = std::floor(vmin) - 2;
    c.W = static_cast<int>(std::ceil((umax - c.u0 + 3) * s));
    c.H = static_cast<int>(std::ceil((vmax - c.v0 + 3) * s));
    c.map_x.create(h * s, w * s, CV_32F);
    c.map_y.create(h * s, w * s, CV_32F);
    for (int J = 0; J < h * s; ++J)
      for (int I = 0; I < w * s; ++I) {
        const Vector2d q = undistortedPixel((I + 0.5) / s - 0.5, (J + 0.5) / s - 0.5);
        c.map_x.at<float>(J, I) = static_cast<float>(c.uToCanvas(q.x()));
        c.map_y.at<float>(J, I) = static_cast<float>(c.vToCanvas(q.y()));
      }
    c.in_image = cv::Mat::zeros(c.H, c.W, CV_8U);
    for (int J = 0; J < c.H; ++J)
      for (int I = 0; I < c.W; ++I) {
        const double u = c.canvasToU(I), v = c.canvasToV(J);
        const double y = (v - K(1, 2)) / K(1, 1), x = (u - K(0, 2) - K(0, 1) * y) / K(0, 0);
        if (camera_.inImage(camera_.project({x, y, 1}))) c.in_image.at<std::uint8_t>(J, I) = 1;
      }
  }
  // Illumination at the output resolution.
  const NoiseModel& nm = options_.noise;
  c.illumination.create(h, w, CV_32F);
  const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1), rc2 = cx * cx + cy * cy;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double du = u - cx, dv = v - cy;
      const double g = 1 + nm.gradient.x() * du / w + nm.gradient.y() * dv / h;
      const double vig = 1 - nm.vignetting * (du * du + dv * dv) / rc2;
      c.illumination.at<float>(v, u) = static_cast<float>(255 * nm.gain * g * vig);
    }
  if (options_.jitter && !c.distorted) {
    // Stratified jittered sampling: a fixed random offset of every sample within its cell.
    // A regular grid quantises an edge aligned with it to 1 / s px in every pixel along it
    // (a bias that no averaging along the edge removes); jittered, the error is independent
    // from pixel to pixel.
    c.jitter.create(kJitterTile, kJitterTile, CV_32FC2);
    std::mt19937 g(0x5eed5a3u);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    for (int J = 0; J < kJitterTile; ++J) {
      cv::Vec2f* row = c.jitter.ptr<cv::Vec2f>(J);
      for (int I = 0; I < kJitterTile; ++I) row[I] = cv::Vec2f(u(g), u(g));
    }
  }
  c.radiance.create(c.H, c.W, CV_32F);
  c.depth.create(c.H, c.W, CV_32F);
  c.owner.create(c.H, c.W, CV_32S);
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

namespace {

// A smooth table texture on the canvas (independent of the sampling density in pixels).
cv::Mat makeBackground(const Background& bg, int W, int H, int s, unsigned seed) {
  cv::Mat out(H, W, CV_32F);
  cv::RNG rng(seed * 2654435761u + 1);
  struct Wave { double kx, ky, phase, amp; };
  std::vector<Wave> waves;
  for (int i = 0; i < 6; ++i) {
    const double period = rng.uniform(40.0, 260.0) * s, angle = rng.uniform(0.0, M_PI);
    waves.push_back({2 * M_PI * std::cos(angle) / period, 2 * M_PI * std::sin(angle) / period,
                     rng.uniform(0.0, 2 * M_PI), rng.uniform(0.3, 1.0)});
  }
  double amp_sum = 0;
  for (const Wave& w : waves) amp_sum += w.amp;
  // Separable evaluation: sin(kx x + ky y + p) = sin(a) cos(b) + cos(a) sin(b).
  std::vector<std::vector<float>> sx(waves.size()), cxs(waves.size()), sy(waves.size()),
      cys(waves.size());
  for (std::size_t k = 0; k < waves.size(); ++k) {
    for (int I = 0; I < W; ++I) {
      sx[k].push_back(static_cast<float>(std::sin(waves[k].kx * I + waves[k].phase)));
      cxs[k].push_back(static_cast<float>(std::cos(waves[k].kx * I + waves[k].phase)));
    }
    for (int J = 0; J < H; ++J) {
      sy[k].push_back(static_cast<float>(waves[k].amp / amp_sum * std::cos(waves[k].ky * J)));
      cys[k].push_back(static_cast<float>(waves[k].amp / amp_sum * std::sin(waves[k].ky * J)));
    }
  }
  for (int J = 0; J < H; ++J) {
    float* row = out.ptr<float>(J);
    for (int I = 0; I < W; ++I) {
      float t = 0;
      for (std::size_t k = 0; k < waves.size(); ++k) t += sx[k][I] * sy[k][J] + cxs[k][I] * cys[k][J];
      row[I] = static_cast<float>(bg.albedo * (1 + bg.texture * t));
    }
  }
  return out;
}

// One facet's samples along one canvas row J: the columns [lo, hi] its extent covers,
// [from, to] of them that may hit it, [in_lo, in_hi] certainly inside; normalised ray
// coordinates of J's centre (y_row) and of column lo's (u_row0, before dividing by fx);
// the row's buffers and jitter offsets (jit null without jitter; jit_i: column from's).
struct SampleRow {
  int lo = 0, hi = -1, from = 0, to = -1, in_lo = 1, in_hi = 0;
  double y_row = 0, u_row0 = 0;
  float* rad = nullptr;
  float* dep = nullptr;
  int* own = nullptr;
  const cv::Vec2f* jit = nullptr;
  int jit_i = 0;
};

struct FacetPlane;

// The per-render constants of the sample loop: intrinsics, sample spacing, the light.
struct SampleLoop {
  double fx, skew, near, inv_s, inv_sfy;  // inv_s = 1 / s, inv_sfy = 1 / (s fy)
  Vector3d L;                             // towards the light, unit
  double ambient, diffuse;

  template <Shade kShade, NormalKind kNormal>
  void row(const Facet& f, const FacetPlane& p, const SampleRow& r) const;

  // The sample loop for the facet's shading and normals, without per-sample dispatch.
  using RowFn = void (SampleLoop::*)(const Facet&, const FacetPlane&, const SampleRow&) const;
  static RowFn rowFn(const Facet& f);
};

// A facet's plane terms shared by its samples: ray (x, y, 1) meets it at t = no / d with
// d = n.(x, y, 1); local coordinates a = t ex.(x, y, 1) - exo, b likewise; lit: the
// Lambert factor of its flat normal; cell_scale: 1 / (2 half_L) for its marker cells.
struct FacetPlane {
  double no, exo, eyo, lit, cell_scale;
  FacetPlane(const Facet& f, double no, const SampleLoop& l)
      : no(no), exo(f.ex.dot(f.o)), eyo(f.ey.dot(f.o)),
        lit(l.ambient + l.diffuse * std::max(0.0, f.n.dot(l.L))),
        cell_scale(f.half_L > 0 ? 1 / (2 * f.half_L) : 0) {}
};

// Local (a, b) within the facet's half-planes.
inline bool insideFacet(const Facet& f, double a, double b) {
  for (const Vector3d& hp : f.half)
    if (hp.x() * a + hp.y() * b + hp.z() < 0) return false;
  return true;
}

// static_cast<int>(num / den * cells) for num >= 0, den > 0: from num * inv_den unless
// that product is within 1e-9 of a whole number (a rounding of 1e-15 could then change the
// whole part).
inline int cellIndex(double num, double den, double inv_den, int cells) {
  const double q = num * inv_den * cells;
  const int k = static_cast<int>(q);
  const double frac = q - k;
  if (frac > 1e-9 && frac < 1 - 1e-9) return k;
  return static_cast<int>(num / den * cells);
}

template <Shade kShade, NormalKind kNormal>
void SampleLoop::row(const Facet& f, const FacetPlane& p, const SampleRow& r) const {
  int jit_i = r.jit_i;
  for (int I = r.from; I <= r.to; ++I, jit_i = jit_i + 1 == kJitterTile ? 0 : jit_i + 1) {
    double y = r.y_row, u = r.u_row0 + (I - r.lo) * inv_s;
    if (r.jit) {
      const cv::Vec2f& o = r.jit[jit_i];
      y += o[1] * inv_sfy;
      u += o[0] * inv_s;
    }
    const double x = (u - skew * y) / fx;
    const double d = f.n.x() * x + f.n.y() * y + f.n.z();
    if (std::abs(d) < 1e-12) continue;
    const double t = p.no / d;
    if (t < near || t >= r.dep[I]) continue;
    const double a = t * (f.ex.x() * x + f.ex.y() * y + f.ex.z()) - p.exo,
                 b = t * (f.ey.x() * x + f.ey.y() * y + f.ey.z()) - p.eyo;
    if ((I < r.in_lo || I > r.in_hi) && !insideFacet(f, a, b)) continue;
    // Shading normal.
    Vector3d n = f.n;
    if constexpr (kNormal == NormalKind::Cylinder) {
      n = (f.cyl_r * f.n + b * f.ey) / std::sqrt(f.cyl_r * f.cyl_r + b * b);
    } else if constexpr (kNormal == NormalKind::Torus) {
      const Vector3d q = t * Vector3d(x, y, 1) - f.axis_o;
      const Vector3d qp = q - q.dot(f.axis_d) * f.axis_d;
      n = (q - f.torus_R * qp.normalized()).normalized();
    }
    // n.dot(view) has the sign of -n.(x, y, 1) but where rounding may decide it: view
    // only then and for the highlight.
    const double nw = n.x() * x + n.y() * y + n.z();
    const bool facing =
        nw < -1e-9 * (std::abs(n.x() * x) + std::abs(n.y() * y) + std::abs(n.z()));
    const bool specular = f.specular > 0;
    Vector3d view = Vector3d::Zero();
    if (!facing || specular) {
      view = Vector3d(-x, -y, -1) / std::sqrt(x * x + y * y + 1);
      if (n.dot(view) < 0) n -= 2 * n.dot(view) * view;  // silhouette: keep it visible
    }
    double albedo = f.albedo;
    int owner = -1;
    if constexpr (kShade == Shade::Marker) {
      const double qa = std::abs(a), qb = std::abs(b);
      if (qa <= f.half_L && qb <= f.half_L) {
        const int cells = f.bits->rows;
        const int col = std::clamp(cellIndex(a + f.half_L, 2 * f.half_L, p.cell_scale, cells), 0, cells - 1);
        const int row = std::clamp(cellIndex(f.half_L - b, 2 * f.half_L, p.cell_scale, cells), 0, cells - 1);
        albedo = f.bits->at<std::uint8_t>(row, col) ? kWhite : kBlack;
        owner = f.marker;
      } else if (qa <= f.half_q && qb <= f.half_q) {
        albedo = kWhite;
      }
    } else if constexpr (kShade == Shade::Fabric) {
      if (a >= f.fabric_lo && a <= f.fabric_hi) albedo = f.fabric_albedo * weave(a, b + f.tex_y0);
    }
    const bool flat_lit = kNormal == NormalKind::Flat && facing;  // n is f.n
    double value = albedo * (flat_lit ? p.lit : ambient + diffuse * std::max(0.0, n.dot(L)));
    if (specular) {
      const double nh = n.dot((L + view).normalized());
      if (nh > 0) value += f.specular * highlight(nh, f.shininess);
    }
    r.rad[I] = static_cast<float>(value);
    r.dep[I] = static_cast<float>(t);
    r.own[I] = owner;
  }
}

SampleLoop::RowFn SampleLoop::rowFn(const Facet& f) {
  using N = NormalKind;
  const auto pick = [&](auto shade) -> RowFn {
    constexpr Shade S = decltype(shade)::value;
    switch (f.normal_kind) {
      case N::Cylinder: return &SampleLoop::row<S, N::Cylinder>;
      case N::Torus: return &SampleLoop::row<S, N::Torus>;
      default: return &SampleLoop::row<S, N::Flat>;
    }
  };
  switch (f.shade) {
    case Shade::Marker: return pick(std::integral_constant<Shade, Shade::Marker>{});
    case Shade::Fabric: return pick(std::integral_constant<Shade, Shade::Fabric>{});
    case Shade::Metal: return pick(std::integral_constant<Shade, Shade::Metal>{});
    default: return pick(std::integral_constant<Shade, Shade::Plain>{});
  }
}

}  // namespace

Frame Renderer::render(const Scene& scene, const geom::Pose& T_r_c, std::uint64_t seed) const {
  Cache& c = *cache_;
  const int s = c.s;
  const Eigen::Matrix3d& K = camera_.K;
  Frame frame;
  frame.T_r_c = T_r_c;
  const geom::Pose T_c_r = T_r_c.inverse();

  if (c.background.empty() || !(c.bg_params == scene.background)) {
    c.background = makeBackground(scene.background, c.W, c.H, s, scene.background.pattern_seed);
    c.bg_params = scene.background;
    c.drawn_lo.clear();
  }
  if (!c.jitter.empty()) {
    // The tile from another place in every render: a static scene's quantisation error
    // changes from frame to frame and averages out over frames.
    std::mt19937_64 g(seed * 0xd1342543de82ef95ull + 0x2545f4914f6cdd1dull);
    c.jitter_i0 = static_cast<int>(g() % kJitterTile);
    c.jitter_j0 = static_cast<int>(g() % kJitterTile);
  }

  // The static layer: which items are drawn from it, and whether it is drawn anew (then
  // with this render's samples).
  const std::size_t n_items = scene.adaptors.size() + scene.mandrels.size() + scene.drivers.size();
  std::vector<char> layered(n_items, 0);
  bool redraw_base = c.drawn_lo.empty(), draw_layer = false;
  if (options_.static_layer) {
    const double tol = options_.still_tolerance;
    const bool same_view = c.have_prev && sameLayout(scene, c.prev_scene) && nearPose(T_r_c, c.prev_T_r_c, tol);
    if (!same_view || c.still.size() != n_items) c.still.assign(n_items, 0);
    else
      for (std::size_t i = 0; i < n_items; ++i) c.still[i] = drawnAlike(scene, c.prev_scene, i, tol) ? c.still[i] + 1 : 0;
    std::vector<char> want(n_items, 0);
    bool any_want = false;
    for (std::size_t i = 0; i < n_items; ++i) {
      want[i] = c.still[i] + 1 >= options_.still_renders;
      any_want = any_want || want[i];
    }
    // The layer stands while its items and the camera are where it drew them and no other
    // item has come to rest (the same layout: c.layered has an entry per item).
    bool keep = c.layer_on && sameLayout(scene, c.layer_scene) && nearPose(T_r_c, c.layer_T_r_c, tol);
    for (std::size_t i = 0; keep && i < n_items; ++i)
      if (c.layered[i] ? !drawnAlike(scene, c.layer_scene, i, tol) : want[i]) keep = false;
    if (!keep && (c.layer_on || any_want)) {
      c.layer_on = any_want;
      c.layered = want;
      if (c.layer_on) {
        c.layer_scene = scene;
        c.layer_T_r_c = T_r_c;
        draw_layer = true;
      }
      redraw_base = true;
    }
    if (c.layer_on) layered = c.layered;
    c.prev_scene = scene;
    c.prev_T_r_c = T_r_c;
    c.have_prev = true;
  }

  // Ground truth, and the facets of the items drawn in this render (every item's when the
  // layer is drawn anew).
  const auto drawn = [&](std::size_t i) { return draw_layer || !layered[i]; };
  std::vector<Facet> facets;
  facets.reserve(1024);
  Builder builder{T_c_r, facets};
  std::vector<std::size_t> item_end;  // item i's facets: [item_end[i - 1], item_end[i])
  std::vector<std::vector<cv::Mat>> bits(scene.adaptors.size());
  std::vector<double> marker_length;  // m, of frame.markers[i]
  for (std::size_t k = 0; k < scene.adaptors.size(); ++k) {
    const PrismAdaptorItem& item = scene.adaptors[k];
    if (static_cast<int>(item.body.markers.size()) != item.faces)
      throw std::invalid_argument("renderer: adaptor " + item.body.name +
                                  ": one marker per face needed");
    const geom::Pose T_c_a = T_c_r * item.T_r_a;
    frame.bodies.push_back({item.body.name, T_c_a});
    for (const vision::BodyMarker& mk : item.body.markers) {
      auto key = std::make_pair(item.body.dictionary, mk.id);
      auto it = c.bits.find(key);
      if (it == c.bits.end()) it = c.bits.emplace(key, markerBits(key.first, key.second)).first;
      bits[k].push_back(it->second);
    }
    const int first = static_cast<int>(frame.markers.size());
    for (const vision::BodyMarker& mk : item.body.markers) {
      MarkerTruth t;
      t.body = item.body.name;
      t.id = mk.id;
      t.T_c_marker = T_c_a * mk.T_b_mk;
      const auto corners = mk.corners();
      for (int i = 0; i < 4; ++i) t.corners[i] = camera_.project(T_c_a * corners[i]);
      t.facing = t.T_c_marker.linear().col(2).dot(-t.T_c_marker.translation()) > 0;
      frame.markers.push_back(t);
      marker_length.push_back(mk.length);
    }
    if (drawn(k)) builder.adaptor(item, bits[k], first);
    item_end.push_back(facets.size());
  }
  for (std::size_t k = 0; k < scene.mandrels.size(); ++k) {
    frame.bodies.push_back({"mandrel" + std::to_string(k), T_c_r * scene.mandrels[k].T_r_m});
    if (drawn(scene.adaptors.size() + k)) builder.mandrel(scene.mandrels[k]);
    item_end.push_back(facets.size());
  }
  for (const DriverItem& d : scene.drivers) {
    DriverTruth t;
    t.name = d.name;
    t.T_c_d = T_c_r * d.T_r_d;
    if (d.needle) {
      t.has_needle = true;
      t.T_d_n = d.needle->T_d_n;
      const geom::Pose T_c_n = t.T_c_d * t.T_d_n;
      for (const Vector3d& p : d.needle->model.arcPoints(options_.needle_truth_points))
        t.needle_points.push_back(camera_.project(T_c_n * p));
    }
    if (drawn(item_end.size())) builder.driver(d);
    frame.drivers.push_back(t);
    item_end.push_back(facets.size());
  }

  // Rasterisation.
  const double fx = K(0, 0), fy = K(1, 1), skew = K(0, 1), cx = K(0, 2), cy = K(1, 2);
  const double near = options_.near;
  const SampleLoop loop{fx, skew, near, 1.0 / s, 1.0 / (s * fy),
                        scene.lighting.towards_light_c.normalized(), scene.lighting.ambient,
                        scene.lighting.diffuse};
  std::vector<Vector2d> poly;
  // One facet into the canvas buffers; `track`: the rows' drawn columns are recorded.
  const auto drawFacet = [&](const Facet& f, cv::Mat& radiance, cv::Mat& depth, cv::Mat& owner, bool track) {
    const double no = f.n.dot(f.o);
    if (f.cull && no >= 0) return;  // facing away
    double imin = 1e18, imax = -1e18, jmin = 1e18, jmax = -1e18;
    bool behind = false;
    poly.clear();
    for (const Vector3d& p : f.pts) {
      if (p.z() < near) {
        behind = true;
        break;
      }
      const double x = p.x() / p.z(), y = p.y() / p.z();
      const double I = c.uToCanvas(fx * x + skew * y + cx), J = c.vToCanvas(fy * y + cy);
      poly.emplace_back(I, J);
      imin = std::min(imin, I);
      imax = std::max(imax, I);
      jmin = std::min(jmin, J);
      jmax = std::max(jmax, J);
    }
    if (behind) return;
    // The facet projects to a convex polygon: per row of samples only the columns within
    // its extent over the row's band [J - 0.5, J + 0.5] (+1 sample) are stepped over, and
    // of them only those a sample may hit (by a margin of half a sample for the jitter and
    // 1e-3 sample for rounding) tested. Its left edge is a convex and its right edge a
    // concave function of the row, so the columns between the larger of the left ends and
    // the smaller of the right ends at the band's two sides lie inside for any sample
    // offset within the band: [in_lo, in_hi] (by the same margin) skip the point-in-facet
    // test.
    const double margin = (c.jitter.empty() ? 0.0 : 0.5) + 1e-3;
    const auto rowSpan = [&](int J, SampleRow& r) {
      const double y0 = J - 0.5, y1 = J + 0.5;
      double xl = 1e18, xr = -1e18;
      double cl[2] = {1e18, 1e18}, cr[2] = {-1e18, -1e18};  // the polygon's extent at y0, y1
      const std::size_t n = poly.size();
      for (std::size_t k = 0; k < n; ++k) {
        const Vector2d& a = poly[k];
        const Vector2d& b = poly[(k + 1) % n];
        if (a.y() >= y0 && a.y() <= y1) xl = std::min(xl, a.x()), xr = std::max(xr, a.x());
        for (int e = 0; e < 2; ++e) {
          const double yy = e == 0 ? y0 : y1;
          if ((a.y() - yy) * (b.y() - yy) > 0 || a.y() == b.y()) continue;
          const double x = a.x() + (b.x() - a.x()) * (yy - a.y()) / (b.y() - a.y());
          xl = std::min(xl, x), xr = std::max(xr, x);
          cl[e] = std::min(cl[e], x), cr[e] = std::max(cr[e], x);
        }
      }
      r.lo = std::max(r.lo, static_cast<int>(std::floor(xl)) - 1);
      r.hi = std::min(r.hi, static_cast<int>(std::ceil(xr)) + 1);
      r.from = static_cast<int>(std::max(static_cast<double>(r.lo), std::ceil(xl - margin)));
      r.to = static_cast<int>(std::min(static_cast<double>(r.hi), std::floor(xr + margin)));
      r.in_lo = 1, r.in_hi = 0;
      if (cl[0] <= cr[0] && cl[1] <= cr[1]) {  // the polygon spans the whole band
        r.in_lo = static_cast<int>(std::ceil(std::max(cl[0], cl[1]) + margin));
        r.in_hi = static_cast<int>(std::floor(std::min(cr[0], cr[1]) - margin));
      }
    };
    const int i0 = std::max(0, static_cast<int>(std::floor(imin))),
              i1 = std::min(c.W - 1, static_cast<int>(std::ceil(imax))),
              j0 = std::max(0, static_cast<int>(std::floor(jmin))),
              j1 = std::min(c.H - 1, static_cast<int>(std::ceil(jmax)));
    if (i0 > i1 || j0 > j1) return;
    const FacetPlane plane(f, no, loop);
    const SampleLoop::RowFn drawRow = SampleLoop::rowFn(f);
    for (int J = j0; J <= j1; ++J) {
      SampleRow r;
      r.lo = i0, r.hi = i1;
      rowSpan(J, r);
      if (r.lo > r.hi) continue;
      if (track) {
        c.drawn_lo[J] = std::min(c.drawn_lo[J], r.lo);
        c.drawn_hi[J] = std::max(c.drawn_hi[J], r.hi);
      }
      r.y_row = (c.canvasToV(J) - cy) / fy;
      r.u_row0 = c.canvasToU(r.lo) - cx;
      r.rad = radiance.ptr<float>(J);
      r.dep = depth.ptr<float>(J);
      r.own = owner.ptr<int>(J);
      if (!c.jitter.empty()) {
        r.jit = c.jitter.ptr<cv::Vec2f>((J + c.jitter_j0) % kJitterTile);
        r.jit_i = (r.from + c.jitter_i0) % kJitterTile;
      }
      (loop.*drawRow)(f, plane, r);
    }
  };

  // The layer drawn anew: the background with its items.
  const auto facetsOf = [&](std::size_t i) {
    return std::make_pair(i == 0 ? std::size_t{0} : item_end[i - 1], item_end[i]);
  };
  if (draw_layer) {
    c.background.copyTo(c.layer_radiance);
    c.layer_depth.create(c.H, c.W, CV_32F);
    c.layer_depth.setTo(std::numeric_limits<float>::infinity());
    c.layer_owner.create(c.H, c.W, CV_32S);
    c.layer_owner.setTo(-1);
    for (std::size_t i = 0; i < n_items; ++i) {
      if (!layered[i]) continue;
      const auto [first, last] = facetsOf(i);
      for (std::size_t fi = first; fi < last; ++fi)
        drawFacet(facets[fi], c.layer_radiance, c.layer_depth, c.layer_owner, false);
    }
  }
  // The base under this render's items: the layer (or the background), copied whole or
  // over what the last render drew.
  const cv::Mat& base = c.layer_on ? c.layer_radiance : c.background;
  if (redraw_base) {
    base.copyTo(c.radiance);
    if (c.layer_on) {
      c.layer_depth.copyTo(c.depth);
      c.layer_owner.copyTo(c.owner);
    } else {
      c.depth.setTo(std::numeric_limits<float>::infinity());
      c.owner.setTo(-1);
    }
  } else {
    for (int J = 0; J < c.H; ++J) {
      const int lo = c.drawn_lo[J], n = c.drawn_hi[J] - lo + 1;
      if (n <= 0) continue;
      std::copy_n(base.ptr<float>(J) + lo, n, c.radiance.ptr<float>(J) + lo);
      if (c.layer_on) {
        std::copy_n(c.layer_depth.ptr<float>(J) + lo, n, c.depth.ptr<float>(J) + lo);
        std::copy_n(c.layer_owner.ptr<int>(J) + lo, n, c.owner.ptr<int>(J) + lo);
      } else {
        std::fill_n(c.depth.ptr<float>(J) + lo, n, std::numeric_limits<float>::infinity());
        std::fill_n(c.owner.ptr<int>(J) + lo, n, -1);
      }
    }
  }
  c.drawn_lo.assign(c.H, c.W);
  c.drawn_hi.assign(c.H, -1);
  for (std::size_t i = 0; i < n_items; ++i) {
    if (layered[i]) continue;
    const auto [first, last] = facetsOf(i);
    for (std::size_t fi = first; fi < last; ++fi) drawFacet(facets[fi], c.radiance, c.depth, c.owner, true);
  }

  // Marker visibility: visible samples over the projected area (pinhole canvas).
  for (std::size_t mi = 0; mi < frame.markers.size(); ++mi) {
    MarkerTruth& t = frame.markers[mi];
    const int marker = static_cast<int>(mi);
    if (!t.facing) continue;
    std::array<Vector2d, 4> q;
    bool behind = false;
    const auto corners = vision::markerCorners(marker_length[mi]);
    for (int i = 0; i < 4; ++i) {
      const Vector3d p = t.T_c_marker * corners[i];
      if (p.z() < near) behind = true;
      const double x = p.x() / p.z(), y = p.y() / p.z();
      q[i] = {c.uToCanvas(fx * x + skew * y + cx), c.vToCanvas(fy * y + cy)};
    }
    if (behind) continue;
    double area = 0, imin = 1e18, imax = -1e18, jmin = 1e18, jmax = -1e18;
    for (int i = 0; i < 4; ++i) {
      const Vector2d& a = q[i];
      const Vector2d& b = q[(i + 1) % 4];
      area += a.x() * b.y() - b.x() * a.y();
      imin = std::min(imin, a.x());
      imax = std::max(imax, a.x());
      jmin = std::min(jmin, a.y());
      jmax = std::max(jmax, a.y());
    }
    area = 0.5 * std::abs(area);
    const int i0 = std::max(0, static_cast<int>(std::floor(imin))),
              i1 = std::min(c.W - 1, static_cast<int>(std::ceil(imax))),
              j0 = std::max(0, static_cast<int>(std::floor(jmin))),
              j1 = std::min(c.H - 1, static_cast<int>(std::ceil(jmax)));
    long visible = 0;
    for (int J = j0; J <= j1; ++J) {
      const int* own = c.owner.ptr<int>(J);
      const std::uint8_t* in = c.distorted ? c.in_image.ptr<std::uint8_t>(J) : nullptr;
      for (int I = i0; I <= i1; ++I)
        if (own[I] == marker && (!in || in[I])) ++visible;
    }
    t.visibility = area > 0 ? std::min(1.0, visible / area) : 0;
  }

  // Lens distortion, area averaging, blur (into the cache's buffers); then illumination,
  // noise and quantisation in one pass.
  const int w = camera_.width, h = camera_.height;
  if (c.distorted) cv::remap(c.radiance, c.resampled, c.map_x, c.map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  const cv::Mat& sub = c.distorted ? c.resampled : c.radiance;
  // At the output size: c.image, or the canvas itself (no supersampling, no blur).
  const cv::Mat* out_size = &sub;
  if (s > 1) {
    cv::resize(sub, c.image, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    out_size = &c.image;
  }
  const NoiseModel& nm = options_.noise;
  if (nm.blur_sigma > 0) {
    cv::GaussianBlur(*out_size, c.image, cv::Size(0, 0), nm.blur_sigma, nm.blur_sigma, cv::BORDER_REPLICATE);
    out_size = &c.image;
  }
  frame.image.create(h, w, CV_8U);
  const auto offset = static_cast<float>(nm.offset), sigma = static_cast<float>(nm.sigma);
  NormalStream noise(seed ^ 0x9e3779b97f4a7c15ull);
  for (int v = 0; v < h; ++v) {
    const float* in = out_size->ptr<float>(v);
    const float* gain = c.illumination.ptr<float>(v);
    std::uint8_t* out = frame.image.ptr<std::uint8_t>(v);
    if (sigma > 0) {
      int u = 0;
      for (float z[4]; u + 4 <= w; u += 4) {
        noise.next4(z);
        for (int k = 0; k < 4; ++k)
          out[u + k] = cv::saturate_cast<std::uint8_t>(in[u + k] * gain[u + k] + offset + sigma * z[k]);
      }
      for (; u < w; ++u) out[u] = cv::saturate_cast<std::uint8_t>(in[u] * gain[u] + offset + sigma * noise.next());
    } else
      for (int u = 0; u < w; ++u) out[u] = cv::saturate_cast<std::uint8_t>(in[u] * gain[u] + offset);
  }
  return frame;
}

StereoRenderer::StereoRenderer(const vision::StereoCamera& stereo, RenderOptions options)
    : left_(stereo.left, options), right_(stereo.right, options), T_l_r_(stereo.T_l_r) {}

StereoFrame StereoRenderer::render(const Scene& scene, const geom::Pose& T_r_l,
                                   std::uint64_t seed) const {
  // The two cameras' renderers share nothing but the scene: the right image on a thread of
  // its own.
  std::future<Frame> right = std::async(std::launch::async, [&] {
    return right_.render(scene, T_r_l * T_l_r_, seed * 6364136223846793005ull + 1442695040888963407ull);
  });
  Frame left = left_.render(scene, T_r_l, seed);
  return {std::move(left), right.get()};
}

}  // namespace stentsew::sim
