#pragma once
// The obstacle-flag scheduler (contract §6, §7; the paper's sections 4.1-4.4): events in,
// decisions out. The caller passes the time with every call and carries out the decisions;
// the scheduler keeps no clock, does no I/O and has no global state, so the simulator and the
// ZeroMQ manager drive the very same object.
//
// Cost: obstacle flags, obscure counts and the count of unsent front neighbours are updated in
// O(1) per neighbour; the next brick comes from a lazy heap in O(log n); the idle agents are
// kept fastest first in O(log A). When every brick costs the same, speed-aware placement asks
// a BusyIndex in O(log A) (else it walks speed classes), and (without EH) the eligible bricks
// sit in RankTrees, so a dispatch passes over the bricks it defers in O(log n), not one by one.
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "scheduler/busy_index.h"
#include "scheduler/events.h"
#include "scheduler/policy.h"
#include "scheduler/rank_heap.h"
#include "scheduler/rank_tree.h"
#include "scheduler/running_median.h"
#include "scheduler/visibility_dag.h"

namespace bc::sched {

enum class BrickState : std::uint8_t {
  kPending,      // not being rendered (never sent, or every copy was lost)
  kInFlight,     // at least one copy is being rendered
  kHeld,         // its tile came back before it was combinable: the manager holds it
  kCompositing,  // a Composite decision was made; waiting for kComposited
  kComposited,
  kSkipped,
};

constexpr std::int32_t kNoGroup = -1;

struct SchedulerConfig {
  PolicyConfig policy;
  std::vector<double> brick_cost;         // per brick, in cost units; empty: 1 each
  std::vector<std::uint64_t> tile_bytes;  // per brick; empty: 0 each
  std::uint64_t held_budget_bytes = std::numeric_limits<std::uint64_t>::max();
  double min_send_interval_s = 0;  // manager submission rate limit (1 / jobs per s)
  double expected_transfer_s = 0;  // per job, both ways: used only in projections
  // Bricks stay where they are (docs/scheduling.md, affinity): per brick, the group of the
  // agent that holds its data from an earlier frame (kNoGroup: none); empty: no brick is held.
  // The fastest idle agent of that group gets the brick instead of the fastest idle agent when
  // it is expected to finish no later once the other pays fetch_s to read the brick; and the
  // brick waits for a busy agent of that group projected to finish it no later that way.
  std::vector<std::int32_t> home;
  double fetch_s = 0;  // 0: the holder only where the speeds tie
  // Tests only: place by scanning every agent and pass over bricks one by one from the heaps,
  // the definition the indexes and the bulk dispatch must agree with.
  bool scan_placement = false;
};

class Scheduler {
 public:
  Scheduler(const VisibilityDag& dag, SchedulerConfig config);

  // Feed one event at time `now` (seconds, never decreasing); the decisions it leads to are
  // appended to `out`, in the order to carry them out.
  void handle(double now, const Event& event, std::vector<Decision>& out);
  // The same for several events at one time, with one dispatch after the last: agents that
  // join together (a frame's pool) are all there when the first brick is placed.
  void handle_all(double now, const std::vector<Event>& events, std::vector<Decision>& out);
  // Re-examine time-driven rules (rate limit, stragglers) at `now`.
  void tick(double now, std::vector<Decision>& out);
  // When tick() may next have something to do, if ever.
  std::optional<double> next_wakeup() const;

  bool done() const { return finished_ == dag_.brick_count(); }
  BrickState state(BrickId b) const { return bricks_[b].state; }
  std::uint8_t flag(BrickId b) const { return bricks_[b].flag; }
  std::uint64_t held_bytes() const { return held_bytes_; }
  // Budget set aside for copies in flight whose tiles may come back before they are combinable.
  std::uint64_t reserved_bytes() const { return committed_bytes_ - held_bytes_; }
  std::uint64_t peak_held_bytes() const { return peak_held_bytes_; }
  std::int32_t held_tiles() const { return held_tiles_; }
  std::int32_t peak_held_tiles() const { return peak_held_tiles_; }
  std::int32_t backup_count() const { return backups_sent_; }
  std::int32_t rescue_count() const { return rescues_sent_; }
  std::int32_t drop_count() const { return drops_; }
  // Agent-seconds between sending and receiving the copies whose tiles were dropped (the
  // manager's stats report it; the simulator counts the exact computing seconds itself).
  double dropped_agent_seconds() const { return dropped_agent_s_; }
  // Live copies of one brick at most: primary, one backup, one rescue (the trace's max_copies).
  static constexpr int max_copies() { return kMaxCopies; }
  const VisibilityDag& dag() const { return dag_; }
  const SchedulerConfig& config() const { return config_; }
  // The policy's priority order: rank 0 is sent first among eligible bricks.
  std::int32_t rank(BrickId b) const { return rank_of_[b]; }

