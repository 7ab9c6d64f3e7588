// A user's program on the installed package: a built-in scenario (its arena is compiled into the
// library, so no file of the source tree is needed), run for 10 s through the learner contract.
#include <cmath>
#include <cstdio>

#include <rapidadapt/learning/policy_learner.hpp>
#include <rapidadapt/loop/scenario.hpp>

int main() {
  rapidadapt::Scenario scenario(rapidadapt::find_scenario("policy_static", rapidadapt::ScenarioOverrides{}));
  scenario.loop().reserve_log(200);
  scenario.loop().run(200);
  const rapidadapt::TickLog& log = scenario.loop().log();
  const double bel = log.belief.row(log.row(log.size() - 1)).sum();
  if (log.size() != 200 || std::abs(bel - 1.0) > 1e-12) return 1;
  std::printf("consumer: %zu ticks, Bel sums to 1 (%s)\n", log.size(), scenario.learner().type_name().c_str());
  return 0;
}
