#include "pavedem/world/integrate.hpp"

#include <cmath>

#include "pavedem/core/simd.hpp"

namespace pavedem {

namespace {

// Eigen stores a quaternion as (x, y, z, w).
PAVEDEM_CLONES double kick_drift_simd(double* __restrict X, double* __restrict V, double* __restrict W,
                                      double* __restrict Q, const double* __restrict F, const double* __restrict T,
                                      const double* __restrict M, const double* __restrict I,
                                      const double* __restrict XR, std::size_t begin, std::size_t end, double h,
                                      double dt, double& a2max_out) {
  double d2max = 0.0;
  double a2max = 0.0;
#pragma omp simd reduction(max : d2max, a2max)
  for (std::size_t p = begin; p < end; ++p) {
    const double km = h / M[p], ki = h / I[3 * p];
    const double vx = V[3 * p] + km * F[3 * p], vy = V[3 * p + 1] + km * F[3 * p + 1],
                 vz = V[3 * p + 2] + km * F[3 * p + 2];
    const double wx = W[3 * p] + ki * T[3 * p], wy = W[3 * p + 1] + ki * T[3 * p + 1],
                 wz = W[3 * p + 2] + ki * T[3 * p + 2];
    V[3 * p] = vx, V[3 * p + 1] = vy, V[3 * p + 2] = vz;
    W[3 * p] = wx, W[3 * p + 1] = wy, W[3 * p + 2] = wz;
    const double x = X[3 * p] + dt * vx, y = X[3 * p + 1] + dt * vy, z = X[3 * p + 2] + dt * vz;
    X[3 * p] = x, X[3 * p + 1] = y, X[3 * p + 2] = z;
    const double ex = x - XR[3 * p], ey = y - XR[3 * p + 1], ez = z - XR[3 * p + 2];
    const double d2 = ex * ex + ey * ey + ez * ez;
    d2max = d2 > d2max ? d2 : d2max;
    // Rotation by theta = dt omega as the quaternion (cos(a/2), sin(a/2)/a theta), by the series of
    // half_angle_series() (core/types.hpp), exact to double precision up to a = 0.1 rad; larger angles (never seen in
    // a step: 10^4 rad/s at dt = 1e-5 s) are redone with trigonometry after the loop.
    const double tx = dt * wx, ty = dt * wy, tz = dt * wz;
    const double a2 = tx * tx + ty * ty + tz * tz;
    const bool small = a2 <= kSeriesAngle2;
    a2max = a2 > a2max ? a2 : a2max;
    double c, s;
    half_angle_series(a2, c, s);
    const double rx = s * tx, ry = s * ty, rz = s * tz;
    const double qx = Q[4 * p], qy = Q[4 * p + 1], qz = Q[4 * p + 2], qw = Q[4 * p + 3];
    // (c, r) * (qw, q) = (c qw - r.q, c q + qw r + r x q)
    double nw = c * qw - (rx * qx + ry * qy + rz * qz);
    double nx = c * qx + qw * rx + (ry * qz - rz * qy);
    double ny = c * qy + qw * ry + (rz * qx - rx * qz);
    double nz = c * qz + qw * rz + (rx * qy - ry * qx);
    const double inv = 1.0 / std::sqrt(nw * nw + nx * nx + ny * ny + nz * nz);
    // New orientation where the series holds, the old one (redone below) where it does not; written as a blend
    // with weights exactly 1 and 0, which the vectoriser keeps as plain stores.
    const double keep_new = small ? 1.0 : 0.0, keep_old = 1.0 - keep_new;
    Q[4 * p] = keep_new * (nx * inv) + keep_old * qx;
    Q[4 * p + 1] = keep_new * (ny * inv) + keep_old * qy;
    Q[4 * p + 2] = keep_new * (nz * inv) + keep_old * qz;
    Q[4 * p + 3] = keep_new * (nw * inv) + keep_old * qw;
  }
  a2max_out = a2max;
  return d2max;
}

}  // namespace

double kick_drift_range(Particles& P, const Vec3* x_ref, std::size_t begin, std::size_t end, double h, double dt) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Quat) == 4 * sizeof(double));
  double a2max = 0.0;
  const double d2max = kick_drift_simd(P.x[0].data(), P.v[0].data(), P.omega[0].data(), P.q[0].coeffs().data(),
                                       P.force[0].data(), P.torque[0].data(), P.mass.data(), P.inertia[0].data(),
                                       x_ref[0].data(), begin, end, h, dt, a2max);
  if (a2max > kSeriesAngle2)
    for (std::size_t p = begin; p < end; ++p) {
      const Vec3 theta = dt * P.omega[p];
      if (theta.squaredNorm() > kSeriesAngle2) P.q[p] = (rotation_from_vector(theta) * P.q[p]).normalized();
    }
  return d2max;
}

}  // namespace pavedem