 private:
  static constexpr int kMaxCopies = 5;  // primary, one backup, one rescue; more in the end game

  struct BrickInfo {
    BrickState state = BrickState::kPending;
    std::uint8_t flag = 0;          // contract §6 obstacle flag
    std::uint8_t unsent_front = 0;  // front neighbours still kPending
    std::uint8_t copies = 0;
    std::uint32_t sends = 0;  // times it went from pending to in flight
    bool backup_sent = false;
    bool rescue_sent = false;
    bool reserved = false;            // counted in committed_bytes_
    bool dropped = false;             // its tile was dropped once for want of budget
    bool optimistic = false;          // speculative, in flight, unreserved: watched by risk_heap_
    double risk_key = 0;              // its live risk_heap_ entry; kInf: none; < 0: in at_risk_full_
    std::int64_t optimistic_seq = 0;  // when it became optimistic (the order of examination)
    // Its entry in spec_tree_: the latest expected composite time of its unfinished fronts
    // (-inf: reserved, goes whatever the budget; inf: dropped, never without a reservation),
    // and that again while no front is overdue (fresh), else inf.
    bool in_spec_tree = false;
    double fronts_last = 0;
    double fronts_last_fresh = 0;
    double fronts_first = 0;  // the earliest of those times: when it stops being fresh
    std::array<AgentId, kMaxCopies> agents{kNoAgent, kNoAgent, kNoAgent, kNoAgent, kNoAgent};
  };

  struct AgentInfo {
    bool joined = false;
    bool lost = false;
    bool paused = false;  // paused or silent
    double seconds_per_cost = 1;
    BrickId job = kNoBrick;
    CopyKind copy = CopyKind::kPrimary;
    double sent_at = 0;
    double expected_done = 0;
    bool in_busy = false;  // in busy_by_class_[busy_class]
    int busy_class = 0;
    double declared_spc = 1;   // as joined (or last kAgentSpeed)
    double measured_s = 0;     // sum over its used results of send-to-result less transfer
    double measured_cost = 0;  // sum of those results' brick costs
    double joined_at = 0;
    double paused_at = 0;           // when its current pause (or silence) began
    bool joined_paused = false;     // its current pause began before it joined: its length is unknown
    double pause_s = 0;             // sum of its pauses that ended (resumed)
    double pause_len_s = 0;         // the same, less any that began before it joined
    std::int32_t pauses = 0;        // how many of those
    double job_paused_s = 0;        // known paused time since its job was sent (pauses that ended)
    double worked_s = 0;            // sum over its used results of send-to-result less known pauses and transfer
    std::int32_t group = kNoGroup;  // what holds bricks for it (Event::group): one process's slots
  };

  double cost(BrickId b) const { return config_.brick_cost.empty() ? 1.0 : config_.brick_cost[b]; }
  std::uint64_t tile(BrickId b) const { return config_.tile_bytes.empty() ? 0 : config_.tile_bytes[b]; }
  double job_time(BrickId b, AgentId a) const {
    return cost(b) * agents_[a].seconds_per_cost + config_.expected_transfer_s;
  }
  bool eligible(const AgentInfo& a) const { return a.joined && !a.lost && !a.paused && a.job == kNoBrick; }
  void update_idle(AgentId a);
  void erase_idle(AgentId a);
  // The agent a brick goes to instead of `fastest` (idle, the scheduler's pick): an idle agent
  // of its home group when affinity costs nothing (SchedulerConfig::home).
  AgentId prefer_home(BrickId b, AgentId fastest) const;
  // True when b should wait for a busy agent of its home group instead of going to `to`.
  bool wait_for_home(double now, BrickId b, AgentId to) const;
  void update_speed(AgentInfo& ag);  // seconds_per_cost from the declared and measured figures
  void set_busy_projection(AgentId a, bool busy);

  void offer(BrickId b);  // put b into every heap whose condition it meets
  // bulk_: b's entries in ready_tree_ and spec_tree_ as its state and its fronts stand.
  void refresh_trees(BrickId b);
  void dispatch_bulk(double now, std::vector<Decision>& out);
  std::int32_t pass_over(std::int32_t k);  // the next k candidates of dispatch_bulk: k left
  void leave_pending(BrickId b);
  void enter_pending(BrickId b);
  void clear_front_bit(BrickId back, int axis, std::vector<Decision>& out);
  void on_finished(BrickId b, std::vector<Decision>& out);  // composited or skipped
  void make_combinable_work(BrickId b, std::vector<Decision>& out);
  void release_reservation(BrickId b);
  bool reserve(BrickId b);
  void drop_copy(BrickId b, AgentId a);
  void cancel_copies(BrickId b, AgentId except, std::vector<Decision>& out);
  void send(double now, BrickId b, AgentId a, CopyKind kind, std::vector<Decision>& out);
  void take_job_away(AgentId a);  // the agent's copy is gone (lost, reset)

