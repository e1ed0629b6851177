// tests/app/run_command.h: run a `saae` subcommand in-process with its
// stdout and stderr captured, as the CLI tests of every command need.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/cli/commands.h"
#include "core/base/atomic_file.h"

namespace saae::test {

struct Run {
  int code;
  std::string out, err;
};

// Runs a command with file descriptors 1 and 2 sent to scratch files in dir.
inline Run run(saae::app::CommandFn fn, std::vector<std::string> args, const std::filesystem::path& dir) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out_path = (dir / "stdout.txt").string(), err_path = (dir / "stderr.txt").string();
  std::fflush(stdout);
  std::fflush(stderr);
  const int saved_out = dup(1), saved_err = dup(2);
  FILE* fo = std::fopen(out_path.c_str(), "w");
  FILE* fe = std::fopen(err_path.c_str(), "w");
  dup2(fileno(fo), 1);
  dup2(fileno(fe), 2);
  const int code = fn(static_cast<int>(args.size()), argv.data());
  std::fflush(stdout);
  std::fflush(stderr);
  dup2(saved_out, 1);
  dup2(saved_err, 2);
  close(saved_out);
  close(saved_err);
  std::fclose(fo);
  std::fclose(fe);
  return {code, saae::read_file(out_path), saae::read_file(err_path)};
}

}  // namespace saae::test
