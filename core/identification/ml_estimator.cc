#include "core/identification/ml_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"
#include "core/identification/anderson_acceleration.h"
#include "core/identification/autocorrelation.h"
#include "core/identification/estimators.h"
#include "core/identification/gmm_estimator.h"
#include "core/identification/smoother_pass.h"
#include "core/identification/spectral_radius.h"

namespace balance::identification {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr const char* kEstimateMl = "EstimateMl";
constexpr double kLog2Pi = 1.8378770664093453;

// Parameters of the model in the header. For kSemiImplicitEuler `f` holds F
// and `noise` Sigma_u; a and q are derived from them.
struct Params {
  MatrixXd f;      // A (general) or F (structured)
  MatrixXd noise;  // Q (general) or Sigma_u (structured)
  VectorXd r;      // measurement-noise variances
};

// T0 and S of the semi-implicit Euler step, and S^+ = (S^T S)^{-1} S^T.
struct Structure {
  bool structured = false;
  int n = 0, p = 0;
  MatrixXd t0, s, s_pinv;

  Structure(MlStructure kind, int channels, double dt)
      : structured(kind == MlStructure::kSemiImplicitEuler), n(channels) {
    if (!structured) return;
    p = n / 2;
    const MatrixXd eye = MatrixXd::Identity(p, p);
    t0 = MatrixXd::Identity(n, n);
    t0.topRightCorner(p, p) = dt * eye;
    s.resize(n, p);
    s << dt * dt * eye, dt * eye;
    s_pinv = (s.transpose() * s).ldlt().solve(s.transpose());
  }
  MatrixXd A(const Params& th) const {
    return structured ? MatrixXd(t0 + s * th.f) : th.f;
  }
  MatrixXd Q(const Params& th) const {
    return structured ? MatrixXd(s * th.noise * s.transpose()) : th.noise;
  }
};

// Sufficient statistics of one E-step, summed over trials.
struct Moments {
  MatrixXd s00, s11, s10;  // sum E[x_t x_t^T], E[x+ x+^T], E[x+ x_t^T]
  VectorXd residual;       // sum diag E[(z - x)(z - x)^T]
  double transitions = 0;  // sum (N_i - 1)
  double samples = 0;      // sum N_i
  double log_likelihood = 0;
};

MatrixXd Symmetric(const MatrixXd& m) { return 0.5 * (m + m.transpose()); }

// Discrete Lyapunov X = C + M X M^T by doubling (log2 of the decay time
// squarings instead of one iteration per sample of memory).
MatrixXd Lyapunov(MatrixXd m, MatrixXd c) {
  for (int k = 0; k < 60; ++k) {
    const MatrixXd next = c + m * c * m.transpose();
    m = m * m;
    const bool done = (next - c).norm() <= 1e-15 * next.norm();
    c = next;
    if (done || m.norm() < 1e-17) break;
  }
  return Symmetric(c);
}

// Steady-state filter and smoother quantities for the current parameters.
struct SteadyState {
  MatrixXd a, gain, phi, a_gain, jgain, smooth_input, ps, s_inv;
  // Near a trial's end the smoother covariance P_{t|N} = P_s + D_t is not
  // yet P_s: D_{N-1} = P_f - P_s, D_t = J D_{t+1} J^T. end_excess is the sum
  // of D_t over one trial, the Lyapunov X = D_{N-1} + J X J^T (trials much
  // longer than the smoother's memory); end_last is D_{N-1}.
  MatrixXd end_excess, end_last;
  double log_det_s = 0;
  bool ok = false;
};

SteadyState Solve(const MatrixXd& a, const MatrixXd& q, const VectorXd& r) {
  const Eigen::Index n = a.rows();
  const MatrixXd rr = r.asDiagonal();
  const MatrixXd eye = MatrixXd::Identity(n, n);
  SteadyState ss;
  // Filter Riccati equation P = A (P^{-1} + R^{-1})^{-1} A^T + Q by the
  // structure-preserving doubling algorithm (Chu et al. 2004) on
  // X = Ah^T X (I + G X)^{-1} Ah + H with Ah = A^T, G = R^{-1}, H = Q:
  // quadratic convergence, ~10-20 small steps whatever the filter's memory.
  MatrixXd ak = a.transpose();
  MatrixXd gk = r.cwiseInverse().asDiagonal();
  MatrixXd hk = Symmetric(q);
  for (int k = 0; k < 100; ++k) {
    const Eigen::PartialPivLU<MatrixXd> lu(eye + gk * hk);
    const MatrixXd w_a = lu.solve(ak);   // (I + G H)^{-1} A_k
    const MatrixXd w_g = lu.solve(gk);   // (I + G H)^{-1} G
    const MatrixXd h_next = Symmetric(hk + ak.transpose() * hk * w_a);
    gk = Symmetric(gk + ak * w_g * ak.transpose());
    ak = ak * w_a;
    const bool done = (h_next - hk).norm() <= 1e-14 * h_next.norm();
    hk = h_next;
    if (!AllFinite(hk)) return ss;
    if (done) break;
  }
  const MatrixXd p = hk;  // prediction covariance P_{t+1|t}
  const MatrixXd s = p + rr;
  const Eigen::LLT<MatrixXd> s_llt(s);
  if (s_llt.info() != Eigen::Success) return ss;
  ss.a = a;
  ss.gain = s_llt.solve(p).transpose();  // K = P S^{-1}
  const MatrixXd pf = Symmetric((eye - ss.gain) * p);
  ss.phi = a * (eye - ss.gain);
  ss.a_gain = a * ss.gain;
  const Eigen::LLT<MatrixXd> p_llt(p);
  if (p_llt.info() != Eigen::Success) return ss;
  ss.jgain = p_llt.solve(a * pf).transpose();  // J = P_f A^T P^{-1}
  ss.smooth_input = eye - ss.jgain * a;
  // P_s = P_f + J (P_s - P) J^T.
  ss.ps = Lyapunov(ss.jgain,
                   Symmetric(pf - ss.jgain * p * ss.jgain.transpose()));
  ss.end_last = Symmetric(pf - ss.ps);
  ss.end_excess = Lyapunov(ss.jgain, ss.end_last);
  ss.s_inv = s_llt.solve(eye);
  ss.log_det_s = 2.0 * s_llt.matrixLLT().diagonal().array().log().sum();
  ss.ok = AllFinite(ss.ps) && AllFinite(ss.jgain);
  return ss;
}

// One trial's filter + smoother pass (the four-channel DIP has its own SIMD
// kernel, smoother_pass.h), fused so that small channel counts run on
// fixed-size registers and the two serial chains carry one matrix-vector
// product per sample each:
//   forward   x_{t+1|t} = Phi x_{t|t-1} + A K z_t,  Phi = A (I - K),
//             x_{t|t} = x_{t|t-1} + K e_t,  e_t = z_t - x_{t|t-1};
//   backward  x_{t|N} = (I - J A) x_{t|t} + J x_{t+1|N}.
// Accumulates the moments of x_{t|N} (the covariances are added by the
// caller) and e^T S^{-1} e. `xf` is scratch of at least n x N_i.
template <int N>
void TrialPass(const SteadyState& ss, const MatrixXd& z, MatrixXd& xf,
               Moments& mo, double& quad) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  const Eigen::Index n = z.rows(), len = z.cols();
  const Mat phi = ss.phi, a_gain = ss.a_gain, gain = ss.gain,
            s_inv = ss.s_inv, jgain = ss.jgain, smooth = ss.smooth_input;
  Mat s00 = Mat::Zero(n, n), s10 = Mat::Zero(n, n);
  Vec res = Vec::Zero(n);
  Vec xp = Vec::Zero(n);
  double q = 0;
  for (Eigen::Index t = 0; t < len; ++t) {
    const Eigen::Map<const Vec> zt(z.col(t).data(), n);
    const Vec e = zt - xp;
    q += e.dot(s_inv * e);
    xf.col(t) = xp + gain * e;
    xp = phi * xp + a_gain * zt;
  }
  Vec next = xf.col(len - 1);  // x_{N|N}
  {
    const Eigen::Map<const Vec> zt(z.col(len - 1).data(), n);
    res += (zt - next).cwiseAbs2();
  }
  Mat last = next * next.transpose();
  for (Eigen::Index t = len - 2; t >= 0; --t) {
    const Eigen::Map<const Vec> zt(z.col(t).data(), n);
    const Eigen::Map<const Vec> f(xf.col(t).data(), n);
    const Vec xs = smooth * f + jgain * next;
    s00.noalias() += xs * xs.transpose();
    s10.noalias() += next * xs.transpose();
    res += (zt - xs).cwiseAbs2();
    next = xs;
  }
  mo.s00 += s00;
  // sum_{t>=1} x_t x_t^T = sum_{t<=N-2} x_t x_t^T - x_0 x_0^T + x_{N-1} x_{N-1}^T
  mo.s11 += MatrixXd(s00) - MatrixXd(next * next.transpose()) + MatrixXd(last);
  mo.s10 += s10;
  mo.residual += res;
  quad += q;
}

