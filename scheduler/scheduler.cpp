#include "scheduler/scheduler.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bc::sched {

const char* to_string(CopyKind k) {
  switch (k) {
    case CopyKind::kPrimary:
      return "primary";
    case CopyKind::kBackup:
      return "backup";
    case CopyKind::kRescue:
      return "rescue";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Times are sums of seconds; a wake-up computed as a sum must count as reached.
constexpr double kTimeSlack = 1e-9;
// The median must fall below 1 / this of the one the straggler keys were set with to re-key them.
constexpr double kStraggleRekey = 1.1;

std::vector<std::int32_t> priority_rank(const VisibilityDag& dag, const SchedulerConfig& cfg) {
  const std::int32_t n = dag.brick_count();
  std::vector<BrickId> order = dag.topological_order();  // level, then id
  if (cfg.policy.priority == Priority::kCriticalPath && !cfg.policy.level_barrier) {
    // Bottom level: the brick's cost plus the costliest chain of back neighbours behind it.
    std::vector<double> bottom(n, 0.0);
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
      const BrickId b = *it;
      double behind = 0;
      for (BrickId c : dag.back(b))
        if (c != kNoBrick) behind = std::max(behind, bottom[c]);
      bottom[b] = (cfg.brick_cost.empty() ? 1.0 : cfg.brick_cost[b]) + behind;
    }
    std::stable_sort(order.begin(), order.end(), [&](BrickId x, BrickId y) { return bottom[x] > bottom[y]; });
  }
  std::vector<std::int32_t> rank(n);
  for (std::int32_t r = 0; r < n; ++r) rank[order[r]] = r;
  return rank;
}

std::vector<BrickId> invert(const std::vector<std::int32_t>& rank) {
  std::vector<BrickId> at(rank.size());
  for (std::size_t b = 0; b < rank.size(); ++b) at[rank[b]] = static_cast<BrickId>(b);
  return at;
}

}  // namespace

Scheduler::Scheduler(const VisibilityDag& dag, SchedulerConfig config)
    : dag_(dag),
      config_(std::move(config)),
      bricks_(dag_.brick_count()),
      rank_of_(priority_rank(dag_, config_)),
      brick_at_(invert(rank_of_)),
      ready_(rank_of_, brick_at_),
      count_one_(rank_of_, brick_at_),
      speculable_(rank_of_, brick_at_),
      ready_tree_(dag_.brick_count()),
      spec_tree_(dag_.brick_count()),
      level_left_(dag_.level_count(), 0),
      pending_(dag_.brick_count()),
      expect_composited_(dag_.brick_count(), 0.0) {
  const auto n = static_cast<std::size_t>(dag_.brick_count());
  if (!config_.brick_cost.empty() && config_.brick_cost.size() != n)
    throw std::invalid_argument("Scheduler: brick_cost has " + std::to_string(config_.brick_cost.size()) +
                                " entries for " + std::to_string(n) + " bricks");
  if (!config_.tile_bytes.empty() && config_.tile_bytes.size() != n)
    throw std::invalid_argument("Scheduler: tile_bytes has " + std::to_string(config_.tile_bytes.size()) +
                                " entries for " + std::to_string(n) + " bricks");
  if (!config_.home.empty() && config_.home.size() != n)
    throw std::invalid_argument("Scheduler: home has " + std::to_string(config_.home.size()) + " entries for " +
                                std::to_string(n) + " bricks");
  if (!(config_.fetch_s >= 0)) throw std::invalid_argument("Scheduler: fetch_s must be >= 0");
  for (BrickId b = 0; b < dag_.brick_count(); ++b) {
    bricks_[b].flag = dag_.initial_flag(b);
    ready_pending_ += bricks_[b].flag == 0;
    bricks_[b].unsent_front = static_cast<std::uint8_t>(std::popcount(bricks_[b].flag));
    ++level_left_[dag_.level(b)];
  }
  const auto& costs = config_.brick_cost;
  busy_indexed_ =
      config_.policy.speed_aware && !config_.scan_placement &&
      (costs.empty() || std::all_of(costs.begin(), costs.end(), [&](double x) { return x == costs.front(); }));
  if (!costs.empty()) unit_cost_ = costs.front();
  bulk_ = busy_indexed_ && !config_.policy.exception_handling;
  min_tile_ = config_.tile_bytes.empty() ? 0 : *std::min_element(config_.tile_bytes.begin(), config_.tile_bytes.end());
  for (BrickId b = 0; b < dag_.brick_count(); ++b) offer(b);
}

// ---- bookkeeping -----------------------------------------------------------------------

void Scheduler::erase_idle(AgentId a) {
  const AgentInfo& ag = agents_[a];
  idle_.erase({ag.seconds_per_cost, a});
  if (!config_.home.empty()) idle_by_group_.erase({ag.group, ag.seconds_per_cost, a});
}

void Scheduler::update_idle(AgentId a) {
  AgentInfo& ag = agents_[a];
  erase_idle(a);
  if (!eligible(ag)) return;
  idle_.insert({ag.seconds_per_cost, a});
  if (!config_.home.empty()) idle_by_group_.insert({ag.group, ag.seconds_per_cost, a});
}

AgentId Scheduler::prefer_home(BrickId b, AgentId fastest) const {
  if (config_.home.empty() || fastest == kNoAgent) return fastest;
  const std::int32_t g = config_.home[b];
  if (g == kNoGroup || agents_[fastest].group == g) return fastest;
  // O(log A): the fastest idle agent of group g.
  const auto it = idle_by_group_.lower_bound({g, -kInf, kNoAgent});
  if (it == idle_by_group_.end() || std::get<0>(*it) != g) return fastest;
  const auto [group, spc, holder] = *it;
  const double c = cost(b);
  return c * spc <= c * agents_[fastest].seconds_per_cost + config_.fetch_s ? holder : fastest;
}

bool Scheduler::wait_for_home(double now, BrickId b, AgentId to) const {
  if (config_.home.empty() || to == kNoAgent) return false;
  const std::int32_t g = config_.home[b];
  if (g == kNoGroup || agents_[to].group == g) return false;
  const auto members = group_members_.find(g);
  if (members == group_members_.end()) return false;
  const double c = cost(b);
  // Sent there, the read delays b by fetch_s and then everything `to` does next by as much:
  // waiting for the holder costs no more while it finishes b within both.
  const double there = now + c * agents_[to].seconds_per_cost + 2 * config_.fetch_s;
  for (AgentId m : members->second) {
    const AgentInfo& ag = agents_[m];
    // An overdue job says nothing of when it ends: nothing waits for it. Its result (or loss,
    // or pause) is an event, so a waiting brick is looked at again then.
    if (ag.group != g || !ag.joined || ag.lost || ag.paused || ag.job == kNoBrick || ag.expected_done < now) continue;
    if (ag.expected_done + c * ag.seconds_per_cost <= there) return true;
  }
  return false;
}

void Scheduler::update_speed(AgentInfo& ag) {
  // The declared figure weighs as one unit of cost measured at that speed.
  ag.seconds_per_cost =
      config_.policy.measured_speed ? (ag.declared_spc + ag.measured_s) / (1.0 + ag.measured_cost) : ag.declared_spc;
  ag.seconds_per_cost = std::max(ag.seconds_per_cost, 1e-9);
  fastest_spc_ = std::min(fastest_spc_, ag.seconds_per_cost);
}

