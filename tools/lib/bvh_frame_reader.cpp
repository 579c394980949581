#include "bvh_frame_reader.hpp"

#include <cerrno>
#include <cstring>

namespace bonestream::tools {
namespace {
std::string Trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}
}  // namespace

bool BvhFrameReader::ReadLine(std::string* line) {
  line->clear();
  int c;
  while ((c = std::fgetc(in_)) != EOF) {
    if (c == '\n') break;
    line->push_back(static_cast<char>(c));
  }
  if (c == EOF && line->empty()) return false;
  ++line_;
  return true;
}

Result<scene::BvhData> BvhFrameReader::ReadHeader() {
  std::string line;
  bool frames_seen = false;
  while (ReadLine(&line)) {
    const std::string t = Trimmed(line);
    if (t.rfind("Frames:", 0) == 0) {
      header_ += "Frames: 1\n";  // one data line follows each time a frame is parsed
      frames_seen = true;
      continue;
    }
    header_ += line + "\n";
    if (t.rfind("Frame Time:", 0) == 0) {
      if (!frames_seen) return MakeError(ErrorCode::kParse, name_ + ":" + std::to_string(line_) + ": \"Frame Time:\" before \"Frames:\"");
      header_lines_ = line_;
      // the header alone, as a clip of zero frames: the skeleton and the frame time
      std::string empty = header_;
      empty.replace(empty.find("Frames: 1\n"), 10, "Frames: 0\n");
      return scene::ParseBvh(empty, name_);
    }
  }
  if (std::ferror(in_)) return MakeError(ErrorCode::kIo, name_ + ": read error: " + std::strerror(errno));
  return MakeError(ErrorCode::kParse, name_ + ":" + std::to_string(line_) + ": the input ends before \"Frame Time:\" (a BVH header expected)");
}

Result<bool> BvhFrameReader::NextFrame(scene::Pose* out, int* decimals) {
  std::string line;
  do {
    if (!ReadLine(&line)) {
      if (std::ferror(in_)) return MakeError(ErrorCode::kIo, name_ + ": read error: " + std::strerror(errno));
      return false;
    }
  } while (Trimmed(line).empty());
  auto one = scene::ParseBvh(header_ + line + "\n", name_);
  if (!one.ok()) {
    // the parser counts lines of header + this line; name the line of the input
    std::string msg = one.error().message;
    const std::string at = name_ + ":" + std::to_string(header_lines_ + 1) + ":";
    if (msg.rfind(at, 0) == 0) msg = name_ + ":" + std::to_string(line_) + ":" + msg.substr(at.size());
    return MakeError(one.error().code, msg);
  }
  *out = std::move(one->motion.frames.at(0));
  if (decimals) *decimals = one->decimals;
  return true;
}

}  // namespace bonestream::tools
