// Tests of pedtrack/geometry/ground_plane.hpp, pedtrack/io/calibration_file.hpp (and
// detail/json.hpp).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "eigen_matchers.hpp"
#include "pedtrack/geometry/ground_plane.hpp"
#include "pedtrack/io/calibration_file.hpp"
#include "temp_dir.hpp"

using namespace pedtrack;

namespace {

/// A camera at `centre` looking along +y, pitched down by `pitch` radians (world z up).
PinholeCamera tilted_camera(const Vector3& centre, double pitch, bool distorted) {
  PinholeCamera c;
  c.K << 800.0, 0.0, 320.0, 0.0, 810.0, 240.0, 0.0, 0.0, 1.0;
  if (distorted) c.distortion << -0.15, 0.05, 0.001, 0.002, 0.0001;
  const Vector3 forward(0.0, std::cos(pitch), -std::sin(pitch));
  const Vector3 right(1.0, 0.0, 0.0);
  const Vector3 down = forward.cross(right);
  c.R.row(0) = right.transpose();
  c.R.row(1) = down.transpose();
  c.R.row(2) = forward.transpose();
  c.t = -c.R * centre;
  return c;
}

}  // namespace

TEST(GroundPlane, WorldImageWorldRoundTripIsExact) {
  const auto plane = GroundPlane::from_camera(tilted_camera({0.0, -10.0, 5.0}, 0.5, true));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-4.0, 4.0), uy(0.0, 15.0);
  for (int k = 0; k < 200; ++k) {
    const Vector2 g(ux(rng), uy(rng));
    const Vector2 pixel = plane.to_image(g);
    EXPECT_EIGEN_NEAR(plane.to_ground(pixel), g, 1e-9);
  }
}

TEST(GroundPlane, UndistortionInvertsTheDistortionModel) {
  const PinholeCamera c = tilted_camera({0.0, -10.0, 5.0}, 0.5, true);
  for (const Vector2& n : {Vector2(0.0, 0.0), Vector2(0.3, -0.2), Vector2(-0.35, 0.3)}) {
    const Vector2 d = detail::distort(c.distortion, n);
    const Vector2 pixel(c.K(0, 0) * d(0) + c.K(0, 2), c.K(1, 1) * d(1) + c.K(1, 2));
    EXPECT_EIGEN_NEAR(undistort_pixel(c, pixel), n, 1e-12);
  }
}

TEST(GroundPlane, JacobianMatchesCentralDifferences) {
  const auto plane = GroundPlane::from_camera(tilted_camera({0.0, -10.0, 5.0}, 0.5, true));
  for (const Vector2& pixel : {Vector2(320.0, 400.0), Vector2(100.0, 300.0), Vector2(600.0, 470.0)}) {
    Matrix<2, 2> numeric;
    const double h = 1e-3;
    for (int c = 0; c < 2; ++c) {
      Vector2 step = Vector2::Zero();
      step(c) = h;
      numeric.col(c) = (plane.to_ground(pixel + step) - plane.to_ground(pixel - step)) / (2 * h);
    }
    EXPECT_EIGEN_NEAR(plane.jacobian(pixel), numeric, 1e-7 * numeric.cwiseAbs().maxCoeff());
  }
}

TEST(GroundPlane, FarFootPointsAreLessCertain) {
  const auto plane = GroundPlane::from_camera(tilted_camera({0.0, -10.0, 5.0}, 0.5, false));
  const Covariance<2> px = Covariance<2>::Identity() * 4.0;  // 2 px
  const Vector2 near_pixel = plane.to_image(Vector2(0.0, -2.0));
  const Vector2 far_pixel = plane.to_image(Vector2(0.0, 12.0));
  const auto near_cov = plane.ground_covariance(near_pixel, px);
  const auto far_cov = plane.ground_covariance(far_pixel, px);
  EXPECT_GT(far_cov.determinant(), 10.0 * near_cov.determinant());
  // Elongated along the viewing direction (y), not across it.
  EXPECT_GT(far_cov(1, 1), 2.0 * far_cov(0, 0));
}

TEST(GroundPlane, HomographyOfAnUndistortedCameraAgreesWithTheCamera) {
  const PinholeCamera c = tilted_camera({1.0, -8.0, 4.0}, 0.4, false);
  Matrix3 ground_to_image;  // K [r1 r2 t]
  ground_to_image.col(0) = c.R.col(0);
  ground_to_image.col(1) = c.R.col(1);
  ground_to_image.col(2) = c.t;
  ground_to_image = c.K * ground_to_image;
  Matrix3 h = ground_to_image.inverse();
  const Vector3 w = h * Vector3(320.0, 400.0, 1.0);
  if (w(2) < 0.0) h = -h;
  const auto camera = GroundPlane::from_camera(c);
  const auto homography = GroundPlane::from_homography(h);
  for (const Vector2& pixel : {Vector2(320.0, 400.0), Vector2(20.0, 300.0), Vector2(630.0, 470.0)}) {
    EXPECT_EIGEN_NEAR(homography.to_ground(pixel), camera.to_ground(pixel), 1e-9);
    EXPECT_EIGEN_NEAR(homography.jacobian(pixel), camera.jacobian(pixel), 1e-9);
  }
  EXPECT_EIGEN_NEAR(homography.to_image(Vector2(0.5, 3.0)), camera.to_image(Vector2(0.5, 3.0)),
                    1e-9);
}

