#pragma once
// Calibration files: a camera (or a homography) that maps the image to the ground plane, for
// `pedtrack-mot --calibration FILE [--camera NAME]` and `pedtrack track --calibration`.
//
// Format: JSON (our reader, detail/json.hpp). Either cameras by name, OpenCV's model
// (pedtrack/geometry/ground_plane.hpp), as in cvlab-epfl's PETS2009 S2L1 calibration:
//
//     {"units": "mm",                        optional: length unit of t (m, cm or mm)
//      "View_001": {"K": [[fx, s, cx], [0, fy, cy], [0, 0, 1]],
//                   "dist": [k1, k2, p1, p2(, k3)],
//                   "R": [[...], [...], [...]],   world -> camera rotation
//                   "t": [tx, ty, tz],            world -> camera translation, in units
//                   "units": "mm",                optional, overrides the file's
//                   "area": [[x, y], ...]},       optional surveillance polygon [units]
//      ...}
//
// or one image-to-ground homography (pedtrack calibrate --from-gt writes these):
//
//     {"homography": [[h11, h12, h13], [h21, h22, h23], [h31, h32, h33]],
//      "units": "m",                             length unit of the ground coordinates
//      "area": [[x, y], ...]}                    surveillance polygon (required for tracking)
//
// A file without "units" is read in `default_units` (the command lines' default is "mm", the
// unit of the PETS2009 / cvlab-epfl calibrations). Everything is converted to metres.
// Errors: ParseError "<path>:<line>: field '<camera>.<field>' must be ..., got ..." for a
// malformed file (bad JSON, a missing or mis-shaped field, an unknown unit, a matrix that is not
// a rotation, a camera on the ground); IoError when the file cannot be read; an unknown camera
// name lists the file's cameras.

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pedtrack/detail/json.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/geometry/ground_plane.hpp"
#include "pedtrack/io/mot.hpp"

namespace pedtrack::io {

/// A calibration read from a file.
struct Calibration {
  GroundPlane plane;
  std::string source;              ///< the file, for error messages
  std::string camera;              ///< the camera's name ("" for a homography)
  std::optional<Polygon> area;     ///< surveillance polygon [m], when the file gives one

  /// "<source>, camera '<camera>'" (or just the source), naming the calibration in messages.
  std::string describe() const {
    return camera.empty() ? "'" + source + "'" : "'" + source + "', camera '" + camera + "'";
  }
};

/// Metres per unit for "m", "cm" or "mm"; 0 for anything else.
inline double metres_per_unit(const std::string& unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  return 0.0;
}

namespace detail {

using pedtrack::detail::JsonValue;

class CalibrationReader {
 public:
  explicit CalibrationReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const JsonValue& v, const std::string& field,
                         const std::string& what) const {
    throw ParseError(path_, v.line, pedtrack::detail::concat("field '", field, "' ", what));
  }

  const JsonValue& member(const JsonValue& object, const std::string& prefix,
                          const std::string& key) const {
    const JsonValue* v = object.find(key);
    if (v == nullptr) fail(object, prefix + key, "is missing");
    return *v;
  }

  double number(const JsonValue& v, const std::string& field) const {
    if (v.kind != JsonValue::Kind::kNumber || !std::isfinite(v.number))
      fail(v, field, std::string("must be a finite number, got ") + v.kind_name());
    return v.number;
  }

  /// An r x c array of numbers (c = 0: a flat array of r numbers).
  RowMatrixXd matrix(const JsonValue& v, const std::string& field, int rows, int cols) const {
    const auto shape = cols == 0 ? pedtrack::detail::concat(rows, " numbers")
                                 : pedtrack::detail::concat(rows, " x ", cols, " numbers");
    if (v.kind != JsonValue::Kind::kArray || static_cast<int>(v.array.size()) != rows)
      fail(v, field, pedtrack::detail::concat("must be an array of ", shape, ", got ",
                                              v.kind == JsonValue::Kind::kArray
                                                  ? std::to_string(v.array.size()) +
                                                        (cols == 0 ? " values" : " rows")
                                                  : std::string(v.kind_name())));
    RowMatrixXd out(rows, cols == 0 ? 1 : cols);
    for (int r = 0; r < rows; ++r) {
      const JsonValue& row = v.array[static_cast<std::size_t>(r)];
      if (cols == 0) {
        out(r, 0) = number(row, field + "[" + std::to_string(r) + "]");
        continue;
      }
      if (row.kind != JsonValue::Kind::kArray || static_cast<int>(row.array.size()) != cols)
        fail(row, field, pedtrack::detail::concat("must be an array of ", shape, ", row ", r,
                                                  " is not ", cols, " numbers"));
      for (int c = 0; c < cols; ++c)
        out(r, c) = number(row.array[static_cast<std::size_t>(c)],
                           pedtrack::detail::concat(field, "[", r, "][", c, "]"));
    }
    return out;
  }

