#include "controller_client/python_law.h"

#include "controller_client/user_law_adapter.h"

#include <pybind11/embed.h>
#include <pybind11/numpy.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

namespace hilnet {

namespace py = pybind11;
namespace fs = std::filesystem;

namespace {

// One interpreter per process, started by the first Python law and never
// finalised (a law may still be released by another thread at exit). The
// GIL is released at once: every call below takes it, from whichever thread
// (the loop steps, the control thread builds new parameters).
void ensure_interpreter() {
  static std::once_flag once;
  std::call_once(once, [] {
    // No signal handlers (hilnet keeps its own SIGINT/SIGTERM handling), and
    // not the current directory on sys.path: a json.py wherever hilnet runs
    // would be imported in place of the standard library's.
    py::initialize_interpreter(false, 0, nullptr, false);
    // What hilnet itself imports, before any user directory is on the path.
    py::module_::import("json");
    py::module_::import("traceback");
    py::module_::import("numpy");
    PyEval_SaveThread();
  });
}

// "pid.py:12: ValueError: kp must be positive": one line, the innermost frame.
std::string one_line(const py::error_already_set& e) {
  std::string type = "error", message, where;
  try {
    if (e.type()) type = py::str(e.type().attr("__name__"));
    if (e.value()) message = py::str(e.value());
    if (e.value() && py::isinstance(e.value(), py::reinterpret_borrow<py::object>(PyExc_SyntaxError))) {
      const py::object v = e.value();
      message = py::str(v.attr("msg"));
      where = fs::path(py::str(v.attr("filename")).cast<std::string>()).filename().string() + ":" +
              py::str(v.attr("lineno")).cast<std::string>();
    } else if (e.trace()) {
      const py::list frames = py::module_::import("traceback").attr("extract_tb")(e.trace());
      if (!frames.empty()) {
        const py::object last = frames[frames.size() - 1];
        where = fs::path(py::str(last.attr("filename")).cast<std::string>()).filename().string() + ":" +
                py::str(last.attr("lineno")).cast<std::string>();
      }
    }
  } catch (const std::exception&) {
    message = e.what();
  }
  if (const auto nl = message.find('\n'); nl != std::string::npos) message.resize(nl);
  return (where.empty() ? "" : where + ": ") + type + ": " + message;
}

py::object to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

py::dict plant_dict(const UserLawContext& c) {
  auto channels = [](const std::vector<UserChannel>& from) {
    py::list out;
    for (const auto& ch : from) {
      py::dict d;
      d["name"] = ch.name;
      d["unit"] = ch.unit;
      d["min"] = ch.min_value;
      d["max"] = ch.max_value;
      d["operating"] = ch.operating_value;
      out.append(d);
    }
    return out;
  };
  py::dict d;
  d["plant"] = c.plant;
  d["sample_rate_hz"] = c.sample_rate_hz;
  d["measurements"] = channels(c.measurements);
  d["commands"] = channels(c.commands);
  d["references"] = c.references;
  return d;
}

// The module at that path, imported once per process under a name of its own.
py::object import_file(const std::string& path) {
  static std::map<std::string, py::object>* modules = new std::map<std::string, py::object>;  // never destroyed: see above
  if (const auto it = modules->find(path); it != modules->end()) return it->second;
  const py::module_ util = py::module_::import("importlib.util");
  const std::string name = "hilnet_user_" + std::to_string(modules->size()) + "_" + fs::path(path).stem().string();
  const py::object spec = util.attr("spec_from_file_location")(name, path);
  py::object module = util.attr("module_from_spec")(spec);
  // Its directory after the standard library's, so the module can import its
  // own helpers but not shadow what hilnet and numpy import.
  py::module_::import("sys").attr("path").attr("append")(fs::path(path).parent_path().string());
  spec.attr("loader").attr("exec_module")(module);
  return (*modules)[path] = module;
}

std::string shape_of(const py::object& o) {
  try {
    return py::str(py::module_::import("numpy").attr("shape")(o));
  } catch (const std::exception&) {
    return "?";
  }
}

class PythonLaw final : public UserLaw {
 public:
  PythonLaw(const ControllerSettings& s, const UserLawContext& c) : where_(fs::path(s.user.path).filename().string() + ": " + s.user.class_name) {
    ensure_interpreter();
    const py::gil_scoped_acquire gil;
    commands_ = c.commands.size();
    for (const auto& ch : c.commands) expected_ += (expected_.empty() ? "" : ", ") + ch.name + " [" + ch.unit + "]";
    require_user_code_file(s.user, s.file);
    bool constructing = false;  // which of import and constructor failed
    try {
      const py::object module = import_file(s.user.path);
      if (!py::hasattr(module, s.user.class_name.c_str())) {
        throw ConfigError(s.file + ": class: no class '" + s.user.class_name + "' in " + s.user.path);
      }
      const py::object cls = module.attr(s.user.class_name.c_str());
      params_ = to_python(s.user.params);
      constructing = true;
      object_ = cls(params_, plant_dict(c));
      if (!py::hasattr(object_, "step")) throw ConfigError(s.file + ": class: " + s.user.class_name + " has no step(t_s, y, r, seq) method");
      has_reset_ = py::hasattr(object_, "reset");
    } catch (py::error_already_set& e) {
      release();
      if (!constructing) throw ConfigError(s.file + ": module: cannot import " + s.user.path + ": " + one_line(e));
      throw ConfigError(s.file + ": " + s.user.params_path + ": " + s.user.class_name + "(params, plant) failed: " + one_line(e));
    } catch (...) {
      release();
      throw;
    }
  }
  ~PythonLaw() override {
    const py::gil_scoped_acquire gil;
    release();
  }

