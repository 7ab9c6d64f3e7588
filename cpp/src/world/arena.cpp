#include "rapidadapt/world/arena.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

namespace rapidadapt {
namespace {

using nlohmann::json;

// Reads fields of one file and says exactly where and what when something is wrong.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& expected) const {
    throw std::invalid_argument("arena file '" + source_ + "': field '" + field + "': expected " +
                                expected);
  }

  double number(const json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "a number, got " + describe(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "a finite number");
    return v;
  }

  double positive(const json& j, const std::string& field) const {
    const double v = number(j, field);
    if (!(v > 0)) fail(field, "a positive number, got " + std::to_string(v));
    return v;
  }

  double non_negative(const json& j, const std::string& field) const {
    const double v = number(j, field);
    if (v < 0) fail(field, "a number >= 0, got " + std::to_string(v));
    return v;
  }

  std::vector<double> numbers(const json& j, const std::string& field, std::size_t n,
                              const std::string& what) const {
    if (!j.is_array() || j.size() != n) fail(field, "an array of " + std::to_string(n) +
                                                        " numbers " + what + ", got " + describe(j));
    std::vector<double> out;
    for (std::size_t i = 0; i < n; ++i) out.push_back(number(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

  Point point(const json& j, const std::string& field) const {
    const auto v = numbers(j, field, 2, "[x, y]");
    return {v[0], v[1]};
  }

  std::vector<Point> points(const json& j, const std::string& field, std::size_t min_count) const {
    if (!j.is_array() || j.size() < min_count)
      fail(field, "an array of at least " + std::to_string(min_count) + " points [[x, y], ...], got " +
                      describe(j));
    std::vector<Point> out;
    for (std::size_t i = 0; i < j.size(); ++i) out.push_back(point(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

  const json& member(const json& obj, const char* key, const std::string& field) const {
    if (!obj.contains(key)) fail(field + "." + key, "a value (the field is required)");
    return obj.at(key);
  }

  // An object whose keys are all among `allowed` (so a misspelt key is an error, not ignored).
  void object(const json& j, const std::string& field, std::initializer_list<const char*> allowed) const {
    if (!j.is_object()) fail(field, "an object {...}, got " + describe(j));
    for (const auto& item : j.items()) {
      bool known = false;
      std::string list;
      for (const char* k : allowed) known |= item.key() == k, list += (list.empty() ? "" : ", ") + std::string(k);
      if (!known)
        throw std::invalid_argument("arena file '" + source_ + "': unknown field '" + (field.empty() ? "" : field + ".") +
                                    item.key() + "'; allowed here: " + list);
    }
  }

  const json* array_field(const json& root, const char* key) const {
    if (!root.contains(key)) return nullptr;
    const json& j = root.at(key);
    if (!j.is_array()) fail(key, "an array [...], got " + describe(j));
    return &j;
  }

  static std::string describe(const json& j) {
    std::string text = j.dump();
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    return std::string(j.type_name()) + " " + text;
  }

 private:
  std::string source_;
};

void add_outline(std::vector<Segment>& out, const std::vector<Point>& pts, bool closed) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) out.push_back({pts[i], pts[i + 1]});
  if (closed) out.push_back({pts.back(), pts.front()});
}

void read_walls(const Reader& r, const json& root, Arena& a) {
  const json* walls = r.array_field(root, "walls");
  if (!walls) return;
  for (std::size_t i = 0; i < walls->size(); ++i) {
    const std::string field = "walls[" + std::to_string(i) + "]";
    const json& w = (*walls)[i];
    r.object(w, field, {"segment", "polygon", "polyline"});
    if (w.contains("segment")) {
      const auto v = r.numbers(w["segment"], field + ".segment", 4, "[x1, y1, x2, y2]");
      a.walls.push_back({{v[0], v[1]}, {v[2], v[3]}});
    } else if (w.contains("polygon")) {
      add_outline(a.walls, r.points(w["polygon"], field + ".polygon", 3), true);
    } else if (w.contains("polyline")) {
      add_outline(a.walls, r.points(w["polyline"], field + ".polyline", 2), false);
    } else {
      r.fail(field, "an object with one of \"segment\", \"polygon\" or \"polyline\"");
    }
  }
}

void read_obstacles(const Reader& r, const json& root, Arena& a) {
  const json* obstacles = r.array_field(root, "obstacles");
  if (!obstacles) return;
  for (std::size_t i = 0; i < obstacles->size(); ++i) {
    const std::string field = "obstacles[" + std::to_string(i) + "]";
    const json& o = (*obstacles)[i];
    r.object(o, field, {"polygon", "box", "angle_deg"});
    Obstacle ob;
    if (o.contains("polygon")) {
      ob.outline = r.points(o["polygon"], field + ".polygon", 3);
    } else if (o.contains("box")) {
      const auto v = r.numbers(o["box"], field + ".box", 4, "[cx, cy, width, height]");
      if (!(v[2] > 0 && v[3] > 0)) r.fail(field + ".box", "a positive width and height");
      const double angle = o.contains("angle_deg") ? deg_to_rad(r.number(o["angle_deg"], field + ".angle_deg")) : 0.0;
      const double c = std::cos(angle), s = std::sin(angle);
      const double hx = v[2] / 2, hy = v[3] / 2;
      for (auto [dx, dy] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}})
        ob.outline.push_back({v[0] + c * dx - s * dy, v[1] + s * dx + c * dy});
    } else {
      r.fail(field, "an object with \"polygon\" or \"box\"");
    }
    a.obstacles.push_back(std::move(ob));
  }
}

void read_wanderers(const Reader& r, const json& root, Arena& a) {
  const json* wanderers = r.array_field(root, "wanderers");
  if (!wanderers) return;
  for (std::size_t i = 0; i < wanderers->size(); ++i) {
    const std::string field = "wanderers[" + std::to_string(i) + "]";
    const json& w = (*wanderers)[i];
    r.object(w, field, {"position", "heading_deg", "speed", "radius", "seed", "turn_interval", "turn_jitter_deg"});
    WandererSpec s;
    s.position = r.point(r.member(w, "position", field), field + ".position");
    if (w.contains("heading_deg")) s.heading = deg_to_rad(r.number(w["heading_deg"], field + ".heading_deg"));
    if (w.contains("speed")) s.speed = r.non_negative(w["speed"], field + ".speed");
    if (w.contains("radius")) s.radius = r.positive(w["radius"], field + ".radius");
    if (w.contains("turn_interval")) s.turn_interval = r.non_negative(w["turn_interval"], field + ".turn_interval");
    if (w.contains("turn_jitter_deg"))
      s.turn_jitter = deg_to_rad(r.non_negative(w["turn_jitter_deg"], field + ".turn_jitter_deg"));
    s.seed = i;
    if (w.contains("seed")) {
      if (!w["seed"].is_number_integer() || w["seed"].get<long long>() < 0)
        r.fail(field + ".seed", "a non-negative integer, got " + Reader::describe(w["seed"]));
      s.seed = w["seed"].get<std::uint64_t>();
    }
    a.wanderers.push_back(s);
  }
}

void read_start(const Reader& r, const json& root, Arena& a) {
  if (!root.contains("start")) r.fail("start", "an object {\"x\": .., \"y\": .., \"heading_deg\": ..}");
  const json& s = root["start"];
  r.object(s, "start", {"x", "y", "heading_deg"});
  a.start.x = r.number(r.member(s, "x", "start"), "start.x");
  a.start.y = r.number(r.member(s, "y", "start"), "start.y");
  a.start.theta = s.contains("heading_deg") ? wrap_angle(deg_to_rad(r.number(s["heading_deg"], "start.heading_deg"))) : 0.0;
}

RegionKind region_kind(const Reader& r, const json& j, const std::string& field) {
  if (j == "junction") return RegionKind::junction;
  if (j == "turn") return RegionKind::turn;
  if (j == "goal") return RegionKind::goal;
  r.fail(field, "one of \"junction\", \"turn\", \"goal\", got " + Reader::describe(j));
}

void read_regions(const Reader& r, const json& root, Arena& a) {
  const json* regions = r.array_field(root, "regions");
  if (!regions) return;
  for (std::size_t i = 0; i < regions->size(); ++i) {
    const std::string field = "regions[" + std::to_string(i) + "]";
    const json& g = (*regions)[i];
    r.object(g, field, {"name", "kind", "box", "center", "turn"});
    Region reg;
    reg.name = g.contains("name") && g["name"].is_string() ? g["name"].get<std::string>() : "region" + std::to_string(i);
    reg.kind = region_kind(r, r.member(g, "kind", field), field + ".kind");
    const auto b = r.numbers(r.member(g, "box", field), field + ".box", 4, "[xmin, ymin, xmax, ymax]");
    if (!(b[2] > b[0] && b[3] > b[1])) r.fail(field + ".box", "xmin < xmax and ymin < ymax");
    reg.xmin = b[0], reg.ymin = b[1], reg.xmax = b[2], reg.ymax = b[3];
    reg.center = g.contains("center") ? r.point(g["center"], field + ".center")
                                      : Point{(b[0] + b[2]) / 2, (b[1] + b[3]) / 2};
    if (reg.kind == RegionKind::turn) {
      const json& t = r.member(g, "turn", field);
      if (t == "left") reg.turn = +1;
      else if (t == "right") reg.turn = -1;
      else r.fail(field + ".turn", "\"left\" or \"right\", got " + Reader::describe(t));
    }
    a.regions.push_back(std::move(reg));
  }
}

void set_bounds(const Reader& r, const json& root, Arena& a) {
  if (root.contains("bounds")) {
    const auto b = r.numbers(root["bounds"], "bounds", 4, "[xmin, ymin, xmax, ymax]");
    if (!(b[2] > b[0] && b[3] > b[1])) r.fail("bounds", "xmin < xmax and ymin < ymax");
    a.xmin = b[0], a.ymin = b[1], a.xmax = b[2], a.ymax = b[3];
    return;
  }
  const double inf = std::numeric_limits<double>::infinity();
  double x0 = inf, y0 = inf, x1 = -inf, y1 = -inf;
  auto grow = [&](Point p) { x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y); };
  for (const auto& s : a.static_segments()) grow(s.a), grow(s.b);
  for (const auto& w : a.wanderers) grow(w.position);
  grow({a.start.x, a.start.y});
  const double pad = 0.25;
  a.xmin = x0 - pad, a.ymin = y0 - pad, a.xmax = x1 + pad, a.ymax = y1 + pad;
}

std::string stem(const std::string& path) {
  const auto slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = base.rfind(".json");
  return dot == std::string::npos ? base : base.substr(0, dot);
}

bool looks_like_path(const std::string& s) {
  return s.find('/') != std::string::npos || (s.size() > 5 && s.compare(s.size() - 5, 5, ".json") == 0);
}

bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

}  // namespace

