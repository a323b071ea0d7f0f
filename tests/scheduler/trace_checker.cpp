#include "tests/scheduler/trace_checker.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace bc::test {

namespace {

using nlohmann::json;

struct Replay {
  int nx = 0, ny = 0, nz = 0;
  std::vector<std::vector<int>> fronts;  // per brick: front neighbour ids
  std::vector<int> level;
  std::vector<int> home;  // per brick: the agent holding its data from the last frame (affinity), or -1
  std::vector<double> tile;
  double budget = INFINITY;
  double interval = 0;
  std::string policy;

  std::vector<char> finished;  // composited or skipped
  std::vector<char> composited;
  std::vector<char> returned;
  std::vector<int> backups;
  std::vector<std::set<int>> live;       // agents holding a live copy of the brick
  std::vector<std::set<int>> ghost;      // copies on lost agents, until the brick is sent again
  std::map<int, std::set<int>> jobs_of;  // agent -> bricks it holds
  std::map<int, int> inflight;           // agent -> jobs it may hold (start line or agent event; 1)
  int max_copies = 3;                    // live copies of one brick at most (start line)
  std::set<int> dropping;                // results about to be dropped
  std::set<int> lost_agents;
  std::set<int> silent_agents;  // real runs: taken for silent, until the agent is heard again
  std::vector<std::string> errors;

  void error(double t, const std::string& what) {
    std::ostringstream s;
    s << "t=" << t << " " << policy << ": " << what;
    errors.push_back(s.str());
  }
  int count(int b) const {
    int c = 0;
    for (int f : fronts[b]) c += !finished[f];
    return c;
  }
  double held() const {
    double h = 0;
    for (std::size_t b = 0; b < returned.size(); ++b)
      if (returned[b] && !finished[b] && count(static_cast<int>(b)) > 0) h += tile[b];
    return h;
  }
  // Not being rendered as far as the manager can tell (copies on lost agents still count:
  // the manager learns of a loss later).
  bool available(int b) const { return !finished[b] && !returned[b] && live[b].empty() && ghost[b].empty(); }
  int limit(int a) const {
    const auto it = inflight.find(a);
    return it == inflight.end() ? 1 : it->second;
  }
  // Affinity (docs/scheduling.md): a brick may wait for its home agent while every job slot of
  // that agent is taken, rather than go to `a`.
  bool may_wait_for_home(int b, int a) const {
    if (home.empty() || home[b] < 0 || home[b] == a) return false;
    const auto it = jobs_of.find(home[b]);
    return it != jobs_of.end() && static_cast<int>(it->second.size()) >= limit(home[b]);
  }
};

// contract §6 on one axis: -1 (neighbour i-1), +1 (neighbour i+1) or 0.
int offset(bool ortho, double e_or_d, int i) {
  if (ortho) return e_or_d > 0 ? -1 : (e_or_d < 0 ? 1 : 0);
  if (e_or_d < i) return -1;
  if (e_or_d >= i + 1) return 1;
  return 0;
}

bool starts(const json& j, const char* key) { return j.contains(key) && !j.at(key).is_null(); }

}  // namespace

std::vector<std::vector<json>> split_runs(const std::vector<json>& lines) {
  std::vector<std::vector<json>> runs;
  for (const json& l : lines) {
    if (l.value("event", "") == "start") runs.emplace_back();
    if (!runs.empty()) runs.back().push_back(l);
  }
  return runs;
}

