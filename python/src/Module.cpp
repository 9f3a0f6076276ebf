// sinew._sinew: the C++ core for the Python package (python/sinew/,
// docs/python.md). Config loading as the programs load it, and one
// evaluation through the worker's own path, as sinew-eval makes it. Every
// sinew::Error becomes sinew.Error (sinew.ConfigError for a ConfigError)
// carrying Sinew's one-line message.

#include <google/protobuf/util/json_util.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Fingerprint.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/worker/EvaluateOne.hpp"
#include "sinew/worker/Simulation.hpp"
#if SINEW_HAS_URDF
#include "sinew/common/Urdf.hpp"
#endif

namespace py = pybind11;

namespace {

std::vector<sinew::ConfigOverride> parse_overrides(const std::vector<std::string>& overrides) {
  std::vector<sinew::ConfigOverride> parsed;
  for (const auto& o : overrides)
    parsed.push_back(sinew::parse_override(o));
  return parsed;
}

// A config from a file (`is_file`) or from YAML text named `where`.
sinew::v1::ExperimentConfig load(const std::string& source, bool is_file, const std::string& where,
                                 const std::vector<std::string>& overrides) {
  if (is_file)
    return sinew::load_experiment(source, parse_overrides(overrides));
  return sinew::parse_experiment(source, where, parse_overrides(overrides));
}

template <typename Message>
Message parse_json(const std::string& text, const std::string& where) {
  Message msg;
  const auto status = google::protobuf::util::JsonStringToMessage(text, &msg);
  if (!status.ok()) {
    throw sinew::ConfigError(where + ": not a " + msg.GetDescriptor()->name() +
                             " in JSON: " + std::string(status.message()));
  }
  return msg;
}

// One evaluation at a time in this process (worker::evaluate is not
// thread-safe: ODE's global RNG); other Python threads run meanwhile.
std::mutex evaluation_mutex;

py::dict evaluate(const std::string& source, bool is_file, const std::string& where,
                  const std::vector<std::string>& overrides,
                  const std::optional<std::string>& champion_json,
                  const std::optional<std::string>& genome_json, const std::string& genome_where,
                  std::optional<std::uint64_t> seed, bool trace, bool physics_only,
                  bool solve_test) {
  const auto config = load(source, is_file, where, overrides);
  sinew::v1::ChampionRecord record;
  sinew::v1::Genome genome;
  const sinew::v1::ChampionRecord* champion = nullptr;
  if (champion_json) {
    record = parse_json<sinew::v1::ChampionRecord>(*champion_json, genome_where);
    if (!record.has_genome())
      throw sinew::ConfigError(genome_where + ": has no genome");
    genome = record.genome();
    champion = &record;
  } else if (genome_json) {
    genome = parse_json<sinew::v1::Genome>(*genome_json, genome_where);
  } else {
    throw sinew::ConfigError("evaluate: give a champion or a genome");
  }
  if (config.scenario().has_task() && (physics_only || trace))
    throw sinew::ConfigError(
        "physics_only and trace need a robot; this config is a benchmark task");
  if (solve_test && !config.scenario().has_task())
    throw sinew::ConfigError("solve_test needs a benchmark task config (scenario.task)");
  if (trace && sinew::worker::replays_all_trials(config, champion, seed)) {
    throw sinew::ConfigError(
        "trace replays one trial, and this champion's fitness is the mean of " +
        std::to_string(config.trials()) + " trials: give a seed");
  }

  sinew::worker::EvaluationTrace steps;
  sinew::worker::EvaluationOptions options;
  options.physics_only = physics_only;
  options.solve_test = solve_test;
  if (trace)
    options.trace = &steps;
  sinew::v1::Result result;
  {
    py::gil_scoped_release release;
    std::lock_guard lock(evaluation_mutex);
    result = sinew::worker::evaluate_one(config, genome, champion, seed, options);
  }

  py::dict out;
  out["fitness"] = result.fitness();
  out["outcome"] = sinew::v1::Outcome_Name(result.outcome());
  py::dict metrics;
  for (const auto& m : result.metrics())
    metrics[py::str(m.name())] = m.value();
  out["metrics"] = metrics;
  out["error"] = result.has_error() ? py::object(py::str(result.error())) : py::object(py::none());
  out["seed"] = sinew::worker::evaluation_seed_of(champion, seed);
  out["trials"] = sinew::worker::replays_all_trials(config, champion, seed) ? config.trials() : 1;
  if (trace) {
    py::list columns;
    for (const auto& c : sinew::worker::trace_columns(steps)) {
      py::array_t<double> values(static_cast<py::ssize_t>(c.values.size()));
      std::copy(c.values.begin(), c.values.end(), values.mutable_data());
      columns.append(py::make_tuple(c.name, c.integer, values));
    }
    out["trace"] = columns;
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_sinew, m) {
  m.doc() = "Sinew's C++ core: config loading and one evaluation (docs/python.md)";
  static py::exception<sinew::Error> error(m, "Error", PyExc_Exception);
  static py::exception<sinew::ConfigError> config_error(m, "ConfigError", error.ptr());
  // Translators are tried last registered first: the subclass before its base.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const sinew::ConfigError& e) {
      config_error(e.what());
    } catch (const sinew::Error& e) {
      error(e.what());
    }
  });

  m.def(
      "load_config",
      [](const std::string& source, bool is_file, const std::string& where,
         const std::vector<std::string>& overrides) {
        return sinew::message_to_yaml(load(source, is_file, where, overrides));
      },
      py::arg("source"), py::arg("is_file"), py::arg("where"), py::arg("overrides"),
      "The resolved config (every default filled in) as YAML text, as `sinew config` prints it");
  m.def("evaluate", &evaluate, py::arg("source"), py::arg("is_file"), py::arg("where"),
        py::arg("overrides"), py::arg("champion_json"), py::arg("genome_json"),
        py::arg("genome_where"), py::arg("seed"), py::arg("trace"), py::arg("physics_only"),
        py::arg("solve_test"),
        "One evaluation through the worker's path (sinew::worker::evaluate_one)");
  m.def(
      "describe_robot",
      [](const std::string& source, bool is_file, const std::string& where,
         const std::vector<std::string>& overrides) {
        const auto config = load(source, is_file, where, overrides);
        return sinew::message_to_yaml(sinew::compile_scenario(config.scenario()).robot());
      },
      py::arg("source"), py::arg("is_file"), py::arg("where"), py::arg("overrides"),
      "The config's robot as the master sends it to the workers (compile_scenario), in YAML");
  m.def(
      "robot_from_urdf",
      [](const std::string& file, bool on_ground, bool self_collision) {
#if SINEW_HAS_URDF
        return sinew::message_to_yaml(sinew::robot_from_urdf(file, {on_ground, self_collision}));
#else
        (void)on_ground;
        (void)self_collision;
        throw sinew::Error(
            "robot_from_urdf: this build has no URDF support (liburdfdom-dev: "
            "scripts/setup.sh, then configure again); cannot read " +
            file);
#endif
      },
      py::arg("file"), py::arg("on_ground"), py::arg("self_collision"),
      "A URDF file's robot as a v1.RobotDescription, in YAML (docs/urdf.md)");
  m.def(
      "build", [] { return sinew::describe_fingerprint(sinew::worker::physics_fingerprint()); },
      "This build's fingerprint (Sinew's version, ODE's, the compiler, the flags)");
}
