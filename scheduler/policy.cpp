#include "scheduler/policy.h"

#include <stdexcept>

namespace bc::sched {

namespace {

PolicyConfig preset(const std::string& name) {
  PolicyConfig p;
  p.name = name;
  if (name == "sequential") {
    p.level_barrier = true;
  } else if (name == "dynamic") {
  } else if (name == "dynamic-eh") {
    p.exception_handling = true;
  } else if (name == "critical-path") {
    p.priority = Priority::kCriticalPath;
  } else if (name == "speed-aware") {
    p.priority = Priority::kCriticalPath;
    p.speed_aware = true;
  } else if (name == "speculative") {
    p.priority = Priority::kCriticalPath;
    p.speed_aware = true;
    p.speculation = true;
  } else if (name == "backup") {
    p.priority = Priority::kCriticalPath;
    p.speed_aware = true;
    p.backups = true;
    p.rescues = true;
  } else if (name == "combined") {
    p.priority = Priority::kCriticalPath;
    p.speed_aware = true;
    p.speculation = true;
    p.backups = true;
    p.rescues = true;
    p.measured_speed = true;
  } else {
    throw std::invalid_argument("unknown policy '" + name + "'");
  }
  return p;
}

bool parse_bool(const std::string& key, const std::string& v) {
  if (v == "1" || v == "true" || v == "on") return true;
  if (v == "0" || v == "false" || v == "off") return false;
  throw std::invalid_argument("policy option '" + key + "' wants true/false, got '" + v + "'");
}

double parse_number(const std::string& key, const std::string& v) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::logic_error&) {
    used = 0;
  }
  if (used == 0 || used != v.size())
    throw std::invalid_argument("policy option '" + key + "' wants a number, got '" + v + "'");
  return x;
}

}  // namespace

PolicyConfig parse_policy(const std::string& spec) {
  const auto colon = spec.find(':');
  PolicyConfig p = preset(spec.substr(0, colon));
  if (colon == std::string::npos) return p;
  p.name = spec;
  std::string rest = spec.substr(colon + 1);
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string item = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("policy option '" + item + "' wants key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "k") {
      p.speculation_max_count = static_cast<int>(parse_number(key, value));
      if (p.speculation_max_count < 1 || p.speculation_max_count > 3)
        throw std::invalid_argument("policy option 'k' must be 1..3, got '" + value + "'");
    } else if (key == "backup_factor") {
      p.backup_factor = parse_number(key, value);
      if (!(p.backup_factor > 0)) throw std::invalid_argument("policy option 'backup_factor' must be > 0");
    } else if (key == "endgame_backup_factor") {
      p.endgame_backup_factor = parse_number(key, value);
      if (!(p.endgame_backup_factor > 0))
        throw std::invalid_argument("policy option 'endgame_backup_factor' must be > 0");
    } else if (key == "speculation") {
      p.speculation = parse_bool(key, value);
    } else if (key == "speed_aware") {
      p.speed_aware = parse_bool(key, value);
    } else if (key == "backups") {
      p.backups = parse_bool(key, value);
    } else if (key == "rescues") {
      p.rescues = parse_bool(key, value);
    } else if (key == "measured_speed") {
      p.measured_speed = parse_bool(key, value);
    } else if (key == "critical_path") {
      p.priority = parse_bool(key, value) ? Priority::kCriticalPath : Priority::kVisibility;
    } else {
      throw std::invalid_argument("unknown policy option '" + key + "' in '" + spec + "'");
    }
  }
  return p;
}

const std::vector<std::string>& policy_names() {
  static const std::vector<std::string> names{"sequential",  "dynamic",     "dynamic-eh", "critical-path",
                                              "speed-aware", "speculative", "backup",     "combined"};
  return names;
}

}  // namespace bc::sched
