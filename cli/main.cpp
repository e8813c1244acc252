// metricframe: the native command line. Dispatches to the subcommands of cli/commands.h and
// turns anything thrown into exit code 3, so no input makes it crash.
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>

#include "core/common/keep_freed_memory.h"
#include "cli/commands.h"

namespace {
constexpr const char* kVersion = "0.1.0";  // keep in step with package.json

void printHelp() {
  std::printf(
      "metricframe %s: frame fields by metric customization (Jiang et al. 2015)\n"
      "\n"
      "usage:\n"
      "  metricframe info MESH [--json]     load, validate and describe a mesh (OBJ, OFF, PLY, STL)\n"
      "  metricframe solve MESH [options]   design a frame field (metricframe solve --help)\n"
      "  metricframe --help | --version\n"
      "\n"
      "exit codes: 0 ok, 2 bad input (reason on stderr), 3 internal error\n",
      kVersion);
}
}  // namespace

int main(int argc, char** argv) {
  mf::keepFreedMemory();  // allocator policy of the native executables (keep_freed_memory.h)
  try {
    if (argc < 2) {
      printHelp();
      return mf::cli::kExitBadInput;
    }
    const char* cmd = argv[1];
    if (!std::strcmp(cmd, "--help") || !std::strcmp(cmd, "-h") || !std::strcmp(cmd, "help")) {
      printHelp();
      return mf::cli::kExitOk;
    }
    if (!std::strcmp(cmd, "--version")) {
      std::printf("metricframe %s\n", kVersion);
      return mf::cli::kExitOk;
    }
    if (!std::strcmp(cmd, "info")) return runInfoCommand(argc - 1, argv + 1);
    if (!std::strcmp(cmd, "solve")) return runSolveCommand(argc - 1, argv + 1);
    if (!std::strcmp(cmd, "geometry")) return runGeometryCommand(argc - 1, argv + 1);  // hidden, for tests
    std::fprintf(stderr, "metricframe: unknown command '%s' (try metricframe --help)\n", cmd);
    return mf::cli::kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "metricframe: out of memory\n");
    return mf::cli::kExitInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "metricframe: internal error: %s\n", e.what());
    return mf::cli::kExitInternal;
  } catch (...) {
    std::fprintf(stderr, "metricframe: internal error\n");
    return mf::cli::kExitInternal;
  }
}
