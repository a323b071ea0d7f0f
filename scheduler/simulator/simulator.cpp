#include "scheduler/simulator/simulator.h"

#include <algorithm>
#include <deque>
#include <queue>
#include <set>

#include <nlohmann/json.hpp>

#include "scheduler/error.h"
#include "scheduler/scheduler.h"
#include "scheduler/trace_format.h"

namespace bc::sched::sim {

namespace {

using nlohmann::json;

enum class EvKind : std::uint8_t { kJoin, kOwner, kLost, kLostDetected, kResult, kCompositeDone, kWakeup };

struct SimEvent {
  double t;
  std::uint64_t seq;
  EvKind kind;
  AgentId agent;
  BrickId brick;
  std::uint64_t serial;
  bool operator>(const SimEvent& o) const { return t != o.t ? t > o.t : seq > o.seq; }
};

struct Job {
  BrickId brick = kNoBrick;
  std::uint64_t serial = 0;
  CopyKind copy = CopyKind::kPrimary;
  double sent_at = 0, arrive_at = 0, finish_at = 0, result_at = 0;
};

struct AgentRun {
  Availability availability;
  bool joined = false;
  bool lost = false;
  bool reported_paused = false;  // what the manager was last told
  Job job;
  std::string shown;    // the state last written to the trace
  double told_spc = 0;  // oracle_job_times: the speed last told
};

class Simulation {
 public:
  Simulation(const Scenario& s, const PolicyConfig& p, TraceSink* trace)
      : s_(s), dag_(s.grid, s.view), sched_(dag_, scheduler_config(s, p)), trace_(trace) {
    result_.policy = p.name;
    result_.rendered_by.assign(std::size_t(s.grid.brick_count()), kNoAgent);
    runs_.resize(s.agents.size());
    for (std::size_t a = 0; a < s.agents.size(); ++a) runs_[a].availability = s.agents[a].availability;
  }

  PolicyResult run() {
    write_start();
    for (BrickId b : s_.skip) {
      if (sched_.state(b) == BrickState::kSkipped) continue;
      if (trace_) trace_->record(trace::skip(0.0, b, "empty"));
      deliver(0, Event::skipped(b));
    }
    for (std::size_t a = 0; a < s_.agents.size(); ++a) {
      const AgentSpec& spec = s_.agents[a];
      const auto id = static_cast<AgentId>(a);
      push(spec.join_at, EvKind::kJoin, id);
      if (spec.lost_at < kNever) push(spec.lost_at, EvKind::kLost, id);
      for (const Interval& iv : spec.availability.unavailable()) {
        push(iv.begin, EvKind::kOwner, id);
        push(iv.end, EvKind::kOwner, id);
      }
    }
    while (!sched_.done()) {
      if (queue_.empty())
        throw sched::Error("simulation of " + s_.name + " under " + result_.policy + " stalled with " +
                           std::to_string(finished()) + " of " + std::to_string(dag_.brick_count()) +
                           " bricks done (are all agents lost?)");
      const SimEvent e = queue_.top();
      queue_.pop();
      step(e);
    }
    return finish();
  }

 private:
  static SchedulerConfig scheduler_config(const Scenario& s, const PolicyConfig& p) {
    SchedulerConfig c;
    c.policy = p;
    c.brick_cost = s.brick_cost;
    c.tile_bytes = s.tile_bytes;
    c.held_budget_bytes = s.held_budget_bytes;
    c.min_send_interval_s = s.submissions_per_s > 0 ? 1.0 / s.submissions_per_s : 0.0;
    double tiles = 0;
    for (BrickId b = 0; b < s.grid.brick_count(); ++b) tiles += s.return_transfer_s(b);
    c.expected_transfer_s = s.send_transfer_s() + tiles / s.grid.brick_count();
    if (s.affinity && !s.home.empty()) {
      c.home = s.home;
      c.fetch_s = s.read_s;
    }
    return c;
  }

  std::int32_t finished() const {
    std::int32_t n = 0;
    for (BrickId b = 0; b < dag_.brick_count(); ++b)
      n += sched_.state(b) == BrickState::kComposited || sched_.state(b) == BrickState::kSkipped;
    return n;
  }

