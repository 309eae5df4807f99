// Running the built h2rat_infer from tests: stdout, stderr and exit status of one command line.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace h2rat_cli_testing {

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Shell-quotes any bytes (single quotes, the only character needing care is ' itself).
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A fresh directory, removed with the object.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("h2rat_infer_test_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int code = -1;  // exit status; -1 when it did not exit normally (crash, signal)
  std::string out, err;
};

// Runs `binary args` (args already quoted), optionally with stdin from a file and extra environment
// assignments ("A=b C=d"), in `dir`'s files for the captured streams.
inline RunResult run_command(const std::string& binary, const std::string& args, const TempDir& dir,
                       const std::string& stdin_file = "", const std::string& env = "") {
  const std::string cmd = (env.empty() ? "" : "env " + env + " ") + quote(binary) + " " + args +
                          (stdin_file.empty() ? " < /dev/null" : " < " + quote(stdin_file)) + " > " +
                          quote(dir.file("stdout")) + " 2> " + quote(dir.file("stderr"));
  const int rc = std::system(cmd.c_str());
  RunResult r;
  r.code = (rc != -1 && WIFEXITED(rc)) ? WEXITSTATUS(rc) : -1;
  r.out = read_file(dir.file("stdout"));
  r.err = read_file(dir.file("stderr"));
  return r;
}

inline bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace h2rat_cli_testing