std::vector<Segment> Arena::static_segments() const {
  std::vector<Segment> out = walls;
  for (const auto& o : obstacles) add_outline(out, o.outline, true);
  return out;
}

Arena parse_arena(const std::string& json_text, const std::string& source) {
  const Reader r(source);
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument("arena file '" + source + "': not valid JSON: " + e.what());
  }
  if (!root.is_object()) r.fail("(top level)", "an object {\"walls\": [...], \"start\": {...}, ...}");
  r.object(root, "", {"name", "description", "bounds", "walls", "obstacles", "wanderers", "start", "regions"});
  Arena a;
  a.source = source;
  a.name = root.contains("name") && root["name"].is_string() ? root["name"].get<std::string>() : stem(source);
  read_walls(r, root, a);
  read_obstacles(r, root, a);
  read_wanderers(r, root, a);
  read_start(r, root, a);
  read_regions(r, root, a);
  if (a.walls.empty() && a.obstacles.empty()) r.fail("walls", "at least one wall or obstacle");
  set_bounds(r, root, a);
  return a;
}

Arena load_arena(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ArenaFileError("cannot open arena file '" + path + "' (no such file or not readable)");
  std::stringstream text;
  text << in.rdbuf();
  return parse_arena(text.str(), path);
}

const std::vector<std::string>& builtin_arena_names() {
  static const std::vector<std::string> names{"t_junction", "corridor", "peoplebot_corridor",
                                              "static_obstacle", "dynamic_obstacles", "static_obstacle_6m"};
  return names;
}

