#pragma once
// Agent processes the manager starts itself: N local processes of this executable, or an
// `sbatch --array` of N Slurm jobs that connect back (tools/slurm/brickcast-agent.sbatch).
// Either way they are stopped when the launcher goes out of scope.
#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

namespace bc {

struct AgentPool {
  enum class Kind { Local, Slurm };
  Kind kind = Kind::Local;
  int count = 0;
  std::string device = "cpu";  // cpu | vulkan | a Vulkan device name
};

// Parses "local:N[:cpu|vulkan|NAME]" or "slurm:N[:...]". Throws bc::Error naming the value.
AgentPool parse_agent_pool(const std::string& spec);

class AgentLauncher {
 public:
  virtual ~AgentLauncher() = default;
  virtual std::string describe() const = 0;
  // Process ids of local agents (tests pause and kill them); empty for Slurm.
  virtual std::vector<pid_t> pids() const { return {}; }
};

// `agent_args` are appended to each agent's command line (e.g. --inflight 2, curve keys);
// `executable` is the brickcast binary the agents run (default: this process's).
std::unique_ptr<AgentLauncher> launch_agents(const AgentPool& pool, const std::string& endpoint,
                                             const std::vector<std::string>& agent_args, std::string executable = {});

}  // namespace bc
