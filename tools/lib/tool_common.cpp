#include "tool_common.hpp"

#include <algorithm>
#include <cctype>

#include <unistd.h>

#include "bonestream/codec/file_io.hpp"
#include "output_plan.hpp"

namespace bonestream::tools {

int ReportError(const char* tool, const Error& error) {
  std::fprintf(stderr, "%s: error: %s\n", tool, error.message.c_str());
  switch (error.code) {
    case ErrorCode::kInvalidArgument: return kExitUsage;
    case ErrorCode::kIo: return kExitIo;
    default: return kExitBadInput;
  }
}

namespace {
int g_verbosity = 0;
}  // namespace

void SetVerbosity(int level) { g_verbosity = level; }
bool Verbose() { return g_verbosity > 0; }
bool Quiet() { return g_verbosity < 0; }

std::string Num(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, value);
  return buf;
}

Error InFile(const std::string& path, const Error& error) {
  if (error.message.rfind(path, 0) == 0) return error;
  return MakeError(error.code, path + ": " + error.message);
}

void Warn(const char* tool, const std::string& message) {
  if (Quiet()) return;
  std::fprintf(stderr, "%s: warning: %s\n", tool, message.c_str());
}

std::string Extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

Status WriteJson(const std::string& path, const nlohmann::json& doc, OutputPlan* plan) {
  return WriteOutput(plan, path, doc.dump(2) + "\n");
}

Progress::Progress(const char* tool, const char* what, long total)
    : tool_(tool), what_(what), total_(total), enabled_(total >= 1000 && !Quiet() && ::isatty(2) != 0) {}

void Progress::Update(long done) {
  if (!enabled_ || total_ <= 0) return;
  const long percent = done * 100 / total_;
  if (percent == last_percent_) return;
  last_percent_ = percent;
  std::fprintf(stderr, "\r%s: %s %ld/%ld (%ld%%)", tool_, what_, done, total_, percent);
}

void Progress::Done() {
  if (enabled_ && last_percent_ >= 0) std::fprintf(stderr, "\n");
}

}  // namespace bonestream::tools
