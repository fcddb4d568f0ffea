#pragma once
// Forward-mode automatic differentiation with fixed size, used for the exact gradients and
// Hessians of the per-element shell energies (a few dozen variables per element):
//   Dual1<N>: value and gradient; Dual2<N>: value, gradient and (full, symmetric) Hessian.
// Each operation applies the chain rule, for a unary f:
//   g = f'(a) g_a,   H = f'(a) H_a + f''(a) g_a g_aᵀ,
// and for products  H = a H_b + b H_a + g_a g_bᵀ + g_b g_aᵀ.
// Chosen over Eigen's unsupported AutoDiffScalar, whose nested (second-order) form allocates
// dynamic derivative vectors per operation; these types keep everything on the stack.
#include <Eigen/Core>
#include <cmath>

namespace shellsound {

template <int N>
struct Dual1 {
  using Vec = Eigen::Matrix<double, N, 1>;
  double v = 0;
  Vec g = Vec::Zero();
  Dual1() = default;
  Dual1(double value) : v(value) {}  // NOLINT: constants convert implicitly
  static Dual1 variable(double value, int i) {
    Dual1 d(value);
    d.g[i] = 1;
    return d;
  }
  // Result of a unary function with f(v), f'(v).
  Dual1 chain(double f, double df) const {
    Dual1 r(f);
    r.g = df * g;
    return r;
  }
  Dual1 chain(double f, double df, double /*d2f*/) const { return chain(f, df); }
};

template <int N>
struct Dual2 {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  double v = 0;
  Vec g = Vec::Zero();
  Mat h = Mat::Zero();
  Dual2() = default;
  Dual2(double value) : v(value) {}  // NOLINT
  static Dual2 variable(double value, int i) {
    Dual2 d(value);
    d.g[i] = 1;
    return d;
  }
  Dual2 chain(double f, double df, double d2f) const {
    Dual2 r(f);
    r.g = df * g;
    r.h = df * h + d2f * g * g.transpose();
    return r;
  }
};

inline double value_of(double x) { return x; }
template <int N> double value_of(const Dual1<N>& x) { return x.v; }
template <int N> double value_of(const Dual2<N>& x) { return x.v; }

// ---- arithmetic: Dual1 ----
template <int N> Dual1<N> operator+(const Dual1<N>& a, const Dual1<N>& b) { Dual1<N> r(a.v + b.v); r.g = a.g + b.g; return r; }
template <int N> Dual1<N> operator-(const Dual1<N>& a, const Dual1<N>& b) { Dual1<N> r(a.v - b.v); r.g = a.g - b.g; return r; }
template <int N> Dual1<N> operator-(const Dual1<N>& a) { Dual1<N> r(-a.v); r.g = -a.g; return r; }
template <int N> Dual1<N> operator*(const Dual1<N>& a, const Dual1<N>& b) { Dual1<N> r(a.v * b.v); r.g = b.v * a.g + a.v * b.g; return r; }
template <int N> Dual1<N> operator*(double s, const Dual1<N>& a) { Dual1<N> r(s * a.v); r.g = s * a.g; return r; }
template <int N> Dual1<N> operator*(const Dual1<N>& a, double s) { return s * a; }
template <int N> Dual1<N> operator+(const Dual1<N>& a, double s) { Dual1<N> r = a; r.v += s; return r; }
template <int N> Dual1<N> operator+(double s, const Dual1<N>& a) { return a + s; }
template <int N> Dual1<N> operator-(const Dual1<N>& a, double s) { return a + (-s); }
template <int N> Dual1<N> operator-(double s, const Dual1<N>& a) { return (-a) + s; }
template <int N> Dual1<N> operator/(const Dual1<N>& a, const Dual1<N>& b) { Dual1<N> r(a.v / b.v); r.g = (a.g - r.v * b.g) / b.v; return r; }
template <int N> Dual1<N> operator/(const Dual1<N>& a, double s) { return a * (1.0 / s); }
template <int N> Dual1<N> operator/(double s, const Dual1<N>& b) { return b.chain(s / b.v, -s / (b.v * b.v)); }

// ---- arithmetic: Dual2 ----
template <int N> Dual2<N> operator+(const Dual2<N>& a, const Dual2<N>& b) { Dual2<N> r(a.v + b.v); r.g = a.g + b.g; r.h = a.h + b.h; return r; }
template <int N> Dual2<N> operator-(const Dual2<N>& a, const Dual2<N>& b) { Dual2<N> r(a.v - b.v); r.g = a.g - b.g; r.h = a.h - b.h; return r; }
template <int N> Dual2<N> operator-(const Dual2<N>& a) { Dual2<N> r(-a.v); r.g = -a.g; r.h = -a.h; return r; }
template <int N> Dual2<N> operator*(const Dual2<N>& a, const Dual2<N>& b) {
  Dual2<N> r(a.v * b.v);
  r.g = b.v * a.g + a.v * b.g;
  r.h = b.v * a.h + a.v * b.h + a.g * b.g.transpose() + b.g * a.g.transpose();
  return r;
}
template <int N> Dual2<N> operator*(double s, const Dual2<N>& a) { Dual2<N> r(s * a.v); r.g = s * a.g; r.h = s * a.h; return r; }
template <int N> Dual2<N> operator*(const Dual2<N>& a, double s) { return s * a; }
template <int N> Dual2<N> operator+(const Dual2<N>& a, double s) { Dual2<N> r = a; r.v += s; return r; }
template <int N> Dual2<N> operator+(double s, const Dual2<N>& a) { return a + s; }
template <int N> Dual2<N> operator-(const Dual2<N>& a, double s) { return a + (-s); }
template <int N> Dual2<N> operator-(double s, const Dual2<N>& a) { return (-a) + s; }
template <int N> Dual2<N> operator/(double s, const Dual2<N>& b) {
  const double inv = 1.0 / b.v;
  return b.chain(s * inv, -s * inv * inv, 2 * s * inv * inv * inv);
}
template <int N> Dual2<N> operator/(const Dual2<N>& a, const Dual2<N>& b) { return a * (1.0 / b); }
template <int N> Dual2<N> operator/(const Dual2<N>& a, double s) { return a * (1.0 / s); }

// ---- elementary functions (both orders through chain) ----
template <class D> D sqrt_ad(const D& a) {
  const double s = std::sqrt(a.v);
  return a.chain(s, 0.5 / s, -0.25 / (s * a.v));
}
template <class D> D sin_ad(const D& a) { return a.chain(std::sin(a.v), std::cos(a.v), -std::sin(a.v)); }
template <class D> D cos_ad(const D& a) { return a.chain(std::cos(a.v), -std::sin(a.v), -std::cos(a.v)); }
template <class D> D atan_ad(const D& a) {
  const double d = 1.0 / (1.0 + a.v * a.v);
  return a.chain(std::atan(a.v), d, -2.0 * a.v * d * d);
}
inline double sqrt_ad(double a) { return std::sqrt(a); }
inline double sin_ad(double a) { return std::sin(a); }
inline double cos_ad(double a) { return std::cos(a); }

// atan2(y, x) = 2 atan(y / (r + x)) would lose accuracy near x = -r; instead apply the chain
// rule with the partials of atan2: f_y = x/r², f_x = -y/r², f_yy = -2xy/r⁴ = -f_xx,
// f_xy = (y² - x²)/r⁴.
inline double atan2_ad(double y, double x) { return std::atan2(y, x); }
template <int N> Dual1<N> atan2_ad(const Dual1<N>& y, const Dual1<N>& x) {
  const double r2 = x.v * x.v + y.v * y.v;
  Dual1<N> r(std::atan2(y.v, x.v));
  r.g = (x.v * y.g - y.v * x.g) / r2;
  return r;
}
template <int N> Dual2<N> atan2_ad(const Dual2<N>& y, const Dual2<N>& x) {
  const double r2 = x.v * x.v + y.v * y.v, r4 = r2 * r2;
  const double fy = x.v / r2, fx = -y.v / r2;
  const double fyy = -2 * x.v * y.v / r4, fxx = -fyy, fxy = (y.v * y.v - x.v * x.v) / r4;
  Dual2<N> r(std::atan2(y.v, x.v));
  r.g = fy * y.g + fx * x.g;
  r.h = fy * y.h + fx * x.h + fyy * y.g * y.g.transpose() + fxx * x.g * x.g.transpose() +
        fxy * (x.g * y.g.transpose() + y.g * x.g.transpose());
  return r;
}

// A 3-vector of scalars (double or dual), just the operations the shell energies need.
template <class T>
struct Vec3 {
  T x, y, z;
  Vec3() = default;
  Vec3(T a, T b, T c) : x(a), y(b), z(c) {}
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  template <class S>
  Vec3 operator*(const S& s) const { return {x * s, y * s, z * s}; }
};
template <class T> T dot(const Vec3<T>& a, const Vec3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T> T norm(const Vec3<T>& a) { return sqrt_ad(dot(a, a)); }
template <class T> Vec3<T> normalized(const Vec3<T>& a) { return a * (1.0 / norm(a)); }

}  // namespace shellsound
