#include "scheduler/simulator/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scheduler/error.h"
#include "scheduler/simulator/clairvoyant.h"
#include "scheduler/simulator/random_pool.h"
#include "scheduler/simulator/trace_writer.h"

#ifndef BRICKCAST_PLOT_SCRIPT
#define BRICKCAST_PLOT_SCRIPT "tools/plot_simulation.py"
#endif

namespace bc::sched::sim {

namespace {

PolicyConfig parse_or_throw(const std::string& name) {
  try {
    return parse_policy(name);
  } catch (const std::invalid_argument& e) {
    std::string known;
    for (const auto& p : policy_names()) known += (known.empty() ? "" : ", ") + p;
    throw sched::Error(std::string("--policy: ") + e.what() + " (known: " + known + ")");
  }
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

Report run_policies(const Scenario& scenario, const std::vector<std::string>& policies, TraceSink* trace) {
  Report r;
  r.scenario = scenario;
  r.bounds = lower_bounds(scenario);
  for (const std::string& name : policies) {
    const PolicyConfig p = parse_or_throw(name);
    r.results.push_back(simulate(scenario, p, trace));
    r.holds_tiles.push_back(p.exception_handling || p.speculation);
  }
  return r;
}

std::string format_table(const Report& r) {
  const LowerBounds& lb = r.bounds;
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "scenario %s: %d bricks, %zu agents, seed %llu\n", r.scenario.name.c_str(),
                r.scenario.grid.brick_count(), r.scenario.agents.size(),
                static_cast<unsigned long long>(r.scenario.seed));
  o << line;
  std::snprintf(line, sizeof line,
                "lower bound, every policy: %.1f s (capacity %.1f, indivisible bricks %.1f, submission %.1f, costliest "
                "brick %.1f, "
                "compositing %.1f)\n",
                lb.all_policies, lb.capacity, lb.indivisible, lb.submission, lb.costliest_brick, lb.compositing);
  o << line;
  std::snprintf(line, sizeof line, "lower bound, policies holding no tiles: %.1f s (critical path %.1f)\n",
                std::max(lb.all_policies, lb.critical_path), lb.critical_path);
  o << line;
  std::snprintf(line, sizeof line, "%-16s %11s %7s %7s %6s %6s %7s %5s %7s %7s %5s\n", "policy", "makespan[s]",
                "/bound", "/nohold", "util", "useful", "busy", "held", "backups", "rescues", "drops");
  o << line;
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    const PolicyResult& p = r.results[i];
    const double nohold = std::max(lb.all_policies, lb.critical_path);
    char nohold_ratio[32] = "-";
    if (!r.holds_tiles[i]) std::snprintf(nohold_ratio, sizeof nohold_ratio, "%.3f", p.makespan / nohold);
    std::snprintf(line, sizeof line, "%-16s %11.1f %7.3f %7s %5.1f%% %5.1f%% %6.1f%% %5d %7d %7d %5d%s\n",
                  p.policy.c_str(), p.makespan, lb.all_policies > 0 ? p.makespan / lb.all_policies : 0.0, nohold_ratio,
                  100 * p.utilisation, 100 * p.useful_utilisation, 100 * p.busy_fraction, p.peak_held_tiles, p.backups,
                  p.rescues, p.drops, p.past_horizon ? "  (ran past the owners' schedules)" : "");
    o << line;
  }
  return o.str();
}

nlohmann::json report_json(const Report& r) {
  using nlohmann::json;
  const LowerBounds& lb = r.bounds;
  json policies = json::object();
  std::string best;
  double best_makespan = kNever;
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    const PolicyResult& p = r.results[i];
    const double nohold = std::max(lb.all_policies, lb.critical_path);
    policies[p.policy] = {
        {"makespan", p.makespan},
        {"lower_bound", lb.all_policies},
        {"ratio", lb.all_policies > 0 ? p.makespan / lb.all_policies : 0.0},
        {"critical_path_bound", r.holds_tiles[i] ? json(nullptr) : json(nohold)},
        {"ratio_to_critical_path_bound", r.holds_tiles[i] ? json(nullptr) : json(p.makespan / nohold)},
        {"utilisation", p.utilisation},
        {"useful_utilisation", p.useful_utilisation},
        {"busy_fraction", p.busy_fraction},
        {"peak_held_bytes", p.peak_held_bytes},
        {"peak_held_tiles", p.peak_held_tiles},
        {"sends", p.sends},
        {"backups", p.backups},
        {"rescues", p.rescues},
        {"cancels", p.cancels},
        {"drops", p.drops},
        {"wasted_agent_seconds", p.wasted_agent_s},
        {"past_horizon", p.past_horizon},
    };
    if (p.makespan < best_makespan) {
      best_makespan = p.makespan;
      best = p.policy;
    }
  }
  return {
      {"scenario", r.scenario.name},
      {"seed", r.scenario.seed},
      {"bricks", r.scenario.grid.brick_count()},
      {"agents", r.scenario.agents.size()},
      {"lower_bound",
       {{"all_policies", lb.all_policies},
        {"capacity", lb.capacity},
        {"indivisible", lb.indivisible},
        {"submission", lb.submission},
        {"costliest_brick", lb.costliest_brick},
        {"compositing", lb.compositing},
        {"critical_path", lb.critical_path}}},
      {"best_policy", best},
      {"best_ratio", lb.all_policies > 0 ? best_makespan / lb.all_policies : 0.0},
      {"policies", policies},
  };
}

