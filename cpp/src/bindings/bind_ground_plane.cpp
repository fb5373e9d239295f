// Bindings of pedtrack/geometry/ground_plane.hpp and pedtrack/io/calibration_file.hpp: the camera,
// the image <-> ground maps (vectorised over rows of points), the foot-point covariances, the
// surveillance area and calibration files. Arrays in are (N, 2) float64 (viewed, no copy);
// arrays out are new NumPy arrays.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <optional>
#include <string>

#include "common.hpp"
#include "pedtrack/io/calibration_file.hpp"

namespace py = pybind11;
using namespace pedtrack;
using pedtrack::bindings::as_matrix;
using pedtrack::bindings::check_shape;
using pedtrack::bindings::DoubleArray;

namespace {

/// f applied to every row of an (N, 2) array; errors name the row.
template <typename F>
RowMatrixXd map_rows(const DoubleArray& points, const char* name, F f) {
  check_shape(points, name, {-1, 2}, "(N, 2)");
  const auto in = as_matrix(points);
  RowMatrixXd out(in.rows(), 2);
  for (Eigen::Index i = 0; i < in.rows(); ++i) {
    try {
      out.row(i) = f(Vector2(in.row(i).transpose())).transpose();
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(detail::concat(name, "[", i, "]: ", e.what()));
    }
  }
  return out;
}

/// (N, 4) row-major 2 x 2 blocks as a new (N, 2, 2) array.
py::array_t<double> as_covariance_array(const RowMatrixXd& c) {
  py::array_t<double> out({static_cast<py::ssize_t>(c.rows()), py::ssize_t{2}, py::ssize_t{2}});
  std::copy(c.data(), c.data() + c.size(), out.mutable_data());
  return out;
}

}  // namespace

