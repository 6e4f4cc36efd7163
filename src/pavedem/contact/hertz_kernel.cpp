// The Hertz-Mindlin particle-particle batch kernel written for the vectoriser: flat arrays, no branches, one contact
// per SIMD lane. It computes exactly what HertzMindlinLaw::evaluate() does (tests/test_engine.cpp compares the two);
// built for AVX-512 (x86-64-v4) and for any x86-64, chosen at run time. Both builds perform the same IEEE operations
// in the same order on each contact, so results do not depend on which one runs.
#include <algorithm>

#include "pavedem/contact/hertz_mindlin.hpp"
#include "pavedem/core/simd.hpp"

namespace pavedem {

namespace {

struct HertzConstants {
  double E, G, damp, shear_ratio, mu;
};

/// The loop body; kStride > 0 fixes the history stride at compile time (the usual 3), 0 takes it from the batch.
/// kLoads: the batch wants stiffness and damping (PairBatch::stiffness not null).
template <long kStride, bool kLoads>
[[gnu::always_inline]] inline void hertz_pairs_body(const PairBatch& b, std::size_t begin, std::size_t end,
                                                    const HertzConstants& k) {
  const double* __restrict X = b.x->data();
  const double* __restrict V = b.v->data();
  const double* __restrict W = b.omega->data();
  const double* __restrict R = b.radius;
  const double* __restrict M = b.mass;
  const std::uint32_t* __restrict I = b.i;
  const std::uint32_t* __restrict J = b.j;
  double* __restrict H = b.history;
  double* __restrict F = b.force->data();
  double* __restrict TI = b.torque_i->data();
  double* __restrict TJ = b.torque_j->data();
  double* __restrict FN = b.normal_force;
  double* __restrict SN = b.stiffness;
  double* __restrict CN = b.damping;
  double* __restrict EN = b.energy;
  std::uint8_t* __restrict A = b.active;
  const long stride = kStride > 0 ? kStride : b.stride;
  const double dt = b.dt;
  // Two passes over blocks of kBlock contacts (loop fission): the first gathers the particles and computes the
  // geometry and the normal force, the second the tangential spring and the stores. Each loop keeps fewer values
  // alive than one long loop would, so the vector registers spill less; the block's intermediates stay in L1.
  constexpr std::size_t kBlock = 64;
  alignas(64) double bnx[kBlock], bny[kBlock], bnz[kBlock], bvx[kBlock], bvy[kBlock], bvz[kBlock], bli[kBlock],
      blj[kBlock], bfn[kBlock], bsn[kBlock], bcn[kBlock], bfe[kBlock], bov[kBlock], bst[kBlock], bin[kBlock],
      bvn[kBlock];
  for (std::size_t c0 = begin; c0 < end; c0 += kBlock) {
    const std::size_t m = std::min(kBlock, end - c0);
    // The next block's partners: their data is near in memory (Morton order) but not always in L2 on large beds.
    for (std::size_t c = c0 + kBlock, ce = std::min(end, c0 + 2 * kBlock); c < ce; ++c) {
      const std::size_t j = J[c];
      __builtin_prefetch(X + 3 * j);
      __builtin_prefetch(V + 3 * j);
      __builtin_prefetch(W + 3 * j);
      __builtin_prefetch(R + j);
      __builtin_prefetch(M + j);
    }
#pragma omp simd
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t c = c0 + q;
      const int i = static_cast<int>(I[c]), j = static_cast<int>(J[c]);  // 32-bit gathers
      const double dx = X[3 * j] - X[3 * i], dy = X[3 * j + 1] - X[3 * i + 1], dz = X[3 * j + 2] - X[3 * i + 2];
      const double d2 = dx * dx + dy * dy + dz * dz;
      const double ri = R[i], rj = R[j], rs = ri + rj;
      const bool in = d2 < rs * rs;
      const double dist = std::sqrt(d2), inv = 1.0 / dist;
      const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
      const double ov = in ? rs - dist : 0.0;
      const double li = ri - 0.5 * ov, lj = rj - 0.5 * ov;
      // Velocity of i's contact point relative to j's: v_i + w_i x (li n) - v_j + w_j x (lj n).
      const double ax = li * W[3 * i] + lj * W[3 * j], ay = li * W[3 * i + 1] + lj * W[3 * j + 1],
                   az = li * W[3 * i + 2] + lj * W[3 * j + 2];
      const double vx = V[3 * i] - V[3 * j] + (ay * nz - az * ny);
      const double vy = V[3 * i + 1] - V[3 * j + 1] + (az * nx - ax * nz);
      const double vz = V[3 * i + 2] - V[3 * j + 2] + (ax * ny - ay * nx);
      const double reff = ri * rj / rs, meff = M[i] * M[j] / (M[i] + M[j]);
      const double a = std::sqrt(reff * ov);
      const double sn = 2.0 * k.E * a, st = 8.0 * k.G * a;
      const double vn = nx * vx + ny * vy + nz * vz;
      const double fe = (4.0 / 3.0) * k.E * a * ov;
      const double cn = k.damp * std::sqrt(sn * meff);
      double fn = fe + cn * vn;
      fn = fn < 0.0 ? 0.0 : fn;
      bnx[q] = nx, bny[q] = ny, bnz[q] = nz;
      bvx[q] = vx, bvy[q] = vy, bvz[q] = vz, bvn[q] = vn;
      bli[q] = li, blj[q] = lj;
      bfn[q] = fn, bsn[q] = sn, bcn[q] = cn, bfe[q] = fe, bov[q] = ov, bst[q] = st;
      bin[q] = in ? 1.0 : 0.0;
    }
#pragma omp simd
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t c = c0 + q;
      const bool in = bin[q] != 0.0;
      const double nx = bnx[q], ny = bny[q], nz = bnz[q];
      const double vx = bvx[q], vy = bvy[q], vz = bvz[q], vn = bvn[q];
      const double li = bli[q], lj = blj[q], sn = bsn[q], cn = bcn[q], fe = bfe[q], ov = bov[q], st = bst[q];
      double fn = bfn[q];
      // Tangential spring: rotated into the tangent plane keeping its length, advanced, capped (tangential.hpp).
      double hx = H[stride * c], hy = H[stride * c + 1], hz = H[stride * c + 2];
      const double len0 = hx * hx + hy * hy + hz * hz;
      const double hn = hx * nx + hy * ny + hz * nz;
      hx -= hn * nx;
      hy -= hn * ny;
      hz -= hn * nz;
      const double len1 = hx * hx + hy * hy + hz * hz;
      const double sc = ((len0 > 0.0) & (len1 > 0.0)) ? std::sqrt(len0 / (len1 > 0.0 ? len1 : 1.0)) : 1.0;
      hx *= sc;
      hy *= sc;
      hz *= sc;
      const double tx = vx - vn * nx, ty = vy - vn * ny, tz = vz - vn * nz;
      hx += tx * dt;
      hy += ty * dt;
      hz += tz * dt;
      const double ct = cn * k.shear_ratio;
      double fx = -st * hx - ct * tx, fy = -st * hy - ct * ty, fz = -st * hz - ct * tz;
      const double ft2 = fx * fx + fy * fy + fz * fz, cap = k.mu * fn;
      const bool slide = ft2 > cap * cap;
      const double s = slide ? cap / std::sqrt(ft2 > 0.0 ? ft2 : 1.0) : 1.0;
      fx *= s;
      fy *= s;
      fz *= s;
      const double st_safe = st > 0.0 ? st : 1.0;
      hx = slide ? (st > 0.0 ? -(fx + ct * tx) / st_safe : 0.0) : hx;
      hy = slide ? (st > 0.0 ? -(fy + ct * ty) / st_safe : 0.0) : hy;
      hz = slide ? (st > 0.0 ? -(fz + ct * tz) / st_safe : 0.0) : hz;
      hx = in ? hx : 0.0;
      hy = in ? hy : 0.0;
      hz = in ? hz : 0.0;
      fx = in ? fx : 0.0;
      fy = in ? fy : 0.0;
      fz = in ? fz : 0.0;
      fn = in ? fn : 0.0;
      H[stride * c] = hx;
      H[stride * c + 1] = hy;
      H[stride * c + 2] = hz;
      const double Fx = fx - fn * nx, Fy = fy - fn * ny, Fz = fz - fn * nz;
      F[3 * c] = Fx;
      F[3 * c + 1] = Fy;
      F[3 * c + 2] = Fz;
      const double cx = ny * Fz - nz * Fy, cy = nz * Fx - nx * Fz, cz = nx * Fy - ny * Fx;
      TI[3 * c] = li * cx;
      TI[3 * c + 1] = li * cy;
      TI[3 * c + 2] = li * cz;
      TJ[3 * c] = lj * cx;
      TJ[3 * c + 1] = lj * cy;
      TJ[3 * c + 2] = lj * cz;
      FN[c] = fn;
      if constexpr (kLoads) {
        SN[c] = in ? sn : 0.0;
        CN[c] = in ? cn : 0.0;
      }
      EN[c] = in ? 0.4 * fe * ov + 0.5 * st * (hx * hx + hy * hy + hz * hz) : 0.0;
      A[c] = static_cast<std::uint8_t>(in);
    }
  }
}

