#include "scheduler/simulator/scenario.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scheduler/error.h"
#include "scheduler/policy.h"
#include "scheduler/simulator/random.h"

namespace bc::sched::sim {

namespace {

using nlohmann::json;

// Reads one JSON object, naming the file and the key path in every error, and refusing
// keys it does not know (a typo must not silently fall back to a default).
class Reader {
 public:
  Reader(const json& obj, std::string source, std::string path)
      : obj_(obj), source_(std::move(source)), path_(std::move(path)) {
    if (!obj_.is_object()) fail("", "must be an object");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw sched::Error("scenario " + source_ + ": " +
                       (key.empty() ? (path_.empty() ? "the document" : "'" + path_ + "'") : "key '" + at(key) + "'") +
                       " " + what);
  }
  std::string at(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  bool has(const std::string& key) {
    used_.insert(key);
    return obj_.contains(key) && !obj_.at(key).is_null();
  }
  const json& get(const std::string& key) {
    if (!has(key)) fail(key, "is missing");
    return obj_.at(key);
  }
  double number(const std::string& key, double fallback, double min, bool min_open = false) {
    if (!has(key)) return fallback;
    const json& v = obj_.at(key);
    if (!v.is_number()) fail(key, "must be a number, got " + v.dump());
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < min || (min_open && x == min))
      fail(key, std::string("must be ") + (min_open ? "> " : ">= ") + format(min) + ", got " + v.dump());
    return x;
  }
  bool boolean(const std::string& key, bool fallback) {
    if (!has(key)) return fallback;
    if (!obj_.at(key).is_boolean()) fail(key, "must be true or false, got " + obj_.at(key).dump());
    return obj_.at(key).get<bool>();
  }
  std::string string(const std::string& key, const std::string& fallback) {
    if (!has(key)) return fallback;
    if (!obj_.at(key).is_string()) fail(key, "must be a string, got " + obj_.at(key).dump());
    return obj_.at(key).get<std::string>();
  }
  std::array<double, 3> triple(const std::string& key) {
    const json& v = get(key);
    if (!v.is_array() || v.size() != 3 || !std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); }))
      fail(key, "must be an array of 3 numbers, got " + v.dump());
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  }
  Reader child(const std::string& key) { return Reader(get(key), source_, at(key)); }
  void finish() const {
    for (auto it = obj_.begin(); it != obj_.end(); ++it)
      if (!used_.count(it.key())) fail(it.key(), "is not a known key");
  }
  const std::string& source() const { return source_; }

  static std::string format(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }

 private:
  const json& obj_;
  std::string source_;
  std::string path_;
  std::set<std::string> used_;
};

std::vector<Interval> parse_intervals(Reader& r, const std::string& key) {
  const json& list = r.get(key);
  if (!list.is_array()) r.fail(key, "must be an array of [begin, end] pairs");
  std::vector<Interval> out;
  for (const json& p : list) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number() ||
        !(p[1].get<double>() >= p[0].get<double>()))
      r.fail(key, "must hold [begin, end] pairs with end >= begin, got " + p.dump());
    out.push_back({p[0].get<double>(), p[1].get<double>()});
  }
  return out;
}

// Unavailable intervals of the `index`-th agent of a group, laid out up to the horizon.
std::vector<Interval> parse_availability(Reader& r, std::size_t index, double horizon, Random& rng) {
  std::vector<Interval> out;
  if (r.has("unavailable")) out = parse_intervals(r, "unavailable");
  if (r.has("periodic")) {
    Reader p = r.child("periodic");
    const double period = p.number("period", 0, 0, true);
    const double off = p.number("unavailable", 0, 0);
    if (off > period) p.fail("unavailable", "must be <= period (" + Reader::format(period) + ")");
    const double offset =
        p.number("offset", 0, -1e300) + p.number("offset_step", 0, -1e300) * static_cast<double>(index);
    p.finish();
    // Intervals [offset + n*period, + off) for every n that reaches [0, horizon].
    double start = offset - std::ceil((offset + off) / period) * period;
    for (; start < horizon; start += period)
      if (start + off > 0) out.push_back({std::max(0.0, start), start + off});
  }
  if (r.has("random")) {
    Reader p = r.child("random");
    const double up = p.number("mean_available", 0, 0, true);
    const double down = p.number("mean_unavailable", 0, 0, true);
    p.finish();
    for (double t = rng.exponential(up); t < horizon;) {
      const double d = rng.exponential(down);
      out.push_back({t, t + d});
      t += d + rng.exponential(up);
    }
  }
  r.finish();
  return out;
}