  void step(const UserLawSample& s, std::span<double> commands) override {
    const py::gil_scoped_acquire gil;
    py::object result;
    try {
      result = object_.attr("step")(s.t_s, array(s.measurements), array(s.reference), s.seq);
    } catch (py::error_already_set& e) {
      throw std::runtime_error(where_ + ".step: " + one_line(e));
    }
    const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(result);
    if (!values || values.ndim() != 1 || static_cast<std::size_t>(values.shape(0)) != commands_) {
      throw std::runtime_error(where_ + ".step returned shape " + shape_of(result) + ", expected (" + std::to_string(commands_) +
                               ",): one value per command (" + expected_ + ")");
    }
    for (std::size_t j = 0; j < commands_; ++j) commands[j] = values.at(static_cast<py::ssize_t>(j));
  }

  void reset(const UserLawSample& s) override {
    if (!has_reset_) return;
    const py::gil_scoped_acquire gil;
    try {
      object_.attr("reset")(s.t_s, array(s.measurements), array(s.reference), array(s.applied), s.seq);
    } catch (py::error_already_set& e) {
      throw std::runtime_error(where_ + ".reset: " + one_line(e));
    }
  }

  // Live tuning: the running object gets on_parameters(new params); if it
  // returns True it keeps running, with its state, in place of this one.
  bool continue_from(const UserLaw& running) override {
    const auto* old = dynamic_cast<const PythonLaw*>(&running);
    if (old == nullptr) return false;
    const py::gil_scoped_acquire gil;
    if (!py::hasattr(old->object_, "on_parameters") || !old->object_.get_type().is(object_.get_type())) return false;
    try {
      if (!py::bool_(old->object_.attr("on_parameters")(params_))) return false;
    } catch (py::error_already_set&) {
      return false;  // the running object refused them: the new one, built with them, takes over from reset()
    }
    object_ = old->object_;
    return true;
  }

 private:
  // Python objects are released with the GIL held (a failed constructor's
  // members would otherwise be destroyed after its GIL guard).
  void release() {
    object_ = py::object();
    params_ = py::object();
  }
  static py::array_t<double> array(std::span<const double> v) { return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data()); }

  std::string where_, expected_;
  std::size_t commands_ = 0;
  py::object object_, params_;
  bool has_reset_ = false;
};

}  // namespace

void parse_python(ConfigNode& n, ControllerSettings& s) {
  read_user_code_source(n, "module", s.user);
  if (fs::path(s.user.path).extension() != ".py") n.fail("module", "expected a .py file, got " + s.user.path);
  s.user.class_name = n.required_text("class");
  n.finish();
}

std::unique_ptr<UserLaw> make_python_law(const ControllerSettings& s, const UserLawContext& context) {
  return std::make_unique<PythonLaw>(s, context);
}

}  // namespace hilnet
