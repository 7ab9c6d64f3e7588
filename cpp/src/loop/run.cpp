#include "rapidadapt/loop/run.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "rapidadapt/common/input_files.hpp"
#include "rapidadapt/loop/checkpoint.hpp"
#include "rapidadapt/learning/measures.hpp"

namespace rapidadapt {
namespace {

using nlohmann::json;

constexpr long kPolicyWindow = 20;  // informative ticks in the trailing window of the policy measure

// Per-tick behavior columns as compact text: one character per tick, '0' + (value + 1).
std::string encode(const std::vector<int>& v) {
  std::string s(v.size(), '0');
  for (std::size_t i = 0; i < v.size(); ++i) s[i] = static_cast<char>('0' + v[i] + 1);
  return s;
}

std::vector<int> decode(const std::string& s, int behaviors, const std::string& origin) {
  std::vector<int> v(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    v[i] = s[i] - '0' - 1;
    if (v[i] < -1 || v[i] >= behaviors) throw CheckpointError(origin + ": a recorded behavior is out of range");
  }
  return v;
}

const char* behavior_name(int b) {
  static const char* names[] = {"forward", "left", "right"};
  return b >= 0 && b < 3 ? names[b] : "other";
}

// Switch ticks and labels of the scenario's schedule (the first entry is the start, not a switch).
struct SwitchPoint {
  long tick;
  int label;  // behavior (preference) or policy index
  std::string name;
};

std::vector<SwitchPoint> switch_points(const ScenarioSpec& spec) {
  std::vector<SwitchPoint> out;
  if (spec.teacher.kind == "policy") {
    for (const auto& [step, policy] : spec.teacher.policy_schedule) {
      out.push_back({static_cast<long>(step), static_cast<int>(policy), policy_name(policy)});
    }
  } else {
    for (const auto& [t, b] : spec.teacher.preference_schedule) {
      out.push_back({static_cast<long>(std::llround(t * spec.rate_hz)), b, behavior_name(b)});
    }
  }
  return out;
}

// Strict JSON: a time that never came is null, not Infinity.
json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// A count of data as an integer (374, not 374.0); a weighted (Forgetting) total stays a number.
json count_or_number(double x) {
  return std::isfinite(x) && x == std::floor(x) && std::fabs(x) < 9e15 ? json(static_cast<std::int64_t>(x)) : finite_or_null(x);
}

}  // namespace

Run::Run(const ScenarioSpec& spec) : scenario_(spec) {
  const auto n = static_cast<std::size_t>(spec.ticks());
  for (auto* v : {&actions_, &predicted_, &intended_, &alternative_, &prior_choice_, &kept_label_}) v->reserve(n);
  if (scenario_.ask_rule()) asked_.reserve(n);
}

namespace {

json run_document(const std::string& checkpoint_path) {
  const auto [type, payload] = open_document(read_file(checkpoint_path), "'" + checkpoint_path + "'");
  if (type != "Run") throw CheckpointError("'" + checkpoint_path + "' holds a " + type + ", not a run checkpoint");
  if (const std::string deep = json_depth_problem(payload); !deep.empty())
    throw CheckpointError("'" + checkpoint_path + "': " + deep);
  try {
    return json::parse(payload);
  } catch (const json::exception& e) {
    throw CheckpointError("'" + checkpoint_path + "': " + e.what());
  }
}

// The first setting (a JSON path such as "teacher.schedule") where two scenario documents differ.
std::string first_difference(const json& a, const json& b, const std::string& at) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      const std::string path = at.empty() ? key : at + "." + key;
      if (!b.contains(key)) return path;
      const std::string d = first_difference(value, b.at(key), path);
      if (!d.empty()) return d;
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) return at.empty() ? key : at + "." + key;
    }
    return "";
  }
  return a == b ? "" : (at.empty() ? "(the whole scenario)" : at);
}

