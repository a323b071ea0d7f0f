// Running the brickcast binary as a user would, for the tests that check what a command prints
// and how it exits.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace bc::test {

struct CommandRun {
  // The exit code; 128 + N when signal N killed it (as the shell says), -1 when it never ran.
  int status = -1;
  std::string out;  // stdout and stderr together
};

// `command` run by /bin/sh.
inline CommandRun run_command(const std::string& command) {
  CommandRun r;
  std::FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe)) r.out.append(buf.data(), n);
  const int s = ::pclose(pipe);
  if (WIFEXITED(s)) r.status = WEXITSTATUS(s);
  if (WIFSIGNALED(s)) r.status = 128 + WTERMSIG(s);
  return r;
}

}  // namespace bc::test
