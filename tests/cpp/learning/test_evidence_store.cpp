#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "rapidadapt/learning/evidence_store.hpp"

using namespace rapidadapt;

namespace {

void teach(EvidenceStore& store, int behavior, int times) {
  for (int i = 0; i < times; ++i) store.offer(behavior);
}

int unique_argmax(const Eigen::VectorXd& counts) {
  Eigen::Index best;
  const double top = counts.maxCoeff(&best);
  for (Eigen::Index k = 0; k < counts.size(); ++k) {
    if (k != best && counts[k] == top) return -1;
  }
  return static_cast<int>(best);
}

// Offers `behavior` until it is the unique argmax of the counts; returns how many it took, or -1.
int offers_until_argmax(EvidenceStore& store, int behavior, int limit) {
  for (int i = 1; i <= limit; ++i) {
    store.offer(behavior);
    if (unique_argmax(store.counts()) == behavior) return i;
  }
  return -1;
}

}  // namespace

TEST_CASE("the thesis' criterion locks a new behavior out; the default rule does not") {
  SignificanceConfig thesis;
  thesis.criterion = Criterion::observed;
  thesis.liveness = false;
  EvidenceStore locked(3, thesis);
  teach(locked, 0, 2000);
  CHECK(locked.counts()[0] == 22.0);
  teach(locked, 1, 2000);
  CHECK(locked.counts()[1] == 0.0);  // E ~ 7e-7 < theta for every "left", forever

  EvidenceStore store(3, SignificanceConfig{});
  teach(store, 0, 2000);
  CHECK(offers_until_argmax(store, 1, 2000) > 0);
}

TEST_CASE("liveness: a persistent new behavior becomes the argmax for every theta, u, m and criterion") {
  for (double theta : {1e-12, 1e-6, 1e-3, 0.1}) {
    for (double u : {0.5, 0.3, 0.1, 0.02}) {
      for (int m : {2, 3, 5, 8, 16}) {
        for (Criterion criterion : {Criterion::observed, Criterion::decision}) {
          SignificanceConfig rule;
          rule.theta = theta;
          rule.u = u;
          rule.criterion = criterion;
          EvidenceStore store(m, rule);
          teach(store, 0, 3000);
          CAPTURE(theta);
          CAPTURE(u);
          CAPTURE(m);
          const int took = offers_until_argmax(store, m - 1, 100000);
          REQUIRE(took > 0);
          teach(store, m - 1, 200);  // and it stays the argmax
          CHECK(unique_argmax(store.counts()) == m - 1);
        }
      }
    }
  }
}

TEST_CASE("the stored count is bounded and adaptation does not depend on how long the old behavior was taught") {
  const int minute = 20 * 60, hour = 20 * 3600;
  EvidenceStore short_store(3, SignificanceConfig{}), long_store(3, SignificanceConfig{});
  teach(short_store, 0, minute);
  const double after_minute = short_store.total();
  teach(long_store, 0, hour);
  CHECK(long_store.total() == after_minute);  // stopped growing
  CHECK(offers_until_argmax(short_store, 1, hour) == offers_until_argmax(long_store, 1, 2 * hour));

  EvidenceStore all_short(3, KeepAll{}), all_long(3, KeepAll{});
  teach(all_short, 0, minute);
  teach(all_long, 0, hour);
  CHECK(all_long.total() == hour);
  CHECK(offers_until_argmax(all_short, 1, 3 * hour) == minute + 1);
  CHECK(offers_until_argmax(all_long, 1, 3 * hour) == hour + 1);
}