// The value at a dotted path ("teacher.schedule"), null when absent.
json value_at(const json& doc, const std::string& dotted) {
  const json* node = &doc;
  std::size_t begin = 0;
  while (begin <= dotted.size()) {
    const std::size_t end = std::min(dotted.find('.', begin), dotted.size());
    const std::string key = dotted.substr(begin, end - begin);
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &node->at(key);
    begin = end + 1;
  }
  return *node;
}

// A value for an error message, cut to 120 characters.
std::string short_dump(const json& v) {
  std::string text = v.dump();
  return text.size() > 120 ? text.substr(0, 117) + "..." : text;
}

}  // namespace

ScenarioSpec Run::checkpoint_scenario(const std::string& checkpoint_path) {
  const json j = run_document(checkpoint_path);
  try {
    return parse_scenario(j.at("scenario").dump(), "the scenario in '" + checkpoint_path + "'");
  } catch (const json::exception& e) {
    throw CheckpointError("'" + checkpoint_path + "': " + e.what());
  }
}

void Run::resume(const std::string& checkpoint_path) {
  const json j = run_document(checkpoint_path);
  // How long and how fast a run goes may change on resume; what it simulates may not.
  ScenarioSpec saved = parse_scenario(j.at("scenario").dump(), "in the checkpoint");
  saved.duration_s = scenario_.spec().duration_s;
  saved.pacing = scenario_.spec().pacing;
  saved.overrun = scenario_.spec().overrun;
  if (saved.to_json() != scenario_.spec().to_json()) {
    const json a = json::parse(saved.to_json()), b = json::parse(scenario_.spec().to_json());
    const std::string setting = first_difference(a, b, "");
    throw CheckpointError("'" + checkpoint_path + "' was written with other settings: " + setting + " is " +
                          short_dump(value_at(a, setting)) + " in the checkpoint and " + short_dump(value_at(b, setting)) +
                          " in this run; resume with the checkpoint's own scenario (give no SCENARIO) or the same options");
  }
  const auto done_ticks = static_cast<std::int64_t>(j.at("ticks").get<std::size_t>());
  if (scenario_.spec().ticks() < done_ticks) {
    char held[64];
    std::snprintf(held, sizeof held, "%lld ticks (%g s)", static_cast<long long>(done_ticks),
                  static_cast<double>(done_ticks) / scenario_.spec().rate_hz);
    throw std::invalid_argument("the checkpoint already holds " + std::string(held) +
                                "; a resumed run must last at least that long (--duration)");
  }
  const std::string origin = "'" + checkpoint_path + "'";
  const int behaviors = std::max(scenario_.world().behavior_count(), scenario_.spec().behaviors);
  const std::vector<int> actions = decode(j.at("actions").get<std::string>(), behaviors, origin);
  std::vector<int> predicted = decode(j.at("predicted").get<std::string>(), behaviors, origin);
  std::vector<int> intended = decode(j.at("intended").get<std::string>(), behaviors, origin);
  std::vector<int> alternative = decode(j.at("alternative").get<std::string>(), behaviors, origin);
  std::vector<int> prior_choice = decode(j.at("prior_choice").get<std::string>(), behaviors, origin);
  if (!j.contains("kept_label")) throw CheckpointError(origin + " was written by an older version (no kept_label column)");
  std::vector<int> kept_label = decode(j.at("kept_label").get<std::string>(), behaviors, origin);
  if (predicted.size() != actions.size() || intended.size() != actions.size() || alternative.size() != actions.size() ||
      prior_choice.size() != actions.size() || kept_label.size() != actions.size()) {
    throw CheckpointError(origin + ": the recorded columns differ in length");
  }
  std::unique_ptr<Learner> learner = learner_from_checkpoint(j.at("model").get<std::string>(), origin);
  // Asking (design.md §4.12): the requests are replayed too, and the rule's own state restored.
  std::vector<int> asked;
  AskRule* rule = scenario_.ask_rule();
  if (rule) {
    if (!j.contains("asked") || !j.contains("ask_state")) throw CheckpointError(origin + ": the run asked, but the checkpoint has no requests");
    asked = decode(j.at("asked").get<std::string>(), 2, origin);
    if (asked.size() != actions.size()) throw CheckpointError(origin + ": the recorded columns differ in length");
  }
  World& world = scenario_.world();
  Teacher& teacher = scenario_.teacher();
  const double period = scenario_.loop().period();
  for (std::size_t k = 0; k < actions.size(); ++k) {
    const int a = actions[k];
    if (a < 0) throw CheckpointError(origin + ": a recorded action is missing");
    if (rule) teacher.robot_request(asked[k] > 0, predicted[k]);
    teacher.command(world.time(), world);  // keeps the teacher's own state in step
    world.apply(a);
    world.advance(period);
    if (teacher.episode_over(world.time(), world)) world.restart();
  }
  actions_ = actions;
  predicted_ = std::move(predicted);
  intended_ = std::move(intended);
  alternative_ = std::move(alternative);
  prior_choice_ = std::move(prior_choice);
  kept_label_ = std::move(kept_label);
  taught_ = j.at("taught").get<std::int64_t>();
  if (rule) {
    try {
      rule->restore_state(j.at("ask_state").get<std::string>());
    } catch (const std::exception& e) {
      throw CheckpointError(origin + ": the ask rule's state is invalid (" + e.what() + ")");
    }
    asked_ = std::move(asked);
  }
  scenario_.replace_learner(std::move(learner));
}

