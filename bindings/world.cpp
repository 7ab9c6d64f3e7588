// World, sensors, arenas, teachers, rendering. Thin: conversions between numpy/Python values and
// the C++ types; every rule lives in the library.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <variant>

#include "bindings.hpp"
#include "rapidadapt/world/arena.hpp"
#include "rapidadapt/world/discretizer.hpp"
#include "rapidadapt/world/range_sensors.hpp"
#include "rapidadapt/world/render.hpp"
#include "rapidadapt/loop/teacher.hpp"
#include "rapidadapt/world/world.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace rapidadapt::bindings {
namespace {

using Array = py::array_t<double>;

Array segments_array(const std::vector<Segment>& s) {
  Array out({py::ssize_t(s.size()), py::ssize_t(4)});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < s.size(); ++i) a(i, 0) = s[i].a.x, a(i, 1) = s[i].a.y, a(i, 2) = s[i].b.x, a(i, 3) = s[i].b.y;
  return out;
}

Array points_array(const std::vector<Point>& p) {
  Array out({py::ssize_t(p.size()), py::ssize_t(2)});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.size(); ++i) a(i, 0) = p[i].x, a(i, 1) = p[i].y;
  return out;
}

Array poses_array(const std::vector<Pose>& p) {
  Array out({py::ssize_t(p.size()), py::ssize_t(3)});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.size(); ++i) a(i, 0) = p[i].x, a(i, 1) = p[i].y, a(i, 2) = p[i].theta;
  return out;
}

py::tuple pose_tuple(const Pose& p) { return py::make_tuple(p.x, p.y, p.theta); }

// The installed package's arenas/ folder (rapidadapt.arenas.directory()), searched first.
std::vector<std::string> package_arena_dirs() {
  try {
    return {py::str(py::module_::import("rapidadapt.arenas").attr("directory")()).cast<std::string>()};
  } catch (py::error_already_set&) {
    return {};
  }
}

Arena arena_from(const py::object& spec) {
  if (py::isinstance<Arena>(spec)) return spec.cast<Arena>();
  if (py::isinstance<py::str>(spec)) return find_arena(spec.cast<std::string>(), package_arena_dirs());
  if (py::hasattr(spec, "__fspath__")) return load_arena(py::str(spec.attr("__fspath__")()).cast<std::string>());
  throw py::type_error("World: arena must be a built-in name (str), a path to a .json file or an Arena, got " +
                       std::string(py::str(py::type::of(spec).attr("__name__"))));
}

int behavior_of(const py::handle& h) {
  if (py::isinstance<py::str>(h)) return behavior_from_name(h.cast<std::string>());
  return h.cast<int>();
}

Policy policy_of(const py::handle& h) {
  if (py::isinstance<py::str>(h)) return policy_from_name(h.cast<std::string>());
  return h.cast<Policy>();
}

// Lets Python subclasses of Teacher implement decide(t, world).
class PyTeacher : public Teacher {
 public:
  explicit PyTeacher(std::uint64_t seed) : Teacher(seed) {}
  std::optional<int> decide(double t, const World& world) override {
    py::gil_scoped_acquire gil;
    py::function f = py::get_override(static_cast<const Teacher*>(this), "decide");
    if (!f) throw std::runtime_error("Teacher subclass must define decide(self, t, world)");
    py::object r = f(t, py::cast(&world, py::return_value_policy::reference));
    if (r.is_none()) return std::nullopt;
    return r.cast<int>();
  }
  bool episode_over(double t, const World& world) override {
    py::gil_scoped_acquire gil;
    py::function f = py::get_override(static_cast<const Teacher*>(this), "episode_over");
    if (!f) return false;
    return f(t, py::cast(&world, py::return_value_policy::reference)).cast<bool>();
  }
  using Teacher::decide;
};

// Calls a Python function f(t, world) -> int | None.
FunctionTeacher::Function python_function(py::function f) {
  return [f = std::move(f)](double t, const World& world) -> std::optional<int> {
    py::gil_scoped_acquire gil;
    py::object r = f(t, py::cast(&world, py::return_value_policy::reference));
    if (r.is_none()) return std::nullopt;
    return r.cast<int>();
  };
}

