#include "acoustics/source_hash.h"

#include <openssl/evp.h>

#include <cstdint>
#include <memory>
#include <stdexcept>

namespace shellsound {
namespace {

class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1)
      throw std::runtime_error("OpenSSL: cannot initialize SHA-256");
  }
  void add(const void* data, size_t bytes) { EVP_DigestUpdate(ctx_.get(), data, bytes); }
  void add(double x) { add(&x, sizeof x); }
  void add(std::int64_t x) { add(&x, sizeof x); }
  std::string hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    EVP_DigestFinal_ex(ctx_.get(), digest, &n);
    static const char* digits = "0123456789abcdef";
    std::string s;
    for (unsigned int i = 0; i < n; ++i) {
      s += digits[digest[i] >> 4];
      s += digits[digest[i] & 15];
    }
    return s;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx_;
};

}  // namespace

std::string source_modes_sha256(const ModalModel& model) {
  Sha256 h;
  h.add(std::int64_t(model.mesh.num_vertices()));
  for (int v = 0; v < model.mesh.num_vertices(); ++v)
    for (int c = 0; c < 3; ++c) h.add(model.mesh.vertices(v, c));
  h.add(std::int64_t(model.mesh.num_triangles()));
  for (int t = 0; t < model.mesh.num_triangles(); ++t)
    for (int c = 0; c < 3; ++c) h.add(std::int64_t(model.mesh.triangles(t, c)));
  h.add(std::int64_t(model.num_modes()));
  for (int i = 0; i < model.num_modes(); ++i) h.add(model.eigenvalues[i]);
  for (const auto& shape : model.shapes) h.add(shape.data(), sizeof(double) * size_t(shape.size()));
  const Material& m = model.material;
  for (double x : {m.youngs_modulus, m.poisson_ratio, m.density, m.thickness}) h.add(x);
  return h.hex();
}

std::string sha256_hex(const std::string& bytes) {
  Sha256 h;
  h.add(bytes.data(), bytes.size());
  return h.hex();
}

}  // namespace shellsound