// E-step over every trial (zt[i] is n x N_i, column t = z_t).
Moments EStep(const std::vector<MatrixXd>& zt, const SteadyState& ss,
              MatrixXd& scratch) {
  const Eigen::Index n = ss.a.rows();
  Moments mo;
  mo.s00 = mo.s11 = mo.s10 = MatrixXd::Zero(n, n);
  mo.residual = VectorXd::Zero(n);
  double quad = 0;
  SmootherGains4 gains4;
  if (n == 4) {
    gains4 = {ss.phi, ss.a_gain, ss.gain, ss.jgain, ss.smooth_input};
  }
  for (const MatrixXd& z : zt) {
    if (scratch.rows() != n || scratch.cols() < z.cols()) {
      scratch.resize(n, z.cols());
    }
    switch (n) {
      case 1: TrialPass<1>(ss, z, scratch, mo, quad); break;
      case 2: TrialPass<2>(ss, z, scratch, mo, quad); break;
      case 4: {
        const SmootherPassSums4 sums = SmootherPass4(gains4, z, scratch);
        mo.s00 += sums.s00;
        mo.s11 += sums.s00 - sums.first * sums.first.transpose() +
                  sums.last * sums.last.transpose();
        mo.s10 += sums.s10;
        mo.residual += sums.residual;
        quad += ss.s_inv.cwiseProduct(sums.innovations).sum();
        break;
      }
      case 6: TrialPass<6>(ss, z, scratch, mo, quad); break;
      default: TrialPass<Eigen::Dynamic>(ss, z, scratch, mo, quad); break;
    }
    mo.transitions += static_cast<double>(z.cols() - 1);
    mo.samples += static_cast<double>(z.cols());
  }
  // The smoother covariances: sum_t P_{t|N} = N P_s + end_excess per trial
  // (t = 0..N-2 for s00 leaves out D_{N-1}; the cross term is
  // Cov(x_{t+1}, x_t) = P_{t+1|N} J^T). With them the moments are exactly
  // those of the model whose log-likelihood the filter computes (x_0 drawn
  // from the steady prediction covariance), so that the gradient of
  // Fisher's identity and the likelihood agree.
  const double trials = static_cast<double>(zt.size());
  const MatrixXd tail = mo.transitions * ss.ps + trials * ss.end_excess;
  mo.s00 += tail - trials * ss.end_last;
  mo.s11 += tail;
  mo.s10 += tail * ss.jgain.transpose();
  mo.residual += mo.samples * ss.ps.diagonal() + trials * ss.end_excess.diagonal();
  mo.log_likelihood =
      -0.5 * (mo.samples * (ss.log_det_s + n * kLog2Pi) + quad);
  return mo;
}