void run_simulate(const SimulateOptions& options, std::ostream& out) {
  if (options.random_pools > 0) return run_random_pools(options, out);
  const std::uint64_t* seed = options.seed ? &*options.seed : nullptr;
  const Scenario scenario = load_scenario(options.scenario_path, seed);
  const std::vector<std::string>& policies = options.policies.empty() ? scenario.policies : options.policies;
  for (const auto& p : policies) parse_or_throw(p);

  const std::string plot_trace = options.plot_prefix.empty() ? "" : options.plot_prefix + "-trace.jsonl";
  const std::string trace_path = !options.trace_path.empty() ? options.trace_path : plot_trace;
  std::optional<JsonLinesWriter> writer;
  if (!trace_path.empty()) writer.emplace(trace_path);
  const Report report = run_policies(scenario, policies, writer ? &*writer : nullptr);
  if (writer) writer->close();
  out << format_table(report);

  if (!options.json_path.empty()) {
    std::ofstream f(options.json_path);
    if (!f) throw sched::Error("--json " + options.json_path + ": cannot open the file for writing");
    f << report_json(report).dump(2) << '\n';
    if (!f) throw sched::Error("--json " + options.json_path + ": writing failed");
  }
  if (!options.plot_prefix.empty()) {
    const char* env = std::getenv("BRICKCAST_PLOT_SCRIPT");
    const std::string script = env && *env ? env : BRICKCAST_PLOT_SCRIPT;
    const std::string cmd = "/usr/bin/python3 " + shell_quote(script) + " --out " + shell_quote(options.plot_prefix) +
                            " " + shell_quote(trace_path);
    if (std::system(cmd.c_str()) != 0)
      throw sched::Error("--plot: the plot script failed (" + cmd + "); it needs /usr/bin/python3 with matplotlib");
    out << "plots: " << options.plot_prefix << "-progress.png, " << options.plot_prefix << "-timeline.png\n";
  }
}

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  // Nearest rank: the p90 of 200 values is the 180th.
  const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(k, 1, v.size()) - 1];
}

}  // namespace

