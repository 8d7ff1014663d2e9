#pragma once
// The end-to-end run tests' program: design A -> plan -> learn the shipped demonstrations ->
// compile, made once per test process in a temporary directory, plus fresh sub-directories
// for each test's run.
#include <filesystem>
#include <stdexcept>
#include <string>

#include "support/run_cli.hpp"
#include "support/shapes.hpp"

namespace stentsew::testing {

struct ProgramFixture {
  std::string dir, program;
};

// `tag` names the temporary directory (the first call's tag is used).
inline const ProgramFixture& designAProgram(const std::string& tag) {
  static const ProgramFixture f = [&] {
    ProgramFixture x;
    x.dir = tempDir(tag);
    const std::string src = STENTSEW_SOURCE_DIR;
    auto check = [&](const std::string& args) {
      const auto r = runCli(args + " --quiet", x.dir);
      if (r.code != 0) throw std::runtime_error(args + ": " + r.err);
    };
    check("design '" + src + "/designs/A.yaml' -o '" + x.dir + "/A.stl'");
    check("plan '" + x.dir + "/A.stl' -o '" + x.dir + "/A.plan.yaml'");
    check("learn '" + src + "/demos' -o '" + x.dir + "/primitives.yaml'");
    x.program = x.dir + "/A.program.yaml";
    check("compile '" + x.dir + "/A.plan.yaml' '" + x.dir + "/primitives.yaml' -o '" + x.program + "'");
    return x;
  }();
  return f;
}

// An empty directory `name` inside the fixture's.
inline std::string freshDir(const ProgramFixture& f, const std::string& name) {
  const std::string d = f.dir + "/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace stentsew::testing
