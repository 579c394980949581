// bba_decode: a .bba (or .fba, or an MP4 BBA track) stream -> motion (BVH, JSON, .bap).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "bba_stream_io.hpp"
#include "motion_sink.hpp"
#include "bvh_precision.hpp"
#include "command_line.hpp"
#include "option_rules.hpp"
#include "mp4_io.hpp"
#include "output_plan.hpp"
#include "fba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/bvh.hpp"
#include "tool_common.hpp"
#if BONESTREAM_HTTP
#include <fcntl.h>
#include <unistd.h>

#include "bonestream/codec/bba_demuxer.hpp"
#include "bonestream/transport/http_source.hpp"
#endif

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "bba_decode";

// The first byte of standard input, left unread (EOF: -1).
bool IsHttpUrlName(const std::string& s) { return s.rfind("http://", 0) == 0 || s.rfind("https://", 0) == 0; }

int PeekStdinByte() {
  const int c = std::getc(stdin);
  if (c != EOF) std::ungetc(c, stdin);
  return c;
}

#if BONESTREAM_HTTP
// URL input (http://, https://; libcurl): the stream goes into a temporary file that the file
// paths below read. Without --from-frame, or for MP4, the whole body. A .bba with --from-frame
// is fetched with range requests, as a file read seeks (SPEC.md §2.5): the END record (the last
// 14 bytes), the INDEX record it points at, the HEADER and MODEL records from the start, and
// the bytes from the intra unit at or before the frame to the end; the file is sparse, the
// ranges not fetched are never read. `*fetched` = body bytes transferred.
class UrlInput {
 public:
  ~UrlInput() {
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  Status Fetch(const std::string& url, bool ranges, uint32_t from_frame) {
    char name[] = "/tmp/bba_decode_http_XXXXXX";
    const int fd = ::mkstemp(name);
    if (fd < 0) return MakeError(ErrorCode::kIo, std::string("cannot create a temporary file: ") + std::strerror(errno));
    ::close(fd);
    path_ = name;
    if (ranges && from_frame > 0) {
      auto st = FetchRanges(url, from_frame);
      if (st.ok() || st.error().code != ErrorCode::kUnsupported) return st;
      fetched = 0;  // no index, no range support: the whole body
    }
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) return MakeError(ErrorCode::kIo, path_ + ": cannot write");
    Status st = transport::HttpGet(url, [&](const uint8_t* d, size_t n) {
      fetched += n;
      return std::fwrite(d, 1, n, f) == n ? Status::Ok() : MakeError(ErrorCode::kIo, path_ + ": cannot write");
    });
    if (std::fclose(f) != 0 && st.ok()) st = MakeError(ErrorCode::kIo, path_ + ": cannot write");
    return st;
  }
  const std::string& path() const { return path_; }
  uint64_t fetched = 0;
  int requests = 0;

