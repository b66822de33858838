#include "rotation_6d.hpp"

#include "pose6d/core/error.hpp"

namespace pose6d::learn::detail {

torch::Tensor rotation_from_6d(const torch::Tensor& values) {
  if (values.dim() != 2 || values.size(1) != 6) {
    throw InvalidArgument("rotation_from_6d: the values must be [B, 6], got " + std::to_string(values.dim()) +
                          " dimension(s)");
  }
  constexpr double kEps = 1e-8;
  const torch::Tensor a1 = values.slice(1, 0, 3), a2 = values.slice(1, 3, 6);
  const torch::Tensor b1 = a1 / a1.norm(2, 1, true).clamp_min(kEps);
  const torch::Tensor u2 = a2 - (b1 * a2).sum(1, true) * b1;
  const torch::Tensor b2 = u2 / u2.norm(2, 1, true).clamp_min(kEps);
  const torch::Tensor b3 = torch::cross(b1, b2, 1);
  return torch::stack({b2, b3, b1}, 2);  // the columns: z is a1's direction
}

torch::Tensor symmetric_rotation_loss(const torch::Tensor& R_pred, const torch::Tensor& R_gt,
                                      const torch::Tensor& symmetries, const torch::Tensor& compared, bool squared) {
  // R_gt S for every S: [B, S, 3, 3]; the difference's columns projected by P.
  const torch::Tensor targets = torch::matmul(R_gt.unsqueeze(1), symmetries);
  const torch::Tensor diff = torch::matmul(R_pred.unsqueeze(1) - targets, compared.unsqueeze(1));
  const torch::Tensor per_symmetry = diff.pow(2).sum({2, 3});  // [B, S]
  const torch::Tensor d = std::get<0>(per_symmetry.min(1));
  // sqrt's gradient is infinite at 0: a tiny floor (a rotation error of about 0.001 degrees).
  return squared ? d.mean() : (d + 1e-9).sqrt().mean();
}

}  // namespace pose6d::learn::detail
