#include "mpcde/analysis/plot_scripts.hpp"

#include "mpcde/analysis/run_analysis.hpp"

#include <cerrno>
#include <cstring>
#include <spawn.h>
#include <sys/wait.h>

extern char** environ;

namespace mpcde::analysis {

int run_plot_script(const std::string& script, const std::vector<std::string>& args) {
  // Debian's interpreter, where python3-matplotlib and python3-numpy are installed.
  const std::string python = "/usr/bin/python3";
  const std::string path = std::string(MPCDE_ANALYSIS_SCRIPT_DIR) + "/" + script;
  std::vector<std::string> words{python, path};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (spawned != 0) throw AnalysisError("cannot run " + python + ": " + std::strerror(spawned));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw AnalysisError(std::string("waiting for ") + script + ": " + std::strerror(errno));
  }
  if (!WIFEXITED(status)) throw AnalysisError(script + " was killed by signal " + std::to_string(WTERMSIG(status)));
  return WEXITSTATUS(status);
}

}  // namespace mpcde::analysis