namespace {
// Busy agents are indexed by speed class: seconds per cost in [2^(k/2), 2^((k+1)/2)).
int speed_class(double spc) { return static_cast<int>(std::floor(2.0 * std::log2(spc))); }
double class_floor(int k) {
  const int half = k >> 1;  // floor(k / 2), negative k included
  return std::ldexp(k & 1 ? 1.4142135623730951 : 1.0, half) * (1 - 1e-12);
}
}  // namespace

void Scheduler::set_busy_projection(AgentId a, bool busy) {
  AgentInfo& ag = agents_[a];
  if (ag.in_busy) {
    if (busy_indexed_) {
      busy_index_.erase(a);
    } else if (config_.policy.speed_aware && !config_.scan_placement) {
      const auto cls = busy_by_class_.find(ag.busy_class);
      cls->second.erase({ag.expected_done, a});
      if (cls->second.empty()) busy_by_class_.erase(cls);
    }
    ag.in_busy = false;
  }
  if (busy && !ag.paused) {  // a paused agent's projection means nothing: it is left out
    if (busy_indexed_) {
      busy_index_.insert(a, ag.expected_done, ag.expected_done + unit_cost_ * ag.seconds_per_cost);
    } else if (config_.policy.speed_aware && !config_.scan_placement) {  // read by placement only
      ag.busy_class = speed_class(ag.seconds_per_cost);
      busy_by_class_[ag.busy_class].insert({ag.expected_done, a});
    }
    ag.in_busy = true;
  }
}

namespace {
void insert_sorted(std::vector<std::int32_t>& v, std::int32_t r) {
  v.insert(std::upper_bound(v.begin(), v.end(), r), r);
}
}  // namespace

void Scheduler::refresh_trees(BrickId b) {
  if (!bulk_) return;
  BrickInfo& bi = bricks_[b];
  const std::int32_t r = rank_of_[b];
  const bool pending = bi.state == BrickState::kPending;
  const bool ready = pending && bi.flag == 0;
  if (ready != ready_tree_.member(r)) {
    ready_tree_.set(r, ready, 0, 0);
    if (ready && dispatching_ && r < ready_cur_) insert_sorted(ready_late_, r);
  }
  const bool spec = config_.policy.speculation && pending && bi.flag != 0 &&
                    std::popcount(bi.flag) <= config_.policy.speculation_max_count && bi.unsent_front == 0;
  double last = -kInf, first = kInf;
  if (spec && !bi.reserved) {
    for (BrickId f : dag_.front(b)) {
      if (f == kNoBrick || bricks_[f].state == BrickState::kComposited || bricks_[f].state == BrickState::kSkipped)
        continue;
      last = std::max(last, expect_composited_[f]);
      first = std::min(first, expect_composited_[f]);
    }
    if (bi.dropped) last = kInf;
  }
  const double fresh = first >= last_now_ ? last : kInf;
  if (spec == bi.in_spec_tree &&
      (!spec || (last == bi.fronts_last && fresh == bi.fronts_last_fresh && first == bi.fronts_first)))
    return;
  if (spec && !bi.in_spec_tree && dispatching_ && r < spec_cur_) insert_sorted(spec_late_, r);
  spec_tree_.set(r, spec, last, fresh);
  bi.in_spec_tree = spec;
  bi.fronts_last = last;
  bi.fronts_last_fresh = fresh;
  bi.fronts_first = first;
  if (spec && fresh < kInf && first < kInf) fresh_until_.push({first, b});
}

void Scheduler::offer(BrickId b) {
  if (bulk_) return refresh_trees(b);
  const BrickInfo& bi = bricks_[b];
  if (bi.state != BrickState::kPending) return;
  if (bi.flag == 0) {
    ready_.insert(b);
    return;
  }
  const int count = std::popcount(bi.flag);
  if (config_.policy.exception_handling && count == 1) count_one_.insert(b);
  if (config_.policy.speculation && count <= config_.policy.speculation_max_count && bi.unsent_front == 0)
    speculable_.insert(b);
}

void Scheduler::leave_pending(BrickId b) {
  for (BrickId c : dag_.back(b)) {
    if (c == kNoBrick) continue;
    --bricks_[c].unsent_front;
    offer(c);
  }
}

void Scheduler::enter_pending(BrickId b) {
  if (bricks_[b].state != BrickState::kPending) {
    ++pending_;
    if (bricks_[b].flag == 0) ++ready_pending_;
  }
  bricks_[b].state = BrickState::kPending;
  bricks_[b].rescue_sent = false;
  for (BrickId c : dag_.back(b)) {
    if (c == kNoBrick) continue;
    ++bricks_[c].unsent_front;
    refresh_trees(c);
    watch(last_now_, c);  // a front neighbour pending again: its tile will come back first
  }
  offer(b);
}

bool Scheduler::reserve(BrickId b) {
  BrickInfo& bi = bricks_[b];
  if (bi.reserved) return true;
  if (tile(b) > config_.held_budget_bytes - committed_bytes_) return false;
  committed_bytes_ += tile(b);
  bi.reserved = true;
  refresh_trees(b);
  return true;
}

void Scheduler::release_reservation(BrickId b) {
  BrickInfo& bi = bricks_[b];
  if (!bi.reserved) return;
  committed_bytes_ -= tile(b);
  bi.reserved = false;
  refresh_trees(b);
}

// contract §6: compositing (or skipping) a brick clears the matching bit of its back neighbours.
void Scheduler::clear_front_bit(BrickId back, int axis, std::vector<Decision>& out) {
  BrickInfo& bi = bricks_[back];
  const bool was_set = bi.flag != 0;
  bi.flag = static_cast<std::uint8_t>(bi.flag & ~dag_.bit_towards(back, axis));
  if (bi.flag == 0) {
    if (was_set && bi.state == BrickState::kPending) ++ready_pending_;
    make_combinable_work(back, out);
  } else
    offer(back);
}

void Scheduler::make_combinable_work(BrickId b, std::vector<Decision>& out) {
  BrickInfo& bi = bricks_[b];
  switch (bi.state) {
    case BrickState::kPending:
      release_reservation(b);
      offer(b);
      break;
    case BrickState::kInFlight:
      release_reservation(b);  // its tile will be combinable on arrival: never held
      break;
    case BrickState::kHeld:
      held_bytes_ -= tile(b);
      --held_tiles_;
      release_reservation(b);
      bi.state = BrickState::kCompositing;
      out.push_back({Decision::Kind::kComposite, b, kNoAgent, CopyKind::kPrimary});
      break;
    default:
      break;
  }
}

void Scheduler::on_finished(BrickId b, std::vector<Decision>& out) {
  ++finished_;
  --level_left_[dag_.level(b)];
  while (lowest_open_level_ < dag_.level_count() && level_left_[lowest_open_level_] == 0) ++lowest_open_level_;
  const auto& backs = dag_.back(b);
  for (int slot = 0; slot < 6; ++slot)
    if (backs[slot] != kNoBrick) clear_front_bit(backs[slot], slot / 2, out);
}

void Scheduler::drop_copy(BrickId b, AgentId a) {
  BrickInfo& bi = bricks_[b];
  for (int i = 0; i < bi.copies; ++i) {
    if (bi.agents[i] != a) continue;
    bi.agents[i] = bi.agents[bi.copies - 1];
    bi.agents[--bi.copies] = kNoAgent;
    return;
  }
}