  void push(double t, EvKind k, AgentId a = kNoAgent, BrickId b = kNoBrick, std::uint64_t serial = 0) {
    queue_.push({t, seq_++, k, a, b, serial});
  }

  void write_start() {
    if (!trace_) return;
    json start{{"event", "start"}, {"grid", s_.grid.counts}, {"policy", result_.policy}, {"scenario", s_.name}};
    if (s_.view.orthographic)
      start["direction"] = s_.view.direction;
    else
      start["eye"] = s_.view.eye;
    json agents = json::array();
    for (std::size_t a = 0; a < s_.agents.size(); ++a)
      agents.push_back({{"id", a},
                        {"name", s_.agents[a].name},
                        {"seconds_per_cost", s_.agents[a].seconds_per_cost},
                        {"inflight", 1}});
    start["agents"] = agents;
    // What an independent checker needs without knowing the policy's code: live copies of a
    // brick at most (primary, backup, rescue), and each agent's jobs at most ("inflight").
    start["max_copies"] = Scheduler::max_copies();
    start["tile_bytes"] = s_.tile_bytes;
    start["brick_cost"] = s_.brick_cost;
    start["held_tile_budget_bytes"] =
        s_.held_budget_bytes == std::numeric_limits<std::uint64_t>::max() ? json(nullptr) : json(s_.held_budget_bytes);
    start["submission_interval_s"] = s_.submissions_per_s > 0 ? 1.0 / s_.submissions_per_s : 0.0;
    trace_->record(start);
  }

  // The agent's true state, for the trace: lost, paused by its owner, busy with a job, ready.
  void show(double t, AgentId a) {
    const AgentRun& r = runs_[a];
    if (!r.joined) return;
    const char* state = r.lost                            ? "lost"
                        : !r.availability.available_at(t) ? "paused"
                        : r.job.brick != kNoBrick         ? "busy"
                                                          : "ready";
    if (r.shown == state) return;
    runs_[a].shown = state;
    if (trace_) trace_->record(trace::agent(t, a, state));
  }

  // Account the job's computing up to `until` and take it off the agent.
  void end_job(AgentId a, double until, bool useful) {
    AgentRun& r = runs_[a];
    const double stop = std::min(until, r.job.finish_at);
    const double computed = r.availability.available_between(r.job.arrive_at, stop);
    compute_s_ += computed;
    if (useful) useful_s_ += computed;
    returned_compute_s_[r.job.brick] = computed;  // written off again if its tile is dropped
    busy_s_ += until - r.job.sent_at;
    r.job = Job{};
  }

  void deliver(double t, const Event& e) {
    decisions_.clear();
    if (s_.oracle_job_times) {
      std::vector<Event> batch{e};
      add_oracle_speeds(t, batch);
      sched_.handle_all(t, batch, decisions_);
    } else {
      sched_.handle(t, e, decisions_);
    }
    apply(t);
  }

  // Scenario::oracle_job_times: each agent's seconds for one unit of cost sent now, through its
  // owner's schedule, as a speed event where it changed (after `batch`, which may be its join).
  void add_oracle_speeds(double t, std::vector<Event>& batch) {
    for (std::size_t a = 0; a < runs_.size(); ++a) {
      AgentRun& r = runs_[a];
      if (!r.joined || r.lost) continue;
      const double start = t + s_.send_transfer_s();
      const double spc = std::min(1e12, r.availability.finish_time(start, s_.agents[a].seconds_per_cost) - start);
      if (spc == r.told_spc) continue;
      r.told_spc = spc;
      batch.push_back(Event::speed(static_cast<AgentId>(a), spc));
    }
  }

  void apply(double t) {
    // Decisions may lead to events at the same time, so copy them out first.
    const std::vector<Decision> ds = decisions_;
    for (const Decision& d : ds) {
      switch (d.kind) {
        case Decision::Kind::kSend:
          start_job(t, d);
          break;
        case Decision::Kind::kCancel:
          cancel_job(t, d);
          break;
        case Decision::Kind::kComposite:
          composite_queue_.push_back(d.brick);
          start_compositing(t);
          break;
        case Decision::Kind::kDrop:
          ++result_.drops;
          result_.wasted_agent_s += returned_compute_s_[d.brick];
          useful_s_ -= returned_compute_s_[d.brick];
          if (trace_) trace_->record(trace::drop(t, d.brick, "budget"));
          break;
      }
    }
    if (const auto w = sched_.next_wakeup(); w && (!wakeup_pending_ || *w < wakeup_at_)) {
      wakeup_pending_ = true;
      wakeup_at_ = *w;
      push(*w, EvKind::kWakeup);
    }
  }

