// OptionRules: every option a user gives must do something on the path the run takes, or
// be refused naming the option and why (exit 2) -- never silently ignored.
//
//   OptionRules rules(kTool);
//   rules.OnlyWith(recon_opt, in_ext == "bap", "the reconstruction is written as .bap");
//   if (!rules.ok()) return rules.exit_code();
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "bonestream/codec/status.hpp"

namespace bonestream::tools {

class OptionRules {
 public:
  explicit OptionRules(const char* tool) : tool_(tool) {}
  // When `option` was given and `applies` is false: "--name: not used here: <why>".
  void OnlyWith(const CLI::Option* option, bool applies, const std::string& why);
  // When `refused`: "<subject>: <why>" with `code` (kInvalidArgument -> exit 2, kUnsupported -> 1).
  void Refuse(bool refused, const std::string& subject, const std::string& why,
              ErrorCode code = ErrorCode::kUnsupported);
  bool ok() const { return !error_.has_value(); }
  // Prints the first refusal and returns its exit code.
  int exit_code() const;

 private:
  const char* tool_;
  std::optional<Error> error_;
};

}  // namespace bonestream::tools
