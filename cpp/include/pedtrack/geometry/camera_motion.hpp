#pragma once
// Camera motion compensation: carry tracks from the previous frame's image coordinates to the
// current frame's before the next step(). The paper (Bicanic et al., Sec. VII) notes that
// kinematic JIPDA "is not appropriate for moving camera with unknown motion"; with the motion
// estimated from the images (pedtrack_cpp.camera.estimate_camera_motion) it becomes known.
//
// The camera motion between two frames is modelled as a 2-D affine map of image points,
//
//     p' = A p + t,     [A | t] the 2 x 3 `affine` (OpenCV's convention: estimateAffine2D,
//                       estimateAffinePartial2D, warpAffine),
//
// a good model for rotation about the optical centre, zoom and small translations of a distant
// scene. Applied to a track (state x = [x, vx, y, vy], interleaved per axis):
//
//     position  p' = A p + t
//     velocity  v' = A v              (a velocity is a difference of points: no translation)
//     x' = T x + c,  P' = T P T^T,    T = the 4 x 4 map of A on the interleaved state:
//                                         T(x, x) = a00  T(x, y) = a01  (positions)
//                                         T(y, x) = a10  T(y, y) = a11
//                                         the same four entries between vx and vy,
//                                     c = (t_x, 0, t_y, 0)
//     box size  (w, h)' = s (w, h),  covariance s^2 Sigma,  s = sqrt|det A|
//               (the area scale of A; exact for a similarity transform, whose rotation leaves
//               an upright box's size undefined anyway, and the geometric-mean scale otherwise).
//
// With NoiseScale::kBoxHeight the noise follows the new box height, so a zoom scales the gate
// too. The map is exact for the Gaussian (a linear transform of a Gaussian is Gaussian); it does
// not model motion parallax of people at different depths. It is meaningful only when the state
// is in image coordinates (not with external positions such as ground-plane metres).

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "pedtrack/errors.hpp"
#include "pedtrack/frame.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

/// [A | t]: p' = A p + t.
using Affine = Matrix<2, 3>;

/// The smallest ratio of the singular values of A accepted as invertible.
inline constexpr double kMinAffineConditionRatio = 1e-9;

/// Throws InvalidArgument unless `affine` is finite with an invertible 2 x 2 part A.
inline void validate_camera_motion(const Affine& affine) {
  PEDTRACK_CHECK(affine.allFinite(), "affine must be finite, got [[", affine(0, 0), ", ",
                 affine(0, 1), ", ", affine(0, 2), "], [", affine(1, 0), ", ", affine(1, 1), ", ",
                 affine(1, 2), "]]");
  const Matrix<2, 2> a = affine.leftCols<2>();
  const Eigen::JacobiSVD<Matrix<2, 2>> svd(a);
  const auto sv = svd.singularValues();
  PEDTRACK_CHECK(sv(0) > 0.0 && sv(1) > kMinAffineConditionRatio * sv(0),
                 "affine must be invertible: its 2 x 2 part has det ", a.determinant(),
                 " and singular values ", sv(0), ", ", sv(1));
}

/// [A | t] from a 3 x 3 homogeneous matrix whose last row is (0, 0, 1) (an affine homography).
inline Affine affine_from_homogeneous(const Matrix<3, 3>& h) {
  PEDTRACK_CHECK(h(2, 0) == 0.0 && h(2, 1) == 0.0 && h(2, 2) == 1.0,
                 "a 3 x 3 affine must have last row (0, 0, 1) (no perspective), got (", h(2, 0),
                 ", ", h(2, 1), ", ", h(2, 2), ")");
  return h.topRows<2>();
}

/// T: the 4 x 4 map of A on the interleaved state [x, vx, y, vy].
inline TransitionMatrix<kStateDim> camera_motion_matrix(const Affine& affine) {
  TransitionMatrix<kStateDim> t = TransitionMatrix<kStateDim>::Zero();
  const int pos[2] = {state::kX, state::kY};
  const int vel[2] = {state::kVx, state::kVy};
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      t(pos[r], pos[c]) = affine(r, c);
      t(vel[r], vel[c]) = affine(r, c);
    }
  }
  return t;
}

/// x' = T x + c, P' = T P T^T (symmetrised). `affine` must be valid (validate_camera_motion).
inline StateGaussian transform_state(const StateGaussian& g, const Affine& affine) {
  const TransitionMatrix<kStateDim> t = camera_motion_matrix(affine);
  StateGaussian out;
  out.mean = t * g.mean;
  out.mean(state::kX) += affine(0, 2);
  out.mean(state::kY) += affine(1, 2);
  const StateCovariance p = t * g.covariance * t.transpose();
  out.covariance = 0.5 * (p + p.transpose());
  return out;
}

/// s = sqrt|det A|: the scale of box sizes under the camera motion.
inline double camera_motion_scale(const Affine& affine) {
  return std::sqrt(std::abs(affine.leftCols<2>().determinant()));
}

/// Box size (w, h) and its covariance scaled by s = sqrt|det A|.
inline Gaussian<2> transform_size(const Gaussian<2>& size, const Affine& affine) {
  const double s = camera_motion_scale(affine);
  Gaussian<2> out;
  out.mean = s * size.mean;
  out.covariance = (s * s) * size.covariance;
  return out;
}

/// A box (x1, y1, x2, y2): centre mapped by p' = A p + t, size scaled by s = sqrt|det A|.
inline Eigen::RowVector4d transform_box(const Eigen::RowVector4d& b, const Affine& affine) {
  const Vector<2> centre = box_anchor(b, Anchor::kCentre);
  const Vector<2> moved = affine.leftCols<2>() * centre + affine.col(2);
  return box_from_anchor(moved, camera_motion_scale(affine) * box_size(b), Anchor::kCentre);
}

}  // namespace pedtrack