 private:
  Result<std::vector<uint8_t>> Range(const std::string& url, const transport::HttpRange& r, uint64_t* total) {
    ++requests;
    BS_ASSIGN_OR_RETURN(transport::HttpResponse got, transport::HttpFetch(url, &r));
    if (got.status >= 400) return MakeError(ErrorCode::kIo, url + ": HTTP " + std::to_string(got.status));
    if (got.status != 206 || got.total_size == 0) return MakeError(ErrorCode::kUnsupported, url + ": no range support");
    fetched += got.body.size();
    if (total) *total = got.total_size;
    return std::move(got.body);
  }
  Status Put(uint64_t at, const std::vector<uint8_t>& bytes) {
    const int fd = ::open(path_.c_str(), O_WRONLY);
    if (fd < 0) return MakeError(ErrorCode::kIo, path_ + ": cannot write");
    const bool ok = ::pwrite(fd, bytes.data(), bytes.size(), static_cast<off_t>(at)) == static_cast<ssize_t>(bytes.size());
    ::close(fd);
    return ok ? Status::Ok() : MakeError(ErrorCode::kIo, path_ + ": cannot write");
  }
  Status FetchRanges(const std::string& url, uint32_t from_frame) {
    uint64_t size = 0;
    BS_ASSIGN_OR_RETURN(const std::vector<uint8_t> end, Range(url, {0, codec::kBbaEndRecordSize, true}, &size));
    auto index_at = codec::ParseBbaEndRecord(end.data(), end.size());
    if (!index_at.ok() || *index_at == 0 || *index_at >= size - codec::kBbaEndRecordSize)
      return MakeError(ErrorCode::kUnsupported, url + ": no INDEX");  // (the file path reports damage)
    BS_ASSIGN_OR_RETURN(const std::vector<uint8_t> index_bytes, Range(url, {*index_at, size - codec::kBbaEndRecordSize - *index_at, false}, nullptr));
    auto index = codec::ParseBbaIndexRecord(index_bytes.data(), index_bytes.size());
    if (!index.ok()) return MakeError(ErrorCode::kUnsupported, url + ": INDEX unreadable");
    const codec::BbaIndexEntry* e = index->Lookup(from_frame);
    // in the first intra period the reader does not seek: it reads from the start
    if (!e || e == &index->entries.front()) return MakeError(ErrorCode::kUnsupported, url + ": no seek needed");
    // the start: up to the first unit record (HEADER, MODEL), rounded up so that the reader's
    // 4 KiB reads before its seek see fetched bytes only
    std::vector<uint8_t> head;
    codec::BbaDemuxer demux;
    uint64_t first_unit = 0;
    while (first_unit == 0 && head.size() < size) {
      const uint64_t want = std::min<uint64_t>(size - head.size(), std::max<uint64_t>(4096, head.size()));
      BS_ASSIGN_OR_RETURN(const std::vector<uint8_t> more, Range(url, {head.size(), want, false}, nullptr));
      if (more.empty()) break;
      if (head.empty() && more.size() > 8 && more[8] == codec::kBbaFileVersionLegacy) return MakeError(ErrorCode::kUnsupported, url + ": legacy file");
      head.insert(head.end(), more.begin(), more.end());
      demux.Push(more.data(), more.size());
      codec::BbaDemuxEvent ev;
      while (first_unit == 0 && demux.Next(&ev) == codec::BbaDemuxStatus::kEvent)
        if (ev.type == codec::BbaDemuxEventType::kUnit) first_unit = demux.offset();  // past HEADER, MODEL, one unit
    }
    if (first_unit == 0) return MakeError(ErrorCode::kUnsupported, url + ": no unit record");
    const uint64_t head_end = std::min<uint64_t>(size, (first_unit / 4096 + 2) * 4096);
    if (head.size() < head_end) {
      BS_ASSIGN_OR_RETURN(const std::vector<uint8_t> more, Range(url, {head.size(), head_end - head.size(), false}, nullptr));
      head.insert(head.end(), more.begin(), more.end());
    }
    if (::truncate(path_.c_str(), static_cast<off_t>(size)) != 0) return MakeError(ErrorCode::kIo, path_ + ": cannot size");
    BS_RETURN_IF_ERROR(Put(0, head));
    // from the intra unit to the end (the INDEX and END records included)
    const uint64_t from = std::max<uint64_t>(e->byte_offset, head.size());
    if (from < size) {
      BS_ASSIGN_OR_RETURN(const std::vector<uint8_t> tail, Range(url, {from, 0, false}, nullptr));
      BS_RETURN_IF_ERROR(Put(from, tail));
    }
    return Status::Ok();
  }
  std::string path_;
};
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Decode a bone-based animation stream (.bba) or an MPEG-4 FBA stream (.fba) into motion."};
  std::string input, output, stats_path, format;
  uint32_t from_frame = 0;
  int decimals = -1;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, true,
                   "  bba_decode walk.bba -o walk.bvh\n"
                   "  bba_decode walk.bba -o walk.json --from-frame 300\n"
                   "  bba_decode dance.fba -o dance.bap --stats dance.json\n"
                   "  bba_decode walk.mp4 -o walk.bvh                 # the BBA track of an MP4 (progressive or fragmented)\n"
                   "  cat walk.bba | bba_decode - -o - --format bvh > walk.bvh");
  bool strict = false;
  app.add_option("input", input, "stream: .bba, .mp4 (BBA or FBA track; also a DASH init segment + media segments concatenated) or .fba; "
                                "- = standard input (.bba or .fba, told apart by the first byte); http(s)://…/X.bba or X.mp4: "
                                "fetched with libcurl (a .bba with --from-frame by range requests through its INDEX)")->required();
  app.add_option("-o,--output", output, "output: .bvh or .json (.bap or .fap for .fba input); - = standard output")->required();
  app.add_option("--format", format, "output format when the output name has no extension (or is -): bvh or json (.fba input: also bap, fap)")
      ->check(CLI::IsMember({"bvh", "json", "bap", "fap"}));
  auto* strict_opt = app.add_flag("--strict", strict, ".bba: stop at the first damaged unit (default: decode every intact unit, conceal the rest, exit 4)");
  app.add_option("--from-frame", from_frame, "start at the last intra frame at or before this frame (.bba files: a seek through the index)");
  auto* precision_opt = app.add_option("--precision,--decimals", decimals,
                                       "decimals of BVH values (-1: from the quantization step, exact to half a step)")
                            ->check(CLI::Range(-1, 12));
  app.add_option("--stats", stats_path, "write statistics as JSON");
  // FBA-HOOK: options of the .fba path
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;

  // standard input: a .bba starts with its magic (0x89 'B' 'B' 'A'), an .fba with a start code (0x00 0x00 0x01)
  const std::string in_ext = IsStdio(input) ? (PeekStdinByte() == codec::kBbaMagic[0] ? "bba" : "fba") : Extension(input);
  const bool fba_mp4 = !IsStdio(input) && IsMp4Name(input) && IsFbaMp4File(input);  // an MP4 FBA track: the .fba path
  const std::string out_ext = !format.empty() && (IsStdio(output) || Extension(output).empty()) ? format : Extension(output);
  OptionRules rules(kTool);
  rules.OnlyWith(strict_opt, in_ext != "fba", "an .fba stream has no units to conceal: any damage already stops it");
  rules.OnlyWith(strict_opt, !IsMp4Name(input), "an MP4 file is read strictly (any damaged box is an error)");
  rules.OnlyWith(precision_opt, out_ext == "bvh", "it sets the decimals of a .bvh output; the output is ." + out_ext);
  if (!rules.ok()) return rules.exit_code();
  OutputPlan plan(kTool);
  plan.set_no_overwrite(common.no_overwrite);
  plan.AddInput(input);
  plan.AddOutput(output, "-o");
  plan.AddOutput(stats_path, "--stats");
  if (Status st = plan.Check(); !st.ok()) return ReportError(kTool, st.error());
  // a URL: fetched into a temporary file, then read as one (the name in messages stays the URL)
  const bool url_input = IsHttpUrlName(input);