void bind_ground_plane(py::module_& m) {
  py::class_<PinholeCamera>(m, "PinholeCamera",
                            "OpenCV pinhole camera: K (3, 3), distortion (5,) k1, k2, p1, p2, k3,\n"
                            "R (3, 3) and t (3,) [m] with X_c = R X + t.")
      .def(py::init<>())
      .def_readwrite("K", &PinholeCamera::K)
      .def_readwrite("distortion", &PinholeCamera::distortion)
      .def_readwrite("R", &PinholeCamera::R)
      .def_readwrite("t", &PinholeCamera::t)
      .def_property_readonly("centre", &PinholeCamera::centre, "camera centre -R^T t [m]");

  py::class_<FootPointNoise>(m, "FootPointNoise",
                             "Pixel noise of a box's foot point, relative to the box height h:\n"
                             "diag((x_ratio sigma h)^2, (sigma h)^2).")
      .def(py::init<>())
      .def_readwrite("sigma", &FootPointNoise::sigma)
      .def_readwrite("x_ratio", &FootPointNoise::x_ratio)
      .def("validate", &FootPointNoise::validate);

  py::class_<GroundPlane>(m, "GroundPlane",
                          "A map between the image and the ground plane z = 0 [m]: a calibrated\n"
                          "camera or an image-to-ground homography.")
      .def_static("from_camera", &GroundPlane::from_camera, py::arg("camera"),
                  "Validated camera (ValueError naming K, dist, R or t).")
      .def_static(
          "from_homography",
          [](const DoubleArray& h) {
            check_shape(h, "homography", {3, 3}, "(3, 3)");
            return GroundPlane::from_homography(Matrix3(as_matrix(h)));
          },
          py::arg("homography"),
          "From a (3, 3) image-to-ground homography, scaled so that w > 0 in front of the camera.")
      .def_property_readonly("has_camera", &GroundPlane::has_camera)
      .def_property_readonly("camera", &GroundPlane::camera)
      .def_property_readonly("homography", &GroundPlane::homography)
      .def(
          "to_ground",
          [](const GroundPlane& g, const DoubleArray& pixels) {
            return map_rows(pixels, "pixels", [&](const Vector2& p) { return g.to_ground(p); });
          },
          py::arg("pixels"),
          "(N, 2) pixels -> (N, 2) ground x, y [m] (undistorted, ray meets z = 0). ValueError\n"
          "for a pixel on or above the horizon.")
      .def(
          "to_image",
          [](const GroundPlane& g, const DoubleArray& ground) {
            return map_rows(ground, "ground", [&](const Vector2& p) { return g.to_image(p); });
          },
          py::arg("ground"), "(N, 2) ground x, y [m] -> (N, 2) pixels (with distortion).")
      .def("jacobian", &GroundPlane::jacobian, py::arg("pixel"),
           "d ground / d pixel (2, 2) at a pixel (2,).")
      .def(
          "sees_ground",
          [](const GroundPlane& g, const DoubleArray& pixels) {
            check_shape(pixels, "pixels", {-1, 2}, "(N, 2)");
            const auto in = as_matrix(pixels);
            py::array_t<bool> out(in.rows());
            auto o = out.mutable_unchecked<1>();
            for (Eigen::Index i = 0; i < in.rows(); ++i) {
              try {
                o(i) = g.try_to_ground(Vector2(in.row(i).transpose())).has_value();
              } catch (const InvalidArgument& e) {
                throw InvalidArgument(detail::concat("pixels[", i, "]: ", e.what()));
              }
            }
            return out;
          },
          py::arg("pixels"),
          "(N, 2) pixels -> (N,) bool: whether each sees the ground (below the horizon, where\n"
          "the distortion can be inverted). ValueError for a non-finite pixel.")
      .def("clutter_area", &GroundPlane::clutter_area, py::arg("width"), py::arg("height"),
           py::arg("cell") = GroundPlane::kClutterAreaCell,
           "Surveillance area V [m^2] of a width x height image: A_g^2 / int |det d pixel /\n"
           "d ground| over the pixels that see the ground (pedtrack/geometry/ground_plane.hpp).\n"
           "ValueError when the camera looks above the horizon.")
      .def("clutter_area_at", &GroundPlane::clutter_area_at, py::arg("width"), py::arg("height"),
           py::arg("foot_points"), py::arg("cell") = GroundPlane::kClutterAreaCell,
           "Surveillance area V [m^2] of a width x height image at detections' foot points\n"
           "(N, 2) pixels: A_g / mean |det d pixel / d ground| over those that see the ground\n"
           "(pedtrack/geometry/ground_plane.hpp). ValueError when none (or no pixel) sees the "
           "ground.");

  m.def(
      "foot_points_to_ground",
      [](const GroundPlane& g, const DoubleArray& boxes, const FootPointNoise& noise) {
        check_shape(boxes, "boxes", {-1, 4}, "(N, 4)");
        RowMatrixXd positions, covariances;
        foot_points_to_ground(g, as_matrix(boxes), noise, positions, covariances);
        return py::make_tuple(py::cast(std::move(positions)), as_covariance_array(covariances));
      },
      py::arg("plane"), py::arg("boxes"), py::arg("noise") = FootPointNoise{},
      "Foot points (bottom centres) of boxes (N, 4) x1, y1, x2, y2 on the ground: positions\n"
      "(N, 2) [m] and covariances (N, 2, 2) [m^2] propagated from the pixel noise.");
  m.def(
      "polygon_area",
      [](const DoubleArray& polygon) {
        check_shape(polygon, "polygon", {-1, 2}, "(K, 2)");
        return polygon_area(as_matrix(polygon));
      },
      py::arg("polygon"), "Area of a simple polygon (K, 2) (shoelace formula).");

  py::class_<io::Calibration>(m, "Calibration", "A calibration file's ground plane.")
      .def_readonly("plane", &io::Calibration::plane)
      .def_readonly("source", &io::Calibration::source)
      .def_readonly("camera", &io::Calibration::camera, "camera name ('' for a homography)")
      .def_readonly("area", &io::Calibration::area, "surveillance polygon (K, 2) [m] or None")
      .def("describe", &io::Calibration::describe);
  m.def("read_calibration", &io::read_calibration, py::arg("path"), py::arg("camera") = "",
        py::arg("default_units") = "mm",
        "Read a calibration JSON file (cameras with K, dist, R, t, or a homography; see\n"
        "pedtrack/io/calibration_file.hpp). camera: name ('' = the first); default_units: the\n"
        "length unit when the file has no \"units\". ValueError names the file, line and field.");
  m.def("surveillance_area", &io::surveillance_area, py::arg("calibration"), py::arg("width"),
        py::arg("height"), py::arg("foot_points") = RowMatrixXd(0, 2),
        "Surveillance area V [m^2]: the calibration's polygon, or GroundPlane.clutter_area_at\n"
        "the detections' foot_points (N, 2) when given, or GroundPlane.clutter_area.");
  m.def(
      "config_for_ground_plane",
      [](const TrackerConfig& config, const std::filesystem::path& seqinfo,
         const io::Calibration& calibration, const RowMatrixXd& foot_points) {
        return io::config_for_ground_plane(config, io::read_seqinfo(seqinfo), calibration,
                                           foot_points);
      },
      py::arg("config"), py::arg("seqinfo"), py::arg("calibration"),
      py::arg("foot_points") = RowMatrixXd(0, 2),
      "The config with surveillance_area = the calibration's surveillance area [m^2] in the\n"
      "sequence's image (at the detections' foot_points (N, 2) pixels when given) and\n"
      "default_dt = 1 / frameRate.");
}