template <class T>
std::vector<T> per_brick(Reader& r, const std::string& key, T fallback, std::int32_t n, Random& rng, double min_value) {
  std::vector<T> out(n, fallback);
  if (!r.has(key)) return out;
  const json& v = r.get(key);
  if (v.is_number()) {
    const double x = v.get<double>();
    if (!(x >= min_value)) r.fail(key, "must be >= " + Reader::format(min_value) + ", got " + v.dump());
    std::fill(out.begin(), out.end(), static_cast<T>(x));
  } else if (v.is_array()) {
    if (static_cast<std::int32_t>(v.size()) != n)
      r.fail(key, "has " + std::to_string(v.size()) + " entries for " + std::to_string(n) + " bricks");
    for (std::int32_t b = 0; b < n; ++b) {
      if (!v[b].is_number() || !(v[b].get<double>() >= min_value))
        r.fail(key, "entry " + std::to_string(b) + " must be a number >= " + Reader::format(min_value) + ", got " +
                        v[b].dump());
      out[b] = static_cast<T>(v[b].get<double>());
    }
  } else if (v.is_object()) {
    Reader o = r.child(key);
    Reader u = o.child("random");
    const double lo = u.number("min", 0, min_value), hi = u.number("max", 0, min_value);
    if (hi < lo) u.fail("max", "must be >= min");
    u.finish();
    o.finish();
    for (auto& x : out) x = static_cast<T>(rng.uniform(lo, hi));
  } else {
    r.fail(key, "must be a number, a per-brick array or {\"random\": {\"min\", \"max\"}}");
  }
  return out;
}

}  // namespace

