#include "core/delay/hessenberg_eigenvalues.h"

#include <cfloat>
#include <cmath>

namespace balance::delay::internal {

namespace {
inline double SignOf(double magnitude, double sign) {
  return sign >= 0.0 ? std::fabs(magnitude) : -std::fabs(magnitude);
}
}  // namespace

bool HessenbergEigenvalues(CollocationMatrix* matrix, std::complex<double>* values) {
  CollocationMatrix& h = *matrix;
  const int n = static_cast<int>(h.rows());
  double norm = 0.0;  // of the Hessenberg part, for the deflation test of zero diagonals
  for (int i = 0; i < n; ++i)
    for (int j = std::max(i - 1, 0); j < n; ++j) norm += std::fabs(h(i, j));
  int nn = n - 1;
  double shift = 0.0;  // accumulated exceptional shifts
  double p = 0.0, q = 0.0, r = 0.0, s = 0.0, w = 0.0, x = 0.0, y = 0.0, z = 0.0;
  while (nn >= 0) {
    int iterations = 0;
    int l = 0;
    do {
      // Small subdiagonal element: the active block is rows l..nn.
      for (l = nn; l >= 1; --l) {
        s = std::fabs(h(l - 1, l - 1)) + std::fabs(h(l, l));
        if (s == 0.0) s = norm;
        if (std::fabs(h(l, l - 1)) <= DBL_EPSILON * s) {
          h(l, l - 1) = 0.0;
          break;
        }
      }
      x = h(nn, nn);
      if (l == nn) {  // one real eigenvalue deflated
        values[nn] = {x + shift, 0.0};
        --nn;
        break;
      }
      y = h(nn - 1, nn - 1);
      w = h(nn, nn - 1) * h(nn - 1, nn);
      if (l == nn - 1) {  // a 2 x 2 block deflated: its two eigenvalues
        p = 0.5 * (y - x);
        q = p * p + w;
        z = std::sqrt(std::fabs(q));
        x += shift;
        if (q >= 0.0) {
          z = p + SignOf(z, p);
          values[nn - 1] = values[nn] = {x + z, 0.0};
          if (z != 0.0) values[nn] = {x - w / z, 0.0};
        } else {
          values[nn - 1] = {x + p, -z};
          values[nn] = {x + p, z};
        }
        nn -= 2;
        break;
      }
      if (iterations == 30) return false;
      if (iterations == 10 || iterations == 20) {
        // Exceptional shift against cycling (EISPACK hqr).
        shift += x;
        for (int i = 0; i <= nn; ++i) h(i, i) -= x;
        s = std::fabs(h(nn, nn - 1)) + std::fabs(h(nn - 1, nn - 2));
        y = x = 0.75 * s;
        w = -0.4375 * s * s;
      }
      ++iterations;
      // Two consecutive small subdiagonals: start the bulge at row m.
      int m = nn - 2;
      for (; m >= l; --m) {
        z = h(m, m);
        r = x - z;
        s = y - z;
        p = (r * s - w) / h(m + 1, m) + h(m, m + 1);
        q = h(m + 1, m + 1) - z - r - s;
        r = h(m + 2, m + 1);
        s = std::fabs(p) + std::fabs(q) + std::fabs(r);
        const double inv_s = 1.0 / s;
        p *= inv_s;
        q *= inv_s;
        r *= inv_s;
        if (m == l) break;
        const double u = std::fabs(h(m, m - 1)) * (std::fabs(q) + std::fabs(r));
        const double v =
            std::fabs(p) * (std::fabs(h(m - 1, m - 1)) + std::fabs(z) + std::fabs(h(m + 1, m + 1)));
        if (u <= DBL_EPSILON * v) break;
      }
      for (int i = m + 2; i <= nn; ++i) {
        h(i, i - 2) = 0.0;
        if (i != m + 2) h(i, i - 3) = 0.0;
      }
      // Double-shift QR step on rows l..nn and columns m..nn (3 x 3
      // Householder reflectors chasing the bulge).
      for (int k = m; k <= nn - 1; ++k) {
        if (k != m) {
          p = h(k, k - 1);
          q = h(k + 1, k - 1);
          r = k != nn - 1 ? h(k + 2, k - 1) : 0.0;
          x = std::fabs(p) + std::fabs(q) + std::fabs(r);
          if (x != 0.0) {
            const double inv_x = 1.0 / x;
            p *= inv_x;
            q *= inv_x;
            r *= inv_x;
          }
        }
        s = SignOf(std::sqrt(p * p + q * q + r * r), p);
        if (s == 0.0) continue;
        if (k == m) {
          if (l != m) h(k, k - 1) = -h(k, k - 1);
        } else {
          h(k, k - 1) = -s * x;
        }
        // Reciprocals instead of 5 divisions (the reflector is the hot path).
        p += s;
        const double inv_s = 1.0 / s, inv_p = 1.0 / p;
        x = p * inv_s;
        y = q * inv_s;
        z = r * inv_s;
        q *= inv_p;
        r *= inv_p;
        for (int j = k; j <= nn; ++j) {  // rows k..k+2
          p = h(k, j) + q * h(k + 1, j);
          if (k != nn - 1) {
            p += r * h(k + 2, j);
            h(k + 2, j) -= p * z;
          }
          h(k + 1, j) -= p * y;
          h(k, j) -= p * x;
        }
        const int last = nn < k + 3 ? nn : k + 3;
        for (int i = l; i <= last; ++i) {  // columns k..k+2
          p = x * h(i, k) + y * h(i, k + 1);
          if (k != nn - 1) {
            p += z * h(i, k + 2);
            h(i, k + 2) -= p * r;
          }
          h(i, k + 1) -= p * q;
          h(i, k) -= p;
        }
      }
    } while (l < nn - 1);
  }
  return true;
}

}  // namespace balance::delay::internal
