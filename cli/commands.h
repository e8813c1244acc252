// The metricframe subcommands. Each takes the arguments after its name (argv[0] is the
// subcommand name) and returns the process exit code: 0 ok, 2 bad input (one-line reason on
// stderr: "metricframe: <file>: <reason>"), 3 internal error. See cli/README.md.
#pragma once

namespace mf::cli {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 3;

}  // namespace mf::cli

// `metricframe info MESH [--json]` (cli/info_command.cpp).
int runInfoCommand(int argc, char** argv);
// `metricframe solve MESH ...` (cli/solve_command.cpp).
int runSolveCommand(int argc, char** argv);
// `metricframe geometry MESH --json` (cli/geometry_command.cpp): hidden, for the wasm agreement tests.
int runGeometryCommand(int argc, char** argv);