  void start_job(double t, const Decision& d) {
    AgentRun& r = runs_[d.agent];
    if (r.job.brick != kNoBrick)
      throw std::logic_error("scheduler sent brick " + std::to_string(d.brick) + " to busy agent " +
                             std::to_string(d.agent));
    ++submissions_;
    ++result_.sends;
    const int copy = copies_sent_[d.brick]++;
    if (trace_) trace_->record(trace::send(t, d.brick, d.agent, copy, d.copy));
    if (r.lost) return;  // sent to an agent that is gone but not yet known to be: it vanishes
    Job j;
    j.brick = d.brick;
    j.serial = ++serial_;
    j.copy = d.copy;
    j.sent_at = t;
    j.arrive_at = t + s_.send_transfer_s();
    if (std::binary_search(s_.pause_on_jobs.begin(), s_.pause_on_jobs.end(), submissions_) && s_.pause_on_jobs_s > 0) {
      // contract §8: the agent that receives this job is interrupted on receiving it.
      r.availability.add({j.arrive_at, j.arrive_at + s_.pause_on_jobs_s});
      push(j.arrive_at, EvKind::kOwner, d.agent);
      push(j.arrive_at + s_.pause_on_jobs_s, EvKind::kOwner, d.agent);
    }
    const bool held = !s_.holds.empty() && s_.holds[d.agent][d.brick];
    if (!s_.holds.empty() && !held) ++result_.reads;
    const double read = s_.holds.empty() || held ? 0.0 : s_.read_s;
    j.finish_at =
        r.availability.finish_time(j.arrive_at, s_.brick_cost[d.brick] * s_.agents[d.agent].seconds_per_cost + read);
    j.result_at = j.finish_at + s_.return_transfer_s(d.brick);
    r.job = j;
    push(j.result_at, EvKind::kResult, d.agent, d.brick, j.serial);
    show(t, d.agent);
  }

  void cancel_job(double t, const Decision& d) {
    ++result_.cancels;
    if (trace_) trace_->record(trace::cancel(t, d.brick, d.agent));
    AgentRun& r = runs_[d.agent];
    if (r.job.brick != d.brick) return;
    end_job(d.agent, t, false);
    show(t, d.agent);
  }

  void start_compositing(double t) {
    if (compositing_ || composite_queue_.empty()) return;
    compositing_ = true;
    push(t + s_.composite_s, EvKind::kCompositeDone, kNoAgent, composite_queue_.front());
    composite_queue_.pop_front();
  }

  void step(const SimEvent& e) {
    const double t = e.t;
    switch (e.kind) {
      case EvKind::kJoin: {
        if (runs_[e.agent].lost) break;  // lost before it ever joined
        AgentRun& r = runs_[e.agent];
        r.joined = true;
        show(t, e.agent);
        // Joined and, if the manager can know it, paused in one event: no job may reach an
        // agent whose owner has it at the moment it joins.
        r.reported_paused = s_.manager_knows_owner && !r.availability.available_at(t);
        deliver(t, Event::joined(e.agent, s_.agents[e.agent].seconds_per_cost, r.reported_paused));
        break;
      }
      case EvKind::kOwner:
        show(t, e.agent);
        owner_changed(t, e.agent);
        break;
      case EvKind::kLost: {
        AgentRun& r = runs_[e.agent];
        if (r.job.brick != kNoBrick) end_job(e.agent, t, false);
        r.lost = true;
        show(t, e.agent);
        push(t + s_.loss_detection_s, EvKind::kLostDetected, e.agent);
        break;
      }
      case EvKind::kLostDetected:
        if (runs_[e.agent].joined) deliver(t, Event::lost(e.agent));
        break;
      case EvKind::kResult: {
        AgentRun& r = runs_[e.agent];
        if (r.lost || r.job.serial != e.serial) break;  // cancelled or lost meanwhile
        const BrickId b = r.job.brick;
        end_job(e.agent, t, true);
        if (result_.rendered_by[b] == kNoAgent && sched_.state(b) == BrickState::kInFlight)
          result_.rendered_by[b] = e.agent;
        if (trace_) trace_->record(trace::result(t, b, e.agent));
        show(t, e.agent);
        deliver(t, Event::result(b, e.agent));
        break;
      }
      case EvKind::kCompositeDone:
        compositing_ = false;
        last_composite_ = t;
        result_.composite_times.push_back(t);
        if (trace_) trace_->record(trace::composite(t, e.brick));
        deliver(t, Event::composited(e.brick));
        start_compositing(t);
        break;
      case EvKind::kWakeup:
        if (wakeup_pending_ && t == wakeup_at_) wakeup_pending_ = false;
        decisions_.clear();
        if (s_.oracle_job_times) {
          std::vector<Event> speeds;
          add_oracle_speeds(t, speeds);
          if (speeds.empty())
            sched_.tick(t, decisions_);
          else
            sched_.handle_all(t, speeds, decisions_);  // dispatches, as tick does
        } else {
          sched_.tick(t, decisions_);
        }
        apply(t);
        break;
    }
  }