const char* kind_name(RegionKind k) {
  return k == RegionKind::junction ? "junction" : k == RegionKind::turn ? "turn" : "goal";
}

void bind_arena(py::module_& m) {
  py::register_exception<ArenaFileError>(m, "ArenaFileError", PyExc_OSError);

  py::class_<Region>(m, "Region", "A route annotation of an arena: a junction, a forced turn or a goal.")
      .def_readonly("name", &Region::name)
      .def_property_readonly("kind", [](const Region& r) { return kind_name(r.kind); })
      .def_property_readonly("box", [](const Region& r) { return py::make_tuple(r.xmin, r.ymin, r.xmax, r.ymax); })
      .def_property_readonly("center", [](const Region& r) { return py::make_tuple(r.center.x, r.center.y); })
      .def_property_readonly("turn", [](const Region& r) -> py::object {
        if (r.turn == 0) return py::none();
        return py::str(r.turn > 0 ? "left" : "right");
      })
      .def("contains", [](const Region& r, double x, double y) { return r.contains({x, y}); }, "x"_a, "y"_a)
      .def("__repr__", [](const Region& r) { return "Region('" + r.name + "', " + kind_name(r.kind) + ")"; });

  py::class_<Arena>(m, "Arena", "Walls, obstacles, wanderers, start pose and route regions of one experiment.")
      .def_static("load", &load_arena, "path"_a, "Reads an arena JSON file.")
      .def_static("parse", &parse_arena, "text"_a, "source"_a = "<string>", "Parses arena JSON text.")
      .def_static("find", [](const std::string& spec) { return find_arena(spec, package_arena_dirs()); }, "name_or_path"_a,
                  "A built-in arena by name, or a .json file by path.")
      .def_readonly("name", &Arena::name)
      .def_readonly("source", &Arena::source)
      .def_property_readonly("bounds", [](const Arena& a) { return py::make_tuple(a.xmin, a.ymin, a.xmax, a.ymax); })
      .def_property_readonly("start", [](const Arena& a) { return pose_tuple(a.start); })
      .def_property_readonly("walls", [](const Arena& a) { return segments_array(a.walls); })
      .def_property_readonly("obstacles", [](const Arena& a) {
        py::list out;
        for (const auto& o : a.obstacles) out.append(points_array(o.outline));
        return out;
      })
      .def_property_readonly("wanderers", [](const Arena& a) {
        py::list out;
        for (const auto& w : a.wanderers)
          out.append(py::dict("position"_a = py::make_tuple(w.position.x, w.position.y), "heading"_a = w.heading,
                              "speed"_a = w.speed, "radius"_a = w.radius, "seed"_a = w.seed,
                              "turn_interval"_a = w.turn_interval, "turn_jitter"_a = w.turn_jitter));
        return out;
      })
      .def_readonly("regions", &Arena::regions)
      .def("static_segments", [](const Arena& a) { return segments_array(a.static_segments()); })
      .def("__repr__", [](const Arena& a) { return "Arena('" + a.name + "')"; });

  m.def("arena_names", &builtin_arena_names, "Names of the built-in arenas.");
  m.def("arena_search_path", [] { return arena_search_path(package_arena_dirs()); },
        "Directories searched for built-in arenas, first first.");
}

