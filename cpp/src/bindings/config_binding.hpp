#pragma once
// Binds a configuration struct: keyword constructor (unknown names are errors), read-write
// fields, validate(), to_dict() and a repr listing every field with its value.
#include <pybind11/pybind11.h>

#include <string>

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

}  // namespace pedtrack::bindings