// Smallest variance kept in r and in Sigma_u/Q: EM shrinks a variance whose
// true value is 0 geometrically, and an exact 0 would make S singular.
struct Floors {
  VectorXd r;
  double noise = 0;
};

MatrixXd ProjectPsd(const MatrixXd& m, double floor) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(Symmetric(m));
  const VectorXd d = eig.eigenvalues().cwiseMax(floor);
  return eig.eigenvectors() * d.asDiagonal() * eig.eigenvectors().transpose();
}

// E[a x^T], E[a a^T] and E[x x^T] of the model's innovation regression
// a = F x + u (structured: a = S^+ (x+ - T0 x); general: a = x+, F = A).
struct RegressionMoments {
  MatrixXd eax, eaa, exx;
};

RegressionMoments Regression(const Moments& mo, const Structure& st) {
  RegressionMoments m;
  m.exx = mo.s00;
  if (st.structured) {
    const MatrixXd d10 = mo.s10 - st.t0 * mo.s00;
    const MatrixXd d11 = mo.s11 - st.t0 * mo.s10.transpose() - mo.s10 * st.t0.transpose() +
                         st.t0 * mo.s00 * st.t0.transpose();
    m.eax = st.s_pinv * d10;
    m.eaa = st.s_pinv * d11 * st.s_pinv.transpose();
  } else {
    m.eax = mo.s10;
    m.eaa = mo.s11;
  }
  return m;
}

Params MStep(const Moments& mo, const Structure& st, const Floors& fl) {
  Params th;
  const RegressionMoments m = Regression(mo, st);
  th.f = Eigen::LLT<MatrixXd>(m.exx).solve(m.eax.transpose()).transpose();
  th.noise = (m.eaa - th.f * m.eax.transpose()) / mo.transitions;
  th.noise = ProjectPsd(th.noise, fl.noise);
  th.r = (mo.residual / mo.samples).cwiseMax(fl.r);
  return th;
}

// Relative change of the largest-moving parameter block.
double RelativeChange(const Params& a, const Params& b) {
  auto rel = [](const auto& x, const auto& y) {
    return (x - y).norm() / std::max(y.norm(), 1e-300);
  };
  return std::max({rel(a.f, b.f), rel(a.noise, b.noise), rel(a.r, b.r)});
}

// theta as one vector for SQUAREM, each block divided by its size at the
// start so that one step length suits F (entries ~ 10^2 s^-2) and the
// variances (~ 10^-5) alike; unscaled, the large F entries set the step and
// the slowly converging variances get no acceleration.
struct PackingScales {
  double f_scale = 1, noise_scale = 1;
  VectorXd r_scale;

  explicit PackingScales(const Params& start)
      : f_scale(std::max(start.f.norm(), 1e-300)),
        noise_scale(std::max(start.noise.norm(), 1e-300)),
        r_scale(start.r.cwiseMax(1e-300)) {}
};

struct Packing : PackingScales {
  using PackingScales::PackingScales;

  VectorXd Pack(const Params& th) const {
    VectorXd v(th.f.size() + th.noise.size() + th.r.size());
    v << Eigen::Map<const VectorXd>(th.f.data(), th.f.size()) / f_scale,
        Eigen::Map<const VectorXd>(th.noise.data(), th.noise.size()) /
            noise_scale,
        th.r.cwiseQuotient(r_scale);
    return v;
  }
  Params Unpack(const VectorXd& v, const Params& shape) const {
    Params th = shape;
    Eigen::Index o = 0;
    th.f = f_scale * Eigen::Map<const MatrixXd>(v.data(), shape.f.rows(),
                                                shape.f.cols());
    o += shape.f.size();
    th.noise = noise_scale * Eigen::Map<const MatrixXd>(
                                 v.data() + o, shape.noise.rows(),
                                 shape.noise.cols());
    o += shape.noise.size();
    th.r = v.segment(o, shape.r.size()).cwiseProduct(r_scale);
    return th;
  }
};

// Coordinates for Anderson acceleration: F scaled as in Packing, the
// variances on a log scale (matrix log of Sigma_u or Q, log r_i), each
// relative to its start. Extrapolating the variances linearly can push them
// onto their floor, where EM then creeps (a variance near 0 moves by a
// factor per step) and the step test stops far from the maximum; on the log
// scale every combination is a positive variance.
struct LogPacking : PackingScales {
  using PackingScales::PackingScales;

