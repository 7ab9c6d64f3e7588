#include "rapidadapt/world/world.hpp"

#include <box2d/box2d.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <tuple>

#include "rapidadapt/common/rng.hpp"
#include "rapidadapt/world/limits.hpp"

namespace rapidadapt {
namespace {

constexpr int kWandererSides = 8;

// History tokens (world.hpp, WorldHistory).
enum HistoryOp : int { kApply = 0, kAdvance = 1, kDt = 2, kDrive = 3, kPlace = 4, kRestart = 5, kSense = 6 };
constexpr std::int64_t kMaxRun = std::int64_t(1) << 40;  // an advance run longer than this is split

// Counts contacts that begin between the robot and anything else.
struct ContactCounter final : b2ContactListener {
  const b2Body* robot = nullptr;
  std::int64_t begun = 0;
  void BeginContact(b2Contact* c) override {
    if (c->GetFixtureA()->GetBody() == robot || c->GetFixtureB()->GetBody() == robot) ++begun;
  }
};

struct Wanderer {
  b2Body* body = nullptr;
  WandererSpec spec;
  double heading = 0.0;
  double cos_heading = 1.0, sin_heading = 0.0;  // of heading: read every sub-step, changed on a turn
  double next_turn = 0.0;
  Rng rng;
  void turn_to(double h) {
    heading = h;
    cos_heading = std::cos(h);
    sin_heading = std::sin(h);
  }
};

std::string num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool coordinate_ok(double v) { return std::fabs(v) <= limits::kMaxCoordinate; }  // false for NaN

// An arena built in code rather than parsed is held to the same limits (parse_arena checks them
// field by field with better messages; this is the last line before Box2D).
void check_arena(const Arena& a) {
  auto where = [&](const std::string& what) { return "World: arena '" + a.name + "': " + what; };
  const std::string range = "[-" + num(limits::kMaxCoordinate) + ", " + num(limits::kMaxCoordinate) + "] metres";
  auto point = [&](Point p, const std::string& what) {
    if (!coordinate_ok(p.x) || !coordinate_ok(p.y))
      throw std::invalid_argument(where(what + " (" + num(p.x) + ", " + num(p.y) + ") is outside " + range +
                                        " (the world's size limit)"));
  };
  // Bounds computed from the geometry are padded by 0.25 m, so they may reach 1 m past the limit.
  for (double v : {a.xmin, a.ymin, a.xmax, a.ymax})
    if (!(std::fabs(v) <= limits::kMaxCoordinate + 1.0))
      throw std::invalid_argument(where("bounds must lie within " + range + " (plus 1 m), got " + num(v)));
  if (!(a.xmax > a.xmin && a.ymax > a.ymin)) throw std::invalid_argument(where("bounds need xmin < xmax and ymin < ymax"));
  std::size_t edges = a.walls.size();
  for (const auto& o : a.obstacles) edges += o.outline.size();
  if (edges > limits::kMaxStaticEdges)
    throw std::invalid_argument(where(std::to_string(edges) + " wall and obstacle edges; at most " +
                                      std::to_string(limits::kMaxStaticEdges) + " are allowed"));
  for (const auto& s : a.walls) point(s.a, "a wall point"), point(s.b, "a wall point");
  for (const auto& o : a.obstacles)
    for (const auto& p : o.outline) point(p, "an obstacle point");
  point({a.start.x, a.start.y}, "the start");
  if (!std::isfinite(a.start.theta)) throw std::invalid_argument(where("the start heading must be finite"));
  if (a.wanderers.size() > limits::kMaxWanderers)
    throw std::invalid_argument(where("at most " + std::to_string(limits::kMaxWanderers) + " wanderers are allowed"));
  for (const auto& w : a.wanderers) {
    point(w.position, "a wanderer position");
    if (!(w.radius >= limits::kMinWandererRadius && w.radius <= limits::kMaxWandererRadius))
      throw std::invalid_argument(where("a wanderer radius must be in [" + num(limits::kMinWandererRadius) + ", " +
                                        num(limits::kMaxWandererRadius) + "] metres, got " + num(w.radius)));
    if (!(w.speed >= 0 && w.speed <= limits::kMaxSpeed))
      throw std::invalid_argument(where("a wanderer speed must be in [0, " + num(limits::kMaxSpeed) + "] m/s, got " + num(w.speed)));
    if (!std::isfinite(w.heading) || !(w.turn_interval >= 0) || !std::isfinite(w.turn_interval) || !std::isfinite(w.turn_jitter))
      throw std::invalid_argument(where("a wanderer's heading, turn_interval (>= 0) and turn_jitter must be finite"));
  }
}

// |v| <= kMaxSpeed, |omega| <= kMaxTurnRateDeg, and neither moves a body more than Box2D allows in
// one sub-step. what names the caller; "" when fine.
std::string motion_problem(double v, double omega_rad, double substep) {
  if (!std::isfinite(v) || !std::isfinite(omega_rad)) return "v and omega must be finite numbers";
  if (!(std::fabs(v) <= limits::kMaxSpeed))
    return "|v| must be at most " + num(limits::kMaxSpeed) + " m/s, got v=" + num(v);
  if (!(std::fabs(rad_to_deg(omega_rad)) <= limits::kMaxTurnRateDeg))
    return "|turn rate| must be at most " + num(limits::kMaxTurnRateDeg) + " deg/s, got " + num(rad_to_deg(omega_rad)) + " deg/s";
  if (std::fabs(v) * substep > limits::kMaxStepTranslation)
    return "v=" + num(v) + " m/s moves more than " + num(limits::kMaxStepTranslation) + " m in one sub-step of " + num(substep) +
           " s (Box2D's limit); lower substep or v";
  if (std::fabs(rad_to_deg(omega_rad)) * substep > limits::kMaxStepRotationDeg)
    return "a turn rate of " + num(rad_to_deg(omega_rad)) + " deg/s turns more than " + num(limits::kMaxStepRotationDeg) +
           " deg in one sub-step of " + num(substep) + " s (Box2D's limit); lower substep or the rate";
  return "";
}

b2Body* add_walls(b2World& bw, const Arena& arena) {
  b2BodyDef def;
  b2Body* walls = bw.CreateBody(&def);
  for (const auto& s : arena.static_segments()) {
    if (std::hypot(s.b.x - s.a.x, s.b.y - s.a.y) < 1e-6) continue;  // Box2D rejects degenerate edges
    b2EdgeShape edge;
    edge.SetTwoSided(b2Vec2(float(s.a.x), float(s.a.y)), b2Vec2(float(s.b.x), float(s.b.y)));
    walls->CreateFixture(&edge, 0.0f);
  }
  return walls;
}

// Box2D pools contacts in its block allocator and takes a new chunk (malloc) whenever the number of
// simultaneous contacts reaches a new high, which would allocate inside a control tick. Bodies
// overlapping every static fixture, stepped for zero seconds and destroyed, grow that pool and the
// broad-phase pair buffer past anything a run can need, before the run starts.
//
// Up to kOneBodyEdges edges one body overlapping everything does it (as it always has, so small
// arenas simulate bit for bit as before). Box2D looks for an existing contact by walking the
// body's contact list, so that body costs O(edges^2) beyond; larger arenas get one small probe
// per edge instead (probes never touch each other), which keeps construction near-linear.
constexpr std::size_t kOneBodyEdges = 2048;

void reserve_contact_pool(b2World& bw, const Arena& arena) {
  const std::vector<Segment> edges = arena.static_segments();
  if (edges.size() <= kOneBodyEdges) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(float(0.5 * (arena.xmin + arena.xmax)), float(0.5 * (arena.ymin + arena.ymax)));
    b2Body* everything = bw.CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(float(0.5 * (arena.xmax - arena.xmin) + 1.0), float(0.5 * (arena.ymax - arena.ymin) + 1.0));
    everything->CreateFixture(&box, 1.0f);
    bw.Step(0.0f, 1, 1);  // creates a contact with every fixture; dt = 0 moves nothing
    bw.DestroyBody(everything);
    return;
  }
  std::vector<b2Body*> probes;
  probes.reserve(edges.size() + 1);
  b2PolygonShape box;
  box.SetAsBox(0.01f, 0.01f);
  b2FixtureDef fd;
  fd.shape = &box;
  fd.density = 1.0f;
  fd.filter.groupIndex = -1;  // probes never collide with each other
  for (const Segment& s : edges) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(float(0.5 * (s.a.x + s.b.x)), float(0.5 * (s.a.y + s.b.y)));
    b2Body* probe = bw.CreateBody(&def);
    probe->CreateFixture(&fd);
    probes.push_back(probe);
  }
  bw.Step(0.0f, 1, 1);  // at least one contact per edge (its probe sits on it)
  for (b2Body* probe : probes) bw.DestroyBody(probe);
}

