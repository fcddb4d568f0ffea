#pragma once
// Mode shapes for ParaView: one ASCII VTK UnstructuredGrid file per mode (the surface triangles
// at rest, with the mode shape as a point vector for "Warp By Vector"), plus a .pvd collection
// that steps through the modes.
#include <string>
#include <vector>

#include "modal/modal_model.h"

namespace shellsound {

// Writes dir/mode_00012.vtu for each index in `modes` (all modes when empty) with PointData
// "displacement" (phi_i at the vertices) and "magnitude" (|phi_i|), FieldData "frequency" (Hz)
// and "mode", and dir/modes.pvd listing them (timestep = mode index). Creates dir if needed;
// each file is written atomically. Throws InputError for an index out of range or a directory
// that cannot be created.
void write_modes_vtu(const ModalModel& model, const std::string& dir, const std::vector<int>& modes);

}  // namespace shellsound