TEST_CASE("switch forgetting deletes the oldest datum of another behavior; a verdict reports it") {
  EvidenceStore store(3, SignificanceConfig{});
  teach(store, 0, 100);
  REQUIRE(store.data().front().behavior == 0);
  const Verdict v = store.offer(2);
  CHECK(v.kept);
  CHECK_FALSE(v.guarded);  // under "decision" the contradiction is significant by itself (E ~ 8e-6)
  CHECK(v.change >= 1e-6);
  CHECK(v.evicted == 0);
  CHECK(v.change > 0.0);
  CHECK(store.counts()[0] == 21.0);
  CHECK(store.counts()[2] == 1.0);
  CHECK(store.data().back().behavior == 2);
  CHECK(store.data().back().offer == 100);

  SignificanceConfig observed;
  observed.criterion = Criterion::observed;
  EvidenceStore guarded(3, observed);
  teach(guarded, 0, 100);
  const Verdict g = guarded.offer(1);
  CHECK(g.change < 1e-6);  // the thesis' E alone would discard it ...
  CHECK(g.guarded);        // ... the liveness guard keeps it
  CHECK(g.kept);
}

TEST_CASE("forget none keeps old data; capacity bounds the store") {
  SignificanceConfig keep_old;
  keep_old.forget = Forget::none;
  EvidenceStore store(3, keep_old);
  teach(store, 0, 500);
  teach(store, 1, 500);
  CHECK(store.counts()[0] == 22.0);
  CHECK(store.counts()[1] > 22.0);

  SignificanceConfig capped;
  capped.capacity = 5;
  EvidenceStore small(2, capped);
  teach(small, 0, 100);
  CHECK(small.total() == 5.0);
  CHECK(small.data().size() == 5);
}

TEST_CASE("window and forgetting baselines") {
  EvidenceStore window(3, Window{10});
  teach(window, 0, 50);
  teach(window, 1, 4);
  CHECK(window.counts()[0] == 6.0);
  CHECK(window.counts()[1] == 4.0);
  const Verdict w = window.offer(2);
  CHECK(w.evicted == 0);
  CHECK(std::isnan(w.change));

  EvidenceStore forgetting(2, Forgetting{0.5});
  teach(forgetting, 0, 60);
  CHECK(forgetting.counts()[0] == doctest::Approx(2.0));  // geometric series 1 + 1/2 + ...
  forgetting.offer(1);
  CHECK(forgetting.counts()[0] == doctest::Approx(1.0));
  CHECK(forgetting.counts()[1] == doctest::Approx(1.0));
}

TEST_CASE("restore reproduces a store, and bad contents are refused") {
  EvidenceStore a(3, SignificanceConfig{});
  teach(a, 0, 40);
  teach(a, 1, 5);
  EvidenceStore b(3, SignificanceConfig{});
  b.restore(a.data(), a.counts(), a.offers());
  for (int i = 0; i < 30; ++i) {
    const Verdict va = a.offer(i % 3 == 0 ? 2 : 1), vb = b.offer(i % 3 == 0 ? 2 : 1);
    CHECK(va.kept == vb.kept);
    CHECK(va.change == vb.change);
    CHECK(va.evicted == vb.evicted);
  }
  Eigen::Vector3d wrong(1.0, 0.0, 0.0);
  CHECK_THROWS_AS(b.restore(a.data(), wrong, a.offers()), std::invalid_argument);
}

TEST_CASE("bad rules and behaviors are refused with clear messages") {
  SignificanceConfig bad_theta;
  bad_theta.theta = 1.0;
  CHECK_THROWS_WITH_AS(EvidenceStore(3, bad_theta), doctest::Contains("0 < theta < 1"), std::invalid_argument);
  SignificanceConfig bad_u;
  bad_u.u = 0.6;
  CHECK_THROWS_WITH_AS(EvidenceStore(3, bad_u), doctest::Contains("0 < u <= 0.5"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(EvidenceStore(1, KeepAll{}), doctest::Contains("m must be >= 2"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(EvidenceStore(3, Window{0}), doctest::Contains("n must be >= 1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(EvidenceStore(3, Forgetting{1.5}), doctest::Contains("0 < decay <= 1"), std::invalid_argument);
  EvidenceStore store(3, KeepAll{});
  CHECK_THROWS_WITH_AS(store.offer(3), doctest::Contains("[0, 3)"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_criterion("bogus"), doctest::Contains("'observed', 'decision'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_estimator("map"), doctest::Contains("'mean', 'ml'"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_forget("all"), doctest::Contains("'switch', 'none'"), std::invalid_argument);
}