  // Tell the manager about the owner, if it can know (scenario key manager_knows_owner).
  void owner_changed(double t, AgentId a) {
    AgentRun& r = runs_[a];
    if (!s_.manager_knows_owner || !r.joined || r.lost) return;
    const bool paused = !r.availability.available_at(t);
    if (paused == r.reported_paused) return;
    r.reported_paused = paused;
    deliver(t, paused ? Event::paused(a) : Event::resumed(a));
  }

  PolicyResult finish() {
    const double makespan = last_composite_;
    for (std::size_t a = 0; a < runs_.size(); ++a)
      if (runs_[a].job.brick != kNoBrick) end_job(static_cast<AgentId>(a), makespan, false);
    double available = 0;
    for (std::size_t a = 0; a < runs_.size(); ++a) {
      const AgentSpec& spec = s_.agents[a];
      available += runs_[a].availability.available_between(spec.join_at, std::min(spec.lost_at, makespan));
    }
    result_.makespan = makespan;
    result_.utilisation = available > 0 ? compute_s_ / available : 0;
    result_.useful_utilisation = available > 0 ? useful_s_ / available : 0;
    result_.busy_fraction = makespan > 0 ? busy_s_ / (makespan * static_cast<double>(runs_.size())) : 0;
    result_.peak_held_bytes = sched_.peak_held_bytes();
    result_.peak_held_tiles = sched_.peak_held_tiles();
    result_.backups = sched_.backup_count();
    result_.rescues = sched_.rescue_count();
    result_.past_horizon = makespan > s_.horizon_s;
    if (trace_) trace_->record(trace::end(makespan));
    return result_;
  }

  const Scenario& s_;
  VisibilityDag dag_;
  Scheduler sched_;
  TraceSink* trace_;
  std::vector<AgentRun> runs_;
  std::priority_queue<SimEvent, std::vector<SimEvent>, std::greater<>> queue_;
  std::uint64_t seq_ = 0;
  std::uint64_t serial_ = 0;
  std::int64_t submissions_ = 0;
  std::vector<Decision> decisions_;
  std::deque<BrickId> composite_queue_;
  std::vector<double> returned_compute_s_ = std::vector<double>(static_cast<std::size_t>(s_.grid.brick_count()), 0.0);
  std::vector<int> copies_sent_ = std::vector<int>(static_cast<std::size_t>(s_.grid.brick_count()), 0);
  bool compositing_ = false;
  bool wakeup_pending_ = false;
  double wakeup_at_ = 0;
  double last_composite_ = 0;
  double compute_s_ = 0, useful_s_ = 0, busy_s_ = 0;
  PolicyResult result_;
};

}  // namespace

PolicyResult simulate(const Scenario& scenario, const PolicyConfig& policy, TraceSink* trace) {
  Scenario s = scenario;
  std::sort(s.pause_on_jobs.begin(), s.pause_on_jobs.end());
  return Simulation(s, policy, trace).run();
}

}  // namespace bc::sched::sim
