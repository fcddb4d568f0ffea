#pragma once
// The per-element kernel of the reduced nonlinear remainder (synthesis/nonlinear/element_kernel.h), written
// once as a template over its arithmetic type S: double for one element at a time
// (element_kernel.cpp), an 8-lane AVX-512 pack for eight elements at once
// (remainder_kernel_avx512.cpp). Private to those two translation units.
//
// Everything here has internal linkage (unnamed namespace) on purpose: the AVX-512 translation
// unit instantiates these templates with AVX-512 code, and an externally visible (weak)
// instantiation there could be chosen by the linker for the baseline one and fault on CPUs
// without AVX-512.
//
// The rest data's field type F is double (ShellElementRest) or Lane8 (eight elements' values side
// by side); ld(F) turns a field into an S. The operations S needs: + − * / with S and double,
// unary −, sqrt_s(S) and sincos_s(S, S&, S&).
#include <cmath>

#include "synthesis/nonlinear/element_kernel.h"

namespace shellsound {
namespace {

inline double ld(const double& v) { return v; }
inline double sqrt_s(double x) { return std::sqrt(x); }
inline void sincos_s(double x, double& s, double& c) { s = std::sin(x), c = std::cos(x); }

template <class S>
struct V3s {
  S x, y, z;
};
template <class S> inline V3s<S> operator+(const V3s<S>& a, const V3s<S>& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class S> inline V3s<S> operator-(const V3s<S>& a, const V3s<S>& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class S> inline V3s<S> operator*(const V3s<S>& a, const S& s) { return {a.x * s, a.y * s, a.z * s}; }
template <class S> inline S dot(const V3s<S>& a, const V3s<S>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class S> inline V3s<S> cross(const V3s<S>& a, const V3s<S>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class S, class F> inline V3s<S> ld3(const F* p) { return {S(ld(p[0])), S(ld(p[1])), S(ld(p[2]))}; }
template <class S> inline V3s<S> at3(const S* p) { return {p[0], p[1], p[2]}; }
template <class S> inline void add3(S* p, const V3s<S>& v) { p[0] = p[0] + v.x, p[1] = p[1] + v.y, p[2] = p[2] + v.z; }

// y = c/|c| ⇒ c̄ = (ȳ − y (y·ȳ))/|c|.
template <class S> inline V3s<S> unit_backward(const V3s<S>& y, const S& length, const V3s<S>& ybar) {
  return (ybar - y * dot(y, ybar)) * (1.0 / length);
}

// y = v/|v| at v = v̄ + Δv, as Δy = y − ȳ without cancellation:
//   Δy = Δv/|v| − ȳ (|v| − |v̄|)/|v|,  |v| − |v̄| = Δv·(2v̄ + Δv) / (|v| + |v̄|).
template <class S>
inline V3s<S> unit_delta(const V3s<S>& vbar, const S& lbar, const V3s<S>& ybar, const V3s<S>& dv, S& length) {
  const V3s<S> v = vbar + dv;
  length = sqrt_s(dot(v, v));
  const S d2 = dot(dv, vbar * S(2.0) + dv);
  return dv * (1.0 / length) - ybar * (d2 / (length * (length + lbar)));
}

template <class S>
struct BendingTapeT {
  V3s<S> x[3], q[3], c, n, cf[3], nf[3], mm[3], m[3], t[3], d[3];
  S lc, lf[3], lm[3], lt[3], C[3], S_[3];
};

// Edge k has a flap (a neighbouring triangle): always, for the packed kernel (kAllFlaps).
template <bool kAllFlaps, class F> inline bool flap(const ElementRestT<F>& r, int k) { return kAllFlaps || r.has_flap[k]; }

// The bending edge values' change ε_k = s_k(x̄ + u) − s̄_k in perturbation form: every
// intermediate is its rest value (ShellBendingRest) plus a perturbation computed from u alone
// (bilinear products expanded, unit vectors by unit_delta, cos(ψ̄+φ) − cos ψ̄ = −2 sin(ψ̄+φ/2)
// sin(φ/2)), so ε has relative, not absolute, roundoff: the remainder force keeps its slope 2 down
// to deflections of 1e-8 h (with s(x̄+u) − s̄ the roundoff of the unit directors, ~1e-16 of an
// edge length, was a floor near 1e-9 |Λq| at 1e-6 h). Also fills the tape for bending_backward.
template <bool kAllFlaps, class S, class F>
void bending_forward(const ElementRestT<F>& r, const S* u, BendingTapeT<S>& tp, S eps[3]) {
  const ShellBendingRestT<F>& b = r.bend;
  V3s<S> du[3], xbar[3];
  for (int i = 0; i < 3; ++i) {
    du[i] = at3(u + 3 * i);
    xbar[i] = ld3<S>(r.x[i]);
    tp.x[i] = xbar[i] + du[i];
  }
  const V3s<S> E1 = xbar[1] - xbar[0], E2 = xbar[2] - xbar[0], dE1 = du[1] - du[0], dE2 = du[2] - du[0];
  const V3s<S> dc = cross(E1, dE2) + cross(dE1, E2) + cross(dE1, dE2);
  const V3s<S> cbar = ld3<S>(b.c), nbar = ld3<S>(b.n);
  const V3s<S> dn = unit_delta(cbar, S(ld(b.lc)), nbar, dc, tp.lc);
  tp.c = cbar + dc;
  tp.n = nbar + dn;
  V3s<S> dd[3];
  for (int k = 0; k < 3; ++k) {
    const int ia = (k + 1) % 3, ib = (k + 2) % 3;
    const V3s<S> mbar = ld3<S>(b.m[k]);
    V3s<S> dm;
    if (flap<kAllFlaps>(r, k)) {
      const V3s<S> dq = at3(u + 9 + 3 * k), qbar = ld3<S>(r.x[3 + k]);
      tp.q[k] = qbar + dq;
      // cf = (x_a − x_b) × (q − x_b).
      const V3s<S> P = xbar[ia] - xbar[ib], Q = qbar - xbar[ib], dP = du[ia] - du[ib], dQ = dq - du[ib];
      const V3s<S> dcf = cross(P, dQ) + cross(dP, Q) + cross(dP, dQ);
      const V3s<S> dnf = unit_delta(ld3<S>(b.cf[k]), S(ld(b.lf[k])), ld3<S>(b.nf[k]), dcf, tp.lf[k]);
      tp.cf[k] = ld3<S>(b.cf[k]) + dcf;
      tp.nf[k] = ld3<S>(b.nf[k]) + dnf;
      const V3s<S> dmm = dn + dnf;
      tp.mm[k] = ld3<S>(b.mm[k]) + dmm;
      dm = unit_delta(ld3<S>(b.mm[k]), S(ld(b.lm[k])), mbar, dmm, tp.lm[k]);
    } else {
      dm = dn;
    }
    tp.m[k] = mbar + dm;
    // t = sign · te/|te|, te = x_b − x_a (its rest value is ē_k).
    const V3s<S> tbar = ld3<S>(b.t[k]);
    const S sign = ld(r.edge_sign[k]);
    const V3s<S> dt = unit_delta(ld3<S>(r.ebar[k]), S(ld(b.lt[k])), tbar * sign, du[ib] - du[ia], tp.lt[k]) * sign;
    tp.t[k] = tbar + dt;
    // sin and cos of ψ̄ + φ/2 from those of ψ̄ (stored) and φ/2: one sincos per edge.
    S sh, ch;
    sincos_s(u[18 + k] * 0.5, sh, ch);
    const S Cb = ld(b.C[k]), Sb = ld(b.S[k]);
    const S sm = Sb * ch + Cb * sh, cm = Cb * ch - Sb * sh;
    const S dC = -2.0 * sm * sh, dS = 2.0 * cm * sh;
    tp.C[k] = Cb + dC;
    tp.S_[k] = Sb + dS;
    // d = m C + w S, w = t × m:  Δd = Δm C + m̄ ΔC + Δw S + w̄ ΔS.
    const V3s<S> dw = cross(dt, mbar) + cross(tbar, dm) + cross(dt, dm);
    dd[k] = dm * tp.C[k] + mbar * dC + dw * tp.S_[k] + ld3<S>(b.w[k]) * dS;
    tp.d[k] = ld3<S>(b.d[k]) + dd[k];
  }
  // ε_k = 2 [Δe_k·(d̄_a − d̄_b) + e_k·(Δd_a − Δd_b)],  e_k = x_{k+2} − x_{k+1}, a = k+1, b = k+2.
  for (int k = 0; k < 3; ++k) {
    const int ia = (k + 1) % 3, ib = (k + 2) % 3;
    const V3s<S> de = du[ib] - du[ia];
    const V3s<S> e = ld3<S>(r.ebar[k]) + de;
    eps[k] = 2.0 * (dot(de, ld3<S>(b.d[ia]) - ld3<S>(b.d[ib])) + dot(e, dd[ia] - dd[ib]));
  }
}

// grad (21 slots) += J(u)ᵀ v: the reverse pass of bending_forward. Rules used:
// y = c/|c| (unit_backward);  z = a × b ⇒ ā = b × z̄, b̄ = z̄ × a;
// d = m cos θ + (t × m) sin θ ⇒ m̄ = cos θ d̄ + (sin θ d̄) × t, t̄ = m × (sin θ d̄),
// θ̄ = d̄·(−m sin θ + (t × m) cos θ).
template <bool kAllFlaps, class S, class F>
void bending_backward(const ElementRestT<F>& r, const BendingTapeT<S>& tp, const S v[3], S* grad) {
  const S zero(0.0);
  V3s<S> xb[3], db[3], nb{zero, zero, zero};
  for (int i = 0; i < 3; ++i) xb[i] = db[i] = nb;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    const V3s<S> e = tp.x[b] - tp.x[a];
    const S two_v = 2.0 * v[k];
    const V3s<S> eb = (tp.d[a] - tp.d[b]) * two_v;
    xb[b] = xb[b] + eb;
    xb[a] = xb[a] - eb;
    db[a] = db[a] + e * two_v;
    db[b] = db[b] - e * two_v;
  }
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    const V3s<S>& m = tp.m[k];
    const V3s<S>& t = tp.t[k];
    const V3s<S> wb = db[k] * tp.S_[k];  // adjoint of t × m
    const V3s<S> mb = db[k] * tp.C[k] + cross(wb, t);
    const V3s<S> tb = cross(m, wb);
    const V3s<S> w = cross(t, m);
    grad[18 + k] = grad[18 + k] + dot(db[k], w * tp.C[k] - m * tp.S_[k]);
    // t = sign · te/|te|, te = x_b − x_a.
    const S sign = ld(r.edge_sign[k]);
    const V3s<S> teb = unit_backward(t * sign, tp.lt[k], tb * sign);
    xb[b] = xb[b] + teb;
    xb[a] = xb[a] - teb;
    if (flap<kAllFlaps>(r, k)) {
      const V3s<S> mmb = unit_backward(m, tp.lm[k], mb);
      nb = nb + mmb;
      const V3s<S> cfb = unit_backward(tp.nf[k], tp.lf[k], mmb);
      // cf = (x_a − x_b) × (q − x_b).
      const V3s<S> p = tp.x[a] - tp.x[b], s = tp.q[k] - tp.x[b];
      const V3s<S> pb = cross(s, cfb), sb = cross(cfb, p);
      xb[a] = xb[a] + pb;
      xb[b] = xb[b] - pb - sb;
      add3(grad + 9 + 3 * k, sb);
    } else {
      nb = nb + mb;
    }
  }
  // n = c/|c|, c = (x1 − x0) × (x2 − x0).
  const V3s<S> cb = unit_backward(tp.n, tp.lc, nb);
  const V3s<S> e1 = tp.x[1] - tp.x[0], e2 = tp.x[2] - tp.x[0];
  const V3s<S> e1b = cross(e2, cb), e2b = cross(cb, e1);
  xb[1] = xb[1] + e1b;
  xb[2] = xb[2] + e2b;
  xb[0] = xb[0] - e1b - e2b;
  for (int i = 0; i < 3; ++i) add3(grad + 3 * i, xb[i]);
}

template <class S, class F> inline void mat3_vec(const F P[3][3], const S v[3], S out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = ld(P[i][0]) * v[0] + ld(P[i][1]) * v[1] + ld(P[i][2]) * v[2];
}
template <class S> inline S dot3(const S a[3], const S b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// ρ = g_e(u) − K_e u and W_e(u) − ½ uᵀ K_e u (ShellRemainderKernel::remainder).
template <bool kAllFlaps, class S, class F>
S element_remainder(const ElementRestT<F>& r, const S* u, S* rho) {
  // ---- membrane, closed form: with D_k = u_{k+2} − u_{k+1} the edge's displacement,
  // ε_k = ē_k·D_k + ½|D_k|² = lin_k + quad_k, so
  //   W − ½uᵀKu = kĀ [(lin+quad)ᵀP(lin+quad) − linᵀP lin] = kĀ [2 linᵀP quad + quadᵀP quad],
  //   ρ = 2kĀ Σ_k [(P ε)_k e_k − (P lin)_k ē_k] on u_{k+2} (minus on u_{k+1})
  //     = 2kĀ Σ_k [(P quad)_k (ē_k + D_k) + (P lin)_k D_k]   (no cancellation for small u).
  S D[3][3], lin[3], quad[3];
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    for (int c = 0; c < 3; ++c) D[k][c] = u[3 * b + c] - u[3 * a + c];
    lin[k] = ld(r.ebar[k][0]) * D[k][0] + ld(r.ebar[k][1]) * D[k][1] + ld(r.ebar[k][2]) * D[k][2];
    quad[k] = 0.5 * (D[k][0] * D[k][0] + D[k][1] * D[k][1] + D[k][2] * D[k][2]);
  }
  S Plin[3], Pquad[3];
  mat3_vec(r.P, lin, Plin);
  mat3_vec(r.P, quad, Pquad);
  const S kAm = ld(r.kA_membrane), kAb = ld(r.kA_bending);
  S V = kAm * (2.0 * dot3(lin, Pquad) + dot3(quad, Pquad));

  // ---- bending: ε_b(u) with its Jacobian J(u) by the reverse pass, lin_b = J(0) u,
  //   W − ½uᵀKu = kĀ (ε−lin)ᵀP(ε+lin),  ρ = 2kĀ [J(u)ᵀ P ε − J(0)ᵀ P lin].
  BendingTapeT<S> tape;
  S eps[3];
  bending_forward<kAllFlaps>(r, u, tape, eps);
  S lin_b[3];
  for (int k = 0; k < 3; ++k) {
    S s = ld(r.J0_bending[k][0]) * u[0];
    for (int i = 1; i < 21; ++i) s = s + ld(r.J0_bending[k][i]) * u[i];
    lin_b[k] = s;
  }
  const S diff[3] = {eps[0] - lin_b[0], eps[1] - lin_b[1], eps[2] - lin_b[2]};
  const S sum[3] = {eps[0] + lin_b[0], eps[1] + lin_b[1], eps[2] + lin_b[2]};
  S Psum[3], Plin_b[3];
  mat3_vec(r.P, sum, Psum);
  mat3_vec(r.P, lin_b, Plin_b);
  V = V + kAb * dot3(diff, Psum);
  if (!rho) return V;

  for (int i = 0; i < 21; ++i) rho[i] = S(0.0);
  const S cm = 2.0 * kAm;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    for (int c = 0; c < 3; ++c) {
      const S v = cm * (Pquad[k] * (ld(r.ebar[k][c]) + D[k][c]) + Plin[k] * D[k][c]);
      rho[3 * b + c] = rho[3 * b + c] + v;
      rho[3 * a + c] = rho[3 * a + c] - v;
    }
  }
  const S cb = 2.0 * kAb;
  S Peps[3];
  mat3_vec(r.P, eps, Peps);
  const S v[3] = {cb * Peps[0], cb * Peps[1], cb * Peps[2]};
  bending_backward<kAllFlaps>(r, tape, v, rho);
  const S w[3] = {cb * Plin_b[0], cb * Plin_b[1], cb * Plin_b[2]};
  for (int i = 0; i < 21; ++i)
    rho[i] = rho[i] - (ld(r.J0_bending[0][i]) * w[0] + ld(r.J0_bending[1][i]) * w[1] + ld(r.J0_bending[2][i]) * w[2]);
  return V;
}

}  // namespace
}  // namespace shellsound
