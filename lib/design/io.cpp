#include "design/io.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <ostream>
#include <set>
#include <stdexcept>

#include "geom/error.hpp"
#include "geom/yaml_io.hpp"

namespace stentsew::design {

using geom::YamlView;

namespace {

constexpr const char* kRingKeys[] = {"peaks",        "amplitude",    "phase",
                                     "wire_diameter", "groove_depth", "groove_width"};

// Key path -> line (1-based) of the YAML node it was read from, for validate() errors.
using LineMap = std::map<std::string, int>;

void remember(LineMap& lines, const std::string& key, const YamlView& v) {
  const int line = v.node().Mark().line;
  if (line >= 0) lines[key] = line + 1;
}

double readNumber(const YamlView& parent, const std::string& key, LineMap& lines,
                  const std::string& path) {
  const YamlView v = parent[key];
  remember(lines, path, v);
  return v.asDouble();
}

DesignSpec parseRoot(const YAML::Node& root, const std::string& file) {
  LineMap lines;
  const YamlView top(root, file);
  top.requireHeader("design", 1);
  top.allowKeys({"name", "mandrel", "ring_defaults", "rings", "slots", "mesh"});
  DesignSpec spec;
  spec.name = top["name"].asString();
  remember(lines, "name", top["name"]);

  const YamlView m = top["mandrel"];
  m.allowKeys({"length", "wall", "profile"});
  spec.mandrel.length = readNumber(m, "length", lines, "mandrel.length");
  spec.mandrel.wall = readNumber(m, "wall", lines, "mandrel.wall");
  const YamlView prof = m["profile"];
  remember(lines, "mandrel.profile", prof);
  for (std::size_t i = 0; i < prof.size(); ++i) {
    const YamlView p = prof.at(i);
    p.allowKeys({"z", "diameter"});
    const std::string key = "mandrel.profile[" + std::to_string(i) + "]";
    ProfilePoint pp;
    pp.z = readNumber(p, "z", lines, key + ".z");
    pp.diameter = readNumber(p, "diameter", lines, key + ".diameter");
    spec.mandrel.profile.push_back(pp);
  }

  // Ring defaults: built-in, then ring_defaults, then each ring.
  RingSpec defaults;
  std::map<std::string, YamlView> default_nodes;
  if (top.has("ring_defaults")) {
    const YamlView d = top["ring_defaults"];
    d.allowKeys({"peaks", "amplitude", "phase", "wire_diameter", "groove_depth", "groove_width"});
    for (const char* k : kRingKeys)
      if (d.has(k)) default_nodes.emplace(k, d[k]);
  }
  const YamlView rings = top["rings"];
  remember(lines, "rings", rings);
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const YamlView r = rings.at(i);
    r.allowKeys({"z", "peaks", "amplitude", "phase", "wire_diameter", "groove_depth",
                 "groove_width"});
    const std::string base = "rings[" + std::to_string(i) + "].";
    RingSpec ring = defaults;
    ring.z = readNumber(r, "z", lines, base + "z");
    for (const char* k : kRingKeys) {
      const std::string key = base + k;
      std::optional<YamlView> v;
      if (r.has(k)) {
        v = r[k];
      } else if (default_nodes.count(k)) {
        v = default_nodes.at(k);
      } else if (std::strcmp(k, "peaks") == 0 || std::strcmp(k, "amplitude") == 0) {
        r.fail("missing required key '" + key + "' (and no ring_defaults." + k + ")");
      } else {
        continue;
      }
      remember(lines, key, *v);
      if (std::strcmp(k, "peaks") == 0) {
        ring.peaks = v->asInt(INT_MIN / 2, INT_MAX / 2);
      } else {
        const double x = v->asDouble();
        if (std::strcmp(k, "amplitude") == 0) ring.amplitude = x;
        if (std::strcmp(k, "phase") == 0) ring.phase = x;
        if (std::strcmp(k, "wire_diameter") == 0) ring.wire_diameter = x;
        if (std::strcmp(k, "groove_depth") == 0) ring.groove_depth = x;
        if (std::strcmp(k, "groove_width") == 0) ring.groove_width = x;
      }
    }
    spec.rings.push_back(ring);
  }

