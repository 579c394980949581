#include "output_plan.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bonestream/codec/file_io.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace bonestream::tools {
namespace {

std::string Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path, ec).lexically_normal();
  return p.string();
}

// The descriptor an output name stands for when it is one of this process's own streams.
int OwnStream(const std::string& path) {
  if (path == "-" || path == "/dev/stdout" || path == "/proc/self/fd/1" || path == "/dev/fd/1") return 1;
  if (path == "/dev/stderr" || path == "/proc/self/fd/2" || path == "/dev/fd/2") return 2;
  return -1;
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

Status WriteAll(int fd, const std::string& what, const std::vector<uint8_t>& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return MakeError(ErrorCode::kIo, what + ": write failed: " + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
  return Status::Ok();
}

int g_sequence = 0;

}  // namespace

OutputPlan::~OutputPlan() {
  if (!committed_) Abandon();
}

void OutputPlan::AddInput(const std::string& path) {
  if (path.empty() || path == "-") return;
  Input in;
  in.path = path;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    in.exists = true;
    in.is_char_device = S_ISCHR(st.st_mode);
    in.dev = static_cast<uint64_t>(st.st_dev);
    in.ino = static_cast<uint64_t>(st.st_ino);
  }
  in.resolved = Resolved(path);
  inputs_.push_back(std::move(in));
}

void OutputPlan::AddOutput(const std::string& path, const std::string& option) {
  if (path.empty()) return;
  Output out;
  out.path = path;
  out.option = option;
  const std::string ext = Extension(path);
  // Built by append: GCC 12 -O3 reports a false -Wrestrict in operator+(const char*, string&&).
  std::string suffix = ".";
  suffix += std::to_string(::getpid());
  suffix += '.';
  suffix += std::to_string(g_sequence++);
  suffix += ".part";
  if (!ext.empty()) {
    suffix += '.';
    suffix += ext;
  }
  struct stat st {};
  if (OwnStream(path) >= 0) {
    out.write_through = true;
    out.exists = true;
    if (::fstat(OwnStream(path), &st) == 0) {
      out.is_char_device = S_ISCHR(st.st_mode);
      out.is_regular = S_ISREG(st.st_mode);
      out.dev = static_cast<uint64_t>(st.st_dev);
      out.ino = static_cast<uint64_t>(st.st_ino);
    }
    out.target = path;
  } else {
    if (::stat(path.c_str(), &st) == 0) {  // follows symlinks: the file that would be replaced
      out.exists = true;
      out.is_regular = S_ISREG(st.st_mode);
      out.is_char_device = S_ISCHR(st.st_mode);
      out.dev = static_cast<uint64_t>(st.st_dev);
      out.ino = static_cast<uint64_t>(st.st_ino);
      out.write_through = !out.is_regular;
    }
    const std::string abs = fs::absolute(path).lexically_normal().string();
    if (StartsWith(abs, "/dev/") || StartsWith(abs, "/proc/")) out.write_through = true;
    out.target = out.write_through ? path : Resolved(path);  // the file a symlink points to
  }
  if (out.write_through) {
    out.staging = (fs::temp_directory_path() / ("bonestream-" + fs::path(path).filename().string() + suffix)).string();
  } else {
    const fs::path t(out.target);
    std::string name = ".";
    name += t.filename().string();
    name += suffix;
    out.staging = (t.parent_path() / name).string();
  }
  outputs_.push_back(std::move(out));
}

Status OutputPlan::Check() {
  auto same = [](bool a_exists, uint64_t a_dev, uint64_t a_ino, const std::string& a_path, bool b_exists, uint64_t b_dev,
                 uint64_t b_ino, const std::string& b_path) {
    if (a_exists && b_exists) return a_dev == b_dev && a_ino == b_ino;
    return a_path == b_path;
  };
  for (size_t i = 0; i < outputs_.size(); ++i) {
    const Output& o = outputs_[i];
    const std::string name = o.path + " (" + o.option + ")";
    if (o.is_char_device) continue;  // nothing to lose; /dev/null may take several outputs
    for (const Input& in : inputs_) {
      if (in.is_char_device) continue;
      if (same(o.exists, o.dev, o.ino, o.write_through ? o.path : o.target, in.exists, in.dev, in.ino, in.resolved)) {
        return MakeError(ErrorCode::kInvalidArgument, "output " + name + " is the same file as the input " + in.path +
                                                          "; refusing to overwrite an input (choose another output name)");
      }
    }
    for (size_t j = 0; j < i; ++j) {
      const Output& p = outputs_[j];
      if (p.is_char_device) continue;
      if (same(o.exists, o.dev, o.ino, o.target, p.exists, p.dev, p.ino, p.target)) {
        return MakeError(ErrorCode::kInvalidArgument, "output " + name + " is the same file as the output " + p.path + " (" +
                                                          p.option + "); give each output its own file");
      }
    }
    if (no_overwrite_ && o.exists && o.is_regular && OwnStream(o.path) < 0) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "output " + name + " already exists and -n/--no-overwrite was given; not overwriting it");
    }
    if (!o.write_through) {
      const fs::path dir = fs::path(o.target).parent_path();
      std::error_code ec;
      if (!dir.empty() && !fs::is_directory(dir, ec)) {
        return MakeError(ErrorCode::kIo, "output " + name + ": the folder " + dir.string() + " does not exist");
      }
    }
  }
  return Status::Ok();
}