void Run::drain(std::FILE* csv) {
  TickLog& log = scenario_.loop().log();
  for (std::size_t k = 0; k < log.size(); ++k) {
    const Eigen::Index r = log.row(k);
    actions_.push_back(log.action[r]);
    predicted_.push_back(log.predicted[r]);
    intended_.push_back(log.intended[r]);
    alternative_.push_back(log.alternative[r]);
    prior_choice_.push_back(unique_argmax(log.prior.row(r).transpose()));
    kept_label_.push_back(log.prior_kept[r] ? log.demonstrated[r] : -1);
    taught_ += log.teaching[r];
    if (log.asking) asked_.push_back(log.asked[r] ? 1 : 0);
    if (csv) log.append_csv_row(k, csv_buffer_);
  }
  log.clear();  // before writing: a failed write must not leave these ticks to be recorded twice
  if (csv && !csv_buffer_.empty()) {
    const bool written = std::fwrite(csv_buffer_.data(), 1, csv_buffer_.size(), csv) == csv_buffer_.size();
    const int error = errno;
    csv_buffer_.clear();
    if (!written) throw FileError(std::string("cannot write the log: ") + std::strerror(error));
  }
}

void Run::check_outputs(const RunOptions& options) {
  for (const auto& [what, path] : {std::pair{"log", &options.log_path}, {"checkpoint", &options.checkpoint_path}}) {
    if (path->empty()) continue;
    if (const std::string problem = output_path_problem(*path); !problem.empty()) {
      throw FileError(std::string("cannot write the ") + what + " '" + *path + "': it " +
                      (problem.rfind("is ", 0) == 0 || problem.rfind("cannot", 0) == 0 ? "" : "is refused: ") + problem +
                      " (outputs must be a regular file or a new name in a writable folder)");
    }
  }
  if (!options.log_path.empty() && !options.checkpoint_path.empty() &&
      same_output_file(options.log_path, options.checkpoint_path)) {
    throw std::invalid_argument("the log and the checkpoint are the same file ('" + options.log_path + "', '" +
                                options.checkpoint_path + "'): give them different paths");
  }
  if (!(options.checkpoint_every_s >= 0 && std::isfinite(options.checkpoint_every_s))) {
    throw std::invalid_argument("checkpoint_every_s must be a finite number of seconds >= 0 (0: only at the end), got " +
                                std::to_string(options.checkpoint_every_s));
  }
}

