#pragma once
// Busy agents for speed-aware placement when every brick costs the same c (issue #12): each
// agent's projected finish of one more brick, key = done + c * seconds_per_cost, is then a
// fixed number while it is busy, so "the agent free first (then lowest id) among those with
// done >= now and key < T" is a prefix query on a treap ordered by key and augmented with
// the least (done, id) below each node: O(log A), however the speeds are spread. Agents are
// dropped once overdue (done < now; now never decreases). An agent a deferred brick waits for
// is hidden rather than taken out (no rebalancing, the same path refreshed twice). Priorities
// come from the agent id (splitmix64), so the structure is deterministic.
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <tuple>
#include <utility>
#include <vector>

#include "scheduler/events.h"

namespace bc::sched {

class BusyIndex {
 public:
  using Entry = std::pair<double, AgentId>;  // (done, agent)

  void insert(AgentId a, double done, double key) {
    grow(a);
    Node& n = nodes_[a];
    n = Node{};
    n.key = key;
    n.done = done;
    n.prio = priority(a);
    n.best = {done, a};
    n.shown = 1;
    n.member = true;
    n.generation = ++generation_;
    by_done_.push({done, a, n.generation});
    root_ = insert_at(root_, a);
  }

  void erase(AgentId a) {
    if (!member(a)) return;
    root_ = erase_at(root_, a);
    nodes_[a].member = false;
  }

  // Hidden members are passed over by earliest_below until shown again.
  void set_hidden(AgentId a, bool hidden) {
    if (!member(a) || nodes_[a].hidden == hidden) return;
    nodes_[a].hidden = hidden;
    refresh_path(root_, a);
  }

  // Forget the agents projected to be done before now: they no longer qualify, ever, for
  // this job (now never decreases).
  void drop_overdue(double now) {
    while (!by_done_.empty() && std::get<0>(by_done_.top()) < now) {
      const auto [done, a, generation] = by_done_.top();
      by_done_.pop();
      if (member(a) && nodes_[a].generation == generation) erase(a);
    }
  }

  // The least (done, agent) among shown members with key < limit, into out; false if none.
  bool earliest_below(double limit, Entry& out) const {
    out = kNone;
    for (AgentId n = root_; n != kNoAgent;) {
      const Node& x = nodes_[n];
      if (x.key < limit) {
        if (x.left != kNoAgent) out = std::min(out, nodes_[x.left].best);
        if (!x.hidden) out = std::min(out, Entry{x.done, n});
        n = x.right;
      } else {
        n = x.left;
      }
    }
    return out != kNone;
  }

  // How many shown members have key < limit.
  std::int32_t count_below(double limit) const {
    std::int32_t n = 0;
    for (AgentId t = root_; t != kNoAgent;) {
      const Node& x = nodes_[t];
      if (x.key < limit) {
        n += (x.left != kNoAgent ? nodes_[x.left].shown : 0) + (x.hidden ? 0 : 1);
        t = x.right;
      } else {
        t = x.left;
      }
    }
    return n;
  }

 private:
  struct Node {
    double key = 0;
    double done = 0;
    std::uint64_t prio = 0;
    AgentId left = kNoAgent;
    AgentId right = kNoAgent;
    Entry best{0, kNoAgent};       // least (done, agent) shown in this subtree; kNone: none
    std::int32_t shown = 0;        // members shown in this subtree
    std::uint64_t generation = 0;  // tells a live by_done_ entry from a stale one
    bool member = false;
    bool hidden = false;
  };
  static constexpr Entry kNone{std::numeric_limits<double>::infinity(), std::numeric_limits<AgentId>::max()};

  bool member(AgentId a) const { return a >= 0 && static_cast<std::size_t>(a) < nodes_.size() && nodes_[a].member; }
  void refresh_path(AgentId t, AgentId a) {
    if (t != a) refresh_path(before(a, t) ? nodes_[t].left : nodes_[t].right, a);
    pull(t);
  }
  static std::uint64_t priority(AgentId a) {
    std::uint64_t z = static_cast<std::uint64_t>(a) + 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Treap order: (key, agent), so equal keys are distinct nodes.
  bool before(AgentId x, AgentId y) const {
    return nodes_[x].key < nodes_[y].key || (nodes_[x].key == nodes_[y].key && x < y);
  }
  void grow(AgentId a) {
    if (static_cast<std::size_t>(a) >= nodes_.size()) nodes_.resize(a + 1);
  }
  void pull(AgentId n) {
    Node& x = nodes_[n];
    x.best = x.hidden ? kNone : Entry{x.done, n};
    x.shown = x.hidden ? 0 : 1;
    if (x.left != kNoAgent) {
      x.best = std::min(x.best, nodes_[x.left].best);
      x.shown += nodes_[x.left].shown;
    }
    if (x.right != kNoAgent) {
      x.best = std::min(x.best, nodes_[x.right].best);
      x.shown += nodes_[x.right].shown;
    }
  }
  // Split t into (< pivot, >= pivot) in treap order.
  void split(AgentId t, AgentId pivot, AgentId& l, AgentId& r) {
    if (t == kNoAgent) {
      l = r = kNoAgent;
      return;
    }
    if (before(t, pivot)) {
      split(nodes_[t].right, pivot, nodes_[t].right, r);
      l = t;
    } else {
      split(nodes_[t].left, pivot, l, nodes_[t].left);
      r = t;
    }
    pull(t);
  }
  AgentId merge(AgentId l, AgentId r) {
    if (l == kNoAgent) return r;
    if (r == kNoAgent) return l;
    if (nodes_[l].prio > nodes_[r].prio) {
      nodes_[l].right = merge(nodes_[l].right, r);
      pull(l);
      return l;
    }
    nodes_[r].left = merge(l, nodes_[r].left);
    pull(r);
    return r;
  }
  AgentId insert_at(AgentId t, AgentId a) {
    if (t == kNoAgent) return a;
    if (nodes_[a].prio > nodes_[t].prio) {
      split(t, a, nodes_[a].left, nodes_[a].right);
      pull(a);
      return a;
    }
    if (before(a, t))
      nodes_[t].left = insert_at(nodes_[t].left, a);
    else
      nodes_[t].right = insert_at(nodes_[t].right, a);
    pull(t);
    return t;
  }
  AgentId erase_at(AgentId t, AgentId a) {
    if (t == a) return merge(nodes_[t].left, nodes_[t].right);
    if (before(a, t))
      nodes_[t].left = erase_at(nodes_[t].left, a);
    else
      nodes_[t].right = erase_at(nodes_[t].right, a);
    pull(t);
    return t;
  }

  std::vector<Node> nodes_;
  AgentId root_ = kNoAgent;
  std::uint64_t generation_ = 0;
  using Due = std::tuple<double, AgentId, std::uint64_t>;  // (done, agent, generation)
  // Members by projected end, to drop the overdue; entries of erased members go stale.
  std::priority_queue<Due, std::vector<Due>, std::greater<>> by_done_;
};

}  // namespace bc::sched