void Scheduler::cancel_copies(BrickId b, AgentId except, std::vector<Decision>& out) {
  BrickInfo& bi = bricks_[b];
  for (int i = 0; i < bi.copies; ++i) {
    const AgentId a = bi.agents[i];
    if (a == except) continue;
    out.push_back({Decision::Kind::kCancel, b, a, agents_[a].copy});
    set_busy_projection(a, false);
    agents_[a].job = kNoBrick;
    update_idle(a);
  }
  bi.copies = 0;
  bi.agents.fill(kNoAgent);
}

void Scheduler::take_job_away(AgentId a) {
  AgentInfo& ag = agents_[a];
  const BrickId b = ag.job;
  if (b == kNoBrick) return;
  set_busy_projection(a, false);
  ag.job = kNoBrick;
  drop_copy(b, a);
  if (bricks_[b].state == BrickState::kInFlight && bricks_[b].copies == 0) enter_pending(b);
}

double Scheduler::straggler_threshold(BrickId b, AgentId a) const {
  // From the job's expected time on its own agent as well as from the median: a median
  // swollen by slow agents or long pauses must not hide a fast agent's stalled job for long.
  // With measured_speed the agent's own figure includes its owner's usual interruptions, so
  // a job is a straggler only when late against what that agent really achieves (with the
  // declared figure alone, Table 2 10x10x1 fires 46 backups, mostly of fast agents' jobs
  // onto slow ones, and ends 500 s later).
  const double own = job_time(b, a);
  const double typical = time_per_cost_.empty() ? own : std::min(own, time_per_cost_.median() * cost(b));
  // Once nothing is pending an idle agent has nothing better to do than a copy.
  const double factor = pending_ == 0 ? std::min(config_.policy.backup_factor, config_.policy.endgame_backup_factor)
                                      : config_.policy.backup_factor;
  return factor * typical;
}

void Scheduler::send(double now, BrickId b, AgentId a, CopyKind kind, std::vector<Decision>& out) {
  BrickInfo& bi = bricks_[b];
  if (bi.state == BrickState::kPending) {
    ++bi.sends;
    bi.state = BrickState::kInFlight;
    --pending_;
    if (bi.flag == 0) --ready_pending_;
    leave_pending(b);
  }
  const double arrive = now + job_time(b, a);
  const double own = bi.copies == 0 ? arrive : std::min(arrive, expect_composited_[b]);
  expect_composited_[b] = std::max(own, fronts_expected_composited(now, b));
  AgentInfo& ag = agents_[a];
  // Never place work on an agent last known paused, silent, lost or busy, nor a second copy of
  // a brick in one group (fastest_idle_apart).
  if (!eligible(ag) || bi.copies >= kMaxCopies || group_holds_copy(b, a))
    throw std::logic_error("Scheduler: brick " + std::to_string(b) + " placed on agent " + std::to_string(a) +
                           " that cannot take it");
  bi.agents[bi.copies++] = a;
  ag.job = b;
  ag.copy = kind;
  ag.sent_at = now;
  ag.job_paused_s = 0;
  ag.expected_done = now + job_time(b, a);
  update_idle(a);
  set_busy_projection(a, true);
  // A backup is watched too: when it is as late as its primary, both may sit on agents whose
  // owners took them (a blind manager cannot tell), and the third copy goes (wants_backup).
  if ((kind != CopyKind::kRescue || pending_ == 0) && config_.policy.backups) {
    straggle_at_.push({now + straggler_threshold(b, a), b});
    straggle_median_ = std::max(straggle_median_, time_per_cost_.empty() ? kInf : time_per_cost_.median());
  }
  if (kind == CopyKind::kBackup) {
    bi.backup_sent = true;
    ++backups_sent_;
  } else if (kind == CopyKind::kRescue) {
    bi.rescue_sent = true;
    ++rescues_sent_;
  }
  sent_any_ = true;
  last_send_ = now;
  out.push_back({Decision::Kind::kSend, b, a, kind});
  // Its projections moved: its own (a second copy) and its back neighbours' (their front).
  refresh_trees(b);
  watch(now, b);
  for (BrickId c : dag_.back(b)) {
    if (c == kNoBrick) continue;
    refresh_trees(c);
    watch(now, c);
  }
}

double Scheduler::fronts_expected_composited(double now, BrickId b) const {
  double t = 0;
  for (BrickId f : dag_.front(b)) {
    if (f == kNoBrick) continue;
    const BrickState st = bricks_[f].state;
    if (st == BrickState::kComposited || st == BrickState::kSkipped) continue;
    if (st == BrickState::kPending) return kInf;
    // Overdue (it or something before it is late, by how much nobody knows): guess one more
    // typical job from now. (A front on a known-paused agent keeps its projection until it is
    // overdue: treating it as late at once throttles speculation on §5.4, 1141 -> 1558 s.)
    const double typical = time_per_cost_.empty() ? 0.0 : time_per_cost_.median() * cost(f);
    t = std::max(t, expect_composited_[f] < now ? now + typical : expect_composited_[f]);
  }
  return t;
}

bool Scheduler::rate_ok(double now) const {
  return config_.min_send_interval_s <= 0 || !sent_any_ || now >= last_send_ + config_.min_send_interval_s - kTimeSlack;
}

// ---- events ----------------------------------------------------------------------------

