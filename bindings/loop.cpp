// Python bindings of the control loop. The loop keeps its world, learner and teacher alive.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "rapidadapt/loop/control_loop.hpp"
#include "rapidadapt/loop/run.hpp"

namespace py = pybind11;

namespace rapidadapt::bindings {
namespace {

LearnerRef learner_ref(const py::object& learner) {
  if (py::isinstance<PolicyLearner>(learner)) return learner.cast<PolicyLearner*>();
  if (py::isinstance<PreferenceLearner>(learner)) return learner.cast<PreferenceLearner*>();
  throw py::type_error("learner must be a PolicyLearner or a PreferenceLearner; got " +
                       py::str(py::type::of(learner)).cast<std::string>());
}

// The log's rows, oldest first, as one numpy array per field; `first` skips older rows.
py::dict log_arrays(const TickLog& log, std::size_t first = 0) {
  const std::size_t n = log.size() > first ? log.size() - first : 0;
  auto gather = [&](const auto& column) {
    using Column = std::decay_t<decltype(column)>;
    Eigen::Matrix<typename Column::Scalar, Eigen::Dynamic, Column::ColsAtCompileTime,
                  Column::ColsAtCompileTime == 1 ? Eigen::ColMajor : Eigen::RowMajor>
        out(static_cast<Eigen::Index>(n), column.cols());
    for (std::size_t k = 0; k < n; ++k) out.row(static_cast<Eigen::Index>(k)) = column.row(log.row(first + k));
    return out;
  };
  py::dict d;
  d["time"] = gather(log.time);
  d["pose"] = gather(log.pose);
  d["ranges"] = gather(log.ranges);
  d["states"] = gather(log.states);
  d["command"] = gather(log.command);
  d["demonstrated"] = gather(log.demonstrated);
  d["intended"] = gather(log.intended);
  d["alternative"] = gather(log.alternative);
  d["teaching"] = gather(log.teaching.matrix());
  d["prior_kept"] = gather(log.prior_kept.matrix());
  d["prior_change"] = gather(log.prior_change);
  d["kept"] = gather(log.kept);
  d["change"] = gather(log.change);
  d["prior"] = gather(log.prior);
  d["belief"] = gather(log.belief);
  d["predicted"] = gather(log.predicted);
  d["action"] = gather(log.action);
  d["collisions"] = gather(log.collisions);
  return d;
}

// A scenario by name or file, with the keyword overrides a Python caller gave (None: keep).
ScenarioSpec resolved_spec(const std::string& name_or_path, const py::object& seed, const py::object& duration_s,
                           const py::object& rate_hz) {
  ScenarioOverrides o;
  if (!seed.is_none()) o.seed = seed.cast<std::uint64_t>();
  if (!duration_s.is_none()) o.duration_s = duration_s.cast<double>();
  if (!rate_hz.is_none()) o.rate_hz = rate_hz.cast<double>();
  return find_scenario(name_or_path, o);
}

py::dict report_dict(const PacingReport& r) {
  py::dict d;
  d["ticks"] = r.ticks;
  d["overruns"] = r.overruns;
  d["skipped"] = r.skipped;
  d["p50_us"] = r.p50_us;
  d["p99_us"] = r.p99_us;
  d["max_us"] = r.max_us;
  return d;
}

}  // namespace

void bind_loop(py::module_& m) {
  py::class_<ControlLoop>(m, "ControlLoop",
                          "The fixed-rate loop: sense -> teach/learn -> infer -> act -> step (DESIGN 3).")
      .def(py::init([](World& world, const py::object& learner, Teacher& teacher, double rate_hz,
                       const std::string& pacing, const std::string& overrun, std::size_t log_capacity, double spin_us) {
             LoopConfig config{rate_hz, parse_pacing(pacing), parse_overrun(overrun), log_capacity, spin_us};
             return std::make_unique<ControlLoop>(world, learner_ref(learner), teacher, config);
           }),
           py::arg("world"), py::arg("learner"), py::arg("teacher"), py::arg("rate_hz") = 20.0, py::kw_only(),
           py::arg("pacing") = "virtual", py::arg("overrun") = "skip", py::arg("log_capacity") = 4096,
           py::arg("spin_us") = 200.0,
           py::keep_alive<1, 2>(), py::keep_alive<1, 3>(), py::keep_alive<1, 4>())
      .def("run_ticks",
           [](ControlLoop& loop, std::int64_t ticks) {
             if (ticks < 0) throw py::value_error("ticks = " + std::to_string(ticks) + " must be >= 0");
             loop.log().clear();
             loop.reserve_log(static_cast<std::size_t>(ticks));
             {
               py::gil_scoped_release release;  // C++ teachers never touch Python; Python teachers re-acquire
               loop.run(ticks);
             }
             py::dict d = log_arrays(loop.log());
             loop.log().clear();
             return d;
           },
           py::arg("ticks"), "Run `ticks` ticks; returns the log of those ticks, one numpy array per field.")
      .def("step",
           [](ControlLoop& loop) {
             loop.tick();
             py::dict d = log_arrays(loop.log(), loop.log().size() - 1);
             return d;
           },
           "One tick (for users driving their own loop); returns that tick's log row as arrays of length 1.")
      .def("drain", [](ControlLoop& loop) {
             py::dict d = log_arrays(loop.log());
             loop.log().clear();
             return d;
           }, "The ticks logged since the last drain (oldest first), and clears the log.")
      .def_property_readonly("ticks", &ControlLoop::ticks)
      .def_property_readonly("period", &ControlLoop::period)
      .def_property_readonly("rate_hz", [](const ControlLoop& l) { return l.config().rate_hz; })
      .def_property_readonly("pacing", [](const ControlLoop& l) { return to_string(l.config().pacing); })
      .def_property_readonly("dropped", [](const ControlLoop& l) { return l.log().dropped(); })
      .def_property_readonly("lateness", [](const ControlLoop& l) { return report_dict(l.pacing_report()); },
                             "Realtime pacing: ticks, overruns, skipped, p50_us, p99_us, max_us.")
      .def_property_readonly("world", &ControlLoop::world, py::return_value_policy::reference_internal)
      .def_property_readonly("teacher", &ControlLoop::teacher, py::return_value_policy::reference_internal);

  py::class_<Scenario>(m, "Scenario", "A built-in or JSON scenario with its world, learner, teacher and loop.")
      .def(py::init([](const std::string& name_or_path, py::object seed, py::object duration_s, py::object rate_hz) {
             return std::make_unique<Scenario>(resolved_spec(name_or_path, seed, duration_s, rate_hz));
           }),
           py::arg("name_or_path"), py::kw_only(), py::arg("seed") = py::none(), py::arg("duration_s") = py::none(),
           py::arg("rate_hz") = py::none())
      .def_property_readonly("loop", py::overload_cast<>(&Scenario::loop), py::return_value_policy::reference_internal)
      .def_property_readonly("world", py::overload_cast<>(&Scenario::world), py::return_value_policy::reference_internal)
      .def_property_readonly("teacher", &Scenario::teacher, py::return_value_policy::reference_internal)
      .def_property_readonly("learner",
                             [](py::object self) -> py::object {
                               auto& s = self.cast<Scenario&>();
                               return std::visit([&](auto& l) { return py::cast(&l, py::return_value_policy::reference_internal, self); },
                                                 s.learner());
                             })
      .def_property_readonly("name", [](const Scenario& s) { return s.spec().name; })
      .def_property_readonly("duration_s", [](const Scenario& s) { return s.spec().duration_s; })
      .def_property_readonly("rate_hz", [](const Scenario& s) { return s.spec().rate_hz; })
      .def("to_json", [](const Scenario& s) { return s.spec().to_json(); }, "The resolved scenario as JSON.")
      .def_static("from_json",
                  [](const std::string& text, const std::string& source) {
                    return std::make_unique<Scenario>(parse_scenario(text, source));
                  },
                  py::arg("text"), py::arg("source") = "<json>",
                  "A scenario from JSON text (the format of the scenario files; see to_json()).");
  m.def("scenario_names", &builtin_scenario_names, "Names of the built-in scenarios.");

  py::class_<Run>(m, "Run", "A scenario run as rapidadapt-run does it: CSV log, run checkpoints, resume, summary.")
      .def(py::init([](const std::string& name_or_path, py::object seed, py::object duration_s, py::object rate_hz) {
             return std::make_unique<Run>(resolved_spec(name_or_path, seed, duration_s, rate_hz));
           }),
           py::arg("name_or_path"), py::kw_only(), py::arg("seed") = py::none(), py::arg("duration_s") = py::none(),
           py::arg("rate_hz") = py::none())
      .def("resume", &Run::resume, py::arg("checkpoint"))
      .def("execute",
           [](Run& r, const std::string& log, const std::string& checkpoint, double every) {
             py::gil_scoped_release release;
             r.execute({log, checkpoint, every});
           },
           py::kw_only(), py::arg("log") = "", py::arg("checkpoint") = "", py::arg("checkpoint_every_s") = 0.0)
      .def("save_checkpoint", &Run::save_checkpoint, py::arg("path"))
      .def("summary", [](const Run& r) { return py::module_::import("json").attr("loads")(r.summary().to_json()); })
      .def_property_readonly("ticks_done", &Run::ticks_done)
      .def_property_readonly("scenario", &Run::scenario, py::return_value_policy::reference_internal);
}

}  // namespace rapidadapt::bindings
