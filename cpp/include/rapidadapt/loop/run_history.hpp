#pragma once
// What a Run keeps of its ticks (design.md §7.1), in memory that grows with the number of changes,
// not of ticks: the columns a resume replays, run-length encoded, and the summary's measures
// computed as the ticks come (each switch's state is a few numbers).
#include <cstdint>
#include <string>
#include <vector>

#include "rapidadapt/loop/scenario.hpp"

namespace rapidadapt {

// A per-tick column of small integers in [-1, values - 2], run-length encoded. The text form is the
// one a run checkpoint holds: each run is the token (count - 1) * values + (value + 1), written as a
// varint of 5-bit digits, low digits first, in the characters A-Z a-z 0-9 + / (the first 32 end a
// token, the last 32 continue it). Actions that change every few ticks take about a byte per change.
class RunLengthColumn {
 public:
  explicit RunLengthColumn(int values = 4);

  void push(int value) { push_run(value, 1); }
  void push_run(int value, std::int64_t count);  // merges with the last run when the value is the same
  std::int64_t size() const { return size_; }
  int values() const { return values_; }
  std::size_t runs() const { return runs_ + (count_ > 0 ? 1 : 0); }
  std::size_t bytes() const { return text_.capacity(); }  // the storage (for tests of memory)
  std::string text() const;  // the checkpoint form (the finished runs and the open one)
  // Rebuilds a column from text(); std::invalid_argument naming what is wrong (a character, a value
  // out of range, a token too long).
  static RunLengthColumn from_text(const std::string& text, int values);

  // Reads the column tick by tick from the start.
  class Cursor {
   public:
    explicit Cursor(const RunLengthColumn& column) : column_(&column) {}
    int next();  // the next tick's value; std::out_of_range past the end
   private:
    const RunLengthColumn* column_;
    std::size_t pos_ = 0;
    std::int64_t left_ = 0;
    int value_ = 0;
    bool in_open_ = false;
  };

 private:
  void write_token(int value, std::int64_t count);
  int values_;
  std::string text_;          // the finished runs
  std::size_t runs_ = 0;
  int value_ = 0;             // the open (last) run
  std::int64_t count_ = 0;
  std::int64_t size_ = 0;
};

// One tick's values the summary measures need.
struct TickRecord {
  int predicted = -1, intended = -1, alternative = -1;  // policies (design.md §9)
  int prior_choice = -1, kept_label = -1;               // preferences: unique argmax of P(B); kept datum's label or -1
};

// The summary's per-switch measures (adaptation, settle) computed tick by tick, equal to
// adaptation_ticks, settle_ticks and policy_adaptation_ticks (measures.hpp) on the full columns.
class RunMeasures {
 public:
  struct Switch {
    std::int64_t begin = 0, limit = 0;  // the ticks [begin, limit) the switch's period covers at most
    int label = 0;
    std::string name;
    // preferences
    std::int64_t run_start = -1;  // where the current run of choice == label began (-1: not in one)
    std::int64_t last_kept = -1;  // the last tick whose kept datum was of `label`
    // policies
    std::int64_t informative = 0;  // informative ticks seen
    std::vector<std::int64_t> ring_tick;  // the last `window` informative ticks and whether the robot agreed
    std::vector<char> ring_agree;
    std::int64_t agree = 0;
    std::int64_t from_tick = -1;  // the first informative tick of the final run of good windows (-1: none)
  };
  static constexpr long kWindow = 20;
  static constexpr double kLevel = 0.95;

  explicit RunMeasures(const ScenarioSpec& spec);
  // Ticks in order, from 0.
  void add(std::int64_t tick, const TickRecord& record);
  // Each switch reached by `ticks` ticks: its adaptation and settle ticks (-1: never) and period length.
  struct Result {
    std::int64_t begin, end;
    int label;
    std::string name;
    long adaptation_ticks, settle_ticks;  // settle_ticks: preferences only
  };
  std::vector<Result> results(std::int64_t ticks) const;
  bool policy() const { return policy_; }

  std::string state_json() const;
  // Restores state_json() for a run of `ticks` ticks; std::invalid_argument when it does not fit.
  void restore_state(const std::string& text, std::int64_t ticks);

 private:
  void add_to(Switch& s, std::int64_t tick, const TickRecord& record) const;
  bool policy_;
  std::vector<Switch> switches_;
};

}  // namespace rapidadapt