std::vector<std::string> arena_search_path(const std::vector<std::string>& extra_dirs) {
  std::vector<std::string> dirs = extra_dirs;
  if (const char* env = std::getenv("RAPIDADAPT_ARENA_PATH")) {
    std::stringstream list(env);
    for (std::string dir; std::getline(list, dir, ':');)
      if (!dir.empty()) dirs.push_back(dir);
  }
#ifdef RAPIDADAPT_SOURCE_DIR
  dirs.push_back(std::string(RAPIDADAPT_SOURCE_DIR) + "/arenas");
#endif
  return dirs;
}

Arena find_arena(const std::string& name_or_path, const std::vector<std::string>& extra_dirs) {
  if (looks_like_path(name_or_path)) return load_arena(name_or_path);
  const auto& names = builtin_arena_names();
  if (std::find(names.begin(), names.end(), name_or_path) == names.end()) {
    std::string allowed;
    for (const auto& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown arena '" + name_or_path + "': built-in arenas are " + allowed +
                                "; or give the path of a .json arena file");
  }
  const auto dirs = arena_search_path(extra_dirs);
  for (const auto& dir : dirs) {
    const std::string path = dir + "/" + name_or_path + ".json";
    if (file_exists(path)) return load_arena(path);
  }
  std::string searched;
  for (const auto& d : dirs) searched += (searched.empty() ? "" : ", ") + d;
  throw ArenaFileError("built-in arena '" + name_or_path + ".json' not found; searched: " + searched +
                       " (set RAPIDADAPT_ARENA_PATH to the arenas/ folder)");
}

}  // namespace rapidadapt