  double units(const JsonValue& object, const std::string& prefix, double fallback) const {
    const JsonValue* v = object.find("units");
    if (v == nullptr) return fallback;
    const double scale = v->kind == JsonValue::Kind::kString ? metres_per_unit(v->string) : 0.0;
    if (scale == 0.0)
      fail(*v, prefix + "units", std::string("must be \"m\", \"cm\" or \"mm\", got ") +
                                     (v->kind == JsonValue::Kind::kString ? "\"" + v->string + "\""
                                                                          : v->kind_name()));
    return scale;
  }

  std::optional<Polygon> area(const JsonValue& object, const std::string& prefix,
                              double scale) const {
    const JsonValue* v = object.find("area");
    if (v == nullptr) return std::nullopt;
    if (v->kind != JsonValue::Kind::kArray || v->array.size() < 3)
      fail(*v, prefix + "area", "must be an array of at least 3 [x, y] vertices");
    const RowMatrixXd m = matrix(*v, prefix + "area", static_cast<int>(v->array.size()), 2);
    Polygon p = m * scale;
    return p;
  }

  Calibration read(const JsonValue& root, const std::string& camera_name,
                   double default_scale) const {
    if (root.kind != JsonValue::Kind::kObject)
      throw ParseError(path_, root.line, std::string("a calibration must be a JSON object, got ") +
                                             root.kind_name());
    Calibration out;
    out.source = path_;
    const double file_scale = units(root, "", default_scale);
    if (const JsonValue* h = root.find("homography")) {
      const RowMatrixXd m = matrix(*h, "homography", 3, 3);
      Matrix3 hm = m;
      hm.topRows<2>() *= file_scale;  // ground (X, Y) / w in units -> metres
      try {
        out.plane = GroundPlane::from_homography(hm);
      } catch (const InvalidArgument& e) {
        fail(*h, "homography", std::string("is not usable: ") + e.what());
      }
      out.area = area(root, "", file_scale);
      return out;
    }
    std::vector<std::string> names;
    for (const auto& [key, value] : root.object)
      if (value.kind == JsonValue::Kind::kObject) names.push_back(key);
    if (names.empty())
      throw ParseError(path_, root.line,
                       "a calibration needs a \"homography\" or at least one camera object "
                       "(with K, dist, R, t)");
    const std::string name = camera_name.empty() ? names.front() : camera_name;
    const JsonValue* view = root.find(name);
    if (view == nullptr || view->kind != JsonValue::Kind::kObject) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "'" : ", '") + n + "'";
      throw ParseError(path_, root.line,
                       "no camera '" + name + "' in the calibration; its cameras are " + known);
    }
    const std::string prefix = name + ".";
    const double scale = units(*view, prefix, file_scale);
    PinholeCamera c;
    c.K = matrix(member(*view, prefix, "K"), prefix + "K", 3, 3);
    const JsonValue& dist = member(*view, prefix, "dist");
    if (dist.kind != JsonValue::Kind::kArray || (dist.array.size() != 4 && dist.array.size() != 5))
      fail(dist, prefix + "dist", "must be an array of 4 or 5 numbers (k1, k2, p1, p2[, k3])");
    const RowMatrixXd d = matrix(dist, prefix + "dist", static_cast<int>(dist.array.size()), 0);
    c.distortion.setZero();
    c.distortion.head(d.rows()) = d.col(0);
    c.R = matrix(member(*view, prefix, "R"), prefix + "R", 3, 3);
    c.t = matrix(member(*view, prefix, "t"), prefix + "t", 3, 0).col(0) * scale;
    try {
      out.plane = GroundPlane::from_camera(c);
    } catch (const InvalidArgument& e) {
      // validate_camera's messages start with the field's name.
      const std::string what = e.what();
      const std::string field = what.substr(0, what.find_first_of(" :"));
      const JsonValue* at = view->find(field);
      std::string rest = what.substr(field.size());
      if (!rest.empty() && rest.front() == ' ') rest.erase(0, 1);
      fail(at != nullptr ? *at : *view, prefix + field, rest);
    }
    out.camera = name;
    out.area = area(*view, prefix, scale);
    if (!out.area) out.area = area(root, "", file_scale);
    return out;
  }

 private:
  std::string path_;
};

}  // namespace detail

