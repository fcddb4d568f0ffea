#pragma once
// `shellsound info FILE.h5`: checks an artifact against its schema and summarizes it.
#include <string>

namespace shellsound {

// Reads the root `schema` attribute and hands the file to that schema's reader, which checks
// every field; returns a human-readable summary (provenance, sizes, a short table). Throws
// InputError for a file that is not HDF5, has no or an unknown `schema`, or breaks its schema.
std::string describe_artifact(const std::string& path);

}  // namespace shellsound