  if (top.has("slots")) {
    const YamlView s = top["slots"];
    s.allowKeys({"size", "at"});
    if (s.has("size")) {
      const Eigen::VectorXd size = s["size"].asVector(2);
      remember(lines, "slots.size", s["size"]);
      spec.slots.length = size[0];
      spec.slots.width = size[1];
    }
    if (s.has("at")) {
      const YamlView at = s["at"];
      remember(lines, "slots.at", at);
      spec.slots.at_peaks = spec.slots.at_mids = false;
      for (std::size_t i = 0; i < at.size(); ++i) {
        const std::string w = at.at(i).asString();
        if (w == "peak") {
          spec.slots.at_peaks = true;
        } else if (w == "mid") {
          spec.slots.at_mids = true;
        } else {
          at.at(i).fail("unknown slot position '" + w + "' (allowed: peak, mid)");
        }
      }
    }
  }
  if (top.has("mesh")) {
    const YamlView me = top["mesh"];
    me.allowKeys({"resolution"});
    if (me.has("resolution"))
      spec.mesh.resolution = readNumber(me, "resolution", lines, "mesh.resolution");
  }

  try {
    validate(spec, file);
  } catch (const InputError& e) {
    // Attach the line of the offending key (or of its nearest parent we know).
    std::string key = e.where();
    while (!key.empty() && !lines.count(key)) {
      const auto cut = key.find_last_of(".[");
      key = cut == std::string::npos ? "" : key.substr(0, cut);
    }
    if (key.empty()) throw;
    throw InputError(file, e.where() + " (line " + std::to_string(lines.at(key)) + ")",
                     e.problem());
  }
  return spec;
}

// Little-endian binary output of floats and integers.
void putU32(std::string& buf, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) buf.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void putF32(std::string& buf, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  putU32(buf, u);
}
// Shortest decimal text that reads back as the same float.
void putText(std::string& buf, float f) {
  char tmp[32];
  const auto res = std::to_chars(tmp, tmp + sizeof tmp, f);
  buf.append(tmp, res.ptr);
}

void flushIfLarge(std::ostream& out, std::string& buf, bool force = false) {
  if (buf.size() > (1u << 20) || force) {
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    buf.clear();
  }
}

const char* kindName(TruthSlot::Kind k) { return k == TruthSlot::Peak ? "peak" : "mid"; }

using geom::emitVector;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

DesignSpec readDesignSpec(const std::string& path) {
  return parseRoot(geom::loadYamlFile(path), path);
}

DesignSpec parseDesignSpec(const std::string& yaml_text, const std::string& file) {
  const YAML::Node n = geom::parseYamlText(yaml_text, file);
  return parseRoot(n, file);
}

std::optional<MeshFormat> meshFormatFromName(const std::string& name) {
  const std::string n = lower(name);
  if (n == "stl" || n == "stlb" || n == "stl-binary") return MeshFormat::StlBinary;
  if (n == "stl-ascii" || n == "stla") return MeshFormat::StlAscii;
  if (n == "obj") return MeshFormat::Obj;
  if (n == "ply") return MeshFormat::Ply;
  return std::nullopt;
}

std::optional<MeshFormat> meshFormatForPath(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of("/\\");
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return std::nullopt;
  const std::string ext = lower(path.substr(dot + 1));
  if (ext == "stl") return MeshFormat::StlBinary;
  if (ext == "obj") return MeshFormat::Obj;
  if (ext == "ply") return MeshFormat::Ply;
  return std::nullopt;
}

// Hand-written rather than Assimp::Exporter::ExportToBlob. Measured with assimp 5.2 on a
// 1M-triangle scene: its OBJ and PLY headers embed the library version ("assimp v5.2.0"),
// its OBJ references a separate "$blobfile.mtl" blob, and its ASCII STL took 7.6 s (this
// writer: 2.6 s; binary STL 0.5 s, PLY 0.1 s). Besides, the mesh would first have to be
// copied into an aiScene. The formats are simple; here the bytes depend only on the mesh
// and the scale. Round trips through Assimp::Importer: tests/design/io_test.cpp.
void writeMesh(std::ostream& out, const geom::TriangleMesh& mesh_m, MeshFormat format,
               double scale) {
  if (!(scale > 0) || !std::isfinite(scale))
    throw std::invalid_argument("writeMesh: scale must be positive");
  const std::size_t nv = mesh_m.vertices.size();
  for (const auto& f : mesh_m.faces)
    for (int i : f)
      if (i < 0 || static_cast<std::size_t>(i) >= nv)
        throw std::invalid_argument("writeMesh: face index out of range");
  std::vector<std::array<float, 3>> v(nv);
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) v[i][k] = static_cast<float>(mesh_m.vertices[i][k] * scale);
  auto normal = [&](std::size_t f) {
    const Eigen::Vector3d n = mesh_m.faceNormal(f);
    return std::array<float, 3>{static_cast<float>(n.x()), static_cast<float>(n.y()),
                                static_cast<float>(n.z())};
  };
  std::string buf;
  buf.reserve(1u << 21);
  switch (format) {
    case MeshFormat::StlBinary: {
      std::string header = "stentsew mandrel mesh, binary STL";
      header.resize(80, ' ');
      buf += header;
      putU32(buf, static_cast<std::uint32_t>(mesh_m.faces.size()));
      for (std::size_t f = 0; f < mesh_m.faces.size(); ++f) {
        for (float x : normal(f)) putF32(buf, x);
        for (int i : mesh_m.faces[f])
          for (float x : v[i]) putF32(buf, x);
        buf.push_back('\0');
        buf.push_back('\0');
        flushIfLarge(out, buf);
      }
      break;
    }
    case MeshFormat::StlAscii: {
      buf += "solid stentsew\n";
      for (std::size_t f = 0; f < mesh_m.faces.size(); ++f) {
        buf += "facet normal";
        for (float x : normal(f)) {
          buf.push_back(' ');
          putText(buf, x);
        }
        buf += "\n  outer loop\n";
        for (int i : mesh_m.faces[f]) {
          buf += "    vertex";
          for (float x : v[i]) {
            buf.push_back(' ');
            putText(buf, x);
          }
          buf.push_back('\n');
        }
        buf += "  endloop\nendfacet\n";
        flushIfLarge(out, buf);
      }
      buf += "endsolid stentsew\n";
      break;
    }
    case MeshFormat::Obj: {
      buf += "# stentsew mandrel mesh\n";
      for (const auto& p : v) {
        buf.push_back('v');
        for (float x : p) {
          buf.push_back(' ');
          putText(buf, x);
        }
        buf.push_back('\n');
        flushIfLarge(out, buf);
      }
      for (const auto& f : mesh_m.faces) {
        buf.push_back('f');
        for (int i : f) {
          buf.push_back(' ');
          buf += std::to_string(i + 1);
        }
        buf.push_back('\n');
        flushIfLarge(out, buf);
      }
      break;
    }
    case MeshFormat::Ply: {
      buf += "ply\nformat binary_little_endian 1.0\ncomment stentsew mandrel mesh\n";
      buf += "element vertex " + std::to_string(nv) + "\n";
      buf += "property float x\nproperty float y\nproperty float z\n";
      buf += "element face " + std::to_string(mesh_m.faces.size()) + "\n";
      buf += "property list uchar int vertex_indices\nend_header\n";
      for (const auto& p : v) {
        for (float x : p) putF32(buf, x);
        flushIfLarge(out, buf);
      }
      for (const auto& f : mesh_m.faces) {
        buf.push_back('\3');
        for (int i : f) putU32(buf, static_cast<std::uint32_t>(i));
        flushIfLarge(out, buf);
      }
      break;
    }
  }
  flushIfLarge(out, buf, true);
}

