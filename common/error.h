#pragma once
// Run-time errors of shellsound. Every error a user can cause says what is wrong (naming the
// file, field or option) and how to fix it; the CLI prints both and exits non-zero.
#include <stdexcept>
#include <string>

namespace shellsound {

class InputError : public std::runtime_error {
 public:
  // problem: "mesh.obj: 12 non-manifold edges (first: vertices 4-9)"; fix: "repair the mesh ...".
  InputError(const std::string& problem, const std::string& fix);
  const std::string& problem() const { return problem_; }
  const std::string& fix() const { return fix_; }

 private:
  std::string problem_, fix_;
};

// A numerical failure (factorization, non-convergence) that is not the user's input's fault.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace shellsound
