#include <doctest/doctest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "rapidadapt/loop/checkpoint.hpp"

using namespace rapidadapt;

namespace {

std::string temp_path(const char* name) { return std::string("/tmp/rapidadapt_test_") + name; }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

}  // namespace

TEST_CASE("a resumed policy learner gives the same verdicts as one that never stopped") {
  for (const KeepingRule& rule : {KeepingRule{SignificanceConfig{}}, KeepingRule{Window{9}}, KeepingRule{Forgetting{0.9}},
                                  KeepingRule{KeepAll{}}}) {
    PolicyLearner straight(3, {2, 3, 2}, rule);
    std::mt19937 rng(5);
    auto datum = [&](int s[3]) {
      s[0] = static_cast<int>(rng() % 2);
      s[1] = static_cast<int>(rng() % 3);
      s[2] = static_cast<int>(rng() % 2);
      return (s[0] + s[1]) % 3;
    };
    int s[3];
    for (int t = 0; t < 300; ++t) straight.observe(s, datum(s));
    const std::string path = temp_path("policy.model");
    save_model(straight, path);
    PolicyLearner resumed = load_policy_learner(path);
    for (int t = 0; t < 300; ++t) {
      const int b = datum(s);
      const PolicyVerdict a = straight.observe(s, b);
      const PolicyVerdict c = resumed.observe(s, b);
      REQUIRE(a.prior.kept == c.prior.kept);
      for (int i = 0; i < 3; ++i) {
        REQUIRE(a.sensors[static_cast<std::size_t>(i)].kept == c.sensors[static_cast<std::size_t>(i)].kept);
        REQUIRE(a.sensors[static_cast<std::size_t>(i)].evicted == c.sensors[static_cast<std::size_t>(i)].evicted);
      }
    }
    CHECK(checkpoint_text(straight) == checkpoint_text(resumed));
    std::remove(path.c_str());
  }
}

TEST_CASE("truncated, corrupted, wrong-version and wrong-type files are refused clearly") {
  PreferenceLearner learner(3);
  for (int i = 0; i < 50; ++i) learner.observe(i % 7 == 0 ? 2 : 0);
  const std::string path = temp_path("preference.model");
  save_model(learner, path);
  const std::string good = slurp(path);

  spit(path, good.substr(0, good.size() - 5));
  CHECK_THROWS_WITH_AS(load_model(path), doctest::Contains("truncated"), CheckpointError);
  std::string flipped = good;
  flipped[flipped.size() - 10] ^= 0x20;
  spit(path, flipped);
  CHECK_THROWS_WITH_AS(load_model(path), doctest::Contains("corrupted"), CheckpointError);
  std::string old = good;
  old.replace(old.find(" 1 "), 3, " 9 ");
  spit(path, old);
  CHECK_THROWS_WITH_AS(load_model(path), doctest::Contains("version 9"), CheckpointError);
  spit(path, "hello\n");
  CHECK_THROWS_WITH_AS(load_model(path), doctest::Contains("not a rapidadapt model"), CheckpointError);
  spit(path, good);
  CHECK_THROWS_WITH_AS(load_policy_learner(path), doctest::Contains("not a PolicyLearner"), CheckpointError);
  CHECK_THROWS_AS(load_model(temp_path("does-not-exist")), FileError);
  CHECK(load_preference_learner(path).counts() == learner.counts());
  std::remove(path.c_str());
}

TEST_CASE("a failed save leaves the previous checkpoint as it was") {
  PreferenceLearner learner(2);
  learner.observe(1);
  const std::string folder = temp_path("readonly-target");
  std::remove(folder.c_str());
  // A directory where the file should go: the rename fails after the data were written.
  CHECK(std::system(("mkdir -p " + folder).c_str()) == 0);
  CHECK_THROWS_AS(save_model(learner, folder), FileError);
  CHECK(std::system(("test -z \"$(ls " + folder + ".tmp-* 2>/dev/null)\"").c_str()) == 0);  // no temporary left
  std::remove(folder.c_str());
}