  // exp or log of a symmetric matrix through its eigen-decomposition.
  template <typename Fn>
  static MatrixXd Spectral(const MatrixXd& m, Fn fn) {
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(Symmetric(m));
    const VectorXd d = eig.eigenvalues().unaryExpr(fn);
    return eig.eigenvectors() * d.asDiagonal() * eig.eigenvectors().transpose();
  }

  VectorXd Pack(const Params& th) const {
    const MatrixXd log_noise = Spectral(th.noise / noise_scale, [](double x) {
      return std::log(std::max(x, 1e-300));
    });
    VectorXd v(th.f.size() + th.noise.size() + th.r.size());
    v << Eigen::Map<const VectorXd>(th.f.data(), th.f.size()) / f_scale,
        Eigen::Map<const VectorXd>(log_noise.data(), log_noise.size()),
        th.r.cwiseQuotient(r_scale).array().log().matrix();
    return v;
  }
  Params Unpack(const VectorXd& v, const Params& shape) const {
    Params th = shape;
    Eigen::Index o = 0;
    th.f = f_scale * Eigen::Map<const MatrixXd>(v.data(), shape.f.rows(),
                                                shape.f.cols());
    o += shape.f.size();
    th.noise = noise_scale *
               Spectral(Eigen::Map<const MatrixXd>(v.data() + o, shape.noise.rows(),
                                                   shape.noise.cols()),
                        [](double x) { return std::exp(std::min(x, 700.0)); });
    o += shape.noise.size();
    th.r = v.segment(o, shape.r.size()).array().exp().matrix().cwiseProduct(r_scale);
    return th;
  }
};

// Unconstrained coordinates for the quasi-Newton ascent: F scaled by its
// start size; Sigma_u (or Q) = scale L L^T by its Cholesky factor L with a
// log diagonal; log r_i relative to the start. Every vector is a valid
// parameter set (positive variances, positive-definite noise).
struct CholeskyPacking : PackingScales {
  using PackingScales::PackingScales;

  Eigen::Index Size(const Params& shape) const {
    const Eigen::Index k = shape.noise.rows();
    return shape.f.size() + k * (k + 1) / 2 + shape.r.size();
  }
  VectorXd Pack(const Params& th) const {
    VectorXd v(Size(th));
    Eigen::Index o = 0;
    for (Eigen::Index i = 0; i < th.f.size(); ++i) v(o++) = th.f.data()[i] / f_scale;
    const MatrixXd l = Eigen::LLT<MatrixXd>(Symmetric(th.noise) / noise_scale).matrixL();
    for (Eigen::Index c = 0; c < l.cols(); ++c) {
      for (Eigen::Index r = c; r < l.rows(); ++r) v(o++) = r == c ? std::log(l(r, c)) : l(r, c);
    }
    for (Eigen::Index i = 0; i < th.r.size(); ++i) v(o++) = std::log(th.r(i) / r_scale(i));
    return v;
  }
  MatrixXd Factor(const VectorXd& v, const Params& shape, Eigen::Index offset) const {
    const Eigen::Index k = shape.noise.rows();
    MatrixXd l = MatrixXd::Zero(k, k);
    for (Eigen::Index c = 0; c < k; ++c) {
      for (Eigen::Index r = c; r < k; ++r) {
        const double x = v(offset++);
        l(r, c) = r == c ? std::exp(std::clamp(x, -350.0, 350.0)) : x;
      }
    }
    return l;
  }
  Params Unpack(const VectorXd& v, const Params& shape) const {
    Params th = shape;
    Eigen::Index o = 0;
    for (Eigen::Index i = 0; i < th.f.size(); ++i) th.f.data()[i] = f_scale * v(o++);
    const MatrixXd l = Factor(v, shape, o);
    o += l.rows() * (l.rows() + 1) / 2;
    th.noise = noise_scale * l * l.transpose();
    for (Eigen::Index i = 0; i < th.r.size(); ++i) {
      th.r(i) = r_scale(i) * std::exp(std::clamp(v(o++), -700.0, 700.0));
    }
    return th;
  }

  // The log-likelihood's gradient in these coordinates, by Fisher's
  // identity: the gradient of EM's Q(theta' | theta) at theta' = theta,
  //   dQ/dF = Sigma^-1 (E[a x^T] - F E[x x^T]),
  //   dQ/dSigma = Sigma^-1 (C - T Sigma) Sigma^-1 / 2,
  //     C = E[(a - F x)(a - F x)^T],
  //   dQ/dlog r_i = (res_i / r_i - N) / 2,
  // from the E-step moments that EM's M-step uses.
  VectorXd Gradient(const Params& th, const Moments& mo, const Structure& st,
                    const VectorXd& v) const {
    const RegressionMoments m = Regression(mo, st);
    const Eigen::LLT<MatrixXd> noise(Symmetric(th.noise));
    const MatrixXd gf = noise.solve(m.eax - th.f * m.exx);
    const MatrixXd c = m.eaa - th.f * m.eax.transpose() - m.eax * th.f.transpose() +
                       th.f * m.exx * th.f.transpose();
    const MatrixXd inner = noise.solve(c - mo.transitions * th.noise);
    const MatrixXd gs = 0.5 * Symmetric(noise.solve(inner.transpose()));
    VectorXd g(v.size());
    Eigen::Index o = 0;
    for (Eigen::Index i = 0; i < gf.size(); ++i) g(o++) = gf.data()[i] * f_scale;
    const MatrixXd l = Factor(v, th, o);
    const MatrixXd gl = 2.0 * noise_scale * gs * l;  // d/dL of tr(G L L^T) terms
    for (Eigen::Index cidx = 0; cidx < l.cols(); ++cidx) {
      for (Eigen::Index r = cidx; r < l.rows(); ++r) {
        g(o++) = r == cidx ? gl(r, cidx) * l(r, cidx) : gl(r, cidx);
      }
    }
    for (Eigen::Index i = 0; i < th.r.size(); ++i) {
      g(o++) = 0.5 * (mo.residual(i) / th.r(i) - mo.samples);
    }
    return g;
  }