  BrickId next_candidate(int& heap_used);
  double fronts_expected_composited(double now, BrickId b) const;
  // Busy agents a deferred brick waits for are taken out of busy_by_class_ (hidden in
  // busy_index_; spoken for, when spoken_for is given) until release_spoken() at the end of
  // the dispatch.
  AgentId placement(double now, BrickId b, std::vector<AgentId>* spoken_for);
  // The fastest idle agent of a group holding no copy of b (kNoAgent: none), as
  // (seconds per cost, agent). A group is one agent process, which renders its jobs in order:
  // a second copy there waits behind the first and can never win.
  std::pair<double, AgentId> fastest_idle_apart(BrickId b) const;
  bool group_holds_copy(BrickId b, AgentId a) const;
  // The busy agent placement defers to, if any: the least (projected end, id) among those
  // indexed with end >= now and end + c * its seconds per cost < now + c * spc.
  bool faster_busy(double now, double c, double spc, BusyIndex::Entry& best);
  void release_spoken(std::vector<AgentId>& spoken_for);
  void dispatch(double now, std::vector<Decision>& out);
  void dispatch_rescues(double now, std::vector<Decision>& out, std::vector<AgentId>& spoken_for);
  void dispatch_backups(double now, std::vector<Decision>& out);
  void rekey_stragglers();  // every job in flight into straggle_at_ again, at today's threshold
  bool rate_ok(double now) const;
  // Late reservations: an optimistic copy is re-examined when it may first come back before
  // its front neighbours are composited (risk_time, for the inputs as they stand) and when
  // an input changes (watch(): a copy of it or of a front sent, a front pending again, its
  // agent resumed, the median grown past risk_median_), not at every event.
  void reserve_at_risk(double now);
  bool at_risk(double now, BrickId b) const;
  double risk_time(double now, BrickId b) const;
  void watch(double at, BrickId b);
  void rekey_risks(double now);
  double straggler_threshold(BrickId b, AgentId a) const;
  // In flight with room for one more copy of a kind not yet used (a backup, else the rescue
  // slot), sent once every live copy is late; a rescue copy's brick may still get a backup.
  bool wants_backup(BrickId b) const;
  double late_from(BrickId b) const;  // when every live copy of b is past its straggler threshold
  // When the stuck copies of b (all on paused agents) are expected back, judging by how long
  // their agents' (else the pool's) earlier pauses lasted, else one job: kInf once every pause
  // has lasted longer than that.
  double stuck_copies_back(double now, BrickId b) const;
  double typical_pause(const AgentInfo& ag) const;           // its ended pauses' mean, else the pool's; kInf: none
  double pause_guess(const AgentInfo& ag, BrickId b) const;  // typical_pause, else one job of b
  // Its working seconds per cost: measured without the pauses the manager knew of (measured_speed).
  double working_spc(const AgentInfo& ag) const;
  // When a copy of b sent to idle agent a now is expected back, its owner's share of its time so far counted.
  double rescue_back(double now, BrickId b, AgentId a) const;

