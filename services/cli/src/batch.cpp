// rimp run / rimp batch: whole process sets are started by the deploy scripts (deploy/run.sh,
// deploy/batch.sh); these commands hand over to them so people find everything under `rimp`.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <vector>

#include "commands.hpp"

namespace rimp::cli {
namespace {

int execScript(const std::string& name, const Args& args) {
  const std::string script = RIMP_SOURCE_DIR "/deploy/" + name;
  std::vector<std::string> words{"/bin/bash", script};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  ::execv("/bin/bash", argv.data());
  std::cerr << "rimp: cannot run " << script << ": " << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace

int batch(const Args& args) { return execScript("batch.sh", args); }
int run(const Args& args) { return execScript("run.sh", args); }

}  // namespace rimp::cli
