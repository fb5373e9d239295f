#pragma once
// The ground plane: from a calibrated camera (or an image-to-ground homography) to positions in
// metres on the plane z = 0, and back, with the covariance of each position.
//
// Pinhole camera with OpenCV's distortion model (OpenCV, "Camera calibration and 3D
// reconstruction"; Brown 1966). A world point X maps to the camera frame X_c = R X + t
// ([R | t] in the calibration's length unit, converted to metres on reading), to normalised
// coordinates x' = X_c / Z_c, y' = Y_c / Z_c, r^2 = x'^2 + y'^2, to distorted coordinates
//     x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x' y' + p2 (r^2 + 2 x'^2)
//     y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x' y'
// and to the pixel (u, v, 1)^T = K (x'', y'', 1)^T.
//
// Image to ground. A pixel is undistorted by Newton's method on distort(x') = x'' (the
// Jacobian below; it converges in a few steps where the model is invertible, and a pixel where
// it does not converge is an error), then its ray X(lambda) = C + lambda d, C = -R^T t the
// camera centre and d = R^T (x', y', 1)^T, meets z = 0 at lambda = -C_z / d_z. lambda <= 0 (or
// d_z = 0) means the ray never reaches the ground in front of the camera: the pixel lies on or
// above the horizon, and mapping it is an error.
//
// Homography. A 3 x 3 H maps an (undistorted) pixel to the ground, (X, Y, w)^T = H (u, v, 1)^T,
// ground = (X, Y) / w; H is scaled so that w > 0 in front of the camera (fit_homography in
// pedtrack_cpp.ground_plane does so), and w <= 0 is the pixel-above-the-horizon error.
//
// Covariance. A foot point with pixel covariance Sigma_px gets the ground covariance
//     Sigma_g = J Sigma_px J^T,   J = d ground / d pixel = (d pixel / d ground)^{-1}
// (first-order propagation), with d pixel / d ground = K_2x2 D_dist D_proj R_{:,0:2} evaluated
// analytically: D_proj = [[1/Z, 0, -X/Z^2], [0, 1/Z, -Y/Z^2]] and D_dist the distortion
// Jacobian. A far pedestrian's foot pixel covers more ground, so its Sigma_g is larger, and
// elongated along the viewing direction.
//
// Where the ground is seen. A pixel sees the ground when it can be undistorted and its ray meets
// z = 0 in front of the camera (lambda > 0; for a homography w > 0); every other pixel lies on or
// above the horizon (or where the distortion model is not invertible) and sees no ground. Tracking
// leaves out, as clutter, every detection whose foot point sees no ground (or, when the
// calibration gives a surveillance polygon, lands outside it), counts it and never stops.
//
// Surveillance area V (the clutter density is lambda = clutter_count / V). A detector's false
// alarms fall uniformly over the image pixels that see ground, I_g of area A_g [px^2], not
// uniformly over the ground: c of them per frame have the ground density
//     lambda(g) = (c / A_g) |det d pixel / d ground|(g),
// large near the camera (a pixel covers little ground) and vanishing toward the horizon. The
// tracker has one density c / V; V is chosen so that it equals lambda at the false alarms
// themselves (their expected clutter density):
//     E[lambda] = (1 / c) int lambda(g)^2 dg = (c / A_g^2) int_{I_g} |det d pixel / d ground| dp
//     V = A_g^2 / int_{I_g} |det d pixel / d ground| dp   [m^2],
// with d pixel / d ground the inverse of the jacobian() below. V needs no range limit: a pixel
// near the horizon covers unbounded ground but adds almost nothing to the integral, so V is
// finite whenever some pixel sees the ground (a camera looking straight down sees a constant
// footprint a per pixel: V = a A_g, the area it sees). The integral is the midpoint rule over
// cells of `cell` x `cell` pixels; a cell sees the ground when its centre does. A homography
// gives the same integral from its Jacobian (|det d pixel / d ground| = 1 / |det jacobian()|)
// once the image size is known; a calibration file's polygon, where it has one, is used instead
// by io::surveillance_area.
//
// V at the detections. The tracker weighs a detection z against clutter at z, so the density
// that matters is lambda at the detections it must associate (mostly people), not at the false
// alarms. Those two differ where the ground is seen from low: a camera 2 m up (PETS2009 S2L1
// View_007, View_008) has its image's bottom rows on ground within 2 m, where a pixel covers
// almost no ground and lambda is large; the false-alarm mean above is dominated by them (V = 39
// and 44 m^2) while the people walk 5-20 m away, where lambda is about 7 and 4 times smaller
// (V = 289 and 186 m^2 at the gt's foot points), and no track was ever confirmed. Given the
// foot points p_1..p_n of a sequence's detections that see the ground, the same lambda(g)
// averaged over them instead,
//     E_det[lambda] = (c / A_g) (1 / n) sum_i |det d pixel / d ground|(p_i),
//     V = A_g / ((1 / n) sum_i |det d pixel / d ground|(p_i))   [m^2],
// is the clutter density at the places the tracker actually decides. It needs no bound either
// (every detection is a real pixel with finite |det|); on a camera looking straight down it is
// again a A_g. A foot point that sees no ground is skipped; none left is an error.
// Not the default (io::surveillance_area uses it only when given foot points): it needs the
// sequence's detections before tracking, and on PETS09-S2L1 View_001 (V 386 -> 582 / 532 m^2)
// it moves MOTA / IDF1 at 1 m from 82.4 / 78.1 to 80.2 / 77.3 on ACF det.txt and from
// 77.9 / 67.2 to 77.9 / 65.3 on frcnn.txt (benchmarks/results/ground_plane_area_at_detections.md;
// TUD-Stadtmitte, with a polygon, is unchanged). Projected-gt boxes on View_007 / View_008 go
// from no track to MOTA / IDF1 97.7 / 81.2 and 95.6 / 71.3 (tests/python/test_ground_plane.py).

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/types.hpp"