  VisibilityDag dag_;
  SchedulerConfig config_;
  std::vector<BrickInfo> bricks_;
  std::vector<AgentInfo> agents_;
  std::vector<std::int32_t> rank_of_;
  std::vector<BrickId> brick_at_;
  RankHeap ready_;                             // pending, flag 0
  RankHeap count_one_;                         // pending, obscure count 1 (dynamic-eh)
  RankHeap speculable_;                        // pending, 0 < count <= k, every front neighbour sent
  std::set<std::pair<double, AgentId>> idle_;  // eligible agents, fastest first
  // The same by group, fastest first within each: kept only when config_.home is given.
  std::set<std::tuple<std::int32_t, double, AgentId>> idle_by_group_;
  std::map<std::int32_t, std::vector<AgentId>> group_members_;  // the same condition; a group is small
  // Agents with a job (not paused), by speed class (see set_busy_projection), then projected end.
  // Bricks of different costs only; with one cost busy_index_ instead.
  std::map<int, std::set<std::pair<double, AgentId>>> busy_by_class_;
  // Speed-aware, every brick costs unit_cost_ (and not scan_placement): busy_index_ serves.
  bool busy_indexed_ = false;
  double unit_cost_ = 1;
  BusyIndex busy_index_;
  // busy_indexed_ without EH: the ready and speculable bricks in rank trees instead of heaps,
  // so that a dispatch passes over the bricks it defers by counting (to busy agents) or by one
  // search (those that would need a reservation the budget cannot give), not one by one.
  // During a dispatch ranks below the cursors have been passed over; bricks that join below
  // a cursor meanwhile are candidates first (late, ascending), as they would be in a heap.
  bool bulk_ = false;
  bool dispatching_ = false;
  bool batching_ = false;  // in handle_all: no dispatch until its last event
  RankTree ready_tree_, spec_tree_;
  std::int32_t ready_cur_ = 0, spec_cur_ = 0;
  std::vector<std::int32_t> ready_late_, spec_late_;
  // (fronts_first, brick): when a speculable brick gets an overdue front.
  std::priority_queue<std::pair<double, BrickId>, std::vector<std::pair<double, BrickId>>, std::greater<>> fresh_until_;
  // Primaries and backups in flight, by the time they become stragglers.
  std::priority_queue<std::pair<double, BrickId>, std::vector<std::pair<double, BrickId>>, std::greater<>> straggle_at_;
  // Past the threshold, waiting for a suitable idle agent: (brick, its sends then), so an entry
  // left behind (unwalked while none could go) never stands for a later flight of the brick.
  std::vector<std::pair<BrickId, std::uint32_t>> stragglers_;
  std::size_t stragglers_head_ = 0;  // entries before it are gone
  std::deque<BrickId> rescue_queue_;
  double pool_pause_s_ = 0;  // every agent's ended pauses: the fallback for one with none
  std::int32_t pool_pauses_ = 0;
  double rescue_wakeup_ = std::numeric_limits<double>::infinity();  // a waiting rescue's pause turns long
  RunningMedian time_per_cost_;
  std::vector<std::int32_t> level_left_;  // bricks of each level not yet composited or skipped
  std::int32_t lowest_open_level_ = 0;
  std::int32_t finished_ = 0;
  std::int32_t pending_ = 0;        // bricks kPending
  std::int32_t ready_pending_ = 0;  // of those, with flag 0
  bool end_game_ = false;           // nothing pending: dispatch_backups re-keyed every job in flight
  // The largest median any straggler key in straggle_at_ was set with (infinite: set with no
  // median yet, from the job's own time); once the median falls well below it, every job in
  // flight is re-keyed (a key set too late leaves a slow agent's job without a backup).
  double straggle_median_ = 0;
  std::uint64_t committed_bytes_ = 0;  // held tiles plus tiles reserved for speculative copies
  std::uint64_t held_bytes_ = 0;
  std::uint64_t peak_held_bytes_ = 0;
  std::int32_t held_tiles_ = 0;
  std::int32_t peak_held_tiles_ = 0;
  std::int32_t backups_sent_ = 0;
  std::int32_t rescues_sent_ = 0;
  std::int32_t drops_ = 0;
  double dropped_agent_s_ = 0;
  // Speculative copies in flight without a reservation (expected back after their front
  // neighbours are composited) are re-examined as the expectation changes and reserved late
  // when it breaks (a front neighbour overdue or on a paused agent), so the tile can be held.
  std::vector<std::pair<double, BrickId>> risk_heap_;  // (when to re-examine, brick), min-heap
  // At risk, but the budget was full: re-tried, in the order they were sent, as it frees.
  std::set<std::pair<std::int64_t, BrickId>> at_risk_full_;
  std::uint64_t min_tile_ = 0;            // the smallest tile: less budget left fits nothing
  std::uint64_t at_risk_full_level_ = 0;  // committed_bytes_ at which those last failed
  double risk_median_ = 0;                // >= the median the keys were computed with
  std::int64_t optimistic_seq_ = 0;
  // Speculation: when each sent brick is expected to be composited (its own expected return,
  // or its front neighbours' expected composite time, whichever is later). A speculative
  // copy reserves budget only when it is expected to return before it is combinable.
  std::vector<double> expect_composited_;
  bool sent_any_ = false;
  double last_send_ = 0;
  double deferral_wakeup_ = std::numeric_limits<double>::infinity();
  double backup_wakeup_ = std::numeric_limits<double>::infinity();
  double fastest_spc_ = std::numeric_limits<double>::infinity();  // over every agent that joined
  double last_now_ = 0;
};

}  // namespace bc::sched
