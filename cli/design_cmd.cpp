// stentsew design SPEC.yaml -o OUT.stl: parametric mandrel -> mesh + ground truth.
#include <chrono>
#include <sstream>

#include "commands.hpp"
#include "design/io.hpp"
#include "design/mandrel.hpp"
#include "geom/error.hpp"

namespace stentsew::cli {

namespace {

Run addDesignCommand(CLI::App& app) {
  struct Args {
    std::string spec, output, format, truth, units = "mm";
    double resolution = 0;
  };
  auto a = std::make_shared<Args>();
  app.add_option("SPEC", a->spec, "Design spec (stentsew: design/1, YAML, SI units)")->required();
  app.add_option("-o,--output", a->output, "Mesh file to write")->required();
  app.add_option("--format", a->format,
                 "stl (binary), stl-ascii, obj or ply; default: from the output's extension")
      ->check(CLI::IsMember({"stl", "stl-ascii", "obj", "ply"}));
  app.add_option("--truth", a->truth, "Ground-truth file to write (default: OUT with .truth.yaml)");
  app.add_option("--resolution", a->resolution,
                 "Target mesh edge length in metres (overrides the spec's mesh.resolution)");
  app.add_option("--units", a->units, "Units of the mesh file: mm (3D printing) or m")
      ->check(CLI::IsMember({"mm", "m"}));
  return [a](const Console& con) {
    const auto t0 = std::chrono::steady_clock::now();
    design::DesignSpec spec = design::readDesignSpec(a->spec);
    if (a->resolution > 0) spec.mesh.resolution = a->resolution;
    design::validateMeshOptions(spec, spec.mesh, a->spec);
    const auto fmt = a->format.empty() ? design::meshFormatForPath(a->output)
                                       : design::meshFormatFromName(a->format);
    if (!fmt) throw UsageError("cannot tell the mesh format of '" + a->output + "': use --format");
    const design::DesignTruth truth = design::designTruth(spec);
    con.progress("design: meshing " + spec.name);
    const geom::TriangleMesh mesh = design::buildMandrelMesh(spec, spec.mesh);
    con.progressDone();

    const std::string truth_path = a->truth.empty() ? replaceExtension(a->output, ".truth.yaml") : a->truth;
    std::ostringstream mesh_bytes(std::ios::binary), truth_text;
    design::writeMesh(mesh_bytes, mesh, *fmt, a->units == "mm" ? 1000.0 : 1.0);
    design::writeTruth(truth_text, truth, {a->spec, a->output, a->units});
    AtomicFiles files;
    files.add(a->output, mesh_bytes.str());
    files.add(truth_path, truth_text.str());
    files.commit();
    con.info("{}: {} slots in {} rings; {} triangles -> {} ({}), truth -> {} ({:.2f} s)\n", spec.name,
             truth.slots.size(), truth.rings.size(), mesh.faces.size(), a->output, a->units, truth_path,
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return 0;
  };
}

const Registration registration{"design", "Parametric mandrel -> mesh (STL/OBJ/PLY, mm) and its ground-truth slot frames", 10, addDesignCommand};

}  // namespace

}  // namespace stentsew::cli
