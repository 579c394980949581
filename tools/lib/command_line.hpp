// The command-line conventions every tool shares: --help with defaults and examples,
// --version, -v/--verbose, -q/--quiet, -n/--no-overwrite and -y/--yes for the tools that write
// files, usage (exit 2) when run without arguments, and every parse error as exit code 2
// with the message and a hint to --help (never CLI11's own exit numbers).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace bonestream::tools {

struct CommonOptions {
  bool no_overwrite = false;  // -n: refuse existing output files
  bool yes = false;           // -y: overwrite existing outputs (the default; for symmetry with ffmpeg)
  bool verbose = false;       // -v
  bool quiet = false;         // -q: errors only
};

// The version string of the toolkit ("0.1.0").
const char* ToolkitVersion();

// Adds the shared options to `app`; `examples` becomes the --help footer.
void SetUpCommandLine(const char* tool, CLI::App& app, CommonOptions* common, bool writes_files, const std::string& examples);

// Parses the command line. Returns -1 when the run goes on, else the exit code: 0 after
// --help / --version, 2 (after printing "<tool>: error: <message>" and a hint) for any parse
// or validation error, 2 with the usage on stderr when there are no arguments at all.
int ParseCommandLine(const char* tool, CLI::App& app, const CommonOptions& common, int argc, char** argv);

}  // namespace bonestream::tools
