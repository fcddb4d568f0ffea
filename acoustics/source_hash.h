#pragma once
// The identity of a modal model that derived files (FFAT maps, cubature, caches) belong to:
// SHA-256 over its mesh, mode shapes, eigenvalues and material (docs/file-formats.md, "Common rules").
#include <string>

#include "modal/modal_model.h"

namespace shellsound {

// Lower-case hex SHA-256 of the model's vertices, triangles, eigenvalues, shapes and material
// constants, as little-endian doubles / 64-bit ints in a fixed order. Two files holding the same
// numbers hash the same whoever wrote them.
std::string source_modes_sha256(const ModalModel& model);

// Lower-case hex SHA-256 of a byte string (cache keys, file contents).
std::string sha256_hex(const std::string& bytes);

}  // namespace shellsound
