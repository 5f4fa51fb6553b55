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

inline Outcome run_sable(const std::string& args) {
  const std::string cmd = std::string(SABLE_BINARY) + " " + args + " 2>&1";
  Outcome o{-1, ""};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) o.output += buf.data();
  const int status = pclose(p);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return o;
}

}  // namespace sable::test
