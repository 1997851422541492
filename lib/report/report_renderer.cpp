#include "report/report_renderer.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <system_error>
#include <vector>

#include "accelcal/error.hpp"
#include "io/atomic_file.hpp"
#include "io/whole_file.hpp"

extern char** environ;

namespace accelcal::report {

namespace {

namespace fs = std::filesystem;

// The renderer's HTML embeds the plots' data; far below this for any session.
constexpr std::size_t kMaxReportBytes = std::size_t{64} << 20;

// A private directory under $TMPDIR for the document and the renderer's output, removed with
// everything in it when the render ends (however it ends).
class ScratchDirectory {
 public:
  ScratchDirectory() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern =
        (tmp && *tmp ? std::string(tmp) : std::string("/tmp")) + "/accelcal-report.XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr)
      throw SystemError(pattern, "cannot create a scratch directory", errno);
    path_ = pattern;
  }
  ~ScratchDirectory() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The interpreter: $ACCELCAL_PYTHON, else Debian's own (/usr/bin/python3, the one
// python3-matplotlib installs for; a python3 earlier in PATH, e.g. pyenv's, may lack it), else
// python3 from PATH.
std::string python_interpreter() {
  if (const char* env = std::getenv("ACCELCAL_PYTHON"); env && *env)
    return env;
  if (::access("/usr/bin/python3", X_OK) == 0)
    return "/usr/bin/python3";
  return "python3";
}

// Runs the renderer; its stderr (a matplotlib traceback, a missing module) goes to ours.
// Returns its exit status.
int run_renderer(const fs::path& script, const fs::path& document, const fs::path& html) {
  const std::string python = python_interpreter();
  std::vector<std::string> argv{python, "-B", script.string(), document.string(), html.string()};
  std::vector<char*> args;
  for (auto& a : argv)
    args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, python.c_str(), nullptr, nullptr, args.data(), environ);
  if (rc != 0)
    throw SystemError(python, "cannot start the report renderer", rc);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw SystemError(python, "waiting for the report renderer", errno);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

fs::path renderer_path() {
  if (const char* env = std::getenv("ACCELCAL_REPORT_RENDERER"); env && *env) {
    if (!fs::is_regular_file(env))
      throw Error(env, "ACCELCAL_REPORT_RENDERER names no file");
    return env;
  }
  for (const fs::path& candidate :
       {fs::path(ACCELCAL_REPORT_INSTALLED_RENDERER), fs::path(ACCELCAL_REPORT_SOURCE_RENDERER)}) {
    if (fs::is_regular_file(candidate))
      return candidate;
  }
  throw Error("report renderer",
              std::string("not found (looked for ") + ACCELCAL_REPORT_INSTALLED_RENDERER + " and " +
                  ACCELCAL_REPORT_SOURCE_RENDERER +
                  "); it is installed with accelcal's tools, or set ACCELCAL_REPORT_RENDERER");
}

void check_output_path(const fs::path& output) {
  if (output.empty())
    throw Error("-o", "no output file given");
  if (fs::is_directory(output))
    throw Error(output.string(), "is a directory; name the HTML file to write");
  const fs::path dir = output.parent_path().empty() ? fs::path(".") : output.parent_path();
  if (!fs::exists(dir))
    throw Error(output.string(), "cannot write: directory '" + dir.string() + "' does not exist");
  if (!fs::is_directory(dir))
    throw Error(output.string(), "cannot write: '" + dir.string() + "' is not a directory");
  if (::access(dir.c_str(), W_OK) != 0)
    throw SystemError(output.string(), "cannot write in directory '" + dir.string() + "'", errno);
}

void write_report(const nlohmann::ordered_json& document, const fs::path& output) {
  check_output_path(output);
  const fs::path script = renderer_path();
  const ScratchDirectory scratch;
  const fs::path doc_path = scratch.path() / "report.json";
  const fs::path html_path = scratch.path() / "report.html";
  {
    std::ofstream out(doc_path);
    out << document.dump();
    if (!out.flush())
      throw SystemError(doc_path.string(), "cannot write the report document", errno);
  }
  const int status = run_renderer(script, doc_path, html_path);
  if (status != 0) {
    throw Error(script.string(), "the report renderer failed (exit status " +
                                     std::to_string(status) + "; its message is above)");
  }
  io::write_file_atomically(output, io::read_whole_file(html_path.string(), kMaxReportBytes));
}

}  // namespace accelcal::report
