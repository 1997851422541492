#include "calib/model_params.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace accelcal::calib {

std::array<bool, kNumParams> free_parameters(Model model) {
  std::array<bool, kNumParams> free{};
  for (int r = 0; r < 3; ++r)
    free[static_cast<std::size_t>(kNIndex[r][r])] = true;  // every model has the scales
  const bool full = model == Model::kFull || model == Model::kAuto;
  const bool bias = full || model == Model::kBiasScale;
  for (int r = 0; r < 3; ++r) {
    for (int c = r + 1; c < 3; ++c)
      free[static_cast<std::size_t>(kNIndex[r][c])] = full;
    free[static_cast<std::size_t>(kBetaIndex + r)] = bias;
  }
  return free;
}

std::vector<int> free_indices(Model model) {
  const auto free = free_parameters(model);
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

ParamVector make_theta(const Eigen::Matrix3d& n, const Eigen::Vector3d& beta) {
  ParamVector theta;
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c)
      theta(kNIndex[r][c]) = n(r, c);
  }
  theta.segment<3>(kBetaIndex) = beta;
  return theta;
}

Eigen::Matrix3d InputFrame::matrix(const ParamVector& theta) const {
  return gravity_mps2 * kappa * n_matrix(theta);
}

Eigen::Vector3d InputFrame::bias(const ParamVector& theta) const {
  return center + beta_vector(theta) / kappa;
}

ParamVector InputFrame::output_scale() const {
  ParamVector s;
  s.head<6>().setConstant(gravity_mps2 * kappa);
  s.tail<3>().setConstant(1.0 / kappa);
  return s;
}

Eigen::Matrix<double, 3, kNumParams> correction_jacobian(const ParamVector& theta,
                                                         const Eigen::Vector3d& u) {
  const Eigen::Matrix3d n = n_matrix(theta);
  const Eigen::Vector3d v = n.triangularView<Eigen::Upper>().solve(u);  // q - beta
  Eigen::Matrix<double, 3, kNumParams> a = Eigen::Matrix<double, 3, kNumParams>::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c)
      a(r, kNIndex[r][c]) = v(c);  // d(N v)_r / dN(r, c)
  }
  a.rightCols<3>() = -n;  // d(N (q - beta)) / d beta
  return a;
}

ParamMatrix error_weight(const ParamVector& theta) {
  // A(u) = [A_N(v), -N] with v = N^-1 u; E[u u^T] = I/3 and E[u] = 0 give
  // Q_NN[(r,c),(r',c')] = delta(r,r') (N^-1 N^-T)(c,c') / 3, Q_NB = 0, Q_BB = N^T N.
  const Eigen::Matrix3d n = n_matrix(theta);
  const Eigen::Matrix3d ninv = n.inverse();
  const Eigen::Matrix3d vv = ninv * ninv.transpose() / 3.0;
  ParamMatrix q = ParamMatrix::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c) {
      for (int c2 = r; c2 < 3; ++c2)
        q(kNIndex[r][c], kNIndex[r][c2]) = vv(c, c2);
    }
  }
  q.bottomRightCorner<3, 3>() = n.transpose() * n;
  return q;
}

double predicted_rms_error_mg(const ParamVector& theta, const std::vector<int>& free,
                              const Eigen::MatrixXd& c) {
  const ParamMatrix q = error_weight(theta);
  double mse = 0.0;
  for (std::size_t i = 0; i < free.size(); ++i) {
    for (std::size_t j = 0; j < free.size(); ++j)
      mse += q(free[i], free[j]) * c(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i));
  }
  return 1000.0 * std::sqrt(std::max(mse, 0.0));
}

ParamVector norm_residual_gradient(const ParamVector& theta, const Eigen::Vector3d& u) {
  return correction_jacobian(theta, u).transpose() * u;
}

}  // namespace accelcal::calib
