#pragma once
// Running the partix program from tests: exit code and output, scratch
// folders per test process, scene files written on the fly.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace partix::test {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string output;
};

inline fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("partix_cli_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline Result run_cli(const std::string& args) {
  const fs::path log = scratch("log.txt");
  const std::string cmd = std::string(PARTIX_EXE) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(log)};
}

inline std::string write_scene(const std::string& name, const std::string& text) {
  const fs::path p = scratch(name);
  std::ofstream(p) << text;
  return p.string();
}

inline std::string shipped_scene(const char* name) { return std::string(PARTIX_SCENES) + "/" + name + ".toml"; }

}  // namespace partix::test

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << "output: " << (msg)
