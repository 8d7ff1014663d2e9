#pragma once
// Each subcommand lives in its own cli/<name>_cmd.cpp and registers itself with a
// file-scope `Registration`: its name, one-line help, its place in `stentsew --help`
// (`order`) and the function that adds its options and returns the function that runs it.
// cli/CMakeLists.txt compiles every *_cmd.cpp, so adding a command touches no other file.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "output.hpp"

namespace stentsew::cli {

using Run = std::function<int(const Console&)>;
using AddCommand = Run (*)(CLI::App&);

struct Command {
  std::string name, help;
  int order = 0;
  AddCommand add = nullptr;
};

// Every registered command (registration order is unspecified; sort by `order`).
std::vector<Command>& registeredCommands();

struct Registration {
  Registration(std::string name, std::string help, int order, AddCommand add) {
    registeredCommands().push_back({std::move(name), std::move(help), order, add});
  }
};

}  // namespace stentsew::cli
