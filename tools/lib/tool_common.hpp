// What every command-line program shares: error reporting, exit codes, progress on stderr,
// stats JSON output. Only tools/ talks to the terminal.
#pragma once

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "bonestream/codec/status.hpp"

namespace bonestream::tools {

// Exit codes (README "Exit codes"): 0 success, 1 bad input (malformed file or stream), 2 bad
// usage (also: an output that would overwrite an input), 3 I/O; 4 is reserved for "damaged
// input decoded with concealment" (the stream decoder).
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitIo = 3;
inline constexpr int kExitConcealed = 4;

// -q (-1), normal (0), -v (1). Warn() and the summaries are silent under -q.
void SetVerbosity(int level);
bool Verbose();
bool Quiet();

// A number for messages: at most `digits` significant digits, never hundreds of them
// ("1.79769e+308", "0.0002").
std::string Num(double value, int digits = 6);

// Prints "<tool>: error: <message>" on stderr and returns the exit code for it.
int ReportError(const char* tool, const Error& error);
void Warn(const char* tool, const std::string& message);

// `error` with "<path>: " in front, unless its message already starts with the path (a file
// is named once).
Error InFile(const std::string& path, const Error& error);

// Lower-case file extension without the dot ("bvh", "glb"); "" when none.
std::string Extension(const std::string& path);

class OutputPlan;
// Writes a JSON document (pretty-printed, trailing newline) through `plan` (staged until its
// Commit()) or, without one, atomically.
Status WriteJson(const std::string& path, const nlohmann::json& doc, OutputPlan* plan = nullptr);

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