void Scheduler::handle(double now, const Event& e, std::vector<Decision>& out) {
  last_now_ = now;
  const bool about_agent = e.kind <= Event::Kind::kAgentSpeed;
  if (about_agent) {
    if (e.agent < 0) throw std::invalid_argument("Scheduler: event without an agent");
    if (e.kind == Event::Kind::kAgentJoined && static_cast<std::size_t>(e.agent) >= agents_.size()) {
      agents_.resize(e.agent + 1);
    }
    if (static_cast<std::size_t>(e.agent) >= agents_.size() || !agents_[e.agent].joined) {
      if (e.kind != Event::Kind::kAgentJoined)
        throw std::invalid_argument("Scheduler: event for agent " + std::to_string(e.agent) + " before it joined");
    }
  } else if (e.brick < 0 || e.brick >= dag_.brick_count()) {
    throw std::invalid_argument("Scheduler: event for brick " + std::to_string(e.brick) + " outside the grid");
  }

  switch (e.kind) {
    case Event::Kind::kAgentJoined: {
      AgentInfo& ag = agents_[e.agent];
      if (ag.joined) erase_idle(e.agent);
      take_job_away(e.agent);
      ag = AgentInfo{};
      ag.joined = true;
      ag.group = e.group == kNoGroup ? e.agent : e.group;
      if (!config_.home.empty()) {
        auto& members = group_members_[ag.group];
        if (std::find(members.begin(), members.end(), e.agent) == members.end()) members.push_back(e.agent);
      }
      ag.paused = ag.joined_paused = e.joins_paused;
      ag.paused_at = ag.joined_at = now;
      ag.declared_spc = e.seconds_per_cost > 0 ? e.seconds_per_cost : 1.0;
      update_speed(ag);
      update_idle(e.agent);
      break;
    }
    case Event::Kind::kAgentReady:
      // Only resumed (or a new join) ends a pause: a failed or late job says nothing of it.
      take_job_away(e.agent);
      update_idle(e.agent);
      break;
    case Event::Kind::kAgentLost:
      take_job_away(e.agent);
      agents_[e.agent].lost = true;
      update_idle(e.agent);
      break;
    case Event::Kind::kAgentPaused:
    case Event::Kind::kAgentSilent:
      if (!agents_[e.agent].paused) agents_[e.agent].paused_at = now;
      agents_[e.agent].paused = true;
      update_idle(e.agent);
      set_busy_projection(e.agent, false);
      if (config_.policy.rescues && agents_[e.agent].job != kNoBrick) rescue_queue_.push_back(agents_[e.agent].job);
      break;
    case Event::Kind::kAgentResumed:
      if (agents_[e.agent].paused) {
        AgentInfo& ag = agents_[e.agent];
        const double len = now - ag.paused_at;
        if (ag.job != kNoBrick) ag.job_paused_s += std::min(len, now - ag.sent_at);
        ag.pause_s += len;        // its share of unavailable time counts it all the same
        if (!ag.joined_paused) {  // one seen only from joining would make pauses look short
          ++ag.pauses;
          ag.pause_len_s += len;
          pool_pause_s_ += len;
          ++pool_pauses_;
        }
        ag.joined_paused = false;
      }
      agents_[e.agent].paused = false;
      update_idle(e.agent);
      set_busy_projection(e.agent, agents_[e.agent].job != kNoBrick);
      if (agents_[e.agent].job != kNoBrick) watch(now, agents_[e.agent].job);
      break;
    case Event::Kind::kAgentSpeed: {
      AgentInfo& ag = agents_[e.agent];
      erase_idle(e.agent);
      set_busy_projection(e.agent, false);  // indexed by its speed
      if (e.seconds_per_cost > 0) ag.declared_spc = e.seconds_per_cost;
      update_speed(ag);
      update_idle(e.agent);
      set_busy_projection(e.agent, ag.job != kNoBrick);
      break;
    }
    case Event::Kind::kResultReturned: {
      const BrickId b = e.brick;
      if (e.agent < 0 || static_cast<std::size_t>(e.agent) >= agents_.size()) break;
      AgentInfo& ag = agents_[e.agent];
      if (ag.job != b) break;  // a copy already cancelled or written off: ignore it
      const double took = now - ag.sent_at;
      set_busy_projection(e.agent, false);
      ag.job = kNoBrick;
      drop_copy(b, e.agent);
      BrickInfo& bi = bricks_[b];
      if (bi.state != BrickState::kInFlight) {
        update_idle(e.agent);
        break;
      }
      time_per_cost_.add(took / std::max(cost(b), 1e-12));
      ag.measured_s += std::max(0.0, took - config_.expected_transfer_s);
      ag.worked_s +=
          std::max(0.0, took - ag.job_paused_s - (ag.paused ? now - std::max(ag.paused_at, ag.sent_at) : 0.0) -
                            config_.expected_transfer_s);
      ag.measured_cost += cost(b);
      update_speed(ag);  // before it joins the idle set, which is keyed by its speed
      update_idle(e.agent);
      cancel_copies(b, e.agent, out);  // first result wins
      if (bi.flag == 0) {
        release_reservation(b);
        bi.state = BrickState::kCompositing;
        out.push_back({Decision::Kind::kComposite, b, kNoAgent, CopyKind::kPrimary});
      } else if (!reserve(b)) {
        // Came back before it is combinable and the budget is full (its speculation was
        // expected to return after its front neighbours and could not be reserved when that
        // broke): discard it, render it again later.
        ++drops_;
        dropped_agent_s_ += took;
        bi.dropped = true;
        enter_pending(b);
        out.push_back({Decision::Kind::kDrop, b, kNoAgent, CopyKind::kPrimary});
      } else {
        bi.state = BrickState::kHeld;
        held_bytes_ += tile(b);
        ++held_tiles_;
        peak_held_bytes_ = std::max(peak_held_bytes_, held_bytes_);
        peak_held_tiles_ = std::max(peak_held_tiles_, held_tiles_);
      }
      break;
    }
    case Event::Kind::kComposited:
      if (bricks_[e.brick].state != BrickState::kCompositing)
        throw std::invalid_argument("Scheduler: brick " + std::to_string(e.brick) +
                                    " composited without a Composite decision");
      bricks_[e.brick].state = BrickState::kComposited;
      on_finished(e.brick, out);
      break;
    case Event::Kind::kBrickSkipped: {
      const BrickId b = e.brick;
      BrickInfo& bi = bricks_[b];
      switch (bi.state) {
        case BrickState::kPending:
          leave_pending(b);
          --pending_;
          if (bi.flag == 0) --ready_pending_;
          break;
        case BrickState::kInFlight:
          cancel_copies(b, kNoAgent, out);
          break;
        case BrickState::kHeld:
          held_bytes_ -= tile(b);
          --held_tiles_;
          break;
        default:
          return dispatch(now, out);  // too late to skip: it is (being) composited
      }
      release_reservation(b);
      bi.state = BrickState::kSkipped;
      refresh_trees(b);
      on_finished(b, out);  // contract §6: a skipped brick clears its back neighbours' bits
      break;
    }
  }
  dispatch(now, out);
}

void Scheduler::handle_all(double now, const std::vector<Event>& events, std::vector<Decision>& out) {
  {
    // Set for the events only, however they end (a bad event throws): the dispatch below and
    // every later call dispatch as usual.
    struct Batching {
      bool& on;
      explicit Batching(bool& flag) : on(flag) { on = true; }
      ~Batching() { on = false; }
      Batching(const Batching&) = delete;
      Batching& operator=(const Batching&) = delete;
    } batching{batching_};
    for (const Event& e : events) handle(now, e, out);
  }
  dispatch(now, out);
}

void Scheduler::tick(double now, std::vector<Decision>& out) {
  last_now_ = now;
  dispatch(now, out);
}

std::optional<double> Scheduler::next_wakeup() const {
  if (done() || idle_.empty()) return std::nullopt;  // a busy manager is woken by results
  double t = std::min({deferral_wakeup_, backup_wakeup_, rescue_wakeup_});
  if (config_.min_send_interval_s > 0 && sent_any_) t = std::min(t, last_send_ + config_.min_send_interval_s);
  if (config_.policy.backups && !straggle_at_.empty()) t = std::min(t, straggle_at_.top().first);
  if (!std::isfinite(t) || t <= last_now_) return std::nullopt;
  return t;
}

// ---- decisions -------------------------------------------------------------------------

BrickId Scheduler::next_candidate(int& heap_used) {
  auto pending_with = [&](auto condition) {
    return [&, condition](BrickId b) { return bricks_[b].state == BrickState::kPending && condition(bricks_[b]); };
  };
  auto fits = [&](BrickId b) { return bricks_[b].reserved || tile(b) <= config_.held_budget_bytes - committed_bytes_; };

  heap_used = 0;
  const BrickId b = ready_.top(pending_with([](const BrickInfo& bi) { return bi.flag == 0; }));
  if (config_.policy.level_barrier)  // contract §7 sequential: every lower level composited
    return b != kNoBrick && dag_.level(b) <= lowest_open_level_ ? b : kNoBrick;
  if (b != kNoBrick) return b;
  if (config_.policy.exception_handling) {  // contract §7 dynamic-eh
    heap_used = 1;
    const BrickId c = count_one_.top(pending_with([](const BrickInfo& bi) { return std::popcount(bi.flag) == 1; }));
    if (c != kNoBrick && fits(c)) return c;
  }
  if (config_.policy.speculation) {  // the budget is checked once the agent is known
    heap_used = 2;
    const int k = config_.policy.speculation_max_count;
    return speculable_.top(pending_with(
        [k](const BrickInfo& bi) { return bi.flag != 0 && std::popcount(bi.flag) <= k && bi.unsent_front == 0; }));
  }
  return kNoBrick;
}

