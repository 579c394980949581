// What the tests that run the built programs share: a scratch folder per test and a way to
// run a tool from BONESTREAM_BIN_DIR and read its exit code (and output).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace tool_test {

// A test fixture with its own empty folder, removed after the test.
class ScratchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (std::string(::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name()) + "_" +
            std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

// Runs "<bin>/<args>" through the shell, output discarded; the exit code, -1 on a signal.
inline int RunTool(const std::string& args) {
  const std::string cmd = std::string(BONESTREAM_BIN_DIR) + "/" + args + " >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

struct ToolRun {
  int code = -1;
  std::string out;  // stdout and stderr together
};

// Runs a shell command and captures what it prints (stdout and stderr).
inline ToolRun RunShellCaptured(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  ToolRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Runs "<bin>/<args>" and captures what it prints.
inline ToolRun RunToolCaptured(const std::string& args) { return RunShellCaptured(std::string(BONESTREAM_BIN_DIR) + "/" + args); }

// The path of a built program, for pipelines run through Shell().
inline std::string Bin(const std::string& tool) { return std::string(BONESTREAM_BIN_DIR) + "/" + tool; }

// Runs a shell command (a pipeline), standard error discarded; the exit code, -1 on a signal.
inline int Shell(const std::string& cmd) {
  const int rc = std::system((cmd + " 2>/dev/null").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// A whole file as text ("<unreadable PATH>" when it cannot be read: compares unequal).
inline std::string FileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "<unreadable " + path + ">";
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The vertices ("v x y z" lines) of an .obj file.
inline std::vector<glm::dvec3> ObjVertices(const std::string& path) {
  std::ifstream in(path);
  std::vector<glm::dvec3> v;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream s(line.substr(2));
    glm::dvec3 p;
    s >> p.x >> p.y >> p.z;
    v.push_back(p);
  }
  return v;
}

}  // namespace tool_test
