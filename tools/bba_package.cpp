// bba_package: a BBA or FBA stream (.bba, .fba or .mp4) -> a DASH presentation (ISO/IEC 23009-1): an
// init segment, media segments that each start at an intra unit, and a static MPD.
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include <CLI/CLI.hpp>

#include "command_line.hpp"
#include "bonestream/codec/fba_mp4_track.hpp"
#include "bonestream/codec/file_io.hpp"
#include "mp4_io.hpp"
#include "output_plan.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "bba_package";
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Package a bone-based animation stream (.bba or .mp4) for DASH: init segment, media segments, static MPD."};
  std::string input, dir;
  double segment_s = 2.0;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, true,
                   "  bba_package walk.bba -o walk_dash          # walk_dash/stream.mpd, init.mp4, seg-1.m4s ...\n"
                   "  bba_package walk.mp4 -o walk_dash --segment 4");
  app.add_option("input", input, "stream: .bba, .fba or .mp4 (BBA or FBA track)")->required();
  app.add_option("-o,--output", dir, "output folder (created when missing): stream.mpd, init.mp4, seg-N.m4s")->required();
  app.add_option("--segment", segment_s, "segment length in seconds: a segment ends at the first intra unit after this much media (0: one per intra unit)")
      ->check(CLI::NonNegativeNumber);
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;

  // An FBA stream (.fba, or an MP4 FBA track): a sample per plane (SPEC-FBA §10).
  auto package = [&]() -> Result<DashPackage> {
    if (Extension(input) == "fba" || (IsMp4Name(input) && IsFbaMp4File(input))) {
      BS_ASSIGN_OR_RETURN(std::vector<uint8_t> read, ReadFileBytes(input));
      BS_ASSIGN_OR_RETURN(std::vector<uint8_t> fba, FbaBytesOf(std::move(read), input));
      BS_ASSIGN_OR_RETURN(codec::FbaMp4Track t, codec::SplitFbaForMp4(fba.data(), fba.size()));
      return PackageDashTrack(t.track, t.samples, segment_s);
    }
    BS_ASSIGN_OR_RETURN(StreamFile in, ReadStreamFile(input));
    return PackageDash(in.file, 0, segment_s);
  }();
  if (!package.ok()) return ReportError(kTool, InFile(input, package.error()));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return ReportError(kTool, MakeError(ErrorCode::kIo, dir + ": cannot create the folder: " + ec.message()));
  const std::filesystem::path base(dir);
  OutputPlan plan(kTool);
  plan.set_no_overwrite(common.no_overwrite);
  plan.AddInput(input);
  const std::string mpd = (base / kDashMpdName).string(), init = (base / kDashInitName).string();
  plan.AddOutput(mpd, "-o");
  plan.AddOutput(init, "-o");
  for (size_t k = 0; k < package->segments.size(); ++k) plan.AddOutput((base / DashSegmentName(k + 1)).string(), "-o");
  if (Status st = plan.Check(); !st.ok()) return ReportError(kTool, st.error());
  Status st = plan.Write(mpd, package->mpd);
  if (st.ok()) st = plan.Write(init, package->init);
  for (size_t k = 0; k < package->segments.size() && st.ok(); ++k) st = plan.Write((base / DashSegmentName(k + 1)).string(), package->segments[k]);
  if (!st.ok()) return ReportError(kTool, st.error());
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  if (!Quiet()) {
    size_t bytes = package->init.size();
    for (const auto& s : package->segments) bytes += s.size();
    std::fprintf(stderr, "%s: %s -> %s: %s, %s and %zu media segments (%zu bytes)\n", kTool, input.c_str(), dir.c_str(), kDashMpdName,
                 kDashInitName, package->segments.size(), bytes);
  }
  return kExitOk;
}
