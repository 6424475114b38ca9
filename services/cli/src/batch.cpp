// rimp batch SCENARIO --runs N --seed S: N runs with randomized truth. The runs are whole
// process sets started by deploy/batch.sh (which drives deploy/run.sh); this command hands over
// to it so people find everything under `rimp`.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <vector>

#include "commands.hpp"

namespace rimp::cli {

int batch(const Args& args) {
  const std::string script = RIMP_SOURCE_DIR "/deploy/batch.sh";
  std::vector<std::string> words{"/bin/bash", script};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  ::execv("/bin/bash", argv.data());
  std::cerr << "rimp batch: cannot run " << script << ": " << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace rimp::cli
