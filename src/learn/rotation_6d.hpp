#pragma once
// The 6D rotation head of [Zhou19] (Zhou et al., "On the Continuity of Rotation Representations in
// Neural Networks", CVPR 2019) and its symmetry-aware loss, as torch functions. Private to the learn
// stage (the public face is RotationHead in pose_regressor.hpp).
//
// Why 6D: every representation in 3 or 4 numbers (Euler angles, axis-angle, quaternions) is
// discontinuous somewhere on the rotations, and a network must then learn a jump ([Zhou19]);
// two columns of R, made orthonormal by Gram-Schmidt, are continuous. On the primitives the Euler
// target jumps where two poses look the same as well (a cube at psi = +45 degrees is the cube at -45:
// Table C.2's ranges end on its symmetries); the loss below costs zero for every such pose.
#include <torch/torch.h>

namespace pose6d::learn::detail {

// values [B, 6] (a1, a2) -> R [B, 3, 3] by [Zhou19]'s Gram-Schmidt map: b1 = a1 / |a1|, b2 = the part
// of a2 normal to b1, normalised, b3 = b1 x b2; orthonormal with det +1 for any a1, a2 not parallel (a
// tiny epsilon keeps the division finite when they are). The columns are R = [b2 b3 b1] (a cyclic
// shift: det stays +1), so that the model's z axis, the cylinders' symmetry axis and every part's
// up, is a1's direction alone: the cylinders' loss then depends on three outputs, not on b1 x b2.
torch::Tensor rotation_from_6d(const torch::Tensor& values);

// Per sample: d = min over S of ||(R_pred - R_gt S) P||_F^2 (LossSymmetries, pose_metrics.hpp), then
// the batch mean of d (`squared`, like L2) or of sqrt(d) (like L1: every sample's gradient of the
// same size, however close it is). R_pred, R_gt [B, 3, 3]; symmetries [B, S, 3, 3] (each sample's
// list padded by repeating its identity, which changes no minimum); compared [B, 3, 3] (P).
torch::Tensor symmetric_rotation_loss(const torch::Tensor& R_pred, const torch::Tensor& R_gt,
                                      const torch::Tensor& symmetries, const torch::Tensor& compared, bool squared);

}  // namespace pose6d::learn::detail
