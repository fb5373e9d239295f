#pragma once
// Binds a configuration struct: keyword constructor (unknown names are errors), read-write
// fields, validate(), to_dict() and a repr listing every field with its value.
#include <pybind11/pybind11.h>

#include <string>
#include <utility>
#include <vector>

#include "pedtrack/errors.hpp"

namespace pedtrack::bindings {

namespace py = pybind11;

template <typename Config>
py::class_<Config> bind_config(py::module_& m, const char* name, const char* doc) {
  py::class_<Config> cls(m, name, doc);
  const std::string type_name = name;
  cls.def(py::init([type_name](const py::kwargs& kwargs) {
            Config config;
            py::object self = py::cast(config);
            const py::tuple fields = self.attr("_fields");
            for (const auto& item : kwargs) {
              const auto key = item.first.cast<std::string>();
              if (!fields.contains(py::str(key)))
                throw py::type_error(type_name + " has no field '" + key + "'");
              py::setattr(self, key.c_str(), item.second);
            }
            Config out = self.cast<Config>();
            out.validate();
            return out;
          }),
          "Build with the documented defaults, overriding any field by keyword; validated.");
  cls.def("validate", &Config::validate,
          "Raise ValueError naming the field and the value if any field is out of range.");
  cls.def(
      "to_dict",
      [](const py::object& self) {
        py::dict out;
        for (const auto& field : self.attr("_fields")) {
          const auto key = field.cast<std::string>();
          out[key.c_str()] = self.attr(key.c_str());
        }
        return out;
      },
      "The fields and their values as a dict.");
  cls.def("__repr__", [type_name](const py::object& self) {
    std::string out = type_name + "(";
    bool first = true;
    for (const auto& field : self.attr("_fields")) {
      const auto key = field.cast<std::string>();
      if (!first) out += ", ";
      first = false;
      out += key + "=" + py::repr(self.attr(key.c_str())).cast<std::string>();
    }
    return out + ")";
  });
  return cls;
}

/// Adds a read-write field and records its name in the class's `_fields` tuple.
template <typename Config, typename T>
void field(py::class_<Config>& cls, const char* name, T Config::*member, const char* doc) {
  cls.def_readwrite(name, member, doc);
  py::tuple fields = py::hasattr(cls, "_fields") ? py::tuple(cls.attr("_fields")) : py::tuple();
  py::list names(fields);
  names.append(name);
  cls.attr("_fields") = py::tuple(names);
}

/// Names of an enum's members, in binding order (the lower-case names users type).
template <typename E>
std::vector<std::pair<std::string, E>>& enum_names() {
  static std::vector<std::pair<std::string, E>> table;
  return table;
}

template <typename E>
py::enum_<E> bind_enum(py::module_& m, const char* name,
                       std::initializer_list<std::pair<const char*, E>> values) {
  py::enum_<E> e(m, name);
  for (const auto& [key, value] : values) {
    e.value(key, value);
    enum_names<E>().emplace_back(key, value);
  }
  return e;
}

/// An enum member from itself or from its name; unknown names list the known ones.
template <typename E>
E parse_enum(const py::handle& value, const char* type_name) {
  if (!py::isinstance<py::str>(value)) return value.cast<E>();
  const auto text = value.cast<std::string>();
  std::string known;
  for (const auto& [key, member] : enum_names<E>()) {
    if (key == text) return member;
    known += (known.empty() ? "'" : ", '") + key + "'";
  }
  throw InvalidArgument(std::string(type_name) + " must be one of " + known + ", got '" + text +
                        "'");
}

/// A read-write enum field that also accepts the member's name as a string.
template <typename Config, typename E>
void enum_field(py::class_<Config>& cls, const char* name, E Config::*member,
                const char* type_name, const char* doc) {
  field(cls, name, member, doc);  // records the name in _fields
  cls.def_property(
      name, [member](const Config& c) { return c.*member; },
      [member, type_name](Config& c, const py::object& value) {
        c.*member = parse_enum<E>(value, type_name);
      },
      doc);
}

}  // namespace pedtrack::bindings
