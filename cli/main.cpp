// stentsew: offline programming and learning toolchain for a stent-graft sewing cell.
// The only place that catches exceptions and maps them to exit codes (DESIGN.md):
// 0 ok, 2 usage, 3 invalid input, 4 cell run failed, 1 internal error.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <algorithm>
#include <map>

#include "commands.hpp"
#include "geom/error.hpp"

namespace {
int fail(int code, const std::string& msg) {
  std::fprintf(stderr, "stentsew: error: %s\n", msg.c_str());
  return code;
}
}  // namespace

namespace stentsew::cli {
std::vector<Command>& registeredCommands() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace stentsew::cli

int main(int argc, char** argv) {
  using namespace stentsew;
  CLI::App app{"stentsew: program a robotic cell to sew personalised stent grafts.\n"
               "Files are SI units (m, rad, s) except meshes, read and written in millimetres."};
  app.set_version_flag("--version", std::string("stentsew ") + STENTSEW_VERSION);
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Print only errors and warnings");
  app.require_subcommand(1);
  app.fallthrough();

  std::vector<cli::Command> commands = cli::registeredCommands();
  std::sort(commands.begin(), commands.end(),
            [](const cli::Command& a, const cli::Command& b) { return a.order < b.order; });
  std::map<CLI::App*, cli::Run> runs;
  for (const cli::Command& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    runs[sub] = c.add(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "stentsew: error: %s\n", e.what());
    std::fprintf(stderr, "Run 'stentsew --help' or 'stentsew <command> --help' for usage.\n");
    return 2;
  }

  cli::Console console;
  console.quiet = quiet;
  console.progress_enabled = !quiet && ::isatty(STDERR_FILENO);
  try {
    for (auto& [sub, run] : runs)
      if (sub->parsed()) return run(console);
    return fail(2, "no command given");
  } catch (const UsageError& e) {
    return fail(2, e.what());
  } catch (const InputError& e) {
    return fail(3, e.what());
  } catch (const std::bad_alloc&) {
    return fail(3, "out of memory (input too large?)");
  } catch (const std::exception& e) {
    return fail(1, std::string("internal error: ") + e.what());
  }
}
