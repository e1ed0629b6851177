// app/cli/commands.h: the subcommands of the `saae` command line.
//
// Each command is a free function taking its own argv (argv[0] is the
// command's name) and returning the process exit code: 0 on success, 1 on bad
// input (after printing a message on stderr), 2 on a usage error. Each one
// builds its own CLI11 parser, so `saae CMD --help` describes CMD alone.
// The table lives in commands.cpp; add a line there for a new command.
#pragma once

#include <span>
#include <string_view>

namespace saae::app {

using CommandFn = int (*)(int argc, char** argv);

struct Command {
  std::string_view name;
  std::string_view summary;
  CommandFn run;
};

std::span<const Command> commands();

// `saae bench WHAT`: the benchmarks, dispatched by cmd_bench.
std::span<const Command> benchmarks();

// The commands, one per file (app/cmd_*.cpp).
int cmd_bench(int argc, char** argv);
int cmd_info(int argc, char** argv);
int cmd_convert(int argc, char** argv);
int cmd_retarget(int argc, char** argv);
int cmd_dataset(int argc, char** argv);
int cmd_demo_corpus(int argc, char** argv);
int cmd_export_windows(int argc, char** argv);
int cmd_train(int argc, char** argv);
int cmd_generate(int argc, char** argv);
int cmd_restyle(int argc, char** argv);
int cmd_encode(int argc, char** argv);
int cmd_label_latents(int argc, char** argv);
int cmd_detail(int argc, char** argv);
// Benchmarks (rows of benchmarks()).
int cmd_bench_io(int argc, char** argv);
int cmd_bench_gltf(int argc, char** argv);
int cmd_bench_dataset(int argc, char** argv);
int cmd_bench_train(int argc, char** argv);   // app/cmd_bench_model.cpp
int cmd_bench_decode(int argc, char** argv);  // app/cmd_bench_model.cpp
int cmd_bench_clip(int argc, char** argv);    // app/cli/bench/cmd_bench_clip.cpp
int cmd_render(int argc, char** argv);
int cmd_bench_render(int argc, char** argv);
int cmd_bench_character(int argc, char** argv);  // app/cli/bench/cmd_bench_character.cpp
int cmd_eval(int argc, char** argv);
int cmd_eval_clips(int argc, char** argv);
int cmd_eval_path(int argc, char** argv);
int cmd_experiment(int argc, char** argv);
int cmd_bench_parzen(int argc, char** argv);
int cmd_bench_retarget(int argc, char** argv);  // app/cli/bench/cmd_bench_retarget.cpp

}  // namespace saae::app