  // Inverse of the complete-data information (minus the Hessian of Q) in
  // these coordinates, as the quasi-Newton start: with it the first step is
  // close to an EM step, and the updates then learn the missing
  // information EM is slow along. F block: E[x x^T] (x) Sigma^-1 exactly;
  // the Cholesky block: its diagonal at Q's maximum (2T on a log diagonal,
  // T off it, for unit-scaled noise); log r_i: N / 2.
  MatrixXd InverseCompleteInformation(const Params& th, const Moments& mo) const {
    const Eigen::Index nf = th.f.size(), k = th.noise.rows();
    const Eigen::Index nl = k * (k + 1) / 2, nr = th.r.size();
    MatrixXd h = MatrixXd::Zero(nf + nl + nr, nf + nl + nr);
    const MatrixXd sigma = Symmetric(th.noise);
    // (E[x x^T] (x) Sigma^-1)^-1 = E[x x^T]^-1 (x) Sigma, for column-major vec(F).
    const MatrixXd exx_inv = Eigen::LLT<MatrixXd>(mo.s00).solve(MatrixXd::Identity(mo.s00.rows(), mo.s00.cols()));
    for (Eigen::Index a = 0; a < exx_inv.rows(); ++a) {
      for (Eigen::Index b = 0; b < exx_inv.cols(); ++b) {
        h.block(a * k, b * k, k, k) = exx_inv(a, b) * sigma / (f_scale * f_scale);
      }
    }
    Eigen::Index o = nf;
    for (Eigen::Index c = 0; c < k; ++c) {
      for (Eigen::Index r = c; r < k; ++r, ++o) {
        h(o, o) = 1.0 / ((r == c ? 2.0 : 1.0) * mo.transitions);
      }
    }
    for (Eigen::Index i = 0; i < nr; ++i, ++o) h(o, o) = 2.0 / mo.samples;
    return h;
  }
};

using internal::SpectralRadius;

struct EmResult {
  Params theta;
  double log_likelihood = -std::numeric_limits<double>::infinity();
  int iterations = 0;
  int rejected_steps = 0;
  bool converged = false;
};

// EM from `start`: plain, SQUAREM- or Anderson-accelerated.
class Em {
 public:
  Em(const std::vector<MatrixXd>& zt, const Structure& st, const Floors& fl)
      : zt_(zt), st_(st), fl_(fl) {}

  EmResult Run(const Params& theta, const MlOptions& options) {
    EmResult out;
    Moments mo;
    if (!Evaluate(theta, &mo)) {
      throw NumericalFailure(kEstimateMl, "options.start",
                             "the starting estimate gives no steady-state "
                             "Kalman filter (unstable or degenerate start)");
    }
    out.theta = theta;
    out.iterations = 1;
    switch (options.acceleration) {
      case MlAcceleration::kQuasiNewton: RunQuasiNewton(options, mo, out); break;
      case MlAcceleration::kAnderson: RunAnderson(options, mo, out); break;
      case MlAcceleration::kSquarem: RunSquarem(options, mo, out); break;
      case MlAcceleration::kNone: RunSquarem(options, mo, out, false); break;
    }
    out.log_likelihood = mo.log_likelihood;
    return out;
  }

