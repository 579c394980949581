#include "command_line.hpp"

#include <cstdio>

#include "tool_common.hpp"

namespace bonestream::tools {

const char* ToolkitVersion() { return BONESTREAM_VERSION; }

void SetUpCommandLine(const char* tool, CLI::App& app, CommonOptions* common, bool writes_files, const std::string& examples) {
  app.name(tool);
  app.option_defaults()->always_capture_default();
  app.set_version_flag("--version", std::string(tool) + " (bonestream) " + ToolkitVersion());
  auto* verbose = app.add_flag("-v,--verbose", common->verbose, "print more: settings, every file written");
  auto* quiet = app.add_flag("-q,--quiet", common->quiet, "print errors only (no summary, warnings or progress)");
  verbose->excludes(quiet);
  if (writes_files) {
    auto* n = app.add_flag("-n,--no-overwrite", common->no_overwrite, "refuse to replace an existing output file (exit 2)");
    auto* y = app.add_flag("-y,--yes", common->yes, "replace existing output files (the default)");
    n->excludes(y);
  }
  std::string footer =
      "Exit codes: 0 success, 1 bad input, 2 bad usage, 3 I/O error, 4 damaged input decoded with concealment.";
  if (!examples.empty()) footer = "Examples:\n" + examples + "\n" + footer;
  app.footer(footer);
}

int ParseCommandLine(const char* tool, CLI::App& app, const CommonOptions& common, int argc, char** argv) {
  if (argc <= 1) {
    std::fprintf(stderr, "%s", app.help().c_str());
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::printf("%s", app.help().c_str());
    return kExitOk;
  } catch (const CLI::CallForAllHelp& e) {
    std::printf("%s", app.help("", CLI::AppFormatMode::All).c_str());
    return kExitOk;
  } catch (const CLI::CallForVersion& e) {
    std::printf("%s\n", e.what());
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s\nRun '%s --help' for the options.\n", tool, e.what(), tool);
    return kExitUsage;
  }
  SetVerbosity(common.quiet ? -1 : common.verbose ? 1 : 0);
  return -1;
}

}  // namespace bonestream::tools
