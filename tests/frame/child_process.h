#pragma once
// Child processes whose peak RSS can be read back from wait4. fork + exec, not posix_spawn: a
// vfork child's exec records its parent's peak RSS as its own (the parent's address space was
// its own until exec), while a forked copy starts from the parent's current RSS only, which is
// small here. The arguments are prepared before fork; the child only calls execve.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

extern char** environ;

namespace bc::test {

// Starts `args` (args[0] a path) with `extra_env` ("NAME=value", replacing NAME) added.
inline pid_t start_child(const std::vector<std::string>& args, const std::vector<std::string>& extra_env = {}) {
  std::vector<std::string> env = extra_env;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    bool replaced = false;
    for (const auto& x : extra_env) replaced = replaced || entry.rfind(x.substr(0, x.find('=') + 1), 0) == 0;
    if (!replaced) env.push_back(entry);
  }
  std::vector<char*> argv, envp;
  std::vector<std::string> a = args;
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  for (auto& s : env) envp.push_back(s.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  EXPECT_GT(pid, 0) << "fork failed";
  return pid;
}

// Waits for the child; its peak RSS in bytes. Expects exit status 0.
inline std::int64_t wait_child_peak(pid_t pid, const std::string& what) {
  int status = 0;
  rusage usage{};
  EXPECT_EQ(::wait4(pid, &status, 0, &usage), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << what << " exited with status " << status;
  return std::int64_t(usage.ru_maxrss) * 1024;  // ru_maxrss is in KiB
}

}  // namespace bc::test