// A bullet so that it cannot tunnel through the (dynamic) wanderers either; no friction, so it
// slides along a wall it meets at a slant instead of sticking.
b2Body* add_robot(b2World& bw, const Pose& start, const WorldConfig& config) {
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.bullet = true;
  def.position.Set(float(start.x), float(start.y));
  def.angle = float(start.theta);
  b2Body* robot = bw.CreateBody(&def);
  b2PolygonShape box;
  box.SetAsBox(float(config.length / 2), float(config.width / 2));
  b2FixtureDef fd;
  fd.shape = &box;
  fd.density = 1.0f;
  fd.friction = 0.0f;
  robot->CreateFixture(&fd);
  return robot;
}

// Bounces off whatever it touches and moving into (mirror reflection of its heading), turns back
// where it would come within spec.clearance of the arena's bounds, and turns by a random angle
// every turn_interval seconds.
void steer(Wanderer& w, double now, const Arena& arena) {
  for (b2ContactEdge* e = w.body->GetContactList(); e; e = e->next) {
    if (!e->contact->IsTouching()) continue;
    b2WorldManifold m;
    e->contact->GetWorldManifold(&m);
    double nx = m.normal.x, ny = m.normal.y;  // from fixture A to fixture B
    if (e->contact->GetFixtureB()->GetBody() == w.body) nx = -nx, ny = -ny;
    const double dx = w.cos_heading, dy = w.sin_heading;
    const double into = dx * nx + dy * ny;
    if (into > 0) w.turn_to(std::atan2(dy - 2 * into * ny, dx - 2 * into * nx));
  }
  if (w.spec.clearance > 0) {
    const b2Vec2 p = w.body->GetPosition();
    const double margin = w.spec.radius + w.spec.clearance;
    double dx = w.cos_heading, dy = w.sin_heading;
    const bool flip_x = (p.x < arena.xmin + margin && dx < 0) || (p.x > arena.xmax - margin && dx > 0);
    const bool flip_y = (p.y < arena.ymin + margin && dy < 0) || (p.y > arena.ymax - margin && dy > 0);
    if (flip_x) dx = -dx;
    if (flip_y) dy = -dy;
    if (flip_x || flip_y) w.turn_to(std::atan2(dy, dx));
  }
  if (w.spec.turn_interval > 0 && now >= w.next_turn) {
    w.turn_to(wrap_angle(w.heading + w.spec.turn_jitter * (2 * w.rng.uniform() - 1)));
    w.next_turn += w.spec.turn_interval;
  }
}

