#include "host/planning/blackboard.h"

#include <algorithm>
#include <map>

namespace hg {

uint64_t Blackboard::post(PathSuggestion s) {
  std::lock_guard<std::mutex> lock(m_);
  s.id = next_++;
  ++counts_.posted;
  items_.push_back(std::move(s));
  return items_.back().id;
}

uint64_t Blackboard::replace(uint64_t old, PathSuggestion s) {
  std::lock_guard<std::mutex> lock(m_);
  auto it = std::find_if(items_.begin(), items_.end(), [&](const PathSuggestion& p) { return p.id == old; });
  if (it == items_.end() || !s.valid || (it->valid && !(s.duration < it->duration))) return 0;
  s.id = next_++;
  s.replaced = old;
  *it = std::move(s);
  ++counts_.replaced;
  return it->id;
}

void Blackboard::annotate(const PathSuggestion& s) {
  std::lock_guard<std::mutex> lock(m_);
  for (PathSuggestion& p : items_)
    if (p.id == s.id) {
      p.checkedFrame = s.checkedFrame;
      p.valid = s.valid;
      p.clearance = s.clearance;
      p.caps = s.caps;
      p.duration = s.duration;
      p.queries = s.queries;
    }
}

std::vector<PathSuggestion> Blackboard::all() const {
  std::lock_guard<std::mutex> lock(m_);
  return items_;
}

std::vector<PathSuggestion> Blackboard::forGoal(uint32_t goal) const {
  std::lock_guard<std::mutex> lock(m_);
  std::vector<PathSuggestion> out;
  for (const PathSuggestion& p : items_)
    if (p.goal == goal) out.push_back(p);
  return out;
}

void Blackboard::retireGoal(uint32_t goal) {
  std::lock_guard<std::mutex> lock(m_);
  const size_t before = items_.size();
  std::erase_if(items_, [&](const PathSuggestion& p) { return p.goal == goal; });
  counts_.retired += before - items_.size();
}

void Blackboard::prune(size_t keep) {
  std::lock_guard<std::mutex> lock(m_);
  std::map<uint32_t, std::vector<size_t>> byGoal;
  for (size_t i = 0; i < items_.size(); ++i) byGoal[items_[i].goal].push_back(i);
  std::vector<bool> drop(items_.size(), false);
  for (auto& [goal, idx] : byGoal) {
    if (idx.size() <= keep) continue;
    std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
      const PathSuggestion &p = items_[a], &q = items_[b];
      if (p.valid != q.valid) return p.valid;
      if (p.valid && p.duration != q.duration) return p.duration < q.duration;
      return p.id > q.id;
    });
    for (size_t k = keep; k < idx.size(); ++k) drop[idx[k]] = true;
  }
  size_t w = 0;
  for (size_t i = 0; i < items_.size(); ++i) {
    if (drop[i]) {
      ++counts_.pruned;
      continue;
    }
    if (w != i) items_[w] = std::move(items_[i]);
    ++w;
  }
  items_.resize(w);
}

size_t Blackboard::size() const {
  std::lock_guard<std::mutex> lock(m_);
  return items_.size();
}

BlackboardCounts Blackboard::counts() const {
  std::lock_guard<std::mutex> lock(m_);
  return counts_;
}

}  // namespace hg