void bind_sensors(py::module_& m) {
  py::class_<Discretizer>(m, "Discretizer", "Ranges to sensor states by thresholds (state 0 = below the first).")
      .def(py::init<std::vector<double>>(), "thresholds"_a = std::vector<double>{1.0})
      .def(py::init<std::vector<std::vector<double>>>(), "per_sensor"_a)
      .def("state", &Discretizer::state, "sensor"_a, "range"_a)
      .def("states", [](const Discretizer& d, const std::vector<double>& r) {
        const auto s = d.states(r);
        return py::array_t<std::int64_t>(py::ssize_t(s.size()), std::vector<std::int64_t>(s.begin(), s.end()).data());
      }, "ranges"_a)
      .def("cardinality", &Discretizer::cardinality, "sensor"_a = 0)
      .def("cardinalities", &Discretizer::cardinalities, "n_sensors"_a = 8)
      .def("thresholds", &Discretizer::thresholds, "sensor"_a = 0)
      .def_property_readonly("shared", &Discretizer::shared)
      .def("__repr__", [](const Discretizer& d) { return "Discretizer(" + py::repr(py::cast(d.thresholds(0))).cast<std::string>() + (d.shared() ? ")" : ", ...)"); });

  py::class_<SensorLayout>(m, "SensorLayout", "Range sensor mounts (robot frame: x forward, y left), range, noise.")
      .def(py::init([](std::optional<std::vector<double>> angles, std::optional<std::vector<std::pair<double, double>>> positions,
                       double max_range, double noise_std, double dropout) {
             SensorLayout l;
             if (angles) {
               l.mounts.clear();
               for (std::size_t i = 0; i < angles->size(); ++i) {
                 const auto xy = positions && i < positions->size() ? (*positions)[i] : std::pair<double, double>{0.0, 0.0};
                 l.mounts.push_back({xy.first, xy.second, (*angles)[i]});
               }
               if (positions && positions->size() != angles->size())
                 throw std::invalid_argument("SensorLayout: got " + std::to_string(positions->size()) + " positions for " +
                                             std::to_string(angles->size()) + " angles; give one (x, y) per angle");
             } else if (positions) {
               throw std::invalid_argument("SensorLayout: positions need angles_deg");
             }
             l.max_range = max_range, l.noise_std = noise_std, l.dropout = dropout;
             l.validate();
             return l;
           }),
           "angles_deg"_a = py::none(), "positions"_a = py::none(), "max_range"_a = 5.0, "noise_std"_a = 0.0,
           "dropout"_a = 0.0)
      .def_property_readonly("angles_deg", [](const SensorLayout& l) {
        std::vector<double> a;
        for (const auto& s : l.mounts) a.push_back(s.angle_deg);
        return a;
      })
      .def_property_readonly("positions", [](const SensorLayout& l) {
        std::vector<std::pair<double, double>> p;
        for (const auto& s : l.mounts) p.push_back({s.x, s.y});
        return p;
      })
      .def_readwrite("max_range", &SensorLayout::max_range)
      .def_readwrite("noise_std", &SensorLayout::noise_std)
      .def_readwrite("dropout", &SensorLayout::dropout);
}

void bind_config(py::module_& m) {
  py::class_<WorldConfig>(m, "WorldConfig", "Robot, physics and sensor settings of a World (rates in deg/s).")
      .def(py::init([](double speed, double turn_rate_deg, double turn_speed, double length, double width, double substep,
                       int velocity_iterations, int position_iterations, std::size_t trail_capacity,
                       std::optional<SensorLayout> sensors, std::optional<Discretizer> discretizer) {
             WorldConfig c;
             c.speed = speed, c.turn_rate_deg = turn_rate_deg, c.turn_speed = turn_speed, c.length = length, c.width = width;
             c.substep = substep, c.velocity_iterations = velocity_iterations, c.position_iterations = position_iterations;
             c.trail_capacity = trail_capacity;
             if (sensors) c.sensors = *sensors;
             if (discretizer) c.discretizer = *discretizer;
             c.validate();
             return c;
           }),
           "speed"_a = 0.09, "turn_rate_deg"_a = 15.0, "turn_speed"_a = 0.0, "length"_a = 0.47, "width"_a = 0.38,
           "substep"_a = 1.0 / 60.0, "velocity_iterations"_a = 8, "position_iterations"_a = 3, "trail_capacity"_a = 4096,
           "sensors"_a = py::none(), "discretizer"_a = py::none())
      .def_readwrite("speed", &WorldConfig::speed)
      .def_readwrite("turn_rate_deg", &WorldConfig::turn_rate_deg)
      .def_readwrite("turn_speed", &WorldConfig::turn_speed)
      .def_readwrite("length", &WorldConfig::length)
      .def_readwrite("width", &WorldConfig::width)
      .def_readwrite("substep", &WorldConfig::substep)
      .def_readwrite("velocity_iterations", &WorldConfig::velocity_iterations)
      .def_readwrite("position_iterations", &WorldConfig::position_iterations)
      .def_readwrite("trail_capacity", &WorldConfig::trail_capacity)
      .def_readwrite("sensors", &WorldConfig::sensors)
      .def_readwrite("discretizer", &WorldConfig::discretizer);
}