namespace pedtrack {

using Matrix3 = Matrix<3, 3>;
using Vector3 = Vector<3>;
using Vector2 = Vector<2>;
/// A polygon on the ground or in the image, one vertex per row (x, y).
using Polygon = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// OpenCV's pinhole camera: intrinsics K, distortion (k1, k2, p1, p2, k3), extrinsics R, t in
/// metres (X_c = R X + t).
struct PinholeCamera {
  Matrix3 K = Matrix3::Identity();
  Vector<5> distortion = Vector<5>::Zero();  ///< k1, k2, p1, p2, k3
  Matrix3 R = Matrix3::Identity();
  Vector3 t = Vector3::Zero();  ///< [m]

  /// C = -R^T t [m].
  Vector3 centre() const { return -R.transpose() * t; }
};

/// Checks a camera: finite values, K upper triangular with positive focal lengths and
/// K(2, 2) = 1, R a rotation (R R^T = I and det R = 1 to 1e-6), the camera off the plane z = 0.
/// Throws InvalidArgument naming the field ("K", "R", "t", "dist").
inline void validate_camera(const PinholeCamera& c) {
  PEDTRACK_CHECK(c.K.allFinite() && c.K(0, 0) > 0.0 && c.K(1, 1) > 0.0 && c.K(1, 0) == 0.0 &&
                     c.K(2, 0) == 0.0 && c.K(2, 1) == 0.0 && c.K(2, 2) == 1.0,
                 "K must be finite and upper triangular with fx, fy > 0 and K[2][2] = 1, got fx ",
                 c.K(0, 0), ", fy ", c.K(1, 1), ", K[2] = (", c.K(2, 0), ", ", c.K(2, 1), ", ",
                 c.K(2, 2), ")");
  PEDTRACK_CHECK(c.distortion.allFinite(), "dist must be finite");
  PEDTRACK_CHECK(c.R.allFinite() &&
                     (c.R * c.R.transpose() - Matrix3::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
                     std::abs(c.R.determinant() - 1.0) < 1e-6,
                 "R must be a rotation matrix (R R^T = I, det R = 1), got det R = ",
                 c.R.determinant());
  PEDTRACK_CHECK(c.t.allFinite(), "t must be finite");
  PEDTRACK_CHECK(std::abs(c.centre()(2)) > 1e-9,
                 "t must put the camera centre off the ground plane z = 0, got height ",
                 c.centre()(2), " m");
}

namespace detail {

/// distort(x') and its Jacobian d x'' / d x'.
inline Vector2 distort(const Vector<5>& k, const Vector2& n, Matrix<2, 2>* jacobian = nullptr) {
  const double x = n(0), y = n(1);
  const double k1 = k(0), k2 = k(1), p1 = k(2), p2 = k(3), k3 = k(4);
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const Vector2 out(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                    y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
  if (jacobian != nullptr) {
    const double dr = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r^2
    (*jacobian)(0, 0) = radial + 2.0 * x * x * dr + 2.0 * p1 * y + 6.0 * p2 * x;
    (*jacobian)(0, 1) = 2.0 * x * y * dr + 2.0 * p1 * x + 2.0 * p2 * y;
    (*jacobian)(1, 0) = 2.0 * x * y * dr + 2.0 * p1 * x + 2.0 * p2 * y;
    (*jacobian)(1, 1) = radial + 2.0 * y * y * dr + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return out;
}

inline std::string point_text(const Vector2& p) {
  return concat("(", p(0), ", ", p(1), ")");
}

}  // namespace detail

/// Distorted normalised coordinates x'' of a pixel: K^{-1} (u, v, 1).
inline Vector2 pixel_to_distorted(const PinholeCamera& c, const Vector2& pixel) {
  const double y = (pixel(1) - c.K(1, 2)) / c.K(1, 1);
  const double x = (pixel(0) - c.K(0, 2) - c.K(0, 1) * y) / c.K(0, 0);
  return Vector2(x, y);
}

/// The undistorted normalised coordinates x' of a pixel (Newton's method; see the header).
/// Throws InvalidArgument when the iteration does not converge.
inline Vector2 undistort_pixel(const PinholeCamera& c, const Vector2& pixel) {
  const Vector2 target = pixel_to_distorted(c, pixel);
  Vector2 n = target;
  constexpr int kMaxIterations = 50;
  constexpr double kTolerance = 1e-15;
  for (int it = 0; it < kMaxIterations; ++it) {
    Matrix<2, 2> jac;
    const Vector2 residual = detail::distort(c.distortion, n, &jac) - target;
    if (residual.cwiseAbs().maxCoeff() <= kTolerance * (1.0 + target.cwiseAbs().maxCoeff()))
      return n;
    const double det = jac.determinant();
    PEDTRACK_CHECK(std::isfinite(det) && det != 0.0, "pixel ", detail::point_text(pixel),
                   " cannot be undistorted: the distortion model is singular there");
    n -= jac.inverse() * residual;  // 2 x 2: closed form
  }
  PEDTRACK_CHECK(false, "pixel ", detail::point_text(pixel),
                 " cannot be undistorted: Newton's method did not converge (outside the region "
                 "where the distortion model is invertible)");
  return n;
}

/// The pixel of a world point, and optionally d pixel / d (X, Y) for a point on z = 0.
/// Throws InvalidArgument for a point behind the camera (Z_c <= 0).
inline Vector2 camera_project(const PinholeCamera& c, const Vector3& world,
                              Matrix<2, 2>* ground_jacobian = nullptr) {
  const Vector3 xc = c.R * world + c.t;
  PEDTRACK_CHECK(xc(2) > 0.0, "world point (", world(0), ", ", world(1), ", ", world(2),
                 ") is behind the camera (depth ", xc(2), " m)");
  const Vector2 n(xc(0) / xc(2), xc(1) / xc(2));
  Matrix<2, 2> jd;
  const Vector2 d = detail::distort(c.distortion, n, &jd);
  const Vector2 pixel(c.K(0, 0) * d(0) + c.K(0, 1) * d(1) + c.K(0, 2),
                      c.K(1, 1) * d(1) + c.K(1, 2));
  if (ground_jacobian != nullptr) {
    Matrix<2, 3> jp;
    jp << 1.0 / xc(2), 0.0, -xc(0) / (xc(2) * xc(2)), 0.0, 1.0 / xc(2), -xc(1) / (xc(2) * xc(2));
    Matrix<2, 2> k2;
    k2 << c.K(0, 0), c.K(0, 1), 0.0, c.K(1, 1);
    *ground_jacobian = k2 * jd * jp * c.R.leftCols<2>();
  }
  return pixel;
}

/// Where the ray of undistorted normalised coordinates n meets z = 0, or nothing when it does not
/// in front of the camera (the pixel is on or above the horizon).
inline std::optional<Vector2> try_ray_to_ground(const PinholeCamera& c, const Vector2& n) {
  const Vector3 centre = c.centre();
  const Vector3 d = c.R.transpose() * Vector3(n(0), n(1), 1.0);
  const double lambda = d(2) != 0.0 ? -centre(2) / d(2) : -1.0;
  if (!(lambda > 0.0 && std::isfinite(lambda))) return std::nullopt;
  return (centre + lambda * d).head<2>();
}

/// Where the ray of undistorted normalised coordinates n meets z = 0. Throws InvalidArgument
/// (naming `pixel`) when it does not in front of the camera.
inline Vector2 ray_to_ground(const PinholeCamera& c, const Vector2& n, const Vector2& pixel) {
  const auto g = try_ray_to_ground(c, n);
  PEDTRACK_CHECK(g.has_value(), "foot point ", detail::point_text(pixel),
                 " maps behind the camera: its ray does not meet the ground plane z = 0 in front "
                 "of the camera (the pixel is on or above the horizon)");
  return *g;
}

/// A map between the image and the ground plane: a calibrated camera or a homography.
class GroundPlane {
 public:
  /// From a camera (validated, see validate_camera).
  static GroundPlane from_camera(const PinholeCamera& camera) {
    validate_camera(camera);
    GroundPlane g;
    g.camera_ = camera;
    g.has_camera_ = true;
    return g;
  }

  /// From an image-to-ground homography (finite, invertible; scaled so that w > 0 in front).
  static GroundPlane from_homography(const Matrix3& image_to_ground) {
    PEDTRACK_CHECK(image_to_ground.allFinite(), "homography must be finite");
    const double det = image_to_ground.determinant();
    PEDTRACK_CHECK(std::isfinite(det) && std::abs(det) > 1e-300,
                   "homography must be invertible, got determinant ", det);
    GroundPlane g;
    g.h_ = image_to_ground;
    g.h_inverse_ = image_to_ground.inverse();
    return g;
  }

  bool has_camera() const noexcept { return has_camera_; }
  const PinholeCamera& camera() const noexcept { return camera_; }
  const Matrix3& homography() const noexcept { return h_; }

  /// Ground position [m] of a pixel. Throws InvalidArgument for a pixel on or above the horizon.
  Vector2 to_ground(const Vector2& pixel) const {
    PEDTRACK_CHECK(pixel.allFinite(), "pixel must be finite, got ", detail::point_text(pixel));
    if (has_camera_) return ray_to_ground(camera_, undistort_pixel(camera_, pixel), pixel);
    const Vector3 g = h_ * Vector3(pixel(0), pixel(1), 1.0);
    PEDTRACK_CHECK(g(2) > 0.0, "foot point ", detail::point_text(pixel),
                   " maps behind the camera: the homography's w = ", g(2),
                   " <= 0 (the pixel is on or above the horizon)");
    return g.head<2>() / g(2);
  }

  /// Ground position [m] of a pixel, or nothing when the pixel sees no ground (on or above the
  /// horizon, or where the distortion model cannot be inverted; see the header). Throws
  /// InvalidArgument only for a non-finite pixel.
  std::optional<Vector2> try_to_ground(const Vector2& pixel) const {
    PEDTRACK_CHECK(pixel.allFinite(), "pixel must be finite, got ", detail::point_text(pixel));
    if (has_camera_) {
      try {
        return try_ray_to_ground(camera_, undistort_pixel(camera_, pixel));
      } catch (const InvalidArgument&) {
        return std::nullopt;  // outside the region where the distortion model is invertible
      }
    }
    const Vector3 g = h_ * Vector3(pixel(0), pixel(1), 1.0);
    if (!(g(2) > 0.0)) return std::nullopt;
    return Vector2(g.head<2>() / g(2));
  }

  /// The pixel of a ground position [m]. Throws InvalidArgument for a position behind the camera.
  Vector2 to_image(const Vector2& ground) const {
    PEDTRACK_CHECK(ground.allFinite(), "ground position must be finite, got ",
                   detail::point_text(ground));
    if (has_camera_) return camera_project(camera_, Vector3(ground(0), ground(1), 0.0));
    const Vector3 p = h_inverse_ * Vector3(ground(0), ground(1), 1.0);
    PEDTRACK_CHECK(p(2) != 0.0, "ground position ", detail::point_text(ground),
                   " maps to the image's line at infinity");
    return p.head<2>() / p(2);
  }

  /// d ground / d pixel at a pixel (2 x 2; see the header).
  Matrix<2, 2> jacobian(const Vector2& pixel) const {
    if (has_camera_) {
      const Vector2 g = to_ground(pixel);
      Matrix<2, 2> forward;
      camera_project(camera_, Vector3(g(0), g(1), 0.0), &forward);
      return forward.inverse();
    }
    const Vector3 p(pixel(0), pixel(1), 1.0);
    const Vector3 g = h_ * p;
    PEDTRACK_CHECK(g(2) > 0.0, "foot point ", detail::point_text(pixel),
                   " maps behind the camera: the homography's w = ", g(2), " <= 0");
    Matrix<2, 2> j;
    for (int r = 0; r < 2; ++r)
      for (int col = 0; col < 2; ++col)
        j(r, col) = (h_(r, col) - g(r) / g(2) * h_(2, col)) / g(2);
    return j;
  }

  /// Ground covariance J Sigma_px J^T of a pixel with covariance `pixel_covariance`.
  Covariance<2> ground_covariance(const Vector2& pixel, const Covariance<2>& pixel_covariance) const {
    const Matrix<2, 2> j = jacobian(pixel);
    Covariance<2> s = j * pixel_covariance * j.transpose();
    return 0.5 * (s + s.transpose());
  }

  /// Surveillance area V [m^2] of a width x height image: A_g^2 / int |det d pixel / d ground|
  /// over the pixels that see the ground (see the header), by the midpoint rule on cells of
  /// `cell` x `cell` pixels; with a homography |det d pixel / d ground| = 1 / |det jacobian()|.
  /// Throws InvalidArgument when no cell of the image sees the ground in front of the camera (the
  /// camera looks above the horizon).
  double clutter_area(double width, double height, double cell = kClutterAreaCell) const {
    PEDTRACK_CHECK(width > 0.0 && height > 0.0 && std::isfinite(width) && std::isfinite(height),
                   "image size must be positive, got ", width, " x ", height);
    detail::check_positive("cell", cell);
    const auto nu = static_cast<long>(std::ceil(width / cell));
    const auto nv = static_cast<long>(std::ceil(height / cell));
    double seen = 0.0;     // A_g [px^2]
    double density = 0.0;  // int |det d pixel / d ground| dp [px^4 / m^2]
    for (long iv = 0; iv < nv; ++iv) {
      const double v0 = iv * cell, v1 = std::min(height, v0 + cell);
      for (long iu = 0; iu < nu; ++iu) {
        const double u0 = iu * cell, u1 = std::min(width, u0 + cell);
        const Vector2 pixel(0.5 * (u0 + u1), 0.5 * (v0 + v1));
        const auto g = try_to_ground(pixel);
        if (!g) continue;
        const double a = (u1 - u0) * (v1 - v0);
        seen += a;
        density += a * pixel_per_ground(pixel, *g);
      }
    }
    PEDTRACK_CHECK(seen > 0.0 && density > 0.0 && std::isfinite(density),
                   "R: the camera looks above the horizon: no pixel of the ", width, " x ", height,
                   " image sees the ground plane z = 0 in front of it");
    return seen * seen / density;
  }

  /// Surveillance area V [m^2] of a width x height image at the detections whose foot points
  /// (n x 2 pixels) are given: A_g / mean |det d pixel / d ground|(foot point) over the foot
  /// points that see the ground (see the header; A_g by the same cells as clutter_area). Throws InvalidArgument when no foot point, or no cell, sees the ground.
  double clutter_area_at(double width, double height, const Eigen::Ref<const RowMatrixXd>& feet,
                         double cell = kClutterAreaCell) const {
    PEDTRACK_CHECK(width > 0.0 && height > 0.0 && std::isfinite(width) && std::isfinite(height),
                   "image size must be positive, got ", width, " x ", height);
    PEDTRACK_CHECK(feet.cols() == 2 || feet.rows() == 0, "foot points must have shape (N, 2), got (",
                   feet.rows(), ", ", feet.cols(), ")");
    detail::check_positive("cell", cell);
    const auto nu = static_cast<long>(std::ceil(width / cell));
    const auto nv = static_cast<long>(std::ceil(height / cell));
    double seen = 0.0;  // A_g [px^2]
    for (long iv = 0; iv < nv; ++iv) {
      const double v0 = iv * cell, v1 = std::min(height, v0 + cell);
      for (long iu = 0; iu < nu; ++iu) {
        const double u0 = iu * cell, u1 = std::min(width, u0 + cell);
        if (try_to_ground(Vector2(0.5 * (u0 + u1), 0.5 * (v0 + v1))))
          seen += (u1 - u0) * (v1 - v0);
      }
    }
    PEDTRACK_CHECK(seen > 0.0, "R: the camera looks above the horizon: no pixel of the ", width,
                   " x ", height, " image sees the ground plane z = 0 in front of it");
    double sum = 0.0;  // sum_i |det d pixel / d ground|(p_i) [px^2 / m^2]
    long n = 0;
    for (Eigen::Index i = 0; i < feet.rows(); ++i) {
      const auto g = try_to_ground(Vector2(feet(i, 0), feet(i, 1)));
      if (!g) continue;
      sum += pixel_per_ground(Vector2(feet(i, 0), feet(i, 1)), *g);
      ++n;
    }
    PEDTRACK_CHECK(n > 0 && sum > 0.0 && std::isfinite(sum), "none of the ", feet.rows(),
                   " detections' foot points sees the ground plane z = 0: no surveillance area "
                   "at the detections");
    return seen * n / sum;
  }

  /// |det d pixel / d ground| [px^2 / m^2] at a pixel that sees the ground at `ground`.
  double pixel_per_ground(const Vector2& pixel, const Vector2& ground) const {
    if (has_camera_) {
      Matrix<2, 2> forward;  // d pixel / d ground
      camera_project(camera_, Vector3(ground(0), ground(1), 0.0), &forward);
      return std::abs(forward.determinant());
    }
    return 1.0 / std::abs(jacobian(pixel).determinant());
  }

  /// Cell size of clutter_area's midpoint rule [px]: the integrand varies smoothly over a few
  /// pixels (numerical, not tuned: halving it moves the PETS09-S2L1 views' V by < 0.1%).
  static constexpr double kClutterAreaCell = 2.0;

 private:
  PinholeCamera camera_;
  bool has_camera_ = false;
  Matrix3 h_ = Matrix3::Identity();
  Matrix3 h_inverse_ = Matrix3::Identity();
};

/// Area of a simple polygon (shoelace formula, either orientation) [squared units].
/// Throws InvalidArgument for fewer than 3 vertices or non-finite ones.
inline double polygon_area(const Eigen::Ref<const Polygon>& polygon) {
  PEDTRACK_CHECK(polygon.rows() >= 3, "a polygon needs at least 3 vertices, got ",
                 polygon.rows());
  PEDTRACK_CHECK(polygon.allFinite(), "polygon vertices must be finite");
  double twice = 0.0;
  for (Eigen::Index i = 0; i < polygon.rows(); ++i) {
    const Eigen::Index k = (i + 1) % polygon.rows();
    twice += polygon(i, 0) * polygon(k, 1) - polygon(k, 0) * polygon(i, 1);
  }
  return 0.5 * std::abs(twice);
}

/// Pixel noise of a box's foot point: standard deviations relative to the box height h,
/// Sigma_px = diag((x_ratio sigma h)^2, (sigma h)^2).
struct FootPointNoise {
  /// sigma [box heights]: the image-plane default's pixel noise (mot15_frcnn()'s sigma_r,
  /// 0.141 / 1.7 = 0.083, tuned in pixels on MOT15 frcnn.txt), so both planes assume the same
  /// detector. It agrees with a measurement (benchmarks/foot_point_noise.py): the foot row of a
  /// detection matched to its gt box (IoU >= 0.5; MOT15 train frcnn.txt and ACF det.txt on the 9
  /// sequences without world ground truth, 28698 boxes) is off by sd 0.079 box heights,
  /// horizontally 0.041 (ratio 0.53). An earlier value, 0.15, was chosen on PETS09-S2L1 frcnn.txt
  /// to absorb a heavy tail; on TUD-Stadtmitte's low camera it made a far person's ground depth
  /// sd 3-5 m, so two people in one image column shared a gate and one of them got no track.
  /// Judged in 3D at 1 m (benchmarks/ground_plane_pets.py, MOTA / IDF1, 0.15 -> 0.083):
  /// PETS09-S2L1 ACF 81.8 / 81.7 -> 82.4 / 78.1, frcnn 77.9 / 78.8 -> 77.9 / 67.2;
  /// TUD-Stadtmitte ACF 25.2 / 43.2 -> 33.0 / 54.1, frcnn 27.2 / 51.8 -> 37.2 / 59.3 (in-sample:
  /// all four were seen while making the change; benchmarks/results/ground_plane.md).
  double sigma = TrackerConfig::mot15_frcnn().kinematic.sigma_r;
  /// Horizontal to vertical ratio: mot15_frcnn()'s image-plane value (boxes jitter less
  /// sideways; chosen on MOT15 frcnn.txt), not re-chosen here.
  double x_ratio = TrackerConfig::mot15_frcnn().measurement.noise_x_ratio;

  void validate() const {
    detail::check_positive("foot_noise.sigma", sigma);
    detail::check_positive("foot_noise.x_ratio", x_ratio);
  }
};

/// The foot point (bottom centre) of a box (x1, y1, x2, y2) on the ground [m] and its
/// covariance [m^2] from the pixel noise. Throws InvalidArgument for a foot point on or above
/// the horizon.
inline std::pair<Vector2, Covariance<2>> foot_point_on_ground(
    const GroundPlane& plane, const Eigen::Ref<const Eigen::RowVector4d>& box,
    const FootPointNoise& noise) {
  const Vector2 foot(0.5 * (box(0) + box(2)), box(3));
  const double sy = noise.sigma * std::max(box(3) - box(1), 1e-6);
  const double sx = noise.x_ratio * sy;
  Covariance<2> px = Covariance<2>::Zero();
  px(0, 0) = sx * sx;
  px(1, 1) = sy * sy;
  return {plane.to_ground(foot), plane.ground_covariance(foot, px)};
}

/// foot_point_on_ground for every box (n x 4): positions n x 2 [m] and covariances n x 4
/// (row-major 2 x 2 per row) [m^2]. Errors name the box ("boxes[3]: foot point ...").
inline void foot_points_to_ground(const GroundPlane& plane,
                                  const Eigen::Ref<const RowMatrixXd>& boxes,
                                  const FootPointNoise& noise, RowMatrixXd& positions,
                                  RowMatrixXd& covariances) {
  noise.validate();
  PEDTRACK_CHECK(boxes.cols() == 4 || boxes.rows() == 0, "boxes must have shape (N, 4), got (",
                 boxes.rows(), ", ", boxes.cols(), ")");
  const Eigen::Index n = boxes.rows();
  positions.resize(n, 2);
  covariances.resize(n, 4);
  for (Eigen::Index i = 0; i < n; ++i) {
    try {
      const auto [g, c] = foot_point_on_ground(plane, boxes.row(i), noise);
      positions.row(i) = g.transpose();
      covariances.row(i) << c(0, 0), c(0, 1), c(1, 0), c(1, 1);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(detail::concat("boxes[", i, "]: ", e.what()));
    }
  }
}

}  // namespace pedtrack
