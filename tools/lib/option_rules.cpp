#include "option_rules.hpp"

#include "tool_common.hpp"

namespace bonestream::tools {

void OptionRules::OnlyWith(const CLI::Option* option, bool applies, const std::string& why) {
  if (error_ || applies || option == nullptr || option->count() == 0) return;
  std::string name = option->get_name();
  error_ = MakeError(ErrorCode::kInvalidArgument, name + " does nothing for this run: " + why);
}

void OptionRules::Refuse(bool refused, const std::string& subject, const std::string& why, ErrorCode code) {
  if (error_ || !refused) return;
  error_ = MakeError(code, subject + ": " + why);
}

int OptionRules::exit_code() const { return error_ ? ReportError(tool_, *error_) : kExitOk; }

}  // namespace bonestream::tools