void Scheduler::release_spoken(std::vector<AgentId>& spoken_for) {
  for (AgentId f : spoken_for) {
    if (busy_indexed_)
      busy_index_.set_hidden(f, false);
    else
      set_busy_projection(f, agents_[f].job != kNoBrick);
  }
  spoken_for.clear();
}

bool Scheduler::group_holds_copy(BrickId b, AgentId a) const {
  const BrickInfo& bi = bricks_[b];
  for (int i = 0; i < bi.copies; ++i)
    if (agents_[bi.agents[i]].group == agents_[a].group) return true;
  return false;
}

std::pair<double, AgentId> Scheduler::fastest_idle_apart(BrickId b) const {
  // Walks past at most the idle slots of the (<= kMaxCopies) holding groups.
  for (const auto& entry : idle_)
    if (!group_holds_copy(b, entry.second)) return entry;
  return {kInf, kNoAgent};
}

// The fastest idle agent, unless (speed-aware) a faster agent that is projected to be free
// soon would finish the brick earlier: then kNoAgent, and that agent is spoken for.
AgentId Scheduler::placement(double now, BrickId b, std::vector<AgentId>* spoken_for) {
  // A brick in flight gets its next copy in another agent process (a real manager's agent with
  // --inflight 2 is two scheduler agents of one group; in the simulator every group is one
  // agent, busy with its copy, so this changes nothing there).
  const auto [spc, a] = bricks_[b].copies > 0 ? fastest_idle_apart(b) : *idle_.begin();
  if (a == kNoAgent) return kNoAgent;
  if (!config_.policy.speed_aware) return a;
  const double c = cost(b);
  BusyIndex::Entry best;
  if (!faster_busy(now, c, spc, best)) return a;
  const auto [done_at, f] = best;
  // Spoken for: out of the projection index until the dispatch ends (release_spoken), so the
  // next deferred brick does not walk past it again (quadratic in the busy agents).
  if (spoken_for) {
    if (busy_indexed_)
      busy_index_.set_hidden(f, true);
    else
      set_busy_projection(f, false);
    spoken_for->push_back(f);
  }
  deferral_wakeup_ = std::min(deferral_wakeup_, done_at + 1e-6);
  return kNoAgent;
}

// Faster than the idle agent (seconds per cost < spc) is implied by end >= now and the finish.
bool Scheduler::faster_busy(double now, double c, double spc, BusyIndex::Entry& best) {
  const double mine = now + c * spc;
  if (busy_indexed_) {
    busy_index_.drop_overdue(now);
    return busy_index_.earliest_below(mine, best);
  }
  bool found = false;
  if (config_.scan_placement) {
    for (AgentId f = 0; f < static_cast<AgentId>(agents_.size()); ++f) {
      const AgentInfo& ag = agents_[f];
      if (!ag.in_busy || ag.expected_done < now || ag.expected_done + c * ag.seconds_per_cost >= mine) continue;
      if (!found || BusyIndex::Entry{ag.expected_done, f} < best) best = {ag.expected_done, f};
      found = true;
    }
    return found;
  }
  // The first qualifying agent of each speed class, the earliest of those. Within a class the
  // walk stops once even the class's fastest could not win: O(agents walked past).
  for (auto cls = busy_by_class_.begin(); cls != busy_by_class_.end(); ++cls) {
    const double floor_spc = std::max(fastest_spc_, class_floor(cls->first));
    if (floor_spc >= spc) break;  // this class and the slower ones cannot beat the idle agent
    for (auto it = cls->second.lower_bound({now, kNoAgent}); it != cls->second.end(); ++it) {
      const auto [done_at, f] = *it;
      if (done_at + c * floor_spc >= mine) break;
      if (found && *it >= best) break;
      if (done_at + c * agents_[f].seconds_per_cost >= mine) continue;
      best = *it;
      found = true;
      break;
    }
  }
  return found;
}

double Scheduler::typical_pause(const AgentInfo& ag) const {
  if (ag.pauses > 0) return ag.pause_len_s / ag.pauses;
  return pool_pauses_ > 0 ? pool_pause_s_ / pool_pauses_ : kInf;
}

double Scheduler::pause_guess(const AgentInfo& ag, BrickId b) const {
  const double typical = typical_pause(ag);
  // No pause seen yet: guess one job's time (a rescue then goes at once when it beats that
  // plus the work left, as on equal agents, and a slow agent's waits until the pause is longer).
  return std::isfinite(typical) ? typical : cost(b) * working_spc(ag) + config_.expected_transfer_s;
}

double Scheduler::working_spc(const AgentInfo& ag) const {
  return config_.policy.measured_speed ? (ag.declared_spc + ag.worked_s) / (1.0 + ag.measured_cost) : ag.declared_spc;
}

double Scheduler::rescue_back(double now, BrickId b, AgentId a) const {
  const AgentInfo& ag = agents_[a];
  const double since = now - ag.joined_at;
  // An owner who had the agent most of the time will likely take it again during the copy.
  const double available = since > 0 ? std::max(0.05, 1.0 - ag.pause_s / since) : 1.0;  // 0.05: no divide by ~0
  return now + (cost(b) * working_spc(ag) + config_.expected_transfer_s) / available;
}

double Scheduler::stuck_copies_back(double now, BrickId b) const {
  const BrickInfo& bi = bricks_[b];
  double back = kInf;
  for (int i = 0; i < bi.copies; ++i) {
    const AgentInfo& ag = agents_[bi.agents[i]];
    const double typical = pause_guess(ag, b);
    if (now >= ag.paused_at + typical) continue;  // longer than usual already: no telling when
    // The work left at its working speed (measured without the pauses the manager knew of),
    // its owner's later interruptions not counted: a rescue costs a whole agent, waiting none.
    const double spc = working_spc(ag);
    const double worked = std::max(0.0, ag.paused_at - ag.sent_at - ag.job_paused_s);
    const double left = std::max(0.0, cost(b) * spc + config_.expected_transfer_s - worked);
    back = std::min(back, ag.paused_at + typical + left);
  }
  return back;
}

