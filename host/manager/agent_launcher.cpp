#include "host/manager/agent_launcher.h"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include <spdlog/spdlog.h>

#include "host/error.h"
#include "host/io/data_files.h"

extern char** environ;

namespace bc {

namespace {

pid_t spawn(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // An agent starts with no signal blocked and SIGINT/SIGTERM at their defaults, whatever its
  // starter blocked for a signal thread of its own (serve, paper_run): else it would outlive
  // a Ctrl-C or a kill of its pool.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, args[0], nullptr, &attr, args.data(), environ);
  posix_spawnattr_destroy(&attr);
  if (err != 0) throw Error("cannot start " + argv[0] + ": " + std::strerror(err));
  return pid;
}

// Runs a command to completion and returns its standard output; throws with its status.
std::string run_capture(const std::string& command) {
  std::array<char, 512> buf{};
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) throw Error("cannot run: " + command);
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = ::pclose(p);
  if (status != 0) throw Error("command failed (status " + std::to_string(status) + "): " + command + "\n" + out);
  return out;
}

std::string log_dir() {
  const char* tmp = std::getenv("TMPDIR");
  return tmp && *tmp ? tmp : "/tmp";
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class LocalAgents final : public AgentLauncher {
 public:
  LocalAgents(const AgentPool& pool, const std::string& endpoint, const std::vector<std::string>& extra,
              const std::string& exe) {
    for (int i = 0; i < pool.count; ++i) {
      std::vector<std::string> argv{exe, "agent", "--connect", endpoint, "--device", pool.device, "--give-up", "30"};
      argv.insert(argv.end(), extra.begin(), extra.end());
      pids_.push_back(spawn(argv));
    }
    describe_ = std::to_string(pool.count) + " local " + pool.device + " agents";
  }
  ~LocalAgents() override {
    // Agents leave on the manager's bye; any still running (paused, stuck) are ended here.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    for (pid_t pid : pids_) {
      int status = 0;
      while (::waitpid(pid, &status, WNOHANG) == 0) {
        if (std::chrono::steady_clock::now() > deadline) {
          ::kill(pid, SIGCONT);
          ::kill(pid, SIGKILL);
          ::waitpid(pid, &status, 0);
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  }
  std::string describe() const override { return describe_; }
  std::vector<pid_t> pids() const override { return pids_; }

 private:
  std::vector<pid_t> pids_;
  std::string describe_;
};

class SlurmAgents final : public AgentLauncher {
 public:
  SlurmAgents(const AgentPool& pool, const std::string& endpoint, const std::vector<std::string>& extra,
              const std::string& exe) {
    const std::filesystem::path script = data_file("slurm/brickcast-agent.sbatch", exe);
    std::string args;
    for (const auto& a : extra) args += (args.empty() ? "" : " ") + a;
    // The job script reads these from its environment (sbatch exports ours by default).
    ::setenv("BRICKCAST_MANAGER", endpoint.c_str(), 1);
    ::setenv("BRICKCAST_BIN", exe.c_str(), 1);
    ::setenv("BRICKCAST_DEVICE", pool.device.c_str(), 1);
    ::setenv("BRICKCAST_AGENT_ARGS", args.c_str(), 1);
    const std::string out =
        run_capture("sbatch --parsable --array=0-" + std::to_string(pool.count - 1) +
                    " --job-name=brickcast-agent --output=" + shell_quote(log_dir() + "/brickcast-agent-%A_%a.log") +
                    " " + shell_quote(script.string()));
    job_id_ = out.substr(0, out.find_first_of(";\n"));
    if (job_id_.empty()) throw Error("sbatch printed no job id: " + out);
    describe_ = std::to_string(pool.count) + " Slurm agents (job " + job_id_ + ")";
    spdlog::info("manager: submitted {}", describe_);
  }
  ~SlurmAgents() override {
    const std::string cmd = "scancel " + shell_quote(job_id_) + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) spdlog::warn("manager: scancel {} failed", job_id_);
  }
  std::string describe() const override { return describe_; }

 private:
  std::string job_id_;
  std::string describe_;
};

}  // namespace

AgentPool parse_agent_pool(const std::string& spec) {
  AgentPool p;
  const auto c1 = spec.find(':');
  const std::string kind = spec.substr(0, c1);
  if (kind == "local")
    p.kind = AgentPool::Kind::Local;
  else if (kind == "slurm")
    p.kind = AgentPool::Kind::Slurm;
  else
    throw Error("--agents " + spec + ": expected local:N[:DEVICE] or slurm:N[:DEVICE]");
  if (c1 == std::string::npos) throw Error("--agents " + spec + ": missing the agent count");
  const auto c2 = spec.find(':', c1 + 1);
  const std::string count = spec.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1);
  try {
    std::size_t used = 0;
    p.count = std::stoi(count, &used);
    if (used != count.size()) throw std::invalid_argument(count);
  } catch (const std::exception&) {
    throw Error("--agents " + spec + ": \"" + count + "\" is not a number");
  }
  if (p.count < 1 || p.count > 4096) throw Error("--agents " + spec + ": the count must lie in 1..4096");
  if (c2 != std::string::npos) p.device = spec.substr(c2 + 1);
  if (p.device.empty()) throw Error("--agents " + spec + ": empty device");
  return p;
}

std::unique_ptr<AgentLauncher> launch_agents(const AgentPool& pool, const std::string& endpoint,
                                             const std::vector<std::string>& agent_args, std::string executable) {
  if (executable.empty()) executable = this_executable().string();
  if (pool.kind == AgentPool::Kind::Local) return std::make_unique<LocalAgents>(pool, endpoint, agent_args, executable);
  return std::make_unique<SlurmAgents>(pool, endpoint, agent_args, executable);
}

}  // namespace bc
