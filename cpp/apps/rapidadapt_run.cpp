// rapidadapt-run: runs a scenario in the fixed-rate control loop, the embedded way: no Python,
// a CSV log, checkpoints, a summary. SIGINT/SIGTERM finish the tick in progress, flush the log,
// save the checkpoint and exit 0. Bad options or files: a message on stderr and exit status 2.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "rapidadapt/loop/checkpoint.hpp"
#include "rapidadapt/loop/run.hpp"
#include "rapidadapt/common/version.hpp"

namespace {

std::atomic<bool> stop_requested{false};
extern "C" void request_stop(int) { stop_requested.store(true); }

const char* const kHelp =
    "usage: rapidadapt-run [SCENARIO | --scenario SCENARIO] [options]\n"
    "\n"
    "Runs a rapidadapt scenario (sense -> teach/learn -> infer -> act -> step) at a fixed rate.\n"
    "SCENARIO is a built-in name (see --list) or a JSON scenario file.\n"
    "\n"
    "options:\n"
    "  --scenario S          the scenario (also the first positional argument)\n"
    "  --duration SECONDS    simulated seconds to run (default: the scenario's)\n"
    "  --rate HZ             control rate, 1..1000 (default: the scenario's)\n"
    "  --pacing P            virtual (as fast as possible) | realtime (steady-clock deadlines)\n"
    "  --overrun O           realtime overruns: skip (drop missed deadlines) | late (catch up)\n"
    "  --seed N              seed of the world, sensors and teacher (default: the scenario's)\n"
    "  --log PATH            write the tick log as CSV (appended on --resume)\n"
    "  --checkpoint PATH     save a run checkpoint there at the end and on SIGINT/SIGTERM\n"
    "  --checkpoint-every S  also save one every S simulated seconds\n"
    "  --resume PATH         continue the run saved in that checkpoint\n"
    "  --json                print the summary as JSON\n"
    "  --print-scenario      print the resolved scenario as JSON and exit\n"
    "  --list                list the built-in scenarios and exit\n"
    "  --version             print the version and exit\n"
    "  --help                show this message and exit\n";

struct Options {
  std::string scenario, log, checkpoint, resume;
  rapidadapt::ScenarioOverrides overrides;
  double checkpoint_every = 0;
  bool json = false, print_scenario = false;
};

struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

double number(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') throw UsageError(option + " expects a number; got '" + text + "'");
  return v;
}

std::uint64_t seed_number(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || *end != '\0') throw UsageError(option + " expects a whole number >= 0; got '" + text + "'");
  return v;
}

Options parse(int argc, char** argv, bool& done) {
  Options o;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw UsageError(std::string(argv[i]) + " expects a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") { std::fputs(kHelp, stdout); done = true; return o; }
    if (a == "--version") { std::printf("rapidadapt-run %s\n", rapidadapt::version()); done = true; return o; }
    if (a == "--list") {
      for (const auto& n : rapidadapt::builtin_scenario_names()) std::printf("%s\n", n.c_str());
      done = true;
      return o;
    }
    if (a == "--scenario") o.scenario = value(i);
    else if (a == "--duration") o.overrides.duration_s = number(a, value(i));
    else if (a == "--rate") o.overrides.rate_hz = number(a, value(i));
    else if (a == "--pacing") o.overrides.pacing = rapidadapt::parse_pacing(value(i));
    else if (a == "--overrun") o.overrides.overrun = rapidadapt::parse_overrun(value(i));
    else if (a == "--seed") o.overrides.seed = seed_number(a, value(i));
    else if (a == "--log") o.log = value(i);
    else if (a == "--checkpoint") o.checkpoint = value(i);
    else if (a == "--checkpoint-every") o.checkpoint_every = number(a, value(i));
    else if (a == "--resume") o.resume = value(i);
    else if (a == "--json") o.json = true;
    else if (a == "--print-scenario") o.print_scenario = true;
    else if (!a.empty() && a[0] != '-' && o.scenario.empty()) o.scenario = a;
    else throw UsageError("unknown option '" + a + "'");
  }
  if (o.scenario.empty()) throw UsageError("no scenario given (a built-in name from --list, or a JSON file)");
  if (o.overrides.duration_s && !(*o.overrides.duration_s >= 0)) throw UsageError("--duration must be >= 0 seconds");
  if (o.checkpoint_every < 0) throw UsageError("--checkpoint-every must be >= 0 seconds");
  if (o.checkpoint_every > 0 && o.checkpoint.empty()) throw UsageError("--checkpoint-every needs --checkpoint PATH");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  rapidadapt::ScenarioSpec spec;
  try {
    bool done = false;
    options = parse(argc, argv, done);
    if (done) return 0;
    spec = rapidadapt::find_scenario(options.scenario, options.overrides);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rapidadapt-run: %s\n(see rapidadapt-run --help)\n", e.what());
    return 2;
  }
  if (options.print_scenario) {
    std::printf("%s\n", spec.to_json().c_str());
    return 0;
  }
  try {
    rapidadapt::Run run(spec);
    if (!options.resume.empty()) run.resume(options.resume);
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    run.execute({options.log, options.checkpoint, options.checkpoint_every}, &stop_requested);
    const rapidadapt::RunSummary summary = run.summary();
    std::fputs((options.json ? summary.to_json() + "\n" : summary.to_text()).c_str(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rapidadapt-run: %s\n", e.what());
    return 2;
  }
}