std::vector<std::string> check_trace(const std::vector<json>& lines) {
  Replay r;
  if (lines.empty() || lines.front().value("event", "") != "start") return {"trace does not begin with a start line"};
  const json& st = lines.front();
  r.nx = st["grid"][0];
  r.ny = st["grid"][1];
  r.nz = st["grid"][2];
  r.policy = st.value("policy", "?");
  const int n = r.nx * r.ny * r.nz;
  const bool ortho = starts(st, "direction");
  const json& v = ortho ? st["direction"] : st["eye"];
  const int dims[3] = {r.nx, r.ny, r.nz};
  r.fronts.assign(n, {});
  for (int k = 0; k < r.nz; ++k)
    for (int j = 0; j < r.ny; ++j)
      for (int i = 0; i < r.nx; ++i) {
        const int idx[3] = {i, j, k};
        const int id = i + r.nx * (j + r.ny * k);
        for (int a = 0; a < 3; ++a) {
          const int o = offset(ortho, v[a].get<double>(), idx[a]);
          const int m = idx[a] + o;
          if (o == 0 || m < 0 || m >= dims[a]) continue;
          int q[3] = {i, j, k};
          q[a] = m;
          r.fronts[id].push_back(q[0] + r.nx * (q[1] + r.ny * q[2]));
        }
      }
  r.level.assign(n, -1);
  std::function<int(int)> level = [&](int b) {
    if (r.level[b] >= 0) return r.level[b];
    int l = 0;
    for (int f : r.fronts[b]) l = std::max(l, level(f) + 1);
    return r.level[b] = l;
  };
  for (int b = 0; b < n; ++b) level(b);
  r.tile.assign(n, 0);
  if (st["tile_bytes"].is_array())
    for (int b = 0; b < n; ++b) r.tile[b] = st["tile_bytes"][b].get<double>();
  if (starts(st, "held_tile_budget_bytes")) r.budget = st["held_tile_budget_bytes"].get<double>();
  r.interval = st.value("submission_interval_s", 0.0);
  if (st.contains("home") && st["home"].is_array())
    for (const json& h : st["home"]) r.home.push_back(h.get<int>());
  if (!r.home.empty() && static_cast<int>(r.home.size()) != n) {
    r.error(0, "home names " + std::to_string(r.home.size()) + " bricks, not " + std::to_string(n));
    r.home.clear();
  }
  if (starts(st, "max_copies")) r.max_copies = st["max_copies"].get<int>();
  if (st.contains("agents") && st["agents"].is_array())
    for (const json& a : st["agents"])
      if (a.contains("id") && a.contains("inflight")) r.inflight[a["id"].get<int>()] = a["inflight"].get<int>();
  const bool level_barrier = r.policy == "sequential";
  const bool flag_zero_only =
      r.policy == "dynamic" || r.policy == "critical-path" || r.policy == "speed-aware" || r.policy == "backup";
  const bool eh = r.policy == "dynamic-eh";

  r.finished.assign(n, 0);
  r.composited.assign(n, 0);
  r.returned.assign(n, 0);
  r.backups.assign(n, 0);
  r.live.assign(n, {});
  r.ghost.assign(n, {});
  double last_t = 0, last_send = -INFINITY, last_composite = 0;
  bool ended = false;
  for (std::size_t li = 1; li < lines.size(); ++li) {
    const json& e = lines[li];
    const std::string ev = e.value("event", "");
    const double t = e.value("t", 0.0);
    if (t < last_t - 1e-9) r.error(t, "time goes backwards");
    last_t = t;
    if (ended) r.error(t, "event after end");
    const int b = e.contains("brick") ? e["brick"].get<int>() : -1;
    const int a = e.contains("agent") ? e["agent"].get<int>() : -1;
    if (e.contains("brick") && (b < 0 || b >= n)) {
      r.error(t, "brick id out of range");
      continue;
    }
    if (ev == "send") {
      const std::string kind = e.value("kind", "primary");
      if (r.finished[b] || r.returned[b]) r.error(t, "sent brick " + std::to_string(b) + " that is already done");
      const int limit = r.limit(a);
      if (static_cast<int>(r.jobs_of[a].size()) >= limit)
        r.error(t, "sent brick " + std::to_string(b) + " to agent " + std::to_string(a) + " that holds " +
                       std::to_string(r.jobs_of[a].size()) + " of its " + std::to_string(limit) + " jobs");
      // An agent renders its jobs in order: a second copy there waits behind the first.
      if (r.live[b].count(a))
        r.error(t, "sent a second copy of brick " + std::to_string(b) + " to agent " + std::to_string(a));
      if (r.silent_agents.count(a))
        r.error(t, "sent brick " + std::to_string(b) + " to agent " + std::to_string(a) + " while it is silent");
      if (static_cast<int>(r.live[b].size()) >= r.max_copies)
        r.error(t, "sent a copy of brick " + std::to_string(b) + " beyond max_copies " + std::to_string(r.max_copies));
      if (t < last_send + r.interval - 1e-6) r.error(t, "submissions closer than the rate limit");
      last_send = t;
      if (kind == "backup" && ++r.backups[b] > 1) r.error(t, "second backup of brick " + std::to_string(b));
      if (kind == "primary") {
        if (level_barrier)
          for (int c = 0; c < n; ++c)
            if (r.level[c] < r.level[b] && !r.finished[c]) {
              r.error(t, "sequential sent brick " + std::to_string(b) + " before lower level brick " +
                             std::to_string(c) + " was composited");
              break;
            }
        if ((flag_zero_only || level_barrier) && r.count(b) != 0)
          r.error(t, r.policy + " sent brick " + std::to_string(b) + " with obstacle flag set");
        if (eh) {
          if (r.count(b) > 1)
            r.error(t,
                    "dynamic-eh sent brick " + std::to_string(b) + " of obscure count " + std::to_string(r.count(b)));
          if (r.count(b) == 1)
            for (int c = 0; c < n; ++c)
              if (r.available(c) && r.count(c) == 0 && !r.may_wait_for_home(c, a)) {
                r.error(t, "dynamic-eh sent count-1 brick " + std::to_string(b) + " while count-0 brick " +
                               std::to_string(c) + " was available");
                break;
              }
        }
      }
      // A primary goes again only once the manager has written the lost copies off; a backup
      // or rescue may go while a copy on an agent lost unbeknown to it is still counted.
      if (kind == "primary") r.ghost[b].clear();
      if (r.lost_agents.count(a)) {
        r.ghost[b].insert(a);
      } else {
        r.live[b].insert(a);
        r.jobs_of[a].insert(b);
      }
    } else if (ev == "result") {
      if (!r.live[b].count(a))
        r.error(t,
                "result of brick " + std::to_string(b) + " from agent " + std::to_string(a) + " that had no live copy");
      if (r.returned[b] || r.finished[b]) r.error(t, "second result of brick " + std::to_string(b));
      // A tile that comes back over budget is dropped on the spot (a "drop" at the same time):
      // it is never held.
      bool dropped = false;
      for (std::size_t k = li + 1; k < lines.size() && lines[k].value("t", 0.0) == t; ++k) {
        if (lines[k].value("brick", -1) != b) continue;
        const std::string next = lines[k].value("event", "");
        dropped = next == "drop";
        if (next != "cancel") break;
      }
      if (dropped)
        r.dropping.insert(b);
      else
        r.returned[b] = 1;
      r.live[b].erase(a);
      r.jobs_of[a].erase(b);
    } else if (ev == "failed") {
      // Real runs: the agent reported the job failed; the copy is gone and the brick goes again.
      if (!r.live[b].count(a))
        r.error(t, "failure of brick " + std::to_string(b) + " on agent " + std::to_string(a) + " without a copy");
      r.live[b].erase(a);
      r.jobs_of[a].erase(b);
    } else if (ev == "cancel") {
      // A copy on an agent lost unbeknown to the manager may be cancelled too.
      if (!r.live[b].count(a) && !r.ghost[b].erase(a))
        r.error(t, "cancel of brick " + std::to_string(b) + " on agent " + std::to_string(a) + " without a copy");
      r.live[b].erase(a);
      r.jobs_of[a].erase(b);
    } else if (ev == "composite") {
      if (r.composited[b]) r.error(t, "brick " + std::to_string(b) + " composited twice");
      if (r.finished[b] && !r.composited[b]) r.error(t, "skipped brick " + std::to_string(b) + " composited");
      if (!r.returned[b]) r.error(t, "brick " + std::to_string(b) + " composited before its result came back");
      if (r.count(b) != 0) r.error(t, "brick " + std::to_string(b) + " composited while not combinable");
      if (!r.live[b].empty()) r.error(t, "brick " + std::to_string(b) + " composited with copies still running");
      r.composited[b] = 1;
      r.finished[b] = 1;
      last_composite = t;
    } else if (ev == "skip") {
      if (r.finished[b]) r.error(t, "brick " + std::to_string(b) + " skipped after it was done");
      r.finished[b] = 1;
    } else if (ev == "drop") {
      if (!r.dropping.erase(b)) r.error(t, "drop of brick " + std::to_string(b) + " that did not just come back");
    } else if (ev == "agent") {
      const std::string state = e.value("state", "");
      if (e.contains("inflight")) r.inflight[a] = e["inflight"].get<int>();  // real runs say it here
      if (state == "silent")
        r.silent_agents.insert(a);
      else
        r.silent_agents.erase(a);
      if (state == "lost") {
        r.lost_agents.insert(a);
        for (int held : r.jobs_of[a]) {
          r.live[held].erase(a);
          r.ghost[held].insert(a);
        }
        r.jobs_of.erase(a);
      }
      if (state == "busy" && r.jobs_of[a].empty()) r.error(t, "agent " + std::to_string(a) + " busy without a job");
    } else if (ev == "end") {
      ended = true;
      if (std::abs(e.value("makespan", -1.0) - last_composite) > 1e-6)
        r.error(t, "makespan is not the last composite time");
    } else {
      r.error(t, "unknown event '" + ev + "'");
    }
    if (r.held() > r.budget + 0.5) r.error(t, "held tile bytes exceed the budget");
  }
  if (!ended) r.error(last_t, "no end line");
  for (int b = 0; b < n; ++b)
    if (!r.finished[b]) r.error(last_t, "brick " + std::to_string(b) + " never composited");
  return r.errors;
}

}  // namespace bc::test