void Run::execute(const RunOptions& options, const std::atomic<bool>* stop) {
  check_outputs(options);
  std::FILE* csv = nullptr;
  if (!options.log_path.empty()) {
    // A resumed run appends to its log; a new or empty file gets the header first.
    csv = std::fopen(options.log_path.c_str(), ticks_done() > 0 ? "a" : "w");
    if (!csv) throw FileError("cannot write the log '" + options.log_path + "': " + std::strerror(errno));
    std::fseek(csv, 0, SEEK_END);
    if (std::ftell(csv) == 0) std::fputs(scenario_.loop().log().csv_header().c_str(), csv);
  }
  ControlLoop& loop = scenario_.loop();
  const std::int64_t remaining = std::max<std::int64_t>(0, scenario_.spec().ticks() - ticks_done());
  const std::int64_t every = options.checkpoint_every_s > 0
                                 ? std::max<std::int64_t>(1, std::llround(options.checkpoint_every_s * scenario_.spec().rate_hz))
                                 : 0;
  const std::size_t drain_at = loop.log().capacity() / 2;
  std::int64_t since_checkpoint = 0;
  const std::int64_t before = ticks_done() + static_cast<std::int64_t>(loop.log().size());
  const auto start = std::chrono::steady_clock::now();
  // Between ticks (never inside one): drain the log, write periodic checkpoints, honour a stop.
  try {
    loop.run(remaining, [&] {
      if (loop.log().size() >= drain_at) drain(csv);
      if (every > 0 && ++since_checkpoint >= every && !options.checkpoint_path.empty()) {
        drain(csv);
        save_checkpoint(options.checkpoint_path);
        since_checkpoint = 0;
      }
      return !(stop && stop->load());
    });
    drain(csv);
  } catch (const FileError&) {
    // The log failed (a full disk): the ticks are recorded here all the same, so the checkpoint
    // still saves the run up to now, then the error goes on.
    if (csv) std::fclose(csv);
    if (!options.checkpoint_path.empty()) {
      try {
        drain(nullptr);
        save_checkpoint(options.checkpoint_path);
      } catch (const std::exception&) {
      }
    }
    throw;
  }
  wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  executed_ += ticks_done() - before;
  if (csv && std::fclose(csv) != 0) throw FileError("cannot close the log '" + options.log_path + "'");
  if (!options.checkpoint_path.empty()) save_checkpoint(options.checkpoint_path);
}

void Run::save_checkpoint(const std::string& path) const {
  const std::string model = checkpoint_text(scenario_.learner());
  json payload = {{"scenario", json::parse(scenario_.spec().to_json())},
                        {"ticks", actions_.size()},
                        {"taught", taught_},
                        {"actions", encode(actions_)},
                        {"predicted", encode(predicted_)},
                        {"intended", encode(intended_)},
                        {"alternative", encode(alternative_)},
                        {"prior_choice", encode(prior_choice_)},
                        {"kept_label", encode(kept_label_)},
                        {"model", model}};
  if (const AskRule* rule = scenario_.ask_rule()) {
    payload["asked"] = encode(asked_);
    payload["ask_state"] = rule->state_json();
  }
  write_file_atomically(path, seal_document("Run", payload.dump()));
}

long Run::adaptation_ticks_for(int label, long begin, long end) const {
  const Eigen::Map<const Eigen::VectorXi> predicted(predicted_.data(), static_cast<Eigen::Index>(predicted_.size()));
  if (scenario_.spec().teacher.kind == "policy") {
    const Eigen::Map<const Eigen::VectorXi> intended(intended_.data(), static_cast<Eigen::Index>(intended_.size()));
    const Eigen::Map<const Eigen::VectorXi> alternative(alternative_.data(), static_cast<Eigen::Index>(alternative_.size()));
    return policy_adaptation_ticks(predicted, intended, alternative, begin, end, kPolicyWindow);
  }
  const Eigen::Map<const Eigen::VectorXi> choice(prior_choice_.data(), static_cast<Eigen::Index>(prior_choice_.size()));
  return rapidadapt::adaptation_ticks(choice, begin, end, label);
}

