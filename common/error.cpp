#include "common/error.h"

namespace shellsound {

InputError::InputError(const std::string& problem, const std::string& fix)
    : std::runtime_error(problem + "\n  fix: " + fix), problem_(problem), fix_(fix) {}

}  // namespace shellsound