TEST(GroundPlane, PixelAboveTheHorizonMapsBehindTheCamera) {
  const auto plane = GroundPlane::from_camera(tilted_camera({0.0, -10.0, 5.0}, 0.1, false));
  // Pitch 0.1 rad: the horizon is 810 tan(0.1) = 81 px above the principal point (row 159).
  EXPECT_NO_THROW(plane.to_ground(Vector2(320.0, 170.0)));
  EXPECT_THROW_MSG(plane.to_ground(Vector2(320.0, 100.0)), InvalidArgument,
                   "foot point (320, 100) maps behind the camera: its ray does not meet the "
                   "ground plane z = 0 in front of the camera (the pixel is on or above the "
                   "horizon)");
}

TEST(GroundPlane, ClutterAreaOfACameraLookingStraightDownIsTheAreaItSees) {
  // Height 10 m, straight down, no distortion: every pixel covers (10 / fx) (10 / fy) m^2, so
  // V = A_g^2 / int |det d pixel / d ground| = the image's footprint (W h / fx) x (H h / fy).
  PinholeCamera c;
  c.K << 500.0, 0.0, 320.0, 0.0, 400.0, 240.0, 0.0, 0.0, 1.0;
  c.R << 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0;  // z_c = -z_world
  c.t = -c.R * Vector3(2.0, 3.0, 10.0);
  const auto plane = GroundPlane::from_camera(c);
  EXPECT_NEAR(plane.clutter_area(640.0, 480.0), (640.0 * 10.0 / 500.0) * (480.0 * 10.0 / 400.0),
              1e-6);
}

TEST(GroundPlane, ClutterAreaMatchesTheIntegralOverTheGround) {
  // Pitch 0.1 rad, no distortion: the horizon is row 240 - 810 tan(0.1), A_g = 640 (480 - row).
  // The pixel integral int |det d pixel / d ground| dp is, over the ground it sees,
  // int |det d pixel / d ground|^2 dg: summed here on a ground grid with central differences
  // of to_image, independently of clutter_area's pixel cells.
  const auto plane = GroundPlane::from_camera(tilted_camera({0.0, 0.0, 5.0}, 0.1, false));
  const double horizon = 240.0 - 810.0 * std::tan(0.1);
  const double seen = 640.0 * (480.0 - horizon);
  double integral = 0.0;
  const double step = 0.05, eps = 1e-5;
  for (double y = step / 2; y < 2000.0; y += (y < 100.0 ? step : 1.0)) {
    const double dy = y < 100.0 ? step : 1.0;
    for (double x = -0.5 * y - 1.0; x < 0.5 * y + 1.0; x += dy) {
      const Vector2 p = plane.to_image(Vector2(x, y));
      if (p(0) < 0.0 || p(0) >= 640.0 || p(1) < 0.0 || p(1) >= 480.0) continue;
      Matrix<2, 2> j;
      j.col(0) = (plane.to_image(Vector2(x + eps, y)) - plane.to_image(Vector2(x - eps, y))) /
                 (2 * eps);
      j.col(1) = (plane.to_image(Vector2(x, y + eps)) - plane.to_image(Vector2(x, y - eps))) /
                 (2 * eps);
      integral += j.determinant() * j.determinant() * dy * dy;
    }
  }
  EXPECT_NEAR(plane.clutter_area(640.0, 480.0) / (seen * seen / integral), 1.0, 5e-3);
}

TEST(GroundPlane, CameraLookingAboveTheHorizonIsAnError) {
  // Pitched up by 0.6 rad: the whole 480-row image (half-height 0.3 rad) is above the horizon.
  const auto plane = GroundPlane::from_camera(tilted_camera({0.0, 0.0, 5.0}, -0.6, false));
  EXPECT_THROW_MSG(plane.clutter_area(640.0, 480.0), InvalidArgument,
                   "R: the camera looks above the horizon: no pixel of the 640 x 480 image sees "
                   "the ground plane z = 0 in front of it");
  EXPECT_FALSE(plane.try_to_ground(Vector2(320.0, 240.0)).has_value());
}

TEST(GroundPlane, PolygonArea) {
  Polygon square(4, 2);
  square << 0, 0, 2, 0, 2, 3, 0, 3;
  EXPECT_DOUBLE_EQ(polygon_area(square), 6.0);
  EXPECT_DOUBLE_EQ(polygon_area(square.colwise().reverse()), 6.0);
}

// ---- calibration files -------------------------------------------------------------------

namespace {

const char* kCamera = R"({
  "units": "mm",
  "cam": {
    "K": [[800, 0, 320], [0, 810, 240], [0, 0, 1]],
    "dist": [-0.15, 0.05, 0.001, 0.002],
    "R": [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
    "t": [0, 5000, 10000]
  }
})";

}  // namespace