// An octagon, so geometry() describes it exactly with segments.
Wanderer add_wanderer(b2World& bw, const WandererSpec& spec, std::uint64_t world_seed) {
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.bullet = true;
  def.fixedRotation = true;
  def.position.Set(float(spec.position.x), float(spec.position.y));
  Wanderer wd;
  wd.body = bw.CreateBody(&def);
  b2Vec2 v[kWandererSides];
  for (int k = 0; k < kWandererSides; ++k) {
    const double a = 2 * kPi * k / kWandererSides;
    v[k].Set(float(spec.radius * std::cos(a)), float(spec.radius * std::sin(a)));
  }
  b2PolygonShape octagon;
  octagon.Set(v, kWandererSides);
  b2FixtureDef fd;
  fd.shape = &octagon;
  fd.density = 1.0f;
  fd.friction = 0.0f;
  wd.body->CreateFixture(&fd);
  wd.spec = spec;
  wd.turn_to(spec.heading);
  wd.rng.seed_with(mix_seed(world_seed, spec.seed + 1));
  wd.next_turn = spec.turn_interval;
  return wd;
}

}  // namespace

struct World::Physics {
  b2World world{b2Vec2(0.0f, 0.0f)};
  b2Body* walls = nullptr;
  b2Body* robot = nullptr;
  std::vector<Wanderer> wanderers;
  ContactCounter counter;
};

