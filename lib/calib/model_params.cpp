#include "calib/model_params.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace accelcal::calib {

std::array<bool, kNumParams> free_parameters(Model model, bool temperature) {
  std::array<bool, kNumParams> free{};
  for (int r = 0; r < 3; ++r)
    free[static_cast<std::size_t>(kNIndex[r][r])] = true;  // every model has the scales
  const bool full = model == Model::kFull || model == Model::kAuto;
  const bool bias = full || model == Model::kBiasScale;
  for (int r = 0; r < 3; ++r) {
    for (int c = r + 1; c < 3; ++c)
      free[static_cast<std::size_t>(kNIndex[r][c])] = full;
    free[static_cast<std::size_t>(kBetaIndex + r)] = bias;
    free[static_cast<std::size_t>(kGammaIndex + r)] = bias && temperature;
    free[static_cast<std::size_t>(kKIndex + r)] = bias && temperature;
  }
  return free;
}

std::vector<int> free_indices(Model model, bool temperature) {
  const auto free = free_parameters(model, temperature);
  std::vector<int> out;
  for (int j = 0; j < kNumParams; ++j) {
    if (free[static_cast<std::size_t>(j)])
      out.push_back(j);
  }
  return out;
}

Eigen::Matrix3d n_matrix(const ParamVector& theta) {
  Eigen::Matrix3d n = Eigen::Matrix3d::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c)
      n(r, c) = theta(kNIndex[r][c]);
  }
  return n;
}

Eigen::Vector3d beta_vector(const ParamVector& theta) {
  return theta.segment<3>(kBetaIndex);
}

Eigen::Vector3d gamma_vector(const ParamVector& theta) {
  return theta.segment<3>(kGammaIndex);
}

Eigen::Vector3d k_vector(const ParamVector& theta) {
  return theta.segment<3>(kKIndex);
}

Eigen::Matrix3d scaled_n(const ParamVector& theta, double dt) {
  return (Eigen::Vector3d::Ones() + k_vector(theta) * dt).asDiagonal() * n_matrix(theta);
}

Eigen::Vector3d corrected(const ParamVector& theta, const Eigen::Vector3d& q, double dt) {
  return scaled_n(theta, dt) * (q - beta_vector(theta) - gamma_vector(theta) * dt);
}

ParamVector make_theta(const Eigen::Matrix3d& n, const Eigen::Vector3d& beta) {
  return make_theta(n, beta, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
}

ParamVector make_theta(const Eigen::Matrix3d& n, const Eigen::Vector3d& beta,
                       const Eigen::Vector3d& gamma, const Eigen::Vector3d& k) {
  ParamVector theta;
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c)
      theta(kNIndex[r][c]) = n(r, c);
  }
  theta.segment<3>(kBetaIndex) = beta;
  theta.segment<3>(kGammaIndex) = gamma;
  theta.segment<3>(kKIndex) = k;
  return theta;
}

Eigen::Matrix3d InputFrame::matrix(const ParamVector& theta) const {
  return gravity_mps2 * kappa * n_matrix(theta);
}

Eigen::Vector3d InputFrame::bias(const ParamVector& theta) const {
  return center + beta_vector(theta) / kappa;
}

Eigen::Vector3d InputFrame::bias_per_c(const ParamVector& theta) const {
  return gamma_vector(theta) / kappa;
}

ParamVector InputFrame::output_scale() const {
  ParamVector s;
  s.head<6>().setConstant(gravity_mps2 * kappa);
  s.segment<6>(kBetaIndex).setConstant(1.0 / kappa);
  s.segment<3>(kKIndex).setConstant(1.0);
  return s;
}