/// Parses a calibration's text (see the top of this header); `path` names it in errors.
/// `camera`: the camera to use ("" = the first in the file); `default_units`: the length unit
/// when the file names none ("m", "cm" or "mm").
inline Calibration parse_calibration(const std::string& text, const std::string& path,
                                     const std::string& camera = "",
                                     const std::string& default_units = "mm") {
  const double scale = metres_per_unit(default_units);
  PEDTRACK_CHECK(scale > 0.0, "calibration units must be \"m\", \"cm\" or \"mm\", got \"",
                 default_units, "\"");
  const auto root = pedtrack::detail::parse_json(text, path);
  return detail::CalibrationReader(path).read(root, camera, scale);
}

/// Reads a calibration file (see parse_calibration).
inline Calibration read_calibration(const std::filesystem::path& path,
                                    const std::string& camera = "",
                                    const std::string& default_units = "mm") {
  auto in = detail::open_for_reading(path);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_calibration(text.str(), path.string(), camera, default_units);
}

/// The surveillance area V [m^2] of a calibration for a width x height image: the file's
/// polygon when it has one; else, given the foot points (n x 2 pixels) of the sequence's
/// detections, the area at which the image's false-alarm density equals its mean at them
/// (GroundPlane::clutter_area_at); else the area at which it equals its mean at the false
/// alarms (GroundPlane::clutter_area, pedtrack/geometry/ground_plane.hpp). Errors name the
/// calibration and the field (R: a camera that looks above the horizon; area: a homography without
/// a polygon).
inline double surveillance_area(const Calibration& cal, double width, double height,
                                const RowMatrixXd& feet = RowMatrixXd(0, 2)) {
  if (cal.area) return polygon_area(*cal.area);
  if (!cal.plane.has_camera())
    throw InvalidArgument("calibration " + cal.describe() +
                          ": field 'area' is missing: a homography does not know where the "
                          "camera is, so the surveillance area must be given as a polygon");
  try {
    if (feet.rows() > 0) {
      bool any = false;
      for (Eigen::Index i = 0; i < feet.rows() && !any; ++i)
        any = cal.plane.try_to_ground(Vector2(feet(i, 0), feet(i, 1))).has_value();
      if (any) return cal.plane.clutter_area_at(width, height, feet);
    }
    return cal.plane.clutter_area(width, height);
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();  // "R: the camera looks above the horizon ..."
    const auto colon = what.find(": ");
    throw InvalidArgument("calibration " + cal.describe() + ": field '" + cal.camera + "." +
                          what.substr(0, colon) + "'" + what.substr(colon));
  }
}

/// The configuration for one sequence tracked on the ground plane: surveillance_area = the
/// calibration's surveillance area in the sequence's image at the detections' foot points
/// `feet` (n x 2 pixels; none: at the false alarms; surveillance_area()) [m^2] and
/// default_dt = 1 / frameRate.
inline TrackerConfig config_for_ground_plane(TrackerConfig config, const SequenceInfo& info,
                                             const Calibration& calibration,
                                             const RowMatrixXd& feet = RowMatrixXd(0, 2)) {
  config.surveillance_area = surveillance_area(calibration, info.im_width, info.im_height, feet);
  config.default_dt = 1.0 / info.frame_rate;
  return config;
}

}  // namespace pedtrack::io