void Scheduler::dispatch_rescues(double now, std::vector<Decision>& out, std::vector<AgentId>& spoken_for) {
  rescue_wakeup_ = kInf;
  std::vector<BrickId> waiting;  // for a faster agent projected free soon, or for the pause to turn long
  while (!rescue_queue_.empty() && !idle_.empty() && rate_ok(now)) {
    const BrickId b = rescue_queue_.front();
    rescue_queue_.pop_front();
    const BrickInfo& bi = bricks_[b];
    if (bi.state != BrickState::kInFlight || bi.rescue_sent || bi.copies >= kMaxCopies) continue;
    bool all_stuck = true;
    for (int i = 0; i < bi.copies; ++i) all_stuck = all_stuck && agents_[bi.agents[i]].paused;
    if (!all_stuck) continue;
    // A rescue duplicates work: it never takes an agent a ready brick would get (pool-2-157,
    // four agents mostly away: 15 rescues wasted a quarter of the computing). The same for
    // every rescue: the rest wait in the queue, unexamined.
    if (static_cast<std::int64_t>(idle_.size()) <= ready_pending_) {
      waiting.push_back(b);
      break;
    }
    // To the agent expected to finish it first: the fastest idle one, unless (speed-aware) a
    // faster busy agent projected free soon would finish it earlier; then it waits for that.
    const AgentId a = placement(now, b, &spoken_for);
    if (a == kNoAgent) {
      waiting.push_back(b);
      continue;
    }
    // An owner who usually gives the agent back soon: the stuck copy is expected back before a
    // rescue would be (pools with short, frequent pauses lost an agent per pause to rescues
    // that were then cancelled). Looked at again once the pause lasts longer than usual.
    const double back = stuck_copies_back(now, b);
    if (rescue_back(now, b, a) >= back) {
      for (int i = 0; i < bi.copies; ++i) {
        const AgentInfo& ag = agents_[bi.agents[i]];
        rescue_wakeup_ = std::min(rescue_wakeup_, ag.paused_at + pause_guess(ag, b) + 1e-6);
      }
      waiting.push_back(b);
      continue;
    }
    send(now, b, a, CopyKind::kRescue, out);
  }
  rescue_queue_.insert(rescue_queue_.begin(), waiting.begin(), waiting.end());
}

bool Scheduler::wants_backup(BrickId b) const {
  const BrickInfo& bi = bricks_[b];
  return bi.state == BrickState::kInFlight &&
         (bi.copies < 3 ? (!bi.backup_sent || !bi.rescue_sent) : (bi.copies < kMaxCopies && pending_ == 0));
}

double Scheduler::late_from(BrickId b) const {
  const BrickInfo& bi = bricks_[b];
  double t = -kInf;  // every copy past its threshold
  for (int i = 0; i < bi.copies; ++i)
    t = std::max(t, agents_[bi.agents[i]].sent_at + straggler_threshold(b, bi.agents[i]));
  return t;
}

void Scheduler::rekey_stragglers() {
  for (const AgentInfo& ag : agents_)
    if (ag.job != kNoBrick && wants_backup(ag.job)) straggle_at_.push({late_from(ag.job), ag.job});
  straggle_median_ = time_per_cost_.empty() ? kInf : time_per_cost_.median();
}

void Scheduler::dispatch_backups(double now, std::vector<Decision>& out) {
  backup_wakeup_ = kInf;
  if (idle_.empty()) return;
  // Entering the end game: every job in flight is looked at again, against the end-game factor
  // and today's median (their keys were set with the median of their time, which may have fallen).
  if (pending_ > 0) {
    end_game_ = false;
  } else if (!end_game_) {
    end_game_ = true;
    rekey_stragglers();
  }
  // The median fell well below what the keys were set with (the first results, or slow agents'
  // jobs keyed from their own time): every job in flight is looked at again.
  if (!time_per_cost_.empty() && time_per_cost_.median() * kStraggleRekey < straggle_median_) rekey_stragglers();
  while (!straggle_at_.empty() && straggle_at_.top().first <= now + kTimeSlack) {
    const BrickId b = straggle_at_.top().second;
    straggle_at_.pop();
    if (!wants_backup(b)) continue;
    const double late = late_from(b);
    if (now < late - kTimeSlack) {
      straggle_at_.push({late, b});  // the median grew meanwhile
      continue;
    }
    stragglers_.push_back({b, bricks_[b].sends});
  }
  if (!rate_ok(now)) return;  // none can go: they wait as they are (a done brick is dropped when walked)
  if (stragglers_head_ > 0 && 2 * stragglers_head_ > stragglers_.size()) {
    stragglers_.erase(stragglers_.begin(), stragglers_.begin() + static_cast<std::ptrdiff_t>(stragglers_head_));
    stragglers_head_ = 0;
  }
  std::size_t kept = stragglers_head_;  // the walked ones that stay are written back from here
  // When every straggler from i on must wait, they stay unwalked: the few kept before i move up
  // to meet them (not the long tail down), and the head follows. (Entries carry the brick's
  // send count, so one left unwalked never stands for a later flight of the brick.)
  auto keep_rest = [&](std::size_t i) {
    std::copy_backward(stragglers_.begin() + static_cast<std::ptrdiff_t>(stragglers_head_),
                       stragglers_.begin() + static_cast<std::ptrdiff_t>(kept),
                       stragglers_.begin() + static_cast<std::ptrdiff_t>(i));
    stragglers_head_ = i - (kept - stragglers_head_);
  };
  double waits_at_cost = -1;  // a brick of this cost waits: so does the next (idle set unchanged)
  for (std::size_t i = stragglers_head_; i < stragglers_.size(); ++i) {
    if (idle_.empty() || !rate_ok(now)) return keep_rest(i);  // a send took the last agent or slot
    const auto [b, sends] = stragglers_[i];
    const BrickInfo& bi = bricks_[b];
    if (!wants_backup(b) || bi.sends != sends) continue;  // done, or sent afresh since (its own entry)
    if (cost(b) != waits_at_cost) {
      // Looked at only when it might go: the waiting ones are walked at every event.
      const double late = bi.copies > 1 ? late_from(b) : -kInf;
      if (now < late - kTimeSlack) {  // the median grew: a second copy not yet late itself
        straggle_at_.push({late, b});
        continue;
      }
      // The agent expected to finish it first, as for a primary (a faster agent projected free
      // soon is waited for: a slow idle agent's backup of a fast agent's job rarely wins). Not
      // spoken for: the agent, once free, serves pending bricks first, and speaking for one
      // agent per straggler costs a walk per straggler at every event.
      if (fastest_idle_apart(b).second == kNoAgent) {  // every idle agent's group holds a copy
        stragglers_[kept++] = stragglers_[i];
        continue;
      }
      const AgentId a = placement(now, b, nullptr);
      if (a == kNoAgent) {
        waits_at_cost = cost(b);
        if (busy_indexed_) return keep_rest(i);  // one brick cost: every later straggler waits too
        stragglers_[kept++] = stragglers_[i];
        continue;
      }
      // An on-schedule copy finishes at its projection; an overdue or paused one, who knows.
      double on_schedule = kInf;
      for (int c = 0; c < bi.copies; ++c) {
        const AgentInfo& ag = agents_[bi.agents[c]];
        if (!ag.paused && ag.expected_done >= now) on_schedule = std::min(on_schedule, ag.expected_done);
      }
      if (now + job_time(b, a) < on_schedule) {
        // Every copy so far late (primary and backup): the third copy, the rescue slot.
        send(now, b, a, bi.backup_sent ? CopyKind::kRescue : CopyKind::kBackup, out);
        waits_at_cost = -1;
        continue;
      }
      backup_wakeup_ = std::min(backup_wakeup_, on_schedule + 1e-6);
    }
    stragglers_[kept++] = stragglers_[i];
  }
  stragglers_.resize(kept);
}