void WorldConfig::validate() const {
  auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(speed) || !finite(turn_rate_deg) || !finite(turn_speed))
    throw std::invalid_argument("WorldConfig: speed, turn_rate_deg and turn_speed must be finite numbers");
  auto size_ok = [](double v) { return v >= limits::kMinRobotSize && v <= limits::kMaxRobotSize; };
  if (!size_ok(length) || !size_ok(width))
    throw std::invalid_argument("WorldConfig: the robot's length and width must be in [" + num(limits::kMinRobotSize) + ", " +
                                num(limits::kMaxRobotSize) + "] metres, got " + num(length) + " x " + num(width));
  if (!finite(substep) || !(substep > 0) || substep > 1.0)
    throw std::invalid_argument("WorldConfig: substep must be in (0, 1] seconds, got " + num(substep));
  for (auto [what, v, omega] : {std::tuple{"speed", speed, 0.0}, {"turn_speed", turn_speed, 0.0},
                                {"turn_rate_deg", 0.0, deg_to_rad(turn_rate_deg)}}) {
    const std::string p = motion_problem(v, omega, substep);
    if (!p.empty()) throw std::invalid_argument(std::string("WorldConfig: ") + what + ": " + p);
  }
  if (velocity_iterations < 1 || position_iterations < 1 || velocity_iterations > limits::kMaxSolverIterations ||
      position_iterations > limits::kMaxSolverIterations)
    throw std::invalid_argument("WorldConfig: velocity_iterations and position_iterations must be in [1, " +
                                std::to_string(limits::kMaxSolverIterations) + "], got " +
                                std::to_string(velocity_iterations) + " and " + std::to_string(position_iterations));
  if (trail_capacity > limits::kMaxTrailCapacity)
    throw std::invalid_argument("WorldConfig: trail_capacity must be at most " + std::to_string(limits::kMaxTrailCapacity) +
                                " positions, got " + std::to_string(trail_capacity));
  sensors.validate();
  if (discretizer.sensor_count() != 0 && discretizer.sensor_count() != sensors.mounts.size())
    throw std::invalid_argument("WorldConfig: the discretizer has thresholds for " +
                                std::to_string(discretizer.sensor_count()) + " sensors but the layout has " +
                                std::to_string(sensors.mounts.size()));
}