const OutputPlan::Output* OutputPlan::Find(const std::string& path) const {
  for (const Output& o : outputs_)
    if (o.path == path) return &o;
  return nullptr;
}

std::string OutputPlan::StagingPath(const std::string& path) const {
  const Output* o = Find(path);
  return o ? o->staging : path;
}

Status OutputPlan::Write(const std::string& path, const void* data, size_t size) {
  const Output* o = Find(path);
  const Status st = WriteFileAtomic(o ? o->staging : path, data, size);
  if (!st.ok() && o) return MakeError(st.error().code, path + ": cannot write (staged as " + o->staging + "): " + st.error().message);
  return st;
}

Status OutputPlan::Append(const std::string& path, const void* data, size_t size) {
  const Output* o = Find(path);
  const std::string& file = o ? o->staging : path;
  std::FILE* f = std::fopen(file.c_str(), "ab");
  if (!f) return MakeError(ErrorCode::kIo, path + ": cannot write (staged as " + file + "): " + std::strerror(errno));
  const bool ok = std::fwrite(data, 1, size, f) == size;
  if (std::fclose(f) != 0 || !ok) return MakeError(ErrorCode::kIo, path + ": write failed (staged as " + file + "): " + std::strerror(errno));
  return Status::Ok();
}

Status OutputPlan::CommitStatus() {
  std::error_code ec;
  // Special files first: writing into a FIFO or a device is what can still fail late.
  for (const Output& o : outputs_) {
    if (!o.write_through || !fs::exists(o.staging, ec)) continue;
    // copied in 1 MiB pieces: a long decoded clip is never held whole
    std::FILE* staged = std::fopen(o.staging.c_str(), "rb");
    if (!staged) return MakeError(ErrorCode::kIo, o.staging + ": cannot open: " + std::strerror(errno));
    const int own = OwnStream(o.path);
    const int fd = own >= 0 ? own : ::open(o.target.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) {
      std::fclose(staged);
      return MakeError(ErrorCode::kIo, o.path + ": cannot open for writing: " + std::strerror(errno));
    }
    Status st = Status::Ok();
    size_t total = 0;
    std::vector<uint8_t> piece(1 << 20);
    while (st.ok()) {
      const size_t n = std::fread(piece.data(), 1, piece.size(), staged);
      if (n == 0) {
        if (std::ferror(staged)) st = MakeError(ErrorCode::kIo, o.staging + ": read failed");
        break;
      }
      piece.resize(n);
      st = WriteAll(fd, o.path, piece);
      piece.resize(1 << 20);
      total += n;
    }
    std::fclose(staged);
    if (own < 0 && ::close(fd) != 0 && st.ok()) st = MakeError(ErrorCode::kIo, o.path + ": close failed: " + std::strerror(errno));
    fs::remove(o.staging, ec);
    if (!st.ok()) return st;
    if (Verbose()) std::fprintf(stderr, "%s: wrote %zu bytes into %s\n", tool_.c_str(), total, o.path.c_str());
  }
  for (const Output& o : outputs_) {
    if (o.write_through || !fs::exists(o.staging, ec)) continue;
    if (std::rename(o.staging.c_str(), o.target.c_str()) != 0) {
      return MakeError(ErrorCode::kIo, o.path + ": cannot move into place: " + std::strerror(errno));
    }
    if (Verbose()) std::fprintf(stderr, "%s: wrote %s\n", tool_.c_str(), o.path.c_str());
  }
  committed_ = true;
  return Status::Ok();
}

int OutputPlan::Commit(const char* tool) {
  const Status st = CommitStatus();
  if (st.ok()) return kExitOk;
  Abandon();
  return ReportError(tool, st.error());
}

Status WriteOutput(OutputPlan* plan, const std::string& path, const void* data, size_t size) {
  return plan ? plan->Write(path, data, size) : WriteFileAtomic(path, data, size);
}

void OutputPlan::Abandon() {
  std::error_code ec;
  for (const Output& o : outputs_) fs::remove(o.staging, ec);
}

}  // namespace bonestream::tools