bool Scheduler::at_risk(double now, BrickId b) const {
  const BrickInfo& bi = bricks_[b];
  // Its first copy back: on schedule at its projection, else (overdue or paused) any time.
  double back = kInf;
  for (int i = 0; i < bi.copies; ++i) {
    const AgentInfo& ag = agents_[bi.agents[i]];
    back = std::min(back, ag.paused ? kInf : std::max(now, ag.expected_done));
  }
  return back <= fronts_expected_composited(now, b) + kTimeSlack;
}

// The earliest time >= now at which at_risk() may hold if nothing but the clock changes (no
// later: a check too early costs a look, one too late a drop). With e = a front's expected
// composite time, d = the first copy's projected return: at risk at once when d <= e; else
// once that front is overdue (after e) and now + typical >= d.
double Scheduler::risk_time(double now, BrickId b) const {
  const BrickInfo& bi = bricks_[b];
  double done = kInf;
  for (int i = 0; i < bi.copies; ++i)
    if (!agents_[bi.agents[i]].paused) done = std::min(done, agents_[bi.agents[i]].expected_done);
  if (done == kInf) return kInf;  // every copy paused: watched again when one resumes
  double t = kInf;
  for (BrickId f : dag_.front(b)) {
    if (f == kNoBrick) continue;
    const BrickState st = bricks_[f].state;
    if (st == BrickState::kComposited || st == BrickState::kSkipped) continue;
    if (st == BrickState::kPending) return now;
    const double e = expect_composited_[f];
    if (e >= now && done <= e + kTimeSlack) return now;
    t = std::min(t, std::max({now, e, done - risk_median_ * cost(f) - kTimeSlack}));
  }
  return t;
}

void Scheduler::watch(double at, BrickId b) {
  BrickInfo& bi = bricks_[b];
  if (!bi.optimistic || bi.risk_key < 0) return;  // not watched, or waiting for budget anyway
  bi.risk_key = at;
  if (at == kInf) return;
  risk_heap_.push_back({at, b});
  std::push_heap(risk_heap_.begin(), risk_heap_.end(), std::greater<>{});
}

void Scheduler::rekey_risks(double now) {
  risk_median_ = 1.05 * time_per_cost_.median();  // re-keyed again only after 5 % growth
  std::size_t kept = 0;
  for (auto& [key, b] : risk_heap_) {
    BrickInfo& bi = bricks_[b];
    if (!bi.optimistic || bi.risk_key != key) continue;
    key = bi.risk_key = std::min(key, risk_time(now, b));
    risk_heap_[kept++] = {key, b};
  }
  risk_heap_.resize(kept);
  std::make_heap(risk_heap_.begin(), risk_heap_.end(), std::greater<>{});
}

void Scheduler::reserve_at_risk(double now) {
  auto still_optimistic = [&](BrickId b) {
    BrickInfo& bi = bricks_[b];
    bi.optimistic = bi.optimistic && bi.state == BrickState::kInFlight && bi.flag != 0 && !bi.reserved;
    return bi.optimistic;
  };
  // The candidates: those due, and those at risk when the budget was full once it has freed
  // (below the level they failed at they fail again). Taken in the order they were sent, so
  // that when the budget runs short the same copies are reserved as by examining all of them.
  std::vector<BrickId> due;
  if (!risk_heap_.empty() && !time_per_cost_.empty() && time_per_cost_.median() > risk_median_) rekey_risks(now);
  while (!risk_heap_.empty() && risk_heap_.front().first <= now + kTimeSlack) {
    std::pop_heap(risk_heap_.begin(), risk_heap_.end(), std::greater<>{});
    const auto [key, b] = risk_heap_.back();
    risk_heap_.pop_back();
    if (bricks_[b].risk_key == key && still_optimistic(b)) {
      bricks_[b].risk_key = -1;  // taken out: watch() must not push it meanwhile
      due.push_back(b);
    }
  }
  const bool freed = !at_risk_full_.empty() && committed_bytes_ < at_risk_full_level_;
  if (due.empty() && !freed) return;
  std::sort(due.begin(), due.end(),
            [&](BrickId x, BrickId y) { return bricks_[x].optimistic_seq < bricks_[y].optimistic_seq; });
  auto room = [&] { return config_.held_budget_bytes - committed_bytes_; };
  auto examine = [&](BrickId b) {  // true: it stays (or goes) among those waiting for budget
    BrickInfo& bi = bricks_[b];
    if (!at_risk(now, b)) {
      // Not yet: next when it may be; at once if the median (which moves with every result
      // and is only bounded by risk_median_) may tip it at this very time.
      bi.risk_key = 0;
      const double t = risk_time(now, b);
      watch(t <= now + kTimeSlack ? now : t, b);
      return false;
    }
    if (reserve(b)) {
      bi.optimistic = false;
      return false;
    }
    bi.risk_key = -1;
    return true;
  };
  auto next_full = freed ? at_risk_full_.begin() : at_risk_full_.end();
  for (std::size_t i = 0; i <= due.size(); ++i) {
    // Those waiting for budget that were sent before due[i] (all of them after the last).
    const std::int64_t before =
        i < due.size() ? bricks_[due[i]].optimistic_seq : std::numeric_limits<std::int64_t>::max();
    while (next_full != at_risk_full_.end() && next_full->first < before) {
      const BrickId b = next_full->second;
      if (!still_optimistic(b)) {
        next_full = at_risk_full_.erase(next_full);
      } else if (room() < min_tile_) {
        next_full = at_risk_full_.end();  // none of the rest fits either
      } else if (tile(b) > room() || examine(b)) {
        ++next_full;
      } else {
        next_full = at_risk_full_.erase(next_full);
      }
    }
    if (i < due.size() && examine(due[i])) at_risk_full_.insert({bricks_[due[i]].optimistic_seq, due[i]});
  }
  if (!at_risk_full_.empty()) at_risk_full_level_ = committed_bytes_;
}

std::int32_t Scheduler::pass_over(std::int32_t k) {
  auto from_tree = [&](const RankTree& tree, std::vector<std::int32_t>& late, std::int32_t& cur) {
    std::erase_if(late, [&](std::int32_t r) { return !tree.member(r); });
    const auto n_late = std::min<std::size_t>(late.size(), static_cast<std::size_t>(k));
    late.erase(late.begin(), late.begin() + static_cast<std::ptrdiff_t>(n_late));
    k -= static_cast<std::int32_t>(n_late);
    if (k == 0) return;
    const std::int32_t there = cur < tree.size() ? tree.count_from(cur) : 0;
    if (there >= k) {
      cur = tree.kth_from(cur, k) + 1;
      k = 0;
    } else {
      cur = tree.size();
      k -= there;
    }
  };
  from_tree(ready_tree_, ready_late_, ready_cur_);
  if (k > 0 && config_.policy.speculation) from_tree(spec_tree_, spec_late_, spec_cur_);
  return k;
}