PAVEDEM_CLONES void hertz_pairs_stride3(const PairBatch& b, std::size_t begin, std::size_t end, HertzConstants k) {
  if (b.stiffness)
    hertz_pairs_body<3, true>(b, begin, end, k);
  else
    hertz_pairs_body<3, false>(b, begin, end, k);
}

PAVEDEM_CLONES void hertz_pairs_any(const PairBatch& b, std::size_t begin, std::size_t end, HertzConstants k) {
  if (b.stiffness)
    hertz_pairs_body<0, true>(b, begin, end, k);
  else
    hertz_pairs_body<0, false>(b, begin, end, k);
}

}  // namespace

void HertzMindlinLaw::pair_batch(const PairBatch& b, std::size_t begin, std::size_t end) const {
  // The vector kernel keeps the tangential spring in the first three history slots, as evaluate() does.
  const HertzConstants k{p_.youngs_eff, p_.shear_eff, damp_, shear_ratio_, p_.friction};
  if (b.stride == 3)
    hertz_pairs_stride3(b, begin, end, k);
  else
    hertz_pairs_any(b, begin, end, k);
}

void HertzMindlinLaw::scalar_pair_batch(const PairBatch& b, std::size_t begin, std::size_t end) const {
  ContactLawImpl<HertzMindlinLaw>::pair_batch(b, begin, end);
}

}  // namespace pavedem