World::World(Arena arena, WorldConfig config, std::uint64_t seed)
    : arena_(std::move(arena)), config_(std::move(config)), seed_(seed), sensors_(config_.sensors) {
  config_.validate();
  check_arena(arena_);
  for (std::size_t i = 0; i < arena_.wanderers.size(); ++i) {
    const std::string p = motion_problem(arena_.wanderers[i].speed, 0.0, config_.substep);
    if (!p.empty()) throw std::invalid_argument("World: wanderer " + std::to_string(i) + ": " + p);
  }
  const double w = deg_to_rad(config_.turn_rate_deg);
  behaviors_ = {{config_.speed, 0.0}, {config_.turn_speed, w}, {config_.turn_speed, -w}};
  ranges_.assign(sensors_.size(), config_.sensors.max_range);
  states_.assign(sensors_.size(), 0);
  trail_.assign(std::max<std::size_t>(config_.trail_capacity, 1), Point{});
  ops_.reserve(64 * 1024);  // about 30000 changes of command before the first doubling
  values_.reserve(64);
  reset(seed);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::reset(std::uint64_t seed) {
  seed_ = seed;
  ops_.clear();  // keeps the reserve
  values_.clear();
  run_count_ = 0;
  dt_register_ = -1.0;
  time_ = 0.0;
  time_carry_ = 0.0;
  trail_head_ = trail_size_ = 0;
  sensors_.reseed(mix_seed(seed, 0x5e115e5ULL));
  physics_ = std::make_unique<Physics>();
  b2World& bw = physics_->world;
  physics_->walls = add_walls(bw, arena_);
  physics_->robot = add_robot(bw, arena_.start, config_);
  for (const WandererSpec& spec : arena_.wanderers) physics_->wanderers.push_back(add_wanderer(bw, spec, seed));
  reserve_contact_pool(bw, arena_);  // before the contact counter listens: these contacts do not count
  physics_->counter.robot = physics_->robot;
  bw.SetContactListener(&physics_->counter);
  command_ = {0.0, 0.0};  // at rest until commanded
  current_ = -1;
  record_trail();
  sense_now();
}

void World::restart() {
  record(kRestart, 0);
  place_now(arena_.start);
}

void World::place(const Pose& pose) {
  if (!coordinate_ok(pose.x) || !coordinate_ok(pose.y) || !std::isfinite(pose.theta))
    throw std::invalid_argument("World.place: x and y must be in [-" + num(limits::kMaxCoordinate) + ", " +
                                num(limits::kMaxCoordinate) + "] metres (the world's size limit) and theta finite, got (" +
                                num(pose.x) + ", " + num(pose.y) + ", " + num(pose.theta) + ")");
  const std::size_t at = values_.size();
  values_.push_back(pose.x), values_.push_back(pose.y), values_.push_back(pose.theta);
  record(kPlace, at);
  place_now(pose);
}

void World::place_now(const Pose& pose) {
  b2Body* r = physics_->robot;
  r->SetTransform(b2Vec2(float(pose.x), float(pose.y)), float(wrap_angle(pose.theta)));
  r->SetLinearVelocity(b2Vec2(0, 0));
  r->SetAngularVelocity(0);
  trail_head_ = trail_size_ = 0;
  record_trail();
  sense_now();
}

int World::add_behavior(double v, double omega_rad) {
  if (const std::string p = motion_problem(v, omega_rad, config_.substep); !p.empty())
    throw std::invalid_argument("World.add_behavior: " + p);
  behaviors_.push_back({v, omega_rad});
  return behavior_count() - 1;
}

const Behavior& World::behavior(int index) const {
  if (index < 0 || index >= behavior_count())
    throw std::invalid_argument("World: unknown behavior " + std::to_string(index) + "; allowed 0.." +
                                std::to_string(behavior_count() - 1) +
                                " (0 forward, 1 turn left, 2 turn right, then any added ones)");
  return behaviors_[index];
}

void World::apply(int index) {
  const Behavior& b = behavior(index);
  if (index == current_) return;  // the same command again changes nothing (and records nothing)
  record(kApply, static_cast<std::uint64_t>(index));
  command_ = b;
  current_ = index;
}

void World::drive(double v, double omega_rad) {
  if (const std::string p = motion_problem(v, omega_rad, config_.substep); !p.empty())
    throw std::invalid_argument("World.drive: " + p);
  if (current_ == -1 && same_bits(command_.v, v) && same_bits(command_.omega, omega_rad)) return;  // nothing changes
  const std::size_t at = values_.size();
  values_.push_back(v), values_.push_back(omega_rad);
  record(kDrive, at);
  command_ = {v, omega_rad};
  current_ = -1;
}

void World::advance(double dt) {
  if (!std::isfinite(dt) || dt < 0)
    throw std::invalid_argument("World.advance: dt must be a finite number of seconds >= 0, got " + num(dt));
  if (dt == 0) return;
  const double n = std::ceil(dt / config_.substep - 1e-9);
  if (n > 1e7) throw std::invalid_argument("World.advance: dt=" + num(dt) + " needs more than 1e7 sub-steps of " +
                                           num(config_.substep) + " s; advance in smaller pieces");
  const int steps = std::max(1, static_cast<int>(n));
  record_advance(dt);  // before stepping: an advance that throws below has changed the world too
  const float h = float(dt / steps);
  for (int k = 0; k < steps; ++k) step(h);
  check_escape();
  // Compensated (Kahan) summation: plain += makes 1500 steps of 0.05 s come to 74.99999999999788,
  // and a schedule that switches at t >= 75 would switch a tick late.
  const double y = dt - time_carry_;
  const double sum = time_ + y;
  time_carry_ = (sum - time_) - y;
  time_ = sum;
  record_trail();
  sense_now();
}

void World::step(float h) {
  b2Body* r = physics_->robot;
  const float a = r->GetAngle();
  r->SetLinearVelocity(b2Vec2(float(command_.v) * std::cos(a), float(command_.v) * std::sin(a)));
  r->SetAngularVelocity(float(command_.omega));
  for (auto& w : physics_->wanderers) {
    const float s = float(w.spec.speed);
    w.body->SetLinearVelocity(b2Vec2(s * float(w.cos_heading), s * float(w.sin_heading)));
  }
  physics_->world.Step(h, config_.velocity_iterations, config_.position_iterations);
  for (auto& w : physics_->wanderers) steer(w, time_, arena_);  // random turns at whole advance times
}

void World::check_escape() const {
  const float limit = float(limits::kMaxRuntimeCoordinate);
  auto away = [&](const b2Body* b) {
    const b2Vec2 p = b->GetPosition();
    return !(std::fabs(p.x) <= limit && std::fabs(p.y) <= limit);  // also NaN
  };
  std::string who = away(physics_->robot) ? "the robot" : "";
  for (std::size_t i = 0; who.empty() && i < physics_->wanderers.size(); ++i)
    if (away(physics_->wanderers[i].body)) who = "wanderer " + std::to_string(i);
  if (!who.empty())
    throw std::runtime_error("World.advance: " + who + " left the world (beyond " + num(limits::kMaxRuntimeCoordinate) +
                             " m from the origin); enclose the arena with walls. reset() starts again");
}

void World::sense() {
  record(kSense, 0);
  sense_now();
}

void World::sense_now() {
  sensors_.sense(physics_->world, *physics_->robot, ranges_.data());
  config_.discretizer.states(ranges_.data(), states_.data(), ranges_.size());
}

void World::record_trail() {
  const b2Vec2 p = physics_->robot->GetPosition();
  trail_[trail_head_] = {p.x, p.y};
  trail_head_ = (trail_head_ + 1) % trail_.size();
  if (trail_size_ < trail_.size()) ++trail_size_;
}

// --- history -------------------------------------------------------------------------------

namespace {
void put_varint(std::string& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}
}  // namespace

void World::record(int op, std::uint64_t payload) {
  flush_run();
  put_varint(ops_, (payload << 3) | static_cast<std::uint64_t>(op));
}

void World::flush_run() {
  if (run_count_ == 0) return;
  const std::int64_t count = run_count_;
  run_count_ = 0;
  put_varint(ops_, (static_cast<std::uint64_t>(count - 1) << 3) | kAdvance);
}

void World::record_advance(double dt) {
  if (run_count_ > 0 && dt == run_dt_ && run_count_ < kMaxRun) {
    ++run_count_;
    return;
  }
  flush_run();
  if (dt != dt_register_) {
    const std::size_t at = values_.size();
    values_.push_back(dt);
    put_varint(ops_, (static_cast<std::uint64_t>(at) << 3) | kDt);
    dt_register_ = dt;
  }
  run_dt_ = dt;
  run_count_ = 1;
}

WorldHistory World::history() const {
  WorldHistory h{ops_, values_};
  if (run_count_ > 0) put_varint(h.ops, (static_cast<std::uint64_t>(run_count_ - 1) << 3) | kAdvance);
  return h;
}

void World::reserve_history(std::size_t bytes) {
  if (ops_.capacity() - ops_.size() < bytes + 20) ops_.reserve(std::max(2 * ops_.capacity(), ops_.size() + bytes + 20));
  if (values_.capacity() - values_.size() < 4) values_.reserve(std::max<std::size_t>(2 * values_.capacity(), values_.size() + 4));
}

void World::replay(const WorldHistory& h) {
  if (!ops_.empty() || run_count_ != 0 || !values_.empty())
    throw std::logic_error("World.replay: the world has had calls since its last reset(); replay needs a world just reset");
  std::size_t pos = 0;
  double dt = -1.0;
  auto fail = [&](std::size_t at, const std::string& what) {
    throw std::invalid_argument("World history: token at byte " + std::to_string(at) + ": " + what);
  };
  auto value = [&](std::size_t at, std::uint64_t index, std::size_t count) {
    if (index > h.values.size() || h.values.size() - index < count)
      fail(at, "value index " + std::to_string(index) + " (+" + std::to_string(count) + ") is past the " +
               std::to_string(h.values.size()) + " values");
    return &h.values[index];
  };
  while (pos < h.ops.size()) {
    const std::size_t at = pos;
    std::uint64_t token = 0;
    for (int shift = 0;; shift += 7) {
      if (pos >= h.ops.size()) fail(at, "ends in the middle of a varint");
      if (shift > 63) fail(at, "varint longer than 64 bits");
      const auto byte = static_cast<unsigned char>(h.ops[pos++]);
      token |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if (!(byte & 0x80)) break;
    }
    const std::uint64_t payload = token >> 3;
    switch (static_cast<int>(token & 7)) {
      case kApply:
        if (payload >= static_cast<std::uint64_t>(behavior_count()))
          fail(at, "apply(" + std::to_string(payload) + "): the world has " + std::to_string(behavior_count()) + " behaviors");
        apply(static_cast<int>(payload));
        break;
      case kAdvance:
        if (dt < 0) fail(at, "advance before any dt token");
        if (payload >= static_cast<std::uint64_t>(kMaxRun)) fail(at, "advance run of " + std::to_string(payload) + " is too long");
        for (std::uint64_t k = 0; k <= payload; ++k) {
          try {
            advance(dt);
          } catch (const std::runtime_error&) {
            // a body left the world: it threw the same way when this advance was made
          }
        }
        break;
      case kDt:
        dt = *value(at, payload, 1);
        if (!std::isfinite(dt) || dt <= 0) fail(at, "dt " + num(dt) + " must be a finite number > 0");
        break;
      case kDrive: {
        const double* v = value(at, payload, 2);
        drive(v[0], v[1]);
        break;
      }
      case kPlace: {
        const double* v = value(at, payload, 3);
        place({v[0], v[1], v[2]});
        break;
      }
      case kRestart:
        restart();
        break;
      case kSense:
        sense();
        break;
      default:
        fail(at, "unknown op " + std::to_string(token & 7));
    }
  }
}

Pose World::pose() const {
  const b2Body* r = physics_->robot;
  return {r->GetPosition().x, r->GetPosition().y, wrap_angle(r->GetAngle())};
}

std::int64_t World::collisions() const { return physics_->counter.begun; }

bool World::in_contact() const {
  for (const b2ContactEdge* e = physics_->robot->GetContactList(); e; e = e->next)
    if (e->contact->IsTouching()) return true;
  return false;
}

std::vector<Segment> World::geometry() const {
  std::vector<Segment> out = arena_.static_segments();
  for (const auto& w : physics_->wanderers) {
    const auto* shape = static_cast<const b2PolygonShape*>(w.body->GetFixtureList()->GetShape());
    const b2Transform& xf = w.body->GetTransform();
    for (int k = 0; k < shape->m_count; ++k) {
      const b2Vec2 a = b2Mul(xf, shape->m_vertices[k]);
      const b2Vec2 b = b2Mul(xf, shape->m_vertices[(k + 1) % shape->m_count]);
      out.push_back({{a.x, a.y}, {b.x, b.y}});
    }
  }
  return out;
}

void World::rays(Ray* out) const {
  const b2Body* r = physics_->robot;
  sensors_.rays({r->GetPosition().x, r->GetPosition().y, r->GetAngle()}, out);
}

std::vector<Ray> World::rays() const {
  std::vector<Ray> out(sensor_count());
  rays(out.data());
  return out;
}

std::vector<Pose> World::wanderers() const {
  std::vector<Pose> out;
  for (const auto& w : physics_->wanderers)
    out.push_back({w.body->GetPosition().x, w.body->GetPosition().y, wrap_angle(w.heading)});
  return out;
}

std::vector<Point> World::footprint() const {
  const Pose p = pose();
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  const double hl = config_.length / 2, hw = config_.width / 2;
  std::vector<Point> out;
  for (auto [dx, dy] : {std::pair{hl, hw}, {-hl, hw}, {-hl, -hw}, {hl, -hw}})
    out.push_back({p.x + c * dx - s * dy, p.y + s * dx + c * dy});
  return out;
}

std::vector<Point> World::trail() const {
  std::vector<Point> out;
  const std::size_t cap = trail_.size();
  for (std::size_t i = 0; i < trail_size_; ++i) out.push_back(trail_[(trail_head_ + cap - trail_size_ + i) % cap]);
  return out;
}

}  // namespace rapidadapt
