#include "model_search.h"

#include <cstdlib>
#include <sys/stat.h>
#include <unistd.h>

namespace h2rat_infer {

namespace {
bool is_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
}  // namespace

std::vector<std::string> default_model_candidates() {
  std::vector<std::string> c;
  // An explicit environment variable is the only candidate: a launch script that pins a model must not get
  // another one silently when its path is wrong.
  if (const char* env = std::getenv("H2RAT_MODEL"); env && *env) return {env};
  c.push_back(std::string("models/") + kDefaultModelName);
  c.push_back(std::string(H2RAT_SOURCE_DIR) + "/models/" + kDefaultModelName);
  c.push_back(std::string(H2RAT_INSTALL_DATADIR) + "/models/" + kDefaultModelName);
  // An installation moved elsewhere (or installed with --prefix): <dir of this binary>/../share/h2rat/models.
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof(exe) - 1);
  if (n > 0) {
    std::string dir(exe, static_cast<std::size_t>(n));
    dir = dir.substr(0, dir.rfind('/'));
    const std::string relocated = dir + "/../share/h2rat/models/" + kDefaultModelName;
    if (relocated != c.back()) c.push_back(relocated);
  }
  return c;
}

std::string find_default_model(std::string& searched) {
  searched.clear();
  for (const std::string& path : default_model_candidates()) {
    if (is_file(path)) return path;
    searched += searched.empty() ? path : ", " + path;
  }
  return "";
}

}  // namespace h2rat_infer