void writeTruth(std::ostream& os, const DesignTruth& t, const TruthSource& src) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  geom::emitHeader(out, "truth", 1);
  out << YAML::Key << "name" << YAML::Value << t.name;
  out << YAML::Key << "units" << YAML::Value << "m";
  if (!src.design_file.empty() || !src.mesh_file.empty() || !src.mesh_units.empty()) {
    out << YAML::Key << "source" << YAML::Value << YAML::BeginMap;
    if (!src.design_file.empty()) out << YAML::Key << "design" << YAML::Value << src.design_file;
    if (!src.mesh_file.empty()) out << YAML::Key << "mesh" << YAML::Value << src.mesh_file;
    if (!src.mesh_units.empty()) out << YAML::Key << "mesh_units" << YAML::Value << src.mesh_units;
    out << YAML::EndMap;
  }
  out << YAML::Key << "mandrel" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "frame" << YAML::Value << "m";
  out << YAML::Key << "axis" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "origin" << YAML::Value;
  emitVector(out, Eigen::Vector3d::Zero());
  out << YAML::Key << "direction" << YAML::Value;
  emitVector(out, Eigen::Vector3d::UnitZ());
  out << YAML::EndMap;
  out << YAML::Key << "theta_zero" << YAML::Value;
  emitVector(out, Eigen::Vector3d::UnitX());
  out << YAML::Key << "length" << YAML::Value << t.mandrel.length;
  out << YAML::Key << "wall" << YAML::Value << t.mandrel.wall;
  out << YAML::Key << "profile" << YAML::Value << YAML::BeginSeq;
  for (const ProfilePoint& p : t.mandrel.profile)
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "z" << YAML::Value << p.z << YAML::Key
        << "diameter" << YAML::Value << p.diameter << YAML::EndMap;
  out << YAML::EndSeq << YAML::EndMap;

  out << YAML::Key << "slots" << YAML::Value << YAML::BeginSeq;
  for (const TruthSlot& s : t.slots) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << s.id;
    out << YAML::Key << "ring" << YAML::Value << s.ring;
    out << YAML::Key << "kind" << YAML::Value << kindName(s.kind);
    out << YAML::Key << "T_m_s" << YAML::Value;
    geom::emitPose(out, s.T_m_s);
    out << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << s.size[0]
        << s.size[1] << YAML::EndSeq;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "sequence" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int id : t.sequence) out << id;
  out << YAML::EndSeq;

  out << YAML::Key << "rings" << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < t.rings.size(); ++i) {
    const RingSpec& r = t.rings[i].spec;
    out << YAML::BeginMap;
    out << YAML::Key << "index" << YAML::Value << static_cast<int>(i);
    out << YAML::Key << "z" << YAML::Value << r.z;
    out << YAML::Key << "peaks" << YAML::Value << r.peaks;
    out << YAML::Key << "amplitude" << YAML::Value << r.amplitude;
    out << YAML::Key << "phase" << YAML::Value << r.phase;
    out << YAML::Key << "wire_diameter" << YAML::Value << r.wire_diameter;
    out << YAML::Key << "groove_depth" << YAML::Value << r.groove_depth;
    out << YAML::Key << "groove_width" << YAML::Value << r.groove_width;
    out << YAML::Key << "wire_m" << YAML::Value << YAML::BeginSeq;
    for (const Eigen::Vector3d& p : t.rings[i].wire_m) emitVector(out, p);
    out << YAML::EndSeq << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  os << out.c_str() << '\n';
}

