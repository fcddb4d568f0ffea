#pragma once
// Surface mesh import (OBJ, STL ascii/binary, PLY ascii/binary, gmsh MSH) and export (OBJ, MSH).
// Importers weld coincident vertices of STL files (bitwise-equal coordinates) and triangulate
// polygons; they throw InputError naming the file and line on malformed input.
#include <string>
#include <utility>
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound {

TriMesh read_mesh(const std::string& path);  // by extension, case-insensitive
void write_mesh(const TriMesh& mesh, const std::string& path);  // .obj or .msh, atomically

// Keeps the gmsh library initialized while alive, quiet (General.Terminal = 0) and without the
// user's gmshrc, and works in a model of its own that it removes again at the end.
// Reference-counted, so nested users share one initialization and only the outermost finalizes
// (gmsh 4.8 has no isInitialized() to ask). gmsh is not thread-safe: use it from one thread.
class GmshSession {
 public:
  explicit GmshSession(const std::string& model_name = "shellsound");
  ~GmshSession();  // removes gmsh's current model, then finalizes if outermost
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

// Saves the gmsh options it changes and restores them when it goes out of scope, so that a
// caller that shares the gmsh session (GmshSession is reference-counted) keeps its settings.
class GmshOptionGuard {
 public:
  GmshOptionGuard() = default;
  GmshOptionGuard(const GmshOptionGuard&) = delete;
  GmshOptionGuard& operator=(const GmshOptionGuard&) = delete;
  void set(const std::string& name, double value);
  ~GmshOptionGuard();

 private:
  std::vector<std::pair<std::string, double>> saved_;
};

}  // namespace shellsound
