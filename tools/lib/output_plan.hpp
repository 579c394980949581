// OutputPlan: the files one run of a tool reads and writes, so that no run ever destroys one
// of its inputs or leaves a partial result behind.
//
//   OutputPlan plan(kTool);
//   plan.AddInput(input);
//   plan.AddOutput(output, "-o");  plan.AddOutput(stats, "--stats");
//   if (Status st = plan.Check(); !st.ok()) return ReportError(kTool, st.error());   // exit 2
//   ... write every output through plan.Write(path, bytes) or plan.StagingPath(path) ...
//   return plan.Commit(kTool);                                                       // 0 or 3
//
// Check() refuses an output that is the same file as an input or as another output: by
// device + inode when the file exists (so "./a.bvh", "a.bvh" and a hard link or symlink to it
// are one file), by the resolved path otherwise. Character devices (/dev/null, /dev/stdout on
// a terminal) hold nothing that could be lost and may be named more than once. With
// no_overwrite (-n) an existing regular file is refused as output.
//
// Nothing is written to an output's path before Commit(): each output is staged in a temporary
// file (next to its target for regular and new files, so that Commit() is a rename in the same
// file system). Commit() then writes special files (FIFOs, character devices, "-" for standard
// output) through, by copying the staged bytes into them, and renames the staged regular files
// over their targets; a symlinked target is resolved first, so the link stays and the file it
// points to is replaced. If the run fails, or the plan is destroyed without Commit(), every
// staged file is removed and no output is created or changed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"

namespace bonestream::tools {

class OutputPlan {
 public:
  explicit OutputPlan(std::string tool) : tool_(std::move(tool)) {}
  ~OutputPlan();
  OutputPlan(const OutputPlan&) = delete;
  OutputPlan& operator=(const OutputPlan&) = delete;

  // -n / --no-overwrite: existing regular files are refused as outputs.
  void set_no_overwrite(bool on) { no_overwrite_ = on; }

  // An input file ("-" = standard input, not checked). Empty paths are ignored.
  void AddInput(const std::string& path);
  // An output file; `option` names it in messages ("-o", "--stats"). Empty paths are ignored.
  void AddOutput(const std::string& path, const std::string& option);

  // The refusals above as kInvalidArgument errors (exit code 2), naming both paths.
  Status Check();

  // Where the output registered as `path` is staged (a temporary file); for library functions
  // that write a file themselves. Returns `path` itself when it was never registered.
  std::string StagingPath(const std::string& path) const;
  // Writes the staged content of output `path`.
  Status Write(const std::string& path, const void* data, size_t size);
  Status Write(const std::string& path, const std::string& text) { return Write(path, text.data(), text.size()); }
  Status Write(const std::string& path, const std::vector<uint8_t>& bytes) { return Write(path, bytes.data(), bytes.size()); }
  // Appends to the staged content of output `path` (after a Write, or from empty): outputs
  // written piece by piece as they are produced (bba_decode's frames), never held whole.
  Status Append(const std::string& path, const void* data, size_t size);

  // Moves every staged output into place (special files first, then the renames). Outputs
  // that were registered but never written are left alone. Returns kExitOk or, after printing
  // the error, kExitIo.
  int Commit(const char* tool);
  Status CommitStatus();

  // Removes every staged file (also done by the destructor when Commit() was not reached).
  void Abandon();

 private:
  struct Output {
    std::string path;     // as the user gave it
    std::string option;   // "-o", "--stats", ...
    std::string target;   // the file Commit() replaces (symlinks resolved) or writes through
    std::string staging;  // temporary file
    bool write_through = false;  // FIFO, character device, "-"
    bool exists = false;
    bool is_regular = false;
    bool is_char_device = false;
    uint64_t dev = 0, ino = 0;
  };
  struct Input {
    std::string path;
    bool exists = false;
    bool is_char_device = false;
    uint64_t dev = 0, ino = 0;
    std::string resolved;
  };
  const Output* Find(const std::string& path) const;

  std::string tool_;
  bool no_overwrite_ = false;
  bool committed_ = false;
  std::vector<Input> inputs_;
  std::vector<Output> outputs_;
};

// Writes output `path` through `plan` (staged) or, without a plan, atomically in place.
Status WriteOutput(OutputPlan* plan, const std::string& path, const void* data, size_t size);
inline Status WriteOutput(OutputPlan* plan, const std::string& path, const std::string& text) {
  return WriteOutput(plan, path, text.data(), text.size());
}
inline Status WriteOutput(OutputPlan* plan, const std::string& path, const std::vector<uint8_t>& bytes) {
  return WriteOutput(plan, path, bytes.data(), bytes.size());
}

}  // namespace bonestream::tools
