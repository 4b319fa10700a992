// SPDX-License-Identifier: BSD-3-Clause
// Rotation helpers for the body model (Eigen): elementary rotations, the two
// angle sequences the ISB joint coordinate systems use, angular velocity from
// rotation-matrix samples and sign-continuous quaternions.
//
// Conventions (the whole project):
// - A rotation matrix R (or unit quaternion q, scalar first w,x,y,z) maps
//   vectors given in the rotated (child / sensor) frame into the reference
//   (parent / earth) frame: v_ref = R v_child. Its columns are the child axes
//   expressed in reference coordinates.
// - Sequences are intrinsic (rotating axes): R = R1(a) R2(b) R3(c) turns about
//   the reference axis 1 by a, then about the moved axis 2 by b, then about the
//   twice-moved axis 3 by c. All angles here are radians.
#ifndef imu_BodyRotation_h
#define imu_BodyRotation_h

#include <Eigen/Geometry>

namespace imu
{
namespace body
{

/// Rotation by `angle` (rad) about the x, y or z axis.
Eigen::Matrix3d rotX(double angle);
Eigen::Matrix3d rotY(double angle);
Eigen::Matrix3d rotZ(double angle);

/// R = rotZ(a) rotX(b) rotY(c) (Cardan Z-X-Y, the ISB/Grood-Suntay order).
Eigen::Matrix3d fromCardanZXY(const Eigen::Vector3d& abc);
/// Inverse of fromCardanZXY: (a, b, c) with b in [-pi/2, pi/2], a and c in
/// (-pi, pi]. Singular (gimbal lock) at b = +-pi/2.
Eigen::Vector3d toCardanZXY(const Eigen::Matrix3d& R);

/// R = rotY(a) rotX(b) rotY(c) (Euler Y-X-Y, ISB thoracohumeral).
Eigen::Matrix3d fromEulerYXY(const Eigen::Vector3d& abc);
/// Inverse of fromEulerYXY choosing the solution whose middle angle b has the
/// sign of `middleSign` (+1: b in [0, pi], -1: b in [-pi, 0]). At the
/// singularity (sin b = 0) the first angle is set to 0 and the whole turn
/// about y is reported in c.
Eigen::Vector3d toEulerYXY(const Eigen::Matrix3d& R, double middleSign);

/// Skew-symmetric matrix [v]x with [v]x w = v x w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);
/// The vector of the skew-symmetric part of M: vee((M - M^T) / 2).
Eigen::Vector3d vee(const Eigen::Matrix3d& M);

/// Quaternion of R on the same hemisphere as `previous` (q and -q are the same
/// rotation; choosing the sign closest to the previous sample keeps a sampled
/// orientation signal continuous). Result is normalised.
Eigen::Quaterniond continuousQuaternion(
  const Eigen::Matrix3d& R, const Eigen::Quaterniond& previous);

/// Angle (rad) of the rotation taking a to b (sign-agnostic, in [0, pi]).
double rotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

} // namespace body
} // namespace imu

#endif