 private:
  // BFGS ascent of the log-likelihood (Lange 1995's quasi-Newton
  // acceleration of EM): the gradient by Fisher's identity from each
  // E-step, the inverse Hessian started at the inverse complete-data
  // information and updated from successive gradients, a backtracking
  // (Armijo) line search on the log-likelihood. Every evaluation is one
  // E-step. A step that finds no ascent is replaced by an EM step, which
  // always ascends, and the Hessian restarted.
  void RunQuasiNewton(const MlOptions& options, Moments& mo, EmResult& out) {
    const CholeskyPacking packing(out.theta);
    Params& theta = out.theta;
    int& used = out.iterations;
    VectorXd v = packing.Pack(theta);
    VectorXd g = packing.Gradient(theta, mo, st_, v);
    MatrixXd h = packing.InverseCompleteInformation(theta, mo);
    Eigen::Index updates = 0;  // BFGS updates so far (restarts keep the count)
    while (used < options.max_iterations) {
      VectorXd d = h * g;
      if (!(g.dot(d) > 0.0)) {  // not an ascent direction: restart the Hessian
        h = packing.InverseCompleteInformation(theta, mo);
        d = h * g;
      }
      const double slope = g.dot(d);
      // The step's predicted gain is slope / 2: below gain_tolerance the
      // maximum is reached as closely as the likelihood can tell. Not
      // before H has taken one update per parameter: the start H is the
      // complete-data curvature, which predicts EM's step, and EM's step
      // gains next to nothing exactly where it is slow.
      const bool informed = updates >= v.size();
      if (informed && 0.5 * slope <= options.gain_tolerance) {
        out.converged = true;
        return;
      }
      // EM's own test, free from the same moments: the EM step from here
      // moves every block by less than `tolerance` (how a start that is
      // already at the maximum, e.g. a jackknife replicate's, ends at once).
      if (RelativeChange(MStep(mo, st_, fl_), theta) <= options.tolerance) {
        out.converged = true;
        return;
      }
      bool accepted = false;
      double step = 1.0;
      Params trial;
      Moments trial_mo;
      VectorXd trial_v;
      // Backtracking: the maximiser of the quadratic through the start
      // (value, slope) and the failed point, kept within [0.1, 0.5] of the
      // failed step; an unstable or degenerate trial point halves it.
      for (int back = 0; back < 6 && used < options.max_iterations; ++back) {
        trial_v = v + step * d;
        trial = packing.Unpack(trial_v, theta);
        trial.r = trial.r.cwiseMax(fl_.r);
        if (!(SpectralRadius(st_.A(trial)) < 1.0) || !Evaluate(trial, &trial_mo)) {
          step *= 0.5;
          continue;
        }
        ++used;
        const double gain = trial_mo.log_likelihood - mo.log_likelihood;
        if (gain >= 1e-4 * step * slope) {
          accepted = true;
          break;
        }
        const double curvature = gain - slope * step;  // < 0: the quadratic's x^2 term
        const double best = curvature < 0.0 ? -0.5 * slope * step * step / curvature : 0.1 * step;
        step = std::clamp(best, 0.1 * step, 0.5 * step);
      }
      if (!accepted) {
        // The E-step's gradient (Fisher's identity with the steady-state
        // smoother, which leaves out each trial's start-up transient and
        // the initial state's density) and the steady-state log-likelihood
        // it is checked against disagree slightly. Along the directions the
        // data barely determine (the velocity channels' sigma_v) that makes
        // a step predicted to gain a few tenths of a nat lose instead
        // (case 1 of the paper's DIP). A failed step predicted to gain at
        // most 10 x gain_tolerance ends the ascent: the maximum is reached
        // to the likelihood's resolution.
        if (0.5 * slope <= 10.0 * options.gain_tolerance) {
          out.converged = true;
          return;
        }
        // Otherwise an EM step: it ascends; its change tests convergence.
        const Params theta1 = MStep(mo, st_, fl_);
        if (RelativeChange(theta1, theta) <= options.tolerance) {
          out.converged = true;
          return;
        }
        if (used >= options.max_iterations || !Evaluate(theta1, &trial_mo)) return;
        ++used;
        ++out.rejected_steps;
        theta = theta1;
        mo = std::move(trial_mo);
        v = packing.Pack(theta);
        g = packing.Gradient(theta, mo, st_, v);
        h = packing.InverseCompleteInformation(theta, mo);
        continue;
      }
      const double change = RelativeChange(trial, theta);
      const VectorXd g_new = packing.Gradient(trial, trial_mo, st_, trial_v);
      const VectorXd sv = trial_v - v, y = g - g_new;  // y: change of minus the gradient
      const double sy = sv.dot(y);
      if (sy > 1e-12 * sv.norm() * y.norm()) {
        // BFGS update of the inverse Hessian of -log L.
        const VectorXd hy = h * y;
        const double rho = 1.0 / sy;
        h += rho * ((1.0 + rho * y.dot(hy)) * sv * sv.transpose() - hy * sv.transpose() -
                    sv * hy.transpose());
        h = Symmetric(h);
        ++updates;
      }
      theta = std::move(trial);
      mo = std::move(trial_mo);
      v = std::move(trial_v);
      g = g_new;
      if (step == 1.0 && change <= options.tolerance) {
        out.converged = true;
        return;
      }
    }
  }

  // `mo` holds the E-step at out.theta on entry and on return.
  void RunAnderson(const MlOptions& options, Moments& mo, EmResult& out) {
    const LogPacking packing(out.theta);
    AndersonAcceleration mixer(options.anderson_memory);
    double best = mo.log_likelihood;
    Params& theta = out.theta;
    int& used = out.iterations;
    while (used < options.max_iterations) {
      const Params theta1 = MStep(mo, st_, fl_);
      if (RelativeChange(theta1, theta) <= options.tolerance) {
        out.converged = true;
        return;
      }
      const bool plain = mixer.history() == 0;
      Params trial = packing.Unpack(
          mixer.Next(packing.Pack(theta), packing.Pack(theta1)), theta);
      Moments trial_mo;
      bool ok;
      if (plain) {
        trial = theta1;
        ok = Evaluate(trial, &trial_mo);
      } else {
        trial.noise = ProjectPsd(trial.noise, fl_.noise);
        trial.r = trial.r.cwiseMax(fl_.r);
        ok = SpectralRadius(st_.A(trial)) < 1.0 && Evaluate(trial, &trial_mo);
      }
      if (ok) ++used;
      // Anderson steps are not monotone; one that stays within
      // anderson_slack nats of the best point seen keeps the history.
      if (ok && (plain || trial_mo.log_likelihood >= best - options.anderson_slack)) {
        theta = std::move(trial);
        mo = std::move(trial_mo);
        best = std::max(best, mo.log_likelihood);
        continue;
      }
      if (plain) return;  // even the EM step is degenerate
      ++out.rejected_steps;
      mixer.Reset();
      if (used >= options.max_iterations || !Evaluate(theta1, &trial_mo)) return;
      ++used;
      theta = theta1;
      mo = std::move(trial_mo);
      best = std::max(best, mo.log_likelihood);
    }
  }

