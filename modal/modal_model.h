#pragma once
// The modal model: mesh, material and mass-normalized modes (docs/file-formats.md#modesh5-a-modal-model).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "meshes/tri_mesh.h"
#include "modal/material.h"

namespace shellsound {

struct ModalModel {
  TriMesh mesh;
  Eigen::Matrix<long long, Eigen::Dynamic, 4, Eigen::RowMajor> tetrahedra;  // solids only
  Material material;
  std::string kind = "shell";  // "shell" or "solid"
  bool closed = false;
  int rigid_modes_removed = 0;
  int fe_degree = 0;                 // solids only
  std::string bending_model;         // shells: "midedge" (default) or "hinge"
  std::string mass_model;            // shells: "lumped" (default), "consistent" or "averaged"
  std::string membrane_model;        // shells: "" or "cst" (the default), "smoothed"
  Eigen::VectorXd eigenvalues;       // lambda_i = omega_i^2, [r]
  Eigen::VectorXd residuals;         // backward error per mode, [r]
  // shapes[i] is mode i's displacement, [N,3] row-major, mass-normalized (phi^T M phi = 1).
  std::vector<RowMatrixX3d> shapes;
  // Shells with the mid-edge bending model carry one director angle per edge; these are the
  // modes' values there ([r, E]), so that the nonlinear shell energy can be evaluated along a
  // mode. Empty for other models.
  Eigen::MatrixXd edge_angles;

  int num_modes() const { return int(eigenvalues.size()); }
  double frequency_hz(int i) const;
};

// The model holding only modes `modes` (indices into model, in that order): their shapes,
// eigenvalues, residuals and edge angles; the mesh and material unchanged.
ModalModel modes_subset(const ModalModel& model, const std::vector<int>& modes);

// Writes the file atomically (temporary name, then rename).
void write_modal_model(const ModalModel& model, const std::string& path);
// Reads and checks it against the schema; throws InputError naming the field and the fix.
ModalModel read_modal_model(const std::string& path);

}  // namespace shellsound
