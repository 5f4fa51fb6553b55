// The sable executable run as a user runs it, for the command-line tests: its exit code (128 + the
// signal when it died of one) and everything it printed.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace sable::test {

struct Outcome {
  int code;
  std::string output;
};

inline Outcome run_sable_command(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  Outcome o{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) o.output += buf.data();
  const int status = pclose(p);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return o;
}

inline Outcome run_sable(const std::string& args) { return run_sable_command(std::string(SABLE_BINARY) + " " + args); }

// The same, ended by `timeout` after `seconds` (exit code 124 then).
inline Outcome run_sable_within(int seconds, const std::string& args) {
  return run_sable_command("timeout " + std::to_string(seconds) + " " + std::string(SABLE_BINARY) + " " + args);
}

}  // namespace sable::test
