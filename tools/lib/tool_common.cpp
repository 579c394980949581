#include "tool_common.hpp"

#include <algorithm>
#include <cctype>

#include <unistd.h>

#include "bonestream/codec/file_io.hpp"

namespace bonestream::tools {

int ReportError(const char* tool, const Error& error) {
  std::fprintf(stderr, "%s: error: %s\n", tool, error.message.c_str());
  switch (error.code) {
    case ErrorCode::kInvalidArgument: return kExitUsage;
    case ErrorCode::kIo: return kExitIo;
    default: return kExitBadInput;
  }
}

void Warn(const char* tool, const std::string& message) {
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

Status WriteJson(const std::string& path, const nlohmann::json& doc) {
  return WriteFileAtomic(path, doc.dump(2) + "\n");
}

Progress::Progress(const char* tool, const char* what, long total)
    : tool_(tool), what_(what), total_(total), enabled_(total >= 1000 && ::isatty(2)) {}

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