DesignTruth readTruth(const std::string& path, TruthSource* source) {
  const YamlView top(geom::loadYamlFile(path), path);
  top.requireHeader("truth", 1);
  top.allowKeys({"name", "units", "source", "mandrel", "slots", "sequence", "rings"});
  DesignTruth t;
  t.name = top["name"].asString();
  if (top["units"].asString() != "m") top["units"].fail("expected 'm'");
  if (top.has("source")) {
    const YamlView s = top["source"];
    s.allowKeys({"design", "mesh", "mesh_units"});
    if (source) {
      source->design_file = s.get("design", std::string());
      source->mesh_file = s.get("mesh", std::string());
      source->mesh_units = s.get("mesh_units", std::string());
    }
  } else if (source) {
    *source = TruthSource{};
  }
  const YamlView m = top["mandrel"];
  m.allowKeys({"frame", "axis", "theta_zero", "length", "wall", "profile"});
  if (m["frame"].asString() != "m") m["frame"].fail("expected 'm'");
  const YamlView axis = m["axis"];
  axis.allowKeys({"origin", "direction"});
  if (!axis["origin"].asVector(3).isZero(0) || axis["direction"].asVector(3) != Eigen::Vector3d::UnitZ())
    axis.fail("expected origin [0, 0, 0] and direction [0, 0, 1] (the mandrel frame's z axis)");
  if (m["theta_zero"].asVector(3) != Eigen::Vector3d::UnitX())
    m["theta_zero"].fail("expected [1, 0, 0]");
  t.mandrel.length = m["length"].asDouble(0, 1e9);
  t.mandrel.wall = m["wall"].asDouble(0, 1e9);
  const YamlView prof = m["profile"];
  for (std::size_t i = 0; i < prof.size(); ++i) {
    const YamlView p = prof.at(i);
    p.allowKeys({"z", "diameter"});
    t.mandrel.profile.push_back({p["z"].asDouble(), p["diameter"].asDouble(0, 1e9)});
  }

  const YamlView rings = top["rings"];
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const YamlView r = rings.at(i);
    r.allowKeys({"index", "z", "peaks", "amplitude", "phase", "wire_diameter", "groove_depth",
                 "groove_width", "wire_m"});
    if (r["index"].asInt(0, INT_MAX) != static_cast<int>(i))
      r["index"].fail("expected " + std::to_string(i) + " (rings are listed in order)");
    TruthRing tr;
    tr.spec.z = r["z"].asDouble();
    tr.spec.peaks = r["peaks"].asInt(2, 64);
    tr.spec.amplitude = r["amplitude"].asDouble(0, 1e9);
    tr.spec.phase = r["phase"].asDouble();
    tr.spec.wire_diameter = r["wire_diameter"].asDouble(0, 1e9);
    tr.spec.groove_depth = r["groove_depth"].asDouble(0, 1e9);
    tr.spec.groove_width = r["groove_width"].asDouble(0, 1e9);
    const YamlView w = r["wire_m"];
    for (std::size_t k = 0; k < w.size(); ++k) tr.wire_m.push_back(w.at(k).asVector(3));
    t.rings.push_back(std::move(tr));
  }

  const YamlView slots = top["slots"];
  std::set<int> ids;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const YamlView s = slots.at(i);
    s.allowKeys({"id", "ring", "kind", "T_m_s", "size"});
    TruthSlot ts;
    ts.id = s["id"].asInt(0, INT_MAX);
    if (!ids.insert(ts.id).second) s["id"].fail("duplicate slot id " + std::to_string(ts.id));
    ts.ring = s["ring"].asInt(0, INT_MAX);
    if (ts.ring >= static_cast<int>(t.rings.size()))
      s["ring"].fail("ring " + std::to_string(ts.ring) + " is not listed under rings");
    const std::string kind = s["kind"].asString();
    if (kind == "peak") {
      ts.kind = TruthSlot::Peak;
    } else if (kind == "mid") {
      ts.kind = TruthSlot::Mid;
    } else {
      s["kind"].fail("expected peak or mid, found '" + kind + "'");
    }
    ts.T_m_s = s["T_m_s"].asPose();
    ts.size = s["size"].asVector(2);
    if (!(ts.size.minCoeff() > 0)) s["size"].fail("slot size must be positive");
    t.slots.push_back(ts);
  }
  const YamlView seq = top["sequence"];
  std::set<int> seen;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const int id = seq.at(i).asInt(0, INT_MAX);
    if (!ids.count(id)) seq.at(i).fail("unknown slot id " + std::to_string(id));
    if (!seen.insert(id).second) seq.at(i).fail("slot id " + std::to_string(id) + " listed twice");
    t.sequence.push_back(id);
  }
  if (seen.size() != ids.size()) seq.fail("sequence must list every slot exactly once");
  return t;
}

}  // namespace stentsew::design
