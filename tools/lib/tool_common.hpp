// What every command-line program shares: error reporting, exit codes, progress on stderr,
// stats JSON output. Only tools/ talks to the terminal.
#pragma once

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "bonestream/codec/status.hpp"

namespace bonestream::tools {

// Exit codes: 0 success, 1 bad input (malformed file or stream), 2 bad usage, 3 I/O.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitIo = 3;

// Prints "<tool>: error: <message>" on stderr and returns the exit code for it.
int ReportError(const char* tool, const Error& error);
void Warn(const char* tool, const std::string& message);

// Lower-case file extension without the dot ("bvh", "glb"); "" when none.
std::string Extension(const std::string& path);

// Writes a JSON document atomically (pretty-printed, trailing newline).
Status WriteJson(const std::string& path, const nlohmann::json& doc);

// A one-line progress report on stderr for long jobs ("encode 1200/2752 frames").
class Progress {
 public:
  Progress(const char* tool, const char* what, long total);
  void Update(long done);
  void Done();

 private:
  const char* tool_;
  const char* what_;
  long total_;
  long last_percent_ = -1;
  bool enabled_;
};

}  // namespace bonestream::tools