void bind_world_class(py::module_& m) {
  py::class_<World> w(m, "World", "A top-down Box2D world with one differential-drive robot and range sensors.");
  w.attr("FORWARD") = World::kForward;
  w.attr("LEFT") = World::kLeft;
  w.attr("RIGHT") = World::kRight;
  w.def(py::init([](const py::object& arena, std::uint64_t seed, std::optional<WorldConfig> config) {
          return World(arena_from(arena), config.value_or(WorldConfig{}), seed);
        }),
        "arena"_a, "seed"_a = 0, "config"_a = py::none())
      .def("reset", [](World& self, std::optional<std::uint64_t> seed) { self.reset(seed.value_or(self.seed())); },
           "seed"_a = py::none(), "Rebuilds the world (robot at start, time 0); same seed when none is given.")
      .def("restart", &World::restart, "Episode reset: only the robot goes back to the start pose.")
      .def("place", [](World& self, double x, double y, double theta) { self.place({x, y, theta}); }, "x"_a, "y"_a,
           "theta"_a, "Puts the robot at (x, y, theta [rad]), at rest.")
      .def("add_behavior", [](World& self, double v, double turn_rate_deg) { return self.add_behavior(v, deg_to_rad(turn_rate_deg)); },
           "v"_a, "turn_rate_deg"_a, "Adds a behavior (v m/s, turn rate deg/s); returns its index.")
      .def_property_readonly("behavior_count", &World::behavior_count)
      .def("behaviors", [](const World& self) {
        Array out({py::ssize_t(self.behavior_count()), py::ssize_t(2)});
        auto a = out.mutable_unchecked<2>();
        for (int i = 0; i < self.behavior_count(); ++i) a(i, 0) = self.behavior(i).v, a(i, 1) = rad_to_deg(self.behavior(i).omega);
        return out;
      }, "(n, 2) array: each behavior's v [m/s] and turn rate [deg/s].")
      .def("apply", &World::apply, "behavior"_a, "Commands behavior 0 forward, 1 left, 2 right, or an added one.")
      .def("apply", [](World& self, double b) {
             throw std::invalid_argument("World.apply: behavior must be an integer index 0.." +
                                         std::to_string(self.behavior_count() - 1) + ", got " + std::to_string(b));
           }, "behavior"_a)
      .def("drive", [](World& self, double v, double turn_rate_deg) { self.drive(v, deg_to_rad(turn_rate_deg)); }, "v"_a,
           "turn_rate_deg"_a, "Commands a raw velocity (v m/s, turn rate deg/s).")
      .def_property_readonly("current_behavior", &World::current_behavior)
      .def("advance", &World::advance, "dt"_a, "Runs dt seconds of physics in equal sub-steps, then senses.")
      .def("sense", &World::sense)
      .def("ranges", [](const World& self) { return Array(py::ssize_t(self.ranges().size()), self.ranges().data()); })
      .def("states", [](const World& self) {
        const auto& s = self.states();
        return py::array_t<std::int64_t>(py::ssize_t(s.size()), std::vector<std::int64_t>(s.begin(), s.end()).data());
      })
      .def("pose", [](const World& self) { return pose_tuple(self.pose()); }, "(x, y, theta [rad]).")
      .def_property_readonly("time", &World::time)
      .def_property_readonly("collisions", &World::collisions)
      .def_property_readonly("in_contact", &World::in_contact)
      .def_property_readonly("seed", &World::seed)
      .def_property_readonly("sensor_count", &World::sensor_count)
      .def("geometry", [](const World& self) { return segments_array(self.geometry()); },
           "(n, 4) segments x1, y1, x2, y2: walls, obstacles, then wanderers where they are now.")
      .def("rays", [](const World& self) {
        const auto rays = self.rays();
        Array out({py::ssize_t(rays.size()), py::ssize_t(4)});
        auto a = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < rays.size(); ++i)
          a(i, 0) = rays[i].origin.x, a(i, 1) = rays[i].origin.y, a(i, 2) = rays[i].direction.x, a(i, 3) = rays[i].direction.y;
        return out;
      }, "(n, 4): each ray's origin x, y and unit direction dx, dy in world coordinates.")
      .def("wanderers", [](const World& self) { return poses_array(self.wanderers()); }, "(k, 3) x, y, heading.")
      .def("footprint", [](const World& self) { return points_array(self.footprint()); })
      .def("trail", [](const World& self) { return points_array(self.trail()); })
      .def_property_readonly("arena", &World::arena)
      .def_property_readonly("config", [](const World& self) { return self.config(); }, "A copy of the configuration.")
      .def_property_readonly("discretizer", &World::discretizer)
      .def("render", [](const World& self, double scale, int margin, bool rays, bool trail, bool regions) {
             const Image img = render(self, RenderOptions{scale, margin, rays, trail, regions});
             py::array_t<std::uint8_t> out({py::ssize_t(img.height), py::ssize_t(img.width), py::ssize_t(3)});
             std::copy(img.rgb.begin(), img.rgb.end(), out.mutable_data());
             return out;
           },
           "scale"_a = 60.0, "margin"_a = 8, "rays"_a = true, "trail"_a = true, "regions"_a = true,
           "RGB image (H, W, 3) uint8 of arena, robot, rays and trail.");
}