// The main loop of dispatch() on the rank trees, making the same choices: candidates are the
// ready bricks, then the speculable ones, each in rank order; one agent at a time, the
// fastest idle one, is served.
void Scheduler::dispatch_bulk(double now, std::vector<Decision>& out) {
  dispatching_ = true;
  while (!fresh_until_.empty() && fresh_until_.top().first < now) {  // a front now overdue
    const auto [first, c] = fresh_until_.top();
    fresh_until_.pop();
    BrickInfo& ci = bricks_[c];
    if (!ci.in_spec_tree || ci.fronts_first != first || ci.fronts_last_fresh == kInf) continue;
    ci.fronts_last_fresh = kInf;
    spec_tree_.set(rank_of_[c], true, ci.fronts_last, kInf);
  }
  AgentId counted_for = kNoAgent;
  std::int32_t owed = 0;
  double spoken_below = -kInf, deferred_below = -kInf, mine = 0;
  // The next candidate: where = 0 late ready, 1 ready tree, 2 late speculable, 3 spec tree.
  auto next = [&](int& where) -> BrickId {
    auto from = [&](const RankTree& tree, std::vector<std::int32_t>& late, std::int32_t cur, int w) -> BrickId {
      while (!late.empty() && !tree.member(late.front())) late.erase(late.begin());
      if (!late.empty()) {
        where = w;
        return brick_at_[late.front()];
      }
      const std::int32_t r = cur < tree.size() ? tree.first_from(cur) : -1;
      where = w + 1;
      return r < 0 ? kNoBrick : brick_at_[r];
    };
    const BrickId b = from(ready_tree_, ready_late_, ready_cur_, 0);
    if (b != kNoBrick || !config_.policy.speculation) return b;
    return from(spec_tree_, spec_late_, spec_cur_, 2);
  };
  auto pass = [&](int where, BrickId b) {
    if (where == 0) ready_late_.erase(ready_late_.begin());
    if (where == 1) ready_cur_ = rank_of_[b] + 1;
    if (where == 2) spec_late_.erase(spec_late_.begin());
    if (where == 3) spec_cur_ = rank_of_[b] + 1;
  };
  while (!idle_.empty() && rate_ok(now)) {
    int where = 0;
    const BrickId b = next(where);
    if (b == kNoBrick) break;
    const auto [spc, a] = *idle_.begin();
    if (a != counted_for) {  // as in dispatch(): the busy agents this one defers to
      counted_for = a;
      mine = now + unit_cost_ * spc;
      busy_index_.drop_overdue(now);
      owed = busy_index_.count_below(mine) - busy_index_.count_below(spoken_below);
    }
    if (owed > 0) {
      deferred_below = mine;
      owed = pass_over(owed);
      continue;
    }
    const AgentId to = prefer_home(b, a);
    if (wait_for_home(now, b, to)) {
      pass(where, b);
      continue;
    }
    if (where >= 2) {
      const bool expect_held =
          bricks_[b].dropped || now + job_time(b, to) <= fronts_expected_composited(now, b) + kTimeSlack;
      if (expect_held && !reserve(b)) {
        pass(where, b);
        // The budget holds no tile: the speculable bricks before the first that may go
        // without a reservation would each be deferred in turn (same agent, no ready brick).
        if (where == 3 && config_.held_budget_bytes - committed_bytes_ < min_tile_) {
          const double done = now + job_time(b, to);
          const double typical = time_per_cost_.empty() ? 0.0 : time_per_cost_.median() * unit_cost_;
          // An overdue front (e < now) counts as now + typical: it keeps the brick held.
          const bool overdue_holds = done <= now + typical + kTimeSlack;
          const std::int32_t r =
              spec_cur_ < spec_tree_.size() ? spec_tree_.first_below_from(spec_cur_, overdue_holds ? 1 : 0, done) : -1;
          spec_cur_ = r < 0 ? spec_tree_.size() : r;
        }
        continue;
      }
    }
    pass(where, b);
    send(now, b, to, CopyKind::kPrimary, out);
    spoken_below = mine;
    if (where >= 2 && !bricks_[b].reserved) {
      bricks_[b].optimistic = true;
      bricks_[b].optimistic_seq = ++optimistic_seq_;
      bricks_[b].risk_key = 0;
      watch(now, b);
    }
  }
  BusyIndex::Entry first;
  if (deferred_below > -kInf && busy_index_.earliest_below(deferred_below, first))
    deferral_wakeup_ = std::min(deferral_wakeup_, first.first + 1e-6);
  dispatching_ = false;
  ready_cur_ = spec_cur_ = 0;
  ready_late_.clear();
  spec_late_.clear();
}

void Scheduler::dispatch(double now, std::vector<Decision>& out) {
  if (batching_) return;
  reserve_at_risk(now);
  deferral_wakeup_ = kInf;
  std::vector<AgentId> spoken_for;
  if (config_.policy.rescues) dispatch_rescues(now, out, spoken_for);
  if (bulk_) {
    dispatch_bulk(now, out);
    release_spoken(spoken_for);
    if (config_.policy.backups) dispatch_backups(now, out);
    return;
  }
  std::vector<BrickId> deferred;
  RankHeap* heaps[3] = {&ready_, &count_one_, &speculable_};
  // With one brick cost the deferrals need no look-up each: for the fastest idle agent (finish
  // by `mine`), placement would defer one brick to each shown busy agent with key < mine in
  // turn, and those below the previous agent's `mine` are already spoken for. So count them
  // (O(log A)) and defer that many bricks; which agent each waits for changes nothing but
  // the wake-up, the earliest end among them all.
  AgentId counted_for = kNoAgent;
  std::int32_t owed = 0;
  double spoken_below = -kInf, deferred_below = -kInf, mine = 0;
  while (!idle_.empty() && rate_ok(now)) {
    int heap_used = 0;
    const BrickId b = next_candidate(heap_used);
    if (b == kNoBrick) break;
    AgentId a = kNoAgent;
    if (busy_indexed_) {
      const auto [spc, fastest] = *idle_.begin();
      if (fastest != counted_for) {
        counted_for = fastest;
        mine = now + unit_cost_ * spc;
        busy_index_.drop_overdue(now);
        owed = busy_index_.count_below(mine) - busy_index_.count_below(spoken_below);
      }
      if (owed > 0) {
        --owed;
        deferred_below = mine;
      } else {
        a = fastest;
      }
    } else {
      a = placement(now, b, &spoken_for);
    }
    a = prefer_home(b, a);
    if (wait_for_home(now, b, a)) a = kNoAgent;
    heaps[heap_used]->pop();
    if (a == kNoAgent) {
      deferred.push_back(b);
      continue;
    }
    if (heap_used == 1) reserve(b);  // dynamic-eh: next_candidate checked that it fits
    if (heap_used == 2) {
      // A brick dropped once was expected wrongly: it goes again only with a reservation.
      // A tie counts as held: results come back in any order.
      const bool expect_held =
          bricks_[b].dropped || now + job_time(b, a) <= fronts_expected_composited(now, b) + kTimeSlack;
      if (expect_held && !reserve(b)) {
        deferred.push_back(b);
        continue;
      }
    }
    send(now, b, a, CopyKind::kPrimary, out);
    spoken_below = mine;  // every shown agent below it was spoken for before this send
    if (heap_used == 2 && !bricks_[b].reserved) {
      bricks_[b].optimistic = true;
      bricks_[b].optimistic_seq = ++optimistic_seq_;
      bricks_[b].risk_key = 0;
      watch(now, b);  // examined from the next dispatch on
    }
  }
  BusyIndex::Entry first;
  if (deferred_below > -kInf && busy_index_.earliest_below(deferred_below, first))
    deferral_wakeup_ = std::min(deferral_wakeup_, first.first + 1e-6);
  for (BrickId b : deferred) offer(b);
  release_spoken(spoken_for);
  if (config_.policy.backups) dispatch_backups(now, out);
}

}  // namespace bc::sched