  void RunSquarem(const MlOptions& options, Moments& mo, EmResult& out,
                  bool squarem = true) {
    const Packing packing(out.theta);
    Params& theta = out.theta;
    int& used = out.iterations;
    while (used < options.max_iterations) {
      const Params theta1 = MStep(mo, st_, fl_);
      if (RelativeChange(theta1, theta) <= options.tolerance) {
        out.converged = true;
        break;
      }
      Moments mo1;
      if (!squarem || used + 2 > options.max_iterations) {
        if (!Evaluate(theta1, &mo1)) break;
        ++used;
        theta = theta1;
        mo = std::move(mo1);
        continue;
      }
      // SQUAREM S3: theta' = theta0 - 2 alpha r + alpha^2 v.
      if (!Evaluate(theta1, &mo1)) break;
      ++used;
      const Params theta2 = MStep(mo1, st_, fl_);
      const VectorXd t0 = packing.Pack(theta), t1 = packing.Pack(theta1),
                     t2 = packing.Pack(theta2);
      const VectorXd r = t1 - t0, v = t2 - t1 - r;
      double alpha = -r.norm() / std::max(v.norm(), 1e-300);
      alpha = std::min(alpha, -1.0);
      Moments best_mo;
      Params best;
      bool accepted = false;
      for (int back = 0; back < 6 && used < options.max_iterations; ++back) {
        Params trial = alpha <= -1.0 - 1e-12
                           ? packing.Unpack(
                                 t0 - 2.0 * alpha * r + alpha * alpha * v,
                                 theta)
                           : theta2;
        trial.noise = ProjectPsd(trial.noise, fl_.noise);
        trial.r = trial.r.cwiseMax(fl_.r);
        Moments trial_mo;
        const bool ok = SpectralRadius(st_.A(trial)) < 1.0 &&
                        Evaluate(trial, &trial_mo);
        if (ok) ++used;
        if (ok && trial_mo.log_likelihood >= mo1.log_likelihood) {
          best = std::move(trial);
          best_mo = std::move(trial_mo);
          accepted = true;
          break;
        }
        if (alpha > -1.0 - 1e-12) break;
        alpha = 0.5 * (alpha - 1.0);  // back towards the plain EM step
      }
      if (accepted) {
        theta = std::move(best);
        mo = std::move(best_mo);
      } else {
        theta = theta1;  // the E-step at theta1 is already done
        mo = std::move(mo1);
      }
    }
  }

  bool Evaluate(const Params& theta, Moments* mo) {
    const MatrixXd a = st_.A(theta);
    if (!AllFinite(a) || !AllFinite(theta.noise) || !AllFinite(theta.r)) {
      return false;
    }
    const SteadyState ss = Solve(a, st_.Q(theta), theta.r);
    if (!ss.ok) return false;
    *mo = EStep(zt_, ss, scratch_);
    return std::isfinite(mo->log_likelihood);
  }

  const std::vector<MatrixXd>& zt_;
  const Structure& st_;
  const Floors& fl_;
  MatrixXd scratch_;  // filtered states of the longest trial
};

MatrixXd StartingA(const TrialSet& data, const MlOptions& options) {
  if (options.start == MlStart::kGmm) {
    GmmOptions g;
    g.lags = options.start_lags;
    g.remove_mean = options.remove_mean;
    g.compute_standard_errors = false;
    return EstimateGmm(data, g).A;
  }
  EstimatorOptions e;
  e.m = options.start_lags;
  e.remove_mean = options.remove_mean;
  e.compute_standard_errors = false;
  return options.start == MlStart::kOls ? EstimateOls(data, e).A
                                        : EstimateCr(data, e).A;
}

// Noise parameters matching a start A: Sigma_x = sym(A^{-1} R(1)) (lag 1
// is free of white measurement noise, eq. (3)), r = diag(R(0) - Sigma_x),
// Q = Sigma_x - A Sigma_x A^T, each projected to be positive.
Params StartingParams(const MatrixXd& a0, const Autocorrelation& r,
                      const Structure& st, const Floors& fl) {
  const MatrixXd r0 = Symmetric(r.Lag(0)), r1 = r.Lag(1);
  const VectorXd scale = r0.diagonal();
  MatrixXd sigma_x = Symmetric(a0.fullPivLu().solve(r1));
  Params th;
  th.r = (r0 - sigma_x).diagonal().cwiseMax(1e-2 * scale).cwiseMax(fl.r);
  sigma_x = ProjectPsd(r0 - MatrixXd(th.r.asDiagonal()), 1e-6 * scale.maxCoeff());
  const MatrixXd q = sigma_x - a0 * sigma_x * a0.transpose();
  if (st.structured) {
    th.f = st.s_pinv * (a0 - st.t0);
    th.noise = st.s_pinv * q * st.s_pinv.transpose();
  } else {
    th.f = a0;
    th.noise = q;
  }
  const double top = Symmetric(th.noise).eigenvalues().real().cwiseAbs().maxCoeff();
  th.noise = ProjectPsd(th.noise, std::max(fl.noise, 1e-3 * top));
  return th;
}

std::vector<MatrixXd> Transposed(const TrialSet& data, bool remove_mean) {
  std::vector<MatrixXd> zt;
  zt.reserve(data.trials.size());
  for (const MatrixXd& trial : data.trials) {
    if (remove_mean) {
      zt.push_back((trial.rowwise() - trial.colwise().mean()).transpose());
    } else {
      zt.push_back(trial.transpose());
    }
  }
  return zt;
}

}  // namespace