Eigen::Matrix<double, 3, kNumParams> correction_jacobian(const ParamVector& theta,
                                                         const Eigen::Vector3d& u, double dt) {
  // a = D N w, w = q - beta - gamma dt; at the reading whose a is u: N w = D^-1 u.
  const Eigen::Matrix3d n = n_matrix(theta);
  const Eigen::Vector3d d = Eigen::Vector3d::Ones() + k_vector(theta) * dt;
  const Eigen::Vector3d nw = u.cwiseQuotient(d);
  const Eigen::Vector3d w = n.triangularView<Eigen::Upper>().solve(nw);
  Eigen::Matrix<double, 3, kNumParams> a = Eigen::Matrix<double, 3, kNumParams>::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c)
      a(r, kNIndex[r][c]) = d(r) * w(c);  // d(D N w)_r / dN(r, c)
    a(r, kKIndex + r) = dt * nw(r);       // d(D N w)_r / dk_r
  }
  const Eigen::Matrix3d dn = d.asDiagonal() * n;
  a.middleCols<3>(kBetaIndex) = -dn;
  a.middleCols<3>(kGammaIndex) = -dn * dt;
  return a;
}

ParamMatrix error_weight(const ParamVector& theta, double dt) {
  // A(u, dt) = [A_N(v), -N, -N dt, dt diag(u)] with v = N^-1 u (D = I inside A); E[u u^T] = I/3
  // and E[u] = 0 give
  //   Q0: Q_NN[(r,c),(r,c')] = (N^-1 N^-T)(c,c') / 3, Q_bb = N^T N,
  //   Q1: Q_bg = Q_gb = N^T N, Q_Nk[(r,c), k_r] = (N^-1)(c,r) / 3,
  //   Q2: Q_gg = N^T N, Q_kk = I / 3;
  // the odd moments (N with b or g, b or g with k) vanish.
  const Eigen::Matrix3d n = n_matrix(theta);
  const Eigen::Matrix3d ninv = n.inverse();
  const Eigen::Matrix3d vv = ninv * ninv.transpose() / 3.0;
  const Eigen::Matrix3d ntn = n.transpose() * n;
  ParamMatrix q = ParamMatrix::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c) {
      for (int c2 = r; c2 < 3; ++c2)
        q(kNIndex[r][c], kNIndex[r][c2]) = vv(c, c2);
      q(kNIndex[r][c], kKIndex + r) = dt * ninv(c, r) / 3.0;
      q(kKIndex + r, kNIndex[r][c]) = dt * ninv(c, r) / 3.0;
    }
    q(kKIndex + r, kKIndex + r) = dt * dt / 3.0;
  }
  q.block<3, 3>(kBetaIndex, kBetaIndex) = ntn;
  q.block<3, 3>(kBetaIndex, kGammaIndex) = dt * ntn;
  q.block<3, 3>(kGammaIndex, kBetaIndex) = dt * ntn;
  q.block<3, 3>(kGammaIndex, kGammaIndex) = dt * dt * ntn;
  return q;
}

namespace {
double trace_qc(const ParamMatrix& q, const std::vector<int>& free, const Eigen::MatrixXd& c) {
  double mse = 0.0;
  for (std::size_t i = 0; i < free.size(); ++i) {
    for (std::size_t j = 0; j < free.size(); ++j)
      mse += q(free[i], free[j]) * c(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
  }
  return mse;
}
}  // namespace

double predicted_rms_error_mg(const ParamVector& theta, const std::vector<int>& free,
                              const Eigen::MatrixXd& c, double dt) {
  return 1000.0 * std::sqrt(std::max(trace_qc(error_weight(theta, dt), free, c), 0.0));
}

std::array<double, 3> predicted_mse_mg2(const ParamVector& theta, const std::vector<int>& free,
                                        const Eigen::MatrixXd& c) {
  // Q(dt) is exactly quadratic in dt: three evaluations give its coefficients.
  const double m0 = trace_qc(error_weight(theta, 0.0), free, c);
  const double mp = trace_qc(error_weight(theta, 1.0), free, c);
  const double mm = trace_qc(error_weight(theta, -1.0), free, c);
  return {1e6 * m0, 1e6 * (mp - mm) / 2.0, 1e6 * ((mp + mm) / 2.0 - m0)};
}

ParamVector norm_residual_gradient(const ParamVector& theta, const Eigen::Vector3d& u, double dt) {
  return correction_jacobian(theta, u, dt).transpose() * u;
}

}  // namespace accelcal::calib