void run_random_pools(const SimulateOptions& options, std::ostream& out) {
  const std::uint64_t seed = options.seed.value_or(1);
  const std::vector<std::string> policies = options.policies.empty() ? policy_names() : options.policies;
  for (const auto& p : policies) parse_or_throw(p);
  if (!options.write_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.write_dir, ec);
    if (ec) throw sched::Error("--write " + options.write_dir + ": " + ec.message());
  }
  const std::vector<std::string> paper{"sequential", "dynamic", "dynamic-eh"};
  const std::size_t np = policies.size();
  std::vector<std::vector<double>> ratio(np);
  std::vector<int> best(np, 0), behind(np, 0), drops(np, 0);
  std::vector<double> wasted(np, 0), computed(np, 0);
  std::vector<double> raised;       // how much the indivisible-brick bound raised the bound, where it did
  std::vector<double> clairvoyant;  // a clairvoyant list schedule's makespan / bound, where it kept the budget
  std::vector<std::pair<double, std::string>> worst;  // the last policy's worst pools, for the note
  nlohmann::json all = nlohmann::json::array();
  for (int i = 0; i < options.random_pools; ++i) {
    nlohmann::json doc = random_pool(seed, i);
    for (const auto& [key, value] : options.set_keys) {
      try {
        doc[key] = nlohmann::json::parse(value);
      } catch (const nlohmann::json::parse_error&) {
        throw sched::Error("--set " + key + "=" + value + ": the value is not JSON");
      }
    }
    const Scenario s = parse_scenario(doc, doc["name"].get<std::string>());
    if (!options.write_dir.empty()) {
      const std::string path = options.write_dir + "/" + s.name + ".json";
      std::ofstream f(path);
      f << doc.dump(2) << '\n';
      if (!f) throw sched::Error("--write " + path + ": writing failed");
    }
    const Report r = run_policies(s, policies, nullptr);
    const double bound = r.bounds.all_policies;
    const LowerBounds& lb = r.bounds;
    const double old_bound = std::max({lb.capacity, lb.submission, lb.costliest_brick, lb.compositing});
    if (bound > old_bound * 1.001) raised.push_back(bound / old_bound);
    double best_makespan = kNever, best_paper = kNever;
    for (const PolicyResult& p : r.results) {
      best_makespan = std::min(best_makespan, p.makespan);
      if (std::find(paper.begin(), paper.end(), p.policy) != paper.end()) best_paper = std::min(best_paper, p.makespan);
    }
    for (std::size_t k = 0; k < np; ++k) {
      const PolicyResult& p = r.results[k];
      ratio[k].push_back(p.makespan / bound);
      best[k] += p.makespan <= best_makespan * (1 + 1e-9);
      behind[k] += best_paper < kNever && p.makespan > 1.05 * best_paper;
      drops[k] += p.drops;
      wasted[k] += p.wasted_agent_s;
      computed[k] += p.utilisation;  // summed for the mean below
    }
    const ClairvoyantSchedule c = clairvoyant_schedule(s);
    if (c.makespan < kNever) clairvoyant.push_back(c.makespan / bound);
    char line[64];
    std::snprintf(line, sizeof line, " (clairvoyant %.3f)", c.makespan / bound);
    worst.emplace_back(r.results.back().makespan / bound, s.name + ": " + s.description + line);
    if (!options.json_path.empty()) {
      all.push_back(report_json(r));
      all.back()["clairvoyant_makespan"] = c.makespan < kNever ? nlohmann::json(c.makespan) : nlohmann::json(nullptr);
    }
  }
  char line[512];
  std::snprintf(line, sizeof line, "%d random pools, seed %llu (makespan / lower bound valid for every policy)\n",
                options.random_pools, static_cast<unsigned long long>(seed));
  out << line;
  std::snprintf(line, sizeof line, "%-16s %7s %7s %7s %6s %12s %7s %12s %9s\n", "policy", "median", "p90", "max",
                "best", ">5% behind", "drops", "wasted[a-s]", "mean util");
  out << line;
  for (std::size_t k = 0; k < np; ++k) {
    std::snprintf(line, sizeof line, "%-16s %7.3f %7.3f %7.3f %6d %12d %7d %12.0f %8.1f%%\n", policies[k].c_str(),
                  quantile(ratio[k], 0.5), quantile(ratio[k], 0.9), quantile(ratio[k], 1.0), best[k], behind[k],
                  drops[k], wasted[k], 100 * computed[k] / std::max(1, options.random_pools));
    out << line;
  }
  std::snprintf(line, sizeof line,
                "the indivisible-brick bound raised the bound on %zu of %d pools (median x%.3f, max x%.3f)\n",
                raised.size(), options.random_pools, quantile(raised, 0.5), quantile(raised, 1.0));
  out << line;
  std::snprintf(line, sizeof line,
                "a clairvoyant list schedule (knows every owner's schedule) within the budget on %zu of %d pools: "
                "median %.3f, p90 %.3f, max %.3f x the bound\n",
                clairvoyant.size(), options.random_pools, quantile(clairvoyant, 0.5), quantile(clairvoyant, 0.9),
                quantile(clairvoyant, 1.0));
  out << line;
  std::sort(worst.begin(), worst.end(), std::greater<>());
  out << "worst pools for " << policies.back() << ":\n";
  for (std::size_t i = 0; i < std::min<std::size_t>(5, worst.size()); ++i) {
    std::snprintf(line, sizeof line, "  %.3f  ", worst[i].first);
    out << line << worst[i].second << '\n';
  }
  if (!options.json_path.empty()) {
    std::ofstream f(options.json_path);
    f << all.dump(1) << '\n';
    if (!f) throw sched::Error("--json " + options.json_path + ": writing failed");
  }
}

}  // namespace bc::sched::sim