RunSummary Run::summary() const {
  RunSummary r;
  const Scenario& sc = scenario_;
  r.scenario = sc.spec().name;
  r.ticks = ticks_done();
  r.executed = executed_;
  r.simulated_s = sc.world().time();
  r.wall_s = wall_s_;
  r.taught = taught_;
  r.collisions = sc.world().collisions();
  r.stored = sc.learner().stored();
  r.pacing = sc.loop().pacing_report();
  r.realtime = sc.spec().pacing == Pacing::realtime;
  if (sc.spec().ask) {
    r.asked = 0;
    for (int a : asked_) r.asked += a;
  }
  const auto points = switch_points(sc.spec());
  const double rate = sc.spec().rate_hz;
  for (std::size_t s = 1; s < points.size(); ++s) {
    const long begin = points[s].tick;
    const long end = std::min<long>(s + 1 < points.size() ? points[s + 1].tick : static_cast<long>(r.ticks), r.ticks);
    if (begin >= end) continue;  // not reached (the run stopped early)
    const long ticks = adaptation_ticks_for(points[s].label, begin, end);
    SwitchSummary w;
    w.time_s = begin / rate;
    w.to = points[s].name;
    w.adaptation_s = ticks < 0 ? std::numeric_limits<double>::infinity() : ticks / rate;
    w.rapidness = rapidness((end - begin) / rate, w.adaptation_s);
    if (sc.spec().teacher.kind != "policy") {
      const Eigen::Map<const Eigen::VectorXi> label(kept_label_.data(), static_cast<Eigen::Index>(kept_label_.size()));
      const Eigen::Array<bool, Eigen::Dynamic, 1> kept = label.array() >= 0;
      const long settle = settle_ticks(kept, label, begin, end, points[s].label);
      w.settle_s = settle < 0 ? std::numeric_limits<double>::infinity() : settle / rate;
    }
    r.switches.push_back(w);
  }
  return r;
}

std::string RunSummary::to_json() const {
  json switches_json = json::array();
  for (const SwitchSummary& s : switches) {
    json w = {{"time_s", s.time_s}, {"to", s.to}, {"adaptation_s", finite_or_null(s.adaptation_s)},
              {"rapidness", s.rapidness}};
    if (!std::isnan(s.settle_s)) w["settle_s"] = finite_or_null(s.settle_s);
    switches_json.push_back(w);
  }
  json j = {{"scenario", scenario},   {"ticks", ticks},           {"simulated_s", simulated_s},
            {"wall_s", wall_s},       {"executed_ticks", executed}, {"ticks_per_s", wall_s > 0 ? executed / wall_s : 0.0},
            {"taught_ticks", taught}, {"collisions", collisions}, {"stored", count_or_number(stored)},
            {"switches", switches_json}};
  if (asked >= 0) j["asked_ticks"] = asked;
  if (realtime) {
    j["lateness_us"] = {{"p50", pacing.p50_us}, {"p99", pacing.p99_us}, {"max", pacing.max_us},
                        {"overruns", pacing.overruns}, {"skipped", pacing.skipped}};
  }
  return j.dump(1);
}

std::string RunSummary::to_text() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  s << scenario << ": " << ticks << " ticks, " << simulated_s << " s simulated; " << executed << " ticks run here in "
    << wall_s * 1e3 << " ms (" << (wall_s > 0 ? executed / wall_s : 0.0) << " ticks/s); taught " << taught << " ticks; " << collisions
    << " collisions; " << stored << " data kept";
  if (asked >= 0) s << "; asked on " << asked << " ticks";
  s << "\n";
  for (const SwitchSummary& w : switches) {
    s << "  switch at " << w.time_s << " s to " << w.to << ": adaptation ";
    if (std::isinf(w.adaptation_s)) s << "never"; else s << w.adaptation_s << " s";
    if (!std::isnan(w.settle_s)) {
      s << ", settle ";
      if (std::isinf(w.settle_s)) s << "never"; else s << w.settle_s << " s";
    }
    s << ", rapidness " << w.rapidness << "\n";
  }
  if (realtime) {
    s << "  lateness p50 " << pacing.p50_us << " us, p99 " << pacing.p99_us << " us, max " << pacing.max_us
      << " us; " << pacing.overruns << " overruns\n";
  }
  return s.str();
}

}  // namespace rapidadapt