#if BONESTREAM_HTTP
  UrlInput url_in;
  if (url_input) {
    if (in_ext == "fba") return ReportError(kTool, MakeError(ErrorCode::kUnsupported, input + ": .fba over HTTP is not read (fetch it first)"));
    if (in_ext == "mpd")
      return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, input + ": a DASH MPD: follow it with bba_recv " + input + " (live receiver)"));
    if (Status st = url_in.Fetch(input, !IsMp4Name(input), from_frame); !st.ok()) return ReportError(kTool, st.error());
  }
  const std::string read_path = url_input ? url_in.path() : input;
#else
  if (url_input) return ReportError(kTool, MakeError(ErrorCode::kUnsupported, input + ": built without libcurl: no HTTP input"));
  const std::string read_path = input;
#endif
  // FBA-HOOK: .fba input dispatch
  if (in_ext == "fba" || fba_mp4) {
    const int rc = RunFbaDecode({.tool = kTool, .input = input, .output = output, .format = out_ext, .stats = stats_path,
                                 .decimals = decimals >= 0 ? decimals : BvhDecimalsForFba(), .from_frame = from_frame, .outputs = &plan});
    return rc == kExitOk ? plan.Commit(kTool) : rc;
  }
  if (out_ext != "bvh" && out_ext != "json") {  // (.bap and .fap are FBA outputs)
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": the output must be .bvh or .json"));
  }
  // frames written as they are decoded (motion_sink.hpp)
  const std::unique_ptr<MotionSink> sink = MakeMotionSink(out_ext, &plan, output);
  const StreamDecodeOptions options{.strict = strict, .from_frame = from_frame, .sink = sink.get(), .bvh_decimals = decimals};
  auto decode = [&]() -> Result<StreamDecodeReport> {
    if (IsMp4Name(input)) {
      auto r = DecodeMp4File(read_path, options);
      if (!r.ok() && url_input) return MakeError(r.error().code, input + ": " + r.error().message);
      return r;
    }
    std::FILE* in = IsStdio(input) ? stdin : std::fopen(read_path.c_str(), "rb");
    if (!in) return MakeError(ErrorCode::kIo, input + ": cannot open: " + std::strerror(errno));
    auto r = DecodeBbaStream(in, IsStdio(input) ? "standard input" : input, options);
    if (in != stdin) std::fclose(in);
    return r;
  };
  auto decoded = decode();
  if (!decoded.ok()) return ReportError(kTool, decoded.error());
#if BONESTREAM_HTTP
  if (url_input) decoded->bytes = url_in.fetched;  // what came over the network
#endif
  if (from_frame > decoded->last_frame)
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, "--from-frame " + std::to_string(from_frame) + ": " + input +
                                                                         " has frames 0.." + std::to_string(decoded->last_frame)));
  for (const auto& m : decoded->messages) Warn(kTool, input + ": " + m);
  Status st = sink->End();
  if (!st.ok()) return ReportError(kTool, st.error());
  const size_t frames = sink->frames();
  const double fps = sink->frame_time() > 0 ? 1.0 / sink->frame_time() : 0.0;
  const double duration = static_cast<double>(frames) * sink->frame_time();
  const auto bytes = decoded->bytes;
  if (!stats_path.empty()) {
    st = WriteJson(stats_path, {{"frames", frames},
                                {"fps", fps},
                                {"duration_s", duration},
                                {"bytes", bytes},
                                {"concealed_frames", decoded->concealed_frames},
                                {"recovered", decoded->recovered},
                                {"kbps", duration > 0 ? static_cast<double>(bytes) * 8.0 / duration / 1000.0 : 0.0}},
                   &plan);
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  if (!Quiet())
    std::fprintf(stderr, "%s: %s -> %s: %zu frames at %.4g fps\n", kTool, input.c_str(), output.c_str(),
                 frames, fps);
  if (decoded->recovered) {
    std::fprintf(stderr, "%s: %s: recovered from damaged input (%llu frames concealed; exit code %d)\n", kTool, input.c_str(),
                 static_cast<unsigned long long>(decoded->concealed_frames), kExitRecovered);
    return kExitRecovered;
  }
  return kExitOk;
}