Scenario parse_scenario(const json& doc, const std::string& source, const std::uint64_t* seed_override) {
  Reader r(doc, source, "");
  Scenario s;
  s.name = r.string("name", source);
  s.description = r.string("description", "");
  const auto seed_in_file = static_cast<std::uint64_t>(r.number("seed", 1, 0));
  s.seed = seed_override ? *seed_override : seed_in_file;
  Random rng(s.seed);

  const auto grid = r.triple("grid");
  for (int a = 0; a < 3; ++a) {
    if (grid[a] < 1 || grid[a] != std::floor(grid[a]) || grid[a] > 4096)
      r.fail("grid", "must hold 3 whole brick counts in 1..4096, got " + r.get("grid").dump());
    s.grid.counts[a] = static_cast<std::int32_t>(grid[a]);
  }
  if (static_cast<double>(s.grid.counts[0]) * s.grid.counts[1] * s.grid.counts[2] > (1 << 22))
    r.fail("grid", "has more than 4M bricks");
  const bool has_eye = r.has("eye"), has_dir = r.has("direction");
  if (has_eye == has_dir) r.fail(has_eye ? "direction" : "eye", "give exactly one of 'eye' and 'direction'");
  if (has_eye) {
    s.view.eye = r.triple("eye");
  } else {
    s.view.orthographic = true;
    s.view.direction = r.triple("direction");
    if (s.view.direction == std::array<double, 3>{0, 0, 0}) r.fail("direction", "must not be zero");
  }
  const std::int32_t n = s.grid.brick_count();
  s.brick_cost = per_brick<double>(r, "brick_cost", 1.0, n, rng, 0.0);

  if (r.has("transfer")) {
    Reader t = r.child("transfer");
    s.latency_s = t.number("latency_s", 0, 0);
    s.bandwidth_bytes_per_s = t.number("bandwidth_bytes_per_s", kNever, 0, true);
    s.brick_bytes = static_cast<std::uint64_t>(t.number("brick_bytes", 0, 0));
    s.tile_bytes = per_brick<std::uint64_t>(t, "tile_bytes", 0, n, rng, 0.0);
    t.finish();
  } else {
    s.tile_bytes.assign(n, 0);
  }
  s.submissions_per_s = r.number("submissions_per_s", 0, 0);
  s.composite_s = r.number("composite_s", 0, 0);
  if (r.has("held_tile_budget_bytes"))
    s.held_budget_bytes = static_cast<std::uint64_t>(r.number("held_tile_budget_bytes", 0, 0));
  s.manager_knows_owner = r.boolean("manager_knows_owner", true);
  s.oracle_job_times = r.boolean("oracle_job_times", false);
  s.loss_detection_s = r.number("loss_detection_s", 0, 0);
  if (r.has("pause_on_jobs")) {
    Reader p = r.child("pause_on_jobs");
    const json& jobs = p.get("jobs");
    if (!jobs.is_array()) p.fail("jobs", "must be an array of submission numbers");
    for (const json& j : jobs) {
      if (!j.is_number_integer() || j.get<std::int64_t>() < 1)
        p.fail("jobs", "must hold submission numbers >= 1, got " + j.dump());
      s.pause_on_jobs.push_back(j.get<std::int64_t>());
    }
    s.pause_on_jobs_s = p.number("seconds", 0, 0);
    p.finish();
  }
  if (r.has("skip")) {
    const json& list = r.get("skip");
    if (!list.is_array()) r.fail("skip", "must be an array of brick ids");
    for (const json& b : list) {
      if (!b.is_number_integer() || b.get<std::int64_t>() < 0 || b.get<std::int64_t>() >= n)
        r.fail("skip", "must hold brick ids in 0.." + std::to_string(n - 1) + ", got " + b.dump());
      s.skip.push_back(static_cast<BrickId>(b.get<std::int64_t>()));
    }
  }
  if (r.has("policies")) {
    const json& list = r.get("policies");
    if (!list.is_array() || list.empty()) r.fail("policies", "must be a non-empty array of policy names");
    for (const json& p : list) {
      if (!p.is_string()) r.fail("policies", "must hold policy names, got " + p.dump());
      try {
        parse_policy(p.get<std::string>());
      } catch (const std::invalid_argument& e) {
        r.fail("policies", e.what());
      }
      s.policies.push_back(p.get<std::string>());
    }
  } else {
    s.policies = policy_names();
  }

  // Agents: groups of `count` alike agents. Their schedules are laid out up to a horizon well
  // past any sensible makespan (after it, agents are always available).
  const json& groups = r.get("agents");
  if (!groups.is_array() || groups.empty()) r.fail("agents", "must be a non-empty array of agent groups");
  double total_cost = 0;
  for (double c : s.brick_cost) total_cost += c;
  double slowest = 0, agent_count = 0, latest_join = 0;
  auto number_or = [](const json& g, const char* key, double fallback) {
    return g.contains(key) && g.at(key).is_number() ? g.at(key).get<double>() : fallback;
  };
  for (const json& g : groups) {
    if (!g.is_object()) r.fail("agents", "must hold objects, got " + g.dump());
    slowest = std::max(slowest, number_or(g, "seconds_per_cost", 1.0));
    agent_count += number_or(g, "count", 1.0);
    latest_join = std::max(latest_join, number_or(g, "join_at", 0.0));
  }
  const double rate_time = s.submissions_per_s > 0 ? n / s.submissions_per_s : 0;
  s.horizon_s =
      8 * (total_cost * slowest / std::max(1.0, agent_count) + rate_time + s.pause_on_jobs_s * s.pause_on_jobs.size() +
           slowest * (*std::max_element(s.brick_cost.begin(), s.brick_cost.end()))) +
      latest_join + 1e4;
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    Reader g(groups[gi], source, "agents[" + std::to_string(gi) + "]");
    const double count = g.number("count", 1, 1);
    if (count != std::floor(count) || count > 100000) g.fail("count", "must be a whole number up to 100000");
    const std::string name = g.string("name", "agent");
    const double spc = g.number("seconds_per_cost", 0, 0, true);
    if (!g.has("seconds_per_cost")) g.fail("seconds_per_cost", "is missing");
    const double join = g.number("join_at", 0, 0);
    const double lost = g.number("lost_at", kNever, 0);
    const bool has_avail = g.has("availability");
    for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i) {
      AgentSpec a;
      a.name = name + "-" + std::to_string(i);
      a.seconds_per_cost = spc;
      a.join_at = join;
      a.lost_at = lost;
      if (has_avail) {
        Reader av = g.child("availability");
        a.availability = Availability(parse_availability(av, i, s.horizon_s, rng));
      }
      s.agents.push_back(std::move(a));
    }
    g.finish();
  }
  r.finish();
  return s;
}

Scenario load_scenario(const std::string& path, const std::uint64_t* seed_override) {
  std::ifstream in(path);
  if (!in) throw sched::Error("scenario " + path + ": cannot open the file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw sched::Error("scenario " + path + ": not valid JSON: " + e.what());
  }
  return parse_scenario(doc, path, seed_override);
}

}  // namespace bc::sched::sim
