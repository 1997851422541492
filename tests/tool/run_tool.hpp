// Runs the accelcal binary with arguments (and optional stdin) in a scratch directory per test
// and captures its exit code, stdout and stderr (tests/common does the work).
#pragma once

#include <string>
#include <vector>

#include "common/files.hpp"
#include "common/run_program.hpp"
#include "common/temp_dir.hpp"

namespace accelcal::tool::testing {

// exit_code, out (stdout), err (stderr) of one run.
using ToolRun = test::ProgramRun;
using test::slurp;
using test::spit;

// A scratch directory per test that runs the tool.
class Scratch : public test::TempDir {
 public:
  Scratch() : TempDir("accelcal-tool") {}

  // accelcal ARGS [< stdin_file]
  ToolRun run(const std::vector<std::string>& args, const std::string& stdin_file = "") const {
    std::vector<std::string> argv{ACCELCAL_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    test::RunOptions options;
    options.stdin_file = stdin_file;
    return test::run_program(argv, options);
  }
};

}  // namespace accelcal::tool::testing