void bind_teachers(py::module_& m) {
  py::enum_<Policy>(m, "Policy").value("avoid", Policy::avoid).value("approach", Policy::approach);

  py::class_<Teacher, PyTeacher>(m, "Teacher", "The simulated user at the joystick; subclass and define decide(t, world).")
      .def(py::init<std::uint64_t>(), "seed"_a = 0)
      .def("command", &Teacher::command, "t"_a, "world"_a, "The demonstrated behavior now, or None when not teaching.")
      .def("episode_over", &Teacher::episode_over, "t"_a, "world"_a)
      .def("set_duty", &Teacher::set_duty, "period"_a, "on"_a)
      .def("set_error_rate", &Teacher::set_error_rate, "p"_a)
      .def("reseed", &Teacher::reseed, "seed"_a)
      .def("teaching", &Teacher::teaching, "t"_a)
      .def_property_readonly("error_rate", &Teacher::error_rate)
      .def_property_readonly("duty_period", &Teacher::duty_period)
      .def_property_readonly("duty_on", &Teacher::duty_on)
      .def_property_readonly("steps", &Teacher::steps)
      .def_property_readonly("last_decision", &Teacher::last_decision,
                             "What the policy wanted at the last command(), teaching or not (-1: none).")
      .def_property_readonly("last_alternative", &Teacher::last_alternative,
                             "What the previous policy would have wanted then (-1: none).")
      .def_property_readonly("last_demonstration", &Teacher::last_demonstration,
                             "The datum the last command() gave the learner, or None.");

  py::class_<PreferenceTeacher, Teacher>(m, "PreferenceTeacher", "Drives the route; takes its preferred turn at junctions.")
      .def(py::init([](const py::list& schedule, double episode_timeout, std::uint64_t seed, const std::string& teaches) {
             PreferenceTeacher::Schedule s;
             for (const auto& item : schedule) {
               const auto pair = item.cast<py::tuple>();
               if (pair.size() != 2) throw std::invalid_argument("PreferenceTeacher: schedule entries are (time, behavior) pairs");
               s.emplace_back(pair[0].cast<double>(), behavior_of(pair[1]));
             }
             return PreferenceTeacher(std::move(s), episode_timeout, seed, parse_preference_teaching(teaches));
           }),
           "schedule"_a = py::list(py::make_tuple(py::make_tuple(0.0, "right"))), "episode_timeout"_a = 600.0, "seed"_a = 0,
           "teaches"_a = "route")
      .def_property_readonly("teaches", [](const PreferenceTeacher& t) { return std::string(to_string(t.teaches())); })
      .def("preference", &PreferenceTeacher::preference, "t"_a)
      .def_property_readonly("trials", &PreferenceTeacher::trials)
      .def_property_readonly("failures", &PreferenceTeacher::failures)
      .def_property_readonly("last_turn", &PreferenceTeacher::last_turn)
      .def_property_readonly("schedule", &PreferenceTeacher::schedule)
      .def_readwrite("heading_tolerance_deg", &PreferenceTeacher::heading_tolerance_deg);

  py::class_<PolicyTeacher, Teacher>(m, "PolicyTeacher", "avoid / approach over the range sensors, on a schedule of steps.")
      .def(py::init([](const py::list& schedule, double near, double front_cone_deg, std::uint64_t seed) {
             PolicyTeacher::Schedule s;
             for (const auto& item : schedule) {
               const auto pair = item.cast<py::tuple>();
               if (pair.size() != 2) throw std::invalid_argument("PolicyTeacher: schedule entries are (step, policy) pairs");
               s.emplace_back(pair[0].cast<std::int64_t>(), policy_of(pair[1]));
             }
             return PolicyTeacher(std::move(s), near, front_cone_deg, seed);
           }),
           "schedule"_a = py::list(py::make_tuple(py::make_tuple(0, "avoid"), py::make_tuple(200, "approach"))),
           "near"_a = 1.0, "front_cone_deg"_a = 20.0, "seed"_a = 0)
      .def("policy", [](const PolicyTeacher& t, std::int64_t step) { return policy_name(t.policy(step)); }, "step"_a)
      .def_static("act", [](const py::object& policy, const World& w, double near, double cone) {
                    return PolicyTeacher::act(policy_of(policy), w, near, cone);
                  }, "policy"_a, "world"_a, "near"_a = 1.0, "front_cone_deg"_a = 20.0)
      .def_property_readonly("near", &PolicyTeacher::near)
      .def_property("policies", [](const PolicyTeacher& t) { return std::string(policy_set_name(t.policies())); },
                    [](PolicyTeacher& t, const std::string& name) { t.set_policies(policy_set_from_name(name)); },
                    "'near' (the thesis' pair over ranges below near) or 'levels' (design.md §6.3: over >= 3 levels of the "
                    "8 thesis sensors).")
      .def_static("act_levels", [](const py::object& policy, const py::handle& states) {
                    const std::vector<int> s = states.cast<std::vector<int>>();
                    if (s.size() != 8) throw py::value_error("act_levels needs the 8 sensor states of the thesis' sensors");
                    return PolicyTeacher::act_levels(policy_of(policy), s.data());
                  }, "policy"_a, "states"_a,
                  "The 'levels' policy's behavior for a discretized state (0 near, 1 mid, 2+ far), sensors +90 .. -90 deg.");

  py::class_<FunctionTeacher, Teacher>(m, "FunctionTeacher", "A Python function f(t, world) -> int | None as teacher.")
      .def(py::init([](py::function f, std::uint64_t seed) { return FunctionTeacher(python_function(std::move(f)), seed); }),
           "function"_a, "seed"_a = 0);

  m.def("behavior_from_name", &behavior_from_name, "name"_a);
}

}  // namespace

void bind_world(py::module_& m) {
  bind_arena(m);
  bind_sensors(m);
  bind_config(m);
  bind_world_class(m);
  bind_teachers(m);
}

}  // namespace rapidadapt::bindings
