// Least squares conformal maps (Levy, Petitjean, Ray, Maillot 2002) per chart, projection of
// planar charts, and per-chart distortion measures.
//
// Why LSCM fits this pipeline: its energy per triangle is A (s1 - s2)^2 / 2, which is exactly
// what the L2 stretch of an area-normalised map adds above 1 (L2^2 = 1 + sum A (s1-s2)^2/2 / sum A
// when the UV area equals the 3D area). Minimising it minimises the evaluator's L2 stretch.
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "atlas/chart.h"

namespace radatlas::atlas {

namespace {

/// Inverse-iteration and Rayleigh-Ritz steps of the L2-stretch relaxation after LSCM.
constexpr int kRelaxSteps = 1;

/// Orthonormal 2D coordinates of a triangle in its own plane (corner 0 at the origin, x along
/// the longest edge from a corner so that slivers keep a well-defined frame).
void localFrame(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2, glm::dvec2 out[3]) {
  const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
  glm::dvec3 n = glm::cross(e1, e2);
  glm::dvec3 X = glm::dot(e1, e1) >= glm::dot(e2, e2) ? e1 : e2;
  double lx = glm::length(X);
  if (lx == 0) X = glm::dvec3(1, 0, 0), lx = 1;
  X /= lx;
  double ln = glm::length(n);
  if (ln == 0) {
    // Degenerate: any perpendicular works, every corner lies on the x axis.
    n = std::abs(X.x) < 0.9 ? glm::cross(X, glm::dvec3(1, 0, 0)) : glm::cross(X, glm::dvec3(0, 1, 0));
    ln = glm::length(n);
  }
  n /= ln;
  const glm::dvec3 Y = glm::cross(n, X);
  out[0] = glm::dvec2(0.0);
  out[1] = glm::dvec2(glm::dot(e1, X), glm::dot(e1, Y));
  out[2] = glm::dvec2(glm::dot(e2, X), glm::dot(e2, Y));
}

double signedArea(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c) {
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

/// Rescales to UV area = 3D area and mirrors so that the majority (by 3D area) is positive.
void normalise(const ChartMesh& c, std::vector<glm::dvec2>& uv) {
  double area3 = 0, areaUV = 0, pos = 0, neg = 0;
  for (const glm::uvec3& f : c.tri) {
    const double a3 = 0.5 * glm::length(glm::cross(c.pos[f.y] - c.pos[f.x], c.pos[f.z] - c.pos[f.x]));
    const double au = signedArea(uv[f.x], uv[f.y], uv[f.z]);
    area3 += a3;
    areaUV += std::abs(au);
    (au >= 0 ? pos : neg) += a3;
  }
  const double s = areaUV > 0 && area3 > 0 ? std::sqrt(area3 / areaUV) : 1.0;
  const double sy = neg > pos ? -s : s;
  for (glm::dvec2& p : uv) p = glm::dvec2(p.x * s, p.y * sy);
}

bool projectIfPlanar(const ChartMesh& c, std::vector<glm::dvec2>& uv) {
  glm::dvec3 N(0.0), lo(c.pos[0]), hi(c.pos[0]);
  for (const glm::uvec3& f : c.tri) N += glm::cross(c.pos[f.y] - c.pos[f.x], c.pos[f.z] - c.pos[f.x]);
  for (const glm::dvec3& p : c.pos) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const double ln = glm::length(N), diag = glm::length(hi - lo);
  if (ln == 0 || diag == 0) return false;
  N /= ln;
  // Planar within float precision of the input: vertex heights above the mean plane under
  // 1e-5 of the chart's diagonal (float positions carry about 1e-7 relative).
  const glm::dvec3 o = c.pos[0];
  double h0 = 0;
  for (const glm::dvec3& p : c.pos) h0 += glm::dot(p - o, N);
  h0 /= double(c.pos.size());
  for (const glm::dvec3& p : c.pos)
    if (std::abs(glm::dot(p - o, N) - h0) > 1e-5 * diag) return false;
  const glm::dvec3 X = std::abs(N.x) < 0.9 ? glm::normalize(glm::cross(N, glm::dvec3(1, 0, 0)))
                                          : glm::normalize(glm::cross(N, glm::dvec3(0, 1, 0)));
  const glm::dvec3 Y = glm::cross(N, X);
  uv.resize(c.pos.size());
  for (size_t v = 0; v < c.pos.size(); ++v) uv[v] = glm::dvec2(glm::dot(c.pos[v] - o, X), glm::dot(c.pos[v] - o, Y));
  // A "planar" chart that folds onto itself (triangles facing the other way) is not a plane.
  for (const glm::uvec3& f : c.tri) {
    const glm::dvec3 n = glm::cross(c.pos[f.y] - c.pos[f.x], c.pos[f.z] - c.pos[f.x]);
    if (glm::dot(n, N) < 0 && glm::length(n) > 1e-9 * diag * diag) return false;
  }
  return true;
}

}  // namespace

void triangleSingularValues(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2, const glm::dvec2& q0,
                            const glm::dvec2& q1, const glm::dvec2& q2, double& s1, double& s2, double& det) {
  glm::dvec2 x[3];
  localFrame(p0, p1, p2, x);
  // J = Q P^-1 with P = [x1-x0, x2-x0], Q = [q1-q0, q2-q0] (columns).
  const double p00 = x[1].x, p01 = x[2].x, p10 = x[1].y, p11 = x[2].y;
  const double dp = p00 * p11 - p01 * p10;
  if (dp == 0) {
    s1 = s2 = det = 0;
    return;
  }
  const double i00 = p11 / dp, i01 = -p01 / dp, i10 = -p10 / dp, i11 = p00 / dp;
  const glm::dvec2 a = q1 - q0, b = q2 - q0;
  const double j00 = a.x * i00 + b.x * i10, j01 = a.x * i01 + b.x * i11;
  const double j10 = a.y * i00 + b.y * i10, j11 = a.y * i01 + b.y * i11;
  const double r1 = std::hypot(j00 + j11, j10 - j01), r2 = std::hypot(j00 - j11, j10 + j01);
  s1 = 0.5 * (r1 + r2);
  s2 = 0.5 * std::abs(r1 - r2);
  det = j00 * j11 - j01 * j10;
}

ChartParam parameterizeChart(const ChartMesh& c) {
  ChartParam out;
  const size_t nv = c.pos.size(), nt = c.tri.size();
  if (nt == 0) return out;
  if (projectIfPlanar(c, out.uv)) {
    out.planar = true;
    normalise(c, out.uv);
    return out;
  }
  // Pins: two boundary vertices far apart (farthest from the first, then farthest from that).
  uint32_t first = ~0u;
  for (size_t v = 0; v < nv; ++v)
    if (c.boundaryVertex[v]) { first = uint32_t(v); break; }
  // Closed charts are split before this; should one arrive, any vertices serve as pins.
  const bool hasBoundary = first != ~0u;
  if (!hasBoundary) first = 0;
  auto farthestBoundary = [&](uint32_t from) {
    uint32_t best = from;
    double bd = -1;
    for (size_t v = 0; v < nv; ++v) {
      if (hasBoundary && !c.boundaryVertex[v]) continue;
      const double d = glm::length(c.pos[v] - c.pos[from]);
      if (d > bd) bd = d, best = uint32_t(v);
    }
    return best;
  };
  const uint32_t pinA = farthestBoundary(first);
  uint32_t pinB = farthestBoundary(pinA);
  if (pinB == pinA) pinB = pinA == 0 ? 1 : 0;
  const double pinDist = std::max(glm::length(c.pos[pinB] - c.pos[pinA]), 1e-30);
  std::vector<int> freeIndex(nv, -1);
  int nf = 0;
  for (size_t v = 0; v < nv; ++v)
    if (v != pinA && v != pinB) freeIndex[v] = nf++;
  const glm::dvec2 pinUV[2] = {glm::dvec2(0.0), glm::dvec2(pinDist, 0.0)};
  auto pinned = [&](uint32_t v) -> const glm::dvec2* {
    return v == pinA ? &pinUV[0] : v == pinB ? &pinUV[1] : nullptr;
  };

  // The conformal energy sum_t |sum_j W_tj z_j|^2 (z_j = u_j + i v_j, W_tj the triangle's complex
  // coefficients) has the Hermitian normal matrix H = W^H W: solving it in complex numbers gives
  // the same minimiser as the real 2n x 2n form with half the unknowns (a factorisation about
  // twice as fast, and an ordering of a graph half the size).
  using Cx = std::complex<double>;
  std::vector<Eigen::Triplet<Cx>> trip;
  trip.reserve(nt * 9);
  Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(nf);
  std::vector<std::array<Cx, 3>> coeff(nt, {Cx(0.0), Cx(0.0), Cx(0.0)});  // W_tj, for the relaxation
  for (size_t t = 0; t < nt; ++t) {
    const glm::uvec3 f = c.tri[t];
    glm::dvec2 x[3];
    localFrame(c.pos[f.x], c.pos[f.y], c.pos[f.z], x);
    const double area = std::abs(signedArea(x[0], x[1], x[2]));
    const double l2 = glm::dot(x[1], x[1]) + glm::dot(x[2], x[2]) + glm::dot(x[2] - x[1], x[2] - x[1]);
    if (l2 == 0) continue;
    const double q = 4.0 * std::sqrt(3.0) * area / l2;
    // weight / (2A); for slivers weight = q / kSliverQuality, which cancels A and stays finite.
    const double w2 = q >= kSliverQuality ? 1.0 / (2.0 * area) : 2.0 * std::sqrt(3.0) / (l2 * kSliverQuality);
    const double fs = std::sqrt(w2);
    Cx W[3];
    for (int j = 0; j < 3; ++j) {
      const glm::dvec2 w = x[(j + 2) % 3] - x[(j + 1) % 3];
      W[j] = Cx(w.x * fs, w.y * fs);
      coeff[t][j] = W[j];
    }
    for (int a = 0; a < 3; ++a) {
      const int ia = freeIndex[f[a]];
      if (ia < 0) continue;
      for (int b = 0; b < 3; ++b) {
        const Cx h = std::conj(W[a]) * W[b];
        const uint32_t vb = f[b];
        if (const glm::dvec2* p = pinned(vb)) {
          rhs[ia] -= h * Cx((*p).x, (*p).y);
        } else if (h != Cx(0.0)) {
          trip.emplace_back(ia, freeIndex[vb], h);
        }
      }
    }
  }
  Eigen::SparseMatrix<Cx> M(nf, nf);
  M.setFromTriplets(trip.begin(), trip.end());
  trip.clear();
  trip.shrink_to_fit();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<Cx>> solver;
  solver.compute(M);
  Eigen::VectorXcd sol;
  if (solver.info() == Eigen::Success) sol = solver.solve(rhs);
  out.uv.assign(nv, glm::dvec2(0.0));
  bool ok = solver.info() == Eigen::Success && sol.size() == nf;
  for (size_t v = 0; v < nv && ok; ++v) {
    if (const glm::dvec2* p = pinned(uint32_t(v))) out.uv[v] = *p;
    else out.uv[v] = glm::dvec2(sol[freeIndex[v]].real(), sol[freeIndex[v]].imag());
    ok = std::isfinite(out.uv[v].x) && std::isfinite(out.uv[v].y);
  }
  if (!ok) {
    out.solved = false;
    return out;
  }
  // Relaxation towards the least L2 stretch. With UV area equal to 3D area, a chart's L2^2 is
  // E_D / A (Dirichlet energy over UV area) = 1 + E_C / A, E_C the conformal energy LSCM
  // minimises. LSCM minimises E_C with two pins fixed, not the ratio E_C / A; the ratio's minimiser
  // is the generalised eigenvector of C z = lambda Q z (Q the UV-area form) with the least
  // positive lambda, and LSCM's map is close to it. A few inverse-iteration steps (C y = Q z, with
  // one pin fixing the translation: the two-pin factorisation above gives it as y0 + b y1, y1 the
  // LSCM map with unit pin) and a Rayleigh-Ritz step in span{z, y} each approach it; each costs one
  // back-substitution and a few passes over the triangles.
  {
    const size_t n = nv;
    Eigen::VectorXcd z(n), y1(n);
    for (size_t v = 0; v < n; ++v) z[v] = Cx(out.uv[v].x, out.uv[v].y);
    y1 = z / pinDist;
    auto eDot = [&](const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
      Cx s(0.0);
      for (size_t t = 0; t < nt; ++t) {
        const glm::uvec3 f = c.tri[t];
        const Cx wa = coeff[t][0] * a[f.x] + coeff[t][1] * a[f.y] + coeff[t][2] * a[f.z];
        const Cx wb = coeff[t][0] * b[f.x] + coeff[t][1] * b[f.y] + coeff[t][2] * b[f.z];
        s += std::conj(wa) * wb;
      }
      return s;
    };
    const Cx i4(0.0, 4.0);
    auto aDot = [&](const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
      Cx s(0.0);
      for (size_t t = 0; t < nt; ++t) {
        const glm::uvec3 f = c.tri[t];
        const Cx e1a = a[f.y] - a[f.x], e2a = a[f.z] - a[f.x], e1b = b[f.y] - b[f.x], e2b = b[f.z] - b[f.x];
        s += (std::conj(e1a) * e2b - std::conj(e2a) * e1b) / i4;
      }
      return s;
    };
    auto ratio = [&](const Eigen::VectorXcd& a) {
      const double ar = aDot(a, a).real();
      return ar > 0 ? eDot(a, a).real() / ar : std::numeric_limits<double>::infinity();
    };
    const double r0 = ratio(z);
    double r = r0;
    const double e11 = eDot(y1, y1).real();
    for (int it = 0; it < kRelaxSteps && std::isfinite(r) && r > 0 && e11 > 0; ++it) {
      // g = Q z (so that a^H g = <a, z>_Q).
      Eigen::VectorXcd g = Eigen::VectorXcd::Zero(n);
      for (size_t t = 0; t < nt; ++t) {
        const glm::uvec3 f = c.tri[t];
        g[f.x] += (z[f.y] - z[f.z]) / i4;
        g[f.y] += (z[f.z] - z[f.x]) / i4;
        g[f.z] += (z[f.x] - z[f.y]) / i4;
      }
      Eigen::VectorXcd gf(nf);
      for (size_t v = 0; v < n; ++v)
        if (freeIndex[v] >= 0) gf[freeIndex[v]] = g[v];
      const Eigen::VectorXcd s0 = solver.solve(gf);
      if (solver.info() != Eigen::Success) break;
      Eigen::VectorXcd y = Eigen::VectorXcd::Zero(n);
      for (size_t v = 0; v < n; ++v)
        if (freeIndex[v] >= 0) y[v] = s0[freeIndex[v]];
      const Cx b = (y1.dot(g) - eDot(y1, y)) / e11;  // Eigen's dot conjugates the first argument
      y += b * y1;
      // Rayleigh-Ritz in span{z, y}, y first made orthogonal to z.
      y -= (z.dot(y) / z.dot(z)) * z;
      const double ny = y.norm();
      if (!(ny > 0) || !std::isfinite(ny)) break;
      y *= z.norm() / ny;
      const Cx E11 = eDot(z, z), E12 = eDot(z, y), E22 = eDot(y, y);
      const Cx A11 = aDot(z, z), A12 = aDot(z, y), A22 = aDot(y, y);
      // det(E - l A) = 0: qa l^2 - qb l + qc = 0.
      const double qa = A11.real() * A22.real() - std::norm(A12);
      const double qb = E11.real() * A22.real() + E22.real() * A11.real() - 2.0 * (std::conj(E12) * A12).real();
      const double qc = E11.real() * E22.real() - std::norm(E12);
      const double disc = qb * qb - 4.0 * qa * qc;
      if (!(qa != 0) || !(disc >= 0)) break;
      const double sq = std::sqrt(disc);
      Eigen::VectorXcd best;
      double bestR = r;
      for (const double l : {(qb - sq) / (2.0 * qa), (qb + sq) / (2.0 * qa)}) {
        // (E - l A) v = 0: v = (-(E12 - l A12), E11 - l A11), or from the second row.
        Cx v1 = -(E12 - l * A12), v2 = E11 - l * A11;
        const Cx w1 = E22 - l * A22, w2 = -(std::conj(E12) - l * std::conj(A12));
        if (std::norm(w1) + std::norm(w2) > std::norm(v1) + std::norm(v2)) v1 = w1, v2 = w2;
        if (!(std::norm(v1) + std::norm(v2) > 0)) continue;
        const Eigen::VectorXcd cand = v1 * z + v2 * y;
        const double rc = ratio(cand);
        if (rc > 0 && rc < bestR) bestR = rc, best = cand;
      }
      if (best.size() == 0) break;
      z = best / std::sqrt(aDot(best, best).real());
      r = bestR;
    }
    if (r < r0 * (1.0 - 1e-9)) {
      out.relaxed.resize(n);
      for (size_t v = 0; v < n; ++v) out.relaxed[v] = glm::dvec2(z[v].real(), z[v].imag());
      if (!std::all_of(out.relaxed.begin(), out.relaxed.end(),
                       [](const glm::dvec2& q) { return std::isfinite(q.x) && std::isfinite(q.y); }))
        out.relaxed.clear();
      else
        normalise(c, out.relaxed);
    }
  }
  normalise(c, out.uv);
  return out;
}

ChartMeasure measureChart(const ChartMesh& c, std::span<const glm::dvec2> uv) {
  ChartMeasure m;
  double pos = 0, neg = 0;
  std::vector<double> sign(c.tri.size());
  double distSum = 0;
  m.linf = 0;
  for (size_t t = 0; t < c.tri.size(); ++t) {
    const glm::uvec3 f = c.tri[t];
    const double a3 = 0.5 * glm::length(glm::cross(c.pos[f.y] - c.pos[f.x], c.pos[f.z] - c.pos[f.x]));
    const double au = signedArea(uv[f.x], uv[f.y], uv[f.z]);
    m.area3 += a3;
    m.areaUV += std::abs(au);
    sign[t] = au;
    (au >= 0 ? pos : neg) += a3;
    double s1, s2, det;
    triangleSingularValues(c.pos[f.x], c.pos[f.y], c.pos[f.z], uv[f.x], uv[f.y], uv[f.z], s1, s2, det);
    if (a3 > 0) {
      const double sa = s1 * s2;
      // max(s1 s2, 1/(s1 s2)), bounded so that one collapsed sliver counts as very distorted
      // in proportion to its area rather than infinitely.
      distSum += a3 * std::min(1e3, std::max(sa, sa > 0 ? 1.0 / sa : 1e3));
      m.l2Sum += a3 * 0.5 * (s1 * s1 + s2 * s2);
      m.linf = std::max(m.linf, s1);
    }
  }
  const double majority = neg > pos ? -1.0 : 1.0;
  for (size_t t = 0; t < c.tri.size(); ++t)
    if (sign[t] * majority < 0) ++m.flipped;
  for (size_t t = 0; t < c.tri.size(); ++t)
    if (sign[t] == 0) ++m.uvDegenerate;
  m.areaDistortion = m.area3 > 0 ? distSum / m.area3 : 1.0;
  return m;
}

}  // namespace radatlas::atlas