bool MlOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (structure != MlStructure::kGeneral &&
      structure != MlStructure::kSemiImplicitEuler) {
    return fail("structure must be a known MlStructure");
  }
  if (start != MlStart::kOls && start != MlStart::kCr &&
      start != MlStart::kGmm) {
    return fail("start must be a known MlStart");
  }
  if (start_lags < 1 || start_lags > 200) {
    return fail("start_lags must be in [1, 200]");
  }
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (acceleration != MlAcceleration::kNone &&
      acceleration != MlAcceleration::kSquarem &&
      acceleration != MlAcceleration::kAnderson &&
      acceleration != MlAcceleration::kQuasiNewton) {
    return fail("acceleration must be a known MlAcceleration");
  }
  if (anderson_memory < 1 || anderson_memory > 100) {
    return fail("anderson_memory must be in [1, 100]");
  }
  if (!(std::isfinite(anderson_slack) && anderson_slack >= 0.0)) {
    return fail("anderson_slack must be finite and >= 0");
  }
  if (!(std::isfinite(tolerance) && tolerance > 0.0 && tolerance < 1.0)) {
    return fail("tolerance must be finite and in (0, 1)");
  }
  if (!(std::isfinite(gain_tolerance) && gain_tolerance > 0.0)) {
    return fail("gain_tolerance must be finite and > 0");
  }
  if (jackknife_max_iterations < 0) {
    return fail("jackknife_max_iterations must be >= 0 (0 = max_iterations)");
  }
  return true;
}

MlEstimate EstimateMl(const TrialSet& data, const MlOptions& options) {
  std::string error;
  Require(options.IsValid(&error), kEstimateMl, Argument("options"), error);
  ValidateTrialSet(data, kEstimateMl, std::max(3, options.start_lags + 3));
  const int n = NumChannels(data);
  Require(options.structure != MlStructure::kSemiImplicitEuler || n % 2 == 0,
          kEstimateMl, Argument("options.structure"),
          "SEMI_IMPLICIT_EULER needs positions then velocities (an even "
          "number of channels)");
  const Structure st(options.structure, n, data.sample_period);
  const Autocorrelation r =
      internal::ComputeAutocorrelationUnchecked(data, 1, options.remove_mean);
  const VectorXd scale = r.Lag(0).diagonal();
  if (!(scale.minCoeff() > 0.0) || !AllFinite(scale)) {
    throw NumericalFailure(kEstimateMl, "trials",
                           "a channel is constant (zero variance) or "
                           "overflows; ML needs every channel to vary");
  }
  Floors fl;
  fl.r = 1e-10 * scale;  // 1e-5 of each channel's SD
  const MatrixXd a0 = StartingA(data, options);
  const Params start = StartingParams(a0, r, st, fl);
  {
    const double noise_scale = start.noise.norm();
    fl.noise = 1e-14 * noise_scale;
  }
  const std::vector<MatrixXd> zt = Transposed(data, options.remove_mean);
  Em em(zt, st, fl);
  const EmResult fit = em.Run(start, options);

  MlEstimate estimate;
  estimate.A = st.A(fit.theta);
  MlSummary& s = estimate.summary;
  s.log_likelihood = fit.log_likelihood;
  s.iterations = fit.iterations;
  s.rejected_steps = fit.rejected_steps;
  s.converged = fit.converged;
  s.measurement_noise_sd = fit.theta.r.cwiseSqrt();
  s.process_noise_covariance = fit.theta.noise;
  if (st.structured) s.acceleration_matrix = fit.theta.f;

  IterativeDiagnostics& d = estimate.diagnostics;
  d.eigenvalues = estimate.A.eigenvalues();
  d.spectral_radius = d.eigenvalues.cwiseAbs().maxCoeff();
  d.num_trials = static_cast<int>(data.trials.size());
  d.total_samples = TotalSamples(data);
  d.min_trial_samples = MinTrialLength(data);
  if (!fit.converged) {
    d.AddWarning(IterativeWarningCode::kNotConverged,
                 "EM stopped at max_iterations (or at a degenerate step) "
                 "before the relative parameter change fell below "
                 "tolerance; the estimate is not the maximum-likelihood one");
  }
  if (d.spectral_radius >= 1.0) {
    d.AddWarning(IterativeWarningCode::kUnstableEstimate,
                 "spectral radius of the estimate is >= 1: the fitted system "
                 "is unstable, contradicting the stationarity assumed");
  }
  if (options.compute_standard_errors && data.trials.size() >= 2) {
    MlOptions sub = options;
    if (options.jackknife_max_iterations > 0) {
      sub.max_iterations = options.jackknife_max_iterations;
    }
    bool all_converged = true;
    for (std::size_t j = 0; j < zt.size(); ++j) {
      std::vector<MatrixXd> kept;
      for (std::size_t i = 0; i < zt.size(); ++i) {
        if (i != j) kept.push_back(zt[i]);
      }
      Em sub_em(kept, st, fl);
      const EmResult replicate = sub_em.Run(fit.theta, sub);
      all_converged = all_converged && replicate.converged;
      estimate.jackknife_replicates.push_back(st.A(replicate.theta));
    }
    estimate.standard_errors =
        JackknifeStandardErrors(estimate.jackknife_replicates);
    if (!all_converged) {
      d.AddWarning(IterativeWarningCode::kJackknifeNotConverged,
                   "a leave-one-trial-out EM replicate stopped at its "
                   "iteration limit; jackknife errors may be too small");
    }
  }
  return estimate;
}

}  // namespace balance::identification