class CalibrationFile : public pedtrack::testing::TempDirTest {};

TEST_F(CalibrationFile, ReadsACameraInMillimetres) {
  const auto path = file("cal.json", kCamera);
  const io::Calibration cal = io::read_calibration(path);
  EXPECT_EQ(cal.camera, "cam");
  ASSERT_TRUE(cal.plane.has_camera());
  EXPECT_EIGEN_NEAR(cal.plane.camera().t, Vector3(0.0, 5.0, 10.0), 1e-12);
  EXPECT_EIGEN_NEAR(cal.plane.camera().centre(), Vector3(0.0, -10.0, 5.0), 1e-12);
  EXPECT_DOUBLE_EQ(cal.plane.camera().distortion(4), 0.0);  // k3 absent
}

TEST_F(CalibrationFile, MalformedFilesNameTheFileAndTheField) {
  const std::string bad_json = file("a.json", "{\n  \"cam\": {\"K\": [1, 2,]}\n}");
  EXPECT_THROW_MSG(io::read_calibration(bad_json), ParseError,
                   bad_json + ":2: expected a JSON value, got ']'");
  std::string text = kCamera;
  const std::string no_k = file("b.json", text.replace(text.find("\"K\""), 3, "\"k\""));
  EXPECT_THROW_MSG(io::read_calibration(no_k), ParseError,
                   no_k + ":3: field 'cam.K' is missing");
  text = kCamera;
  const std::string short_t =
      file("c.json", text.replace(text.find("[0, 5000, 10000]"), 16, "[0, 5000]"));
  EXPECT_THROW_MSG(io::read_calibration(short_t), ParseError,
                   short_t + ":7: field 'cam.t' must be an array of 3 numbers, got 2 values");
  text = kCamera;
  const std::string not_rotation =
      file("d.json", text.replace(text.find("[0, 1, 0]]"), 10, "[0, 2, 0]]"));
  EXPECT_THROW_MSG(io::read_calibration(not_rotation), ParseError,
                   not_rotation +
                       ":6: field 'cam.R' must be a rotation matrix (R R^T = I, det R = 1), got "
                       "det R = 2");
  text = kCamera;
  const std::string units = file("e.json", text.replace(text.find("\"mm\""), 4, "\"ft\""));
  EXPECT_THROW_MSG(io::read_calibration(units), ParseError,
                   units + ":2: field 'units' must be \"m\", \"cm\" or \"mm\", got \"ft\"");
  EXPECT_THROW_MSG(io::read_calibration(file("f.json", kCamera), "View_9"), ParseError,
                   (dir_ / "f.json").string() +
                       ":1: no camera 'View_9' in the calibration; its cameras are 'cam'");
}

TEST_F(CalibrationFile, CameraAboveTheHorizonNamesTheFileAndTheField) {
  // R rotates the optical axis to world +z: the camera looks at the sky.
  std::string text = kCamera;
  text.replace(text.find("[[1, 0, 0], [0, 0, -1], [0, 1, 0]]"), 34,
               "[[1, 0, 0], [0, -1, 0], [0, 0, -1]]");
  text.replace(text.find("[0, 5000, 10000]"), 16, "[0, 0, 10000]");  // centre at z = +10 m
  const auto path = file("sky.json", text);
  // Looking straight down from z = +10 m works; flip it to look up:
  const io::Calibration down = io::read_calibration(path);
  EXPECT_GT(io::surveillance_area(down, 640, 480), 0.0);
  text.replace(text.find("[[1, 0, 0], [0, -1, 0], [0, 0, -1]]"), 35,
               "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]");
  text.replace(text.find("[0, 0, 10000]"), 13, "[0, 0, -10000]");  // centre still at z = +10 m
  const auto up_path = file("up.json", text);
  const io::Calibration up = io::read_calibration(up_path);
  EXPECT_THROW_MSG(io::surveillance_area(up, 640, 480), InvalidArgument,
                   "calibration '" + up_path +
                       "', camera 'cam': field 'cam.R': the camera looks above the horizon: no "
                       "pixel of the 640 x 480 image sees the ground plane z = 0 in front of it");
}

TEST_F(CalibrationFile, HomographyNeedsAnAreaForTheSurveillanceArea) {
  const auto path = file("h.json", R"({"homography": [[0.01, 0, -3], [0, 0.02, -4], [0, 0.001, 1]],
    "units": "m"})");
  const io::Calibration cal = io::read_calibration(path);
  EXPECT_FALSE(cal.plane.has_camera());
  EXPECT_THROW_MSG(io::surveillance_area(cal, 640, 480), InvalidArgument,
                   "calibration '" + path +
                       "': field 'area' is missing: a homography does not know where the camera "
                       "is, so the surveillance area must be given as a polygon");
  const auto with_area = file("h2.json", R"({"homography": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
    "units": "cm", "area": [[0, 0], [200, 0], [200, 100], [0, 100]]})");
  EXPECT_DOUBLE_EQ(io::surveillance_area(io::read_calibration(with_area), 640, 480), 2.0);
}
