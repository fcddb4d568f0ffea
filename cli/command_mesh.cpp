// shellsound mesh SHAPE -o mesh.obj: generated surface meshes (gmsh, metres).
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "meshes/generators.h"
#include "meshes/mesh_checks.h"
#include "meshes/mesh_io.h"

namespace shellsound {
namespace {

struct MeshArgs {
  std::string shape, output, algorithm = "frontal";
  double radius = 0.1, height = 0.2, a = 0.3, b = 0.3, depth = 0.05, rim_radius = 0.1, dome_height = 0.02,
         hole_radius = 0.006, edge_length = 0;
  int triangles = 0, subdivisions = 4, frequency = 0;
  double junction_refinement = 1.0;
};

int algorithm_code(const std::string& name) {
  if (name == "frontal") return 6;
  if (name == "delaunay") return 5;
  if (name == "meshadapt") return 1;
  throw InputError("unknown meshing algorithm '" + name + "'", "use frontal (default), delaunay or meshadapt");
}

TriMesh generate_mesh(const MeshArgs& a) {
  ShapeSpec spec;
  spec.shape = a.shape;
  spec.radius = a.radius, spec.height = a.height, spec.a = a.a, spec.b = a.b, spec.depth = a.depth;
  spec.rim_radius = a.rim_radius, spec.dome_height = a.dome_height, spec.hole_radius = a.hole_radius;
  spec.subdivisions = a.subdivisions, spec.frequency = a.frequency;
  spec.size.edge_length = a.edge_length;
  spec.size.triangles = a.triangles;
  spec.size.algorithm = algorithm_code(a.algorithm);
  spec.size.junction_refinement = a.junction_refinement;
  return make_shape(spec);
}

}  // namespace

void add_mesh_command(CLI::App& app) {
  auto args = std::make_shared<MeshArgs>();
  MeshArgs& a = *args;
  auto* cmd = app.add_subcommand("mesh", "Generate a surface mesh (gmsh, metres): sphere, icosphere, plate, disc, "
                                         "can, bowl, cymbal");
  cmd->add_option("shape", a.shape, "sphere | icosphere | plate | disc | can | bowl | cymbal")->required();
  cmd->add_option("--radius", a.radius, "sphere/icosphere/disc/can/cymbal radius (m)")->capture_default_str();
  cmd->add_option("--height", a.height, "can height (m)")->capture_default_str();
  cmd->add_option("--a", a.a, "plate side along x (m)")->capture_default_str();
  cmd->add_option("--b", a.b, "plate side along y (m)")->capture_default_str();
  cmd->add_option("--rim-radius", a.rim_radius, "bowl rim radius (m)")->capture_default_str();
  cmd->add_option("--depth", a.depth, "bowl depth (m)")->capture_default_str();
  cmd->add_option("--dome-height", a.dome_height, "cymbal dome height (m)")->capture_default_str();
  cmd->add_option("--hole-radius", a.hole_radius, "cymbal centre hole radius (m)")->capture_default_str();
  cmd->add_option("--edge-length", a.edge_length, "target edge length (m)");
  cmd->add_option("--triangles", a.triangles, "target triangle count (default 20000)");
  cmd->add_option("--subdivisions", a.subdivisions, "icosphere subdivisions (20*4^s triangles)")->capture_default_str();
  cmd->add_option("--frequency", a.frequency, "icosphere as a geodesic sphere of 20*k^2 triangles (k = 31: 19220)");
  cmd->add_option("--algorithm", a.algorithm, "frontal | delaunay | meshadapt")->capture_default_str();
  cmd->add_option("--junction-refinement", a.junction_refinement,
                  "edge length at creases between faces (the can's bottom edge) as a fraction of the edge length")
      ->capture_default_str();
  cmd->add_option("-o,--output", a.output, "output mesh (.obj or .msh)")->required();
  cmd->callback([args]() {
    const MeshArgs& a = *args;
    require_writable_output(a.output);
    TriMesh mesh = generate_mesh(a);
    MeshCheckOptions check;
    check.source = a.shape;
    check.units = LengthUnit::m;
    const MeshReport rep = check_and_prepare_mesh(mesh, check);
    write_mesh(mesh, a.output);
    std::printf("%s: %d vertices, %d triangles, %s, area %.6g m^2 -> %s\n", a.shape.c_str(), rep.vertices,
                rep.triangles, rep.closed ? "closed" : "open", rep.area, a.output.c_str());
  });
}

}  // namespace shellsound
