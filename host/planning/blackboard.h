#pragma once
// The blackboard of paper 000 section 2.3 (Figure 6): agents post path suggestions from the
// robot's configuration to the current goal; one agent may replace another's suggestion with a
// better one; path annotation re-checks every suggestion against each new snapshot (valid,
// segment speeds, duration); path choice reads the fastest valid one. Every operation takes the
// board's lock briefly and copies: agents and the annotator work on copies, never under it.
#include <cstdint>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "host/planning/path_timing.h"

namespace hg {

inline constexpr uint64_t kNeverChecked = std::numeric_limits<uint64_t>::max();

struct PathSuggestion {
  uint64_t id = 0;            // given by the board
  std::string agent;
  uint32_t goal = 0;          // index into the task's goals
  std::vector<Config> waypoints;
  uint64_t replaced = 0;      // the suggestion this one replaced (0: none)
  // The annotation: against snapshot `checkedFrame`, whether every segment is certified free,
  // each segment's guaranteed clearance (m) and speed cap (fraction of full speed), and the
  // time from rest at the first waypoint to rest at the goal (infinite while a segment's cap is
  // 0: valid, but the robot would wait on it).
  uint64_t checkedFrame = kNeverChecked;
  bool valid = false;
  std::vector<double> clearance, caps;
  double duration = std::numeric_limits<double>::infinity();
  uint32_t queries = 0;  // distance queries the last annotation made
};

struct BlackboardCounts {
  uint64_t posted = 0, replaced = 0, retired = 0, pruned = 0;
};

class Blackboard {
 public:
  // Posts a suggestion; returns its id.
  uint64_t post(PathSuggestion s);
  // Replaces suggestion `old` by `s` when `old` is still on the board and `s` is valid and
  // faster than its annotation; returns the new id, or 0 when it did not replace.
  uint64_t replace(uint64_t old, PathSuggestion s);
  // Writes an annotation back (by id; nothing if the suggestion left the board meanwhile).
  void annotate(const PathSuggestion& s);
  std::vector<PathSuggestion> all() const;
  std::vector<PathSuggestion> forGoal(uint32_t goal) const;
  // Drops every suggestion for a goal (reached, or no longer wanted).
  void retireGoal(uint32_t goal);
  // Keeps at most `keep` suggestions per goal: the valid ones by duration first, then the most
  // recently posted.
  void prune(size_t keep);
  size_t size() const;
  BlackboardCounts counts() const;

 private:
  mutable std::mutex m_;
  std::vector<PathSuggestion> items_;
  uint64_t next_ = 1;
  BlackboardCounts counts_;
};

}  // namespace hg
