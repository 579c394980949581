// bba_recv: receive a live BBA stream (bba_live) from an MQTT broker or as live DASH from a web
// server (http://…/live.mpd), decode it and write the motion (BVH or JSON, as bba_decode). Lost
// messages / segments are concealed up to the next intra unit.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "bba_stream_io.hpp"
#include "bvh_precision.hpp"
#include "command_line.hpp"
#include "motion_json.hpp"
#include "option_rules.hpp"
#include "output_plan.hpp"
#include "bonestream/scene/bba_clip_codec.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bonestream/transport/dash_http_fetcher.hpp"
#include "bonestream/transport/http_source.hpp"
#include "bonestream/transport/mqtt_live.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "bba_recv";
using Clock = std::chrono::steady_clock;

double Millis(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

nlohmann::json LatencyJson(std::vector<double> ms) {
  if (ms.empty()) return {{"count", 0}};
  std::sort(ms.begin(), ms.end());
  double sum = 0;
  for (double v : ms) sum += v;
  auto at = [&](double q) { return ms[std::min(ms.size() - 1, static_cast<size_t>(q * static_cast<double>(ms.size())))]; };
  return {{"count", ms.size()}, {"mean_ms", sum / static_cast<double>(ms.size())}, {"p50_ms", at(0.5)}, {"p95_ms", at(0.95)}, {"max_ms", ms.back()}};
}
// The outputs of every mode: -o and --stats, checked before anything is received.
Status PlanOutputs(OutputPlan* plan, const std::string& output, const std::string& stats_path, const CommonOptions& common) {
  plan->set_no_overwrite(common.no_overwrite);
  plan->AddOutput(output, "-o");
  plan->AddOutput(stats_path, "--stats");
  return plan->Check();
}
// A .bba file from a web server (nginx): fetched with libcurl, decoded by the same streaming
// path as bba_decode (damaged input: concealed, exit 4).
int ReceiveHttp(const std::string& url, const std::string& output, const std::string& out_ext, const std::string& stats_path,
                int decimals, const CommonOptions& common) {
#if BONESTREAM_HTTP
  OutputPlan plan(kTool);
  if (Status st = PlanOutputs(&plan, output, stats_path, common); !st.ok()) return ReportError(kTool, st.error());
  std::vector<uint8_t> body;
  Status st = transport::HttpGet(url, [&](const uint8_t* d, size_t n) {
    body.insert(body.end(), d, d + n);
    return Status::Ok();
  });
  if (!st.ok()) return ReportError(kTool, st.error());
  std::FILE* in = fmemopen(body.data(), body.size(), "rb");
  if (!in) return ReportError(kTool, MakeError(ErrorCode::kIo, url + ": cannot read the body"));
  auto decoded = DecodeBbaStream(in, url, {});
  std::fclose(in);
  if (!decoded.ok()) return ReportError(kTool, decoded.error());
  for (const auto& m : decoded->messages) Warn(kTool, url + ": " + m);
  const auto& clip = decoded->clip;
  st = out_ext == "bvh" ? plan.Write(output, scene::FormatBvh(clip.skeleton, clip.motion, decimals >= 0 ? decimals : BvhDecimalsForHeader(decoded->header)))
                        : plan.Write(output, MotionJson(clip.skeleton, clip.motion).dump() + "\n");
  if (!st.ok()) return ReportError(kTool, st.error());
  if (!stats_path.empty()) {
    st = WriteJson(stats_path, {{"frames", clip.motion.frames.size()}, {"bytes", body.size()}, {"concealed_frames", decoded->concealed_frames}}, &plan);
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  if (!Quiet()) std::fprintf(stderr, "%s: %s -> %s: %zu frames (%zu bytes)\n", kTool, url.c_str(), output.c_str(), clip.motion.frames.size(), body.size());
  return decoded->recovered ? kExitRecovered : kExitOk;
#else
  (void)output, (void)out_ext, (void)stats_path, (void)decimals, (void)common;
  return ReportError(kTool, MakeError(ErrorCode::kUnsupported, url + ": built without libcurl: no HTTP input"));
#endif
}
// A live stream, whichever transport: polled for progress, frames out as they decode.
class LiveSource {
 public:
  virtual ~LiveSource() = default;
  // Waits up to timeout_ms for something to happen; true when it did (a message, a segment).
  virtual Result<bool> Poll(int timeout_ms) = 0;
  virtual bool joined() const = 0;
  virtual bool ended() const = 0;
  virtual const codec::BbaHeader& header() const = 0;
  virtual const codec::BbaModelChunk& model() const = 0;
  virtual bool ReceiveFrame(codec::BbaDecodedFrame* f, transport::LiveFrameInfo* info) = 0;
  virtual uint64_t units_lost() const = 0;
  virtual void AddStats(nlohmann::json* j, double stream_s) const = 0;
  virtual void Close() {}
};

class MqttSource : public LiveSource {
 public:
  explicit MqttSource(std::unique_ptr<transport::MqttLiveReceiver> live) : live_(std::move(live)) {}
  Result<bool> Poll(int timeout_ms) override { return live_->Poll(timeout_ms); }
  bool joined() const override { return live_->receiver().joined(); }
  bool ended() const override { return live_->receiver().ended(); }
  const codec::BbaHeader& header() const override { return live_->receiver().header(); }
  const codec::BbaModelChunk& model() const override { return live_->receiver().model(); }
  bool ReceiveFrame(codec::BbaDecodedFrame* f, transport::LiveFrameInfo* info) override { return live_->receiver().ReceiveFrame(f, info); }
  uint64_t units_lost() const override { return live_->receiver().stats().units_lost; }
  void AddStats(nlohmann::json* j, double stream_s) const override {
    const auto& st = live_->receiver().stats();
    const uint64_t wire = wire_bytes_ ? wire_bytes_ : live_->client().received_wire_bytes();
    (*j)["transport"] = "mqtt";
    (*j)["join_frame"] = st.join_frame;
    (*j)["units"] = st.units;
    (*j)["units_lost"] = st.units_lost;
    (*j)["join_gap_units"] = st.join_gap_units;
    (*j)["units_failed"] = st.units_failed;
    (*j)["unit_bytes"] = st.unit_bytes;
    (*j)["wire_bytes"] = wire;
    (*j)["stream_kbps"] = stream_s > 0 ? static_cast<double>(st.unit_bytes) * 8.0 / stream_s / 1000.0 : 0.0;
    (*j)["wire_kbps"] = stream_s > 0 ? static_cast<double>(wire) * 8.0 / stream_s / 1000.0 : 0.0;
  }
  void Close() override {
    wire_bytes_ = live_->client().received_wire_bytes();
    live_->client().Disconnect();
  }

 private:
  std::unique_ptr<transport::MqttLiveReceiver> live_;
  uint64_t wire_bytes_ = 0;
};

#if BONESTREAM_HTTP
class DashSource : public LiveSource {
 public:
  explicit DashSource(const std::string& url) : fetcher_(url), rx_(&fetcher_, fetcher_.mpd_name()) {}
  Result<bool> Poll(int timeout_ms) override {
    const auto before = rx_.stats().segments + rx_.stats().segments_lost + (rx_.joined() ? 1 : 0) + (rx_.ended() ? 1 : 0);
    BS_ASSIGN_OR_RETURN(const double wait, rx_.Step(transport::WallClockMicros()));
    const auto after = rx_.stats().segments + rx_.stats().segments_lost + (rx_.joined() ? 1 : 0) + (rx_.ended() ? 1 : 0);
    if (after != before) return true;
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, timeout_ms / 1000.0)));
    return false;
  }
  bool joined() const override { return rx_.joined(); }
  bool ended() const override { return rx_.ended(); }
  const codec::BbaHeader& header() const override { return rx_.header(); }
  const codec::BbaModelChunk& model() const override { return rx_.model(); }
  bool ReceiveFrame(codec::BbaDecodedFrame* f, transport::LiveFrameInfo* info) override { return rx_.ReceiveFrame(f, info); }
  uint64_t units_lost() const override { return rx_.stats().segments_lost; }
  void AddStats(nlohmann::json* j, double stream_s) const override {
    const auto& st = rx_.stats();
    (*j)["transport"] = "dash";
    (*j)["join_frame"] = st.join_frame;
    (*j)["join_segment"] = st.join_number;
    (*j)["segments"] = st.segments;
    (*j)["segments_lost"] = st.segments_lost;
    (*j)["units"] = st.units;
    (*j)["units_failed"] = st.units_failed;
    (*j)["unit_bytes"] = st.unit_bytes;
    (*j)["mpd_fetches"] = st.mpd_fetches;
    (*j)["not_found"] = st.not_found;
    (*j)["wire_bytes"] = fetcher_.wire_bytes();
    (*j)["stream_kbps"] = stream_s > 0 ? static_cast<double>(st.unit_bytes) * 8.0 / stream_s / 1000.0 : 0.0;
    (*j)["wire_kbps"] = stream_s > 0 ? static_cast<double>(fetcher_.wire_bytes()) * 8.0 / stream_s / 1000.0 : 0.0;
  }

 private:
  transport::HttpDashFetcher fetcher_;
  transport::DashLiveReceiver rx_;
};
#endif

bool IsMpdUrl(const std::string& url) {
  const std::string path = url.substr(0, url.find_first_of("?#"));
  return path.size() > 4 && path.compare(path.size() - 4, 4, ".mpd") == 0;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Receive a live bone-based animation stream (bba_live) from an MQTT broker or as live DASH from a web server, and decode it into motion."};
  std::string url_text, output, format, stats_path, client_id;
  uint64_t max_frames = 0;
  double seconds = 0.0, timeout = 10.0;
  int decimals = -1;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, true,
                   "  bba_recv mqtt://127.0.0.1:1883/avatar/walk -o walk.bvh --seconds 30\n"
                   "  bba_recv mqtt://127.0.0.1:1883/avatar/walk -o - --format json --frames 600 --stats recv.json\n"
                   "  bba_recv http://127.0.0.1:8080/live/walk/live.mpd -o walk.bvh --seconds 30");
  app.add_option("url", url_text, "the stream: mqtt://HOST[:PORT]/TOPIC (live), http://HOST[:PORT]/PATH/live.mpd (live DASH, bba_live --dash), "
                                  "or http://HOST[:PORT]/PATH.bba (a .bba on a web server)")->required();
  app.add_option("-o,--output", output, "output: .bvh or .json; - = standard output")->required();
  app.add_option("--format", format, "output format when the output name has no extension (or is -): bvh or json")
      ->check(CLI::IsMember({"bvh", "json"}));
  auto* frames_opt = app.add_option("--frames", max_frames, "stop after this many frames (0: at the end of the stream)");
  auto* seconds_opt = app.add_option("--seconds", seconds, "stop after this many seconds (0: at the end of the stream)")->check(CLI::NonNegativeNumber);
  app.add_option("--timeout", timeout, "give up when no message comes for this many seconds")->check(CLI::PositiveNumber);
  auto* precision_opt = app.add_option("--precision,--decimals", decimals, "decimals of BVH values (-1: from the quantization step)")
                            ->check(CLI::Range(-1, 12));
  app.add_option("--stats", stats_path, "write statistics as JSON (frames, losses, latency, bytes, time to first frame)");
  app.add_option("--client-id", client_id, "MQTT client identifier (default: chosen by the library)");
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;
  const std::string out_ext = !format.empty() && (IsStdio(output) || Extension(output).empty()) ? format : Extension(output);
  OptionRules rules(kTool);
  rules.OnlyWith(precision_opt, out_ext == "bvh", "it sets the decimals of a .bvh output; the output is ." + out_ext);
  rules.Refuse(out_ext != "bvh" && out_ext != "json", output, "the output must be .bvh or .json (or --format for -)", ErrorCode::kInvalidArgument);
  const bool dash = transport::IsHttpUrl(url_text) && IsMpdUrl(url_text);
  const bool http = transport::IsHttpUrl(url_text) && !dash;
  for (auto* o : {frames_opt, seconds_opt}) rules.OnlyWith(o, !http, "an http:// .bba is decoded whole");
  if (!rules.ok()) return rules.exit_code();
  if (http) return ReceiveHttp(url_text, output, out_ext, stats_path, decimals, common);
  OutputPlan plan(kTool);
  if (Status st = PlanOutputs(&plan, output, stats_path, common); !st.ok()) return ReportError(kTool, st.error());
  std::unique_ptr<LiveSource> source;
  std::string name = url_text;
  if (!dash) {
    auto url = transport::ParseMqttUrl(url_text);
    if (!url.ok()) return ReportError(kTool, url.error());
    auto opened = transport::MqttLiveReceiver::Open(*url, client_id);
    if (!opened.ok()) return ReportError(kTool, opened.error());
    source = std::make_unique<MqttSource>(std::move(*opened));
  } else {
#if BONESTREAM_HTTP
    source = std::make_unique<DashSource>(url_text);
#else
    return ReportError(kTool, MakeError(ErrorCode::kUnsupported, url_text + ": built without libcurl: no DASH input"));
#endif
  }

  const auto t_start = Clock::now();
  LiveSource& live = *source;
  if (!Quiet()) std::fprintf(stderr, "%s: %s %s\n", kTool, dash ? "following" : "subscribed to", name.c_str());
  scene::Skeleton skeleton;
  scene::Motion motion;
  std::vector<int> target;
  std::vector<uint32_t> frame_numbers, concealed, held;  // held: concealed in the MQTT join gap (not a loss)
  std::vector<double> latency_ms;
  double first_frame_ms = -1;
  codec::BbaDecodedFrame frame;
  transport::LiveFrameInfo info;
  bool have_skeleton = false;
  auto idle_since = Clock::now();
  bool stopped_idle = false;
  auto limit_reached = [&]() {
    return (max_frames > 0 && motion.frames.size() >= max_frames) ||
           (seconds > 0 && Millis(Clock::now() - t_start) >= seconds * 1000.0);
  };
  while (!limit_reached()) {
    auto polled = live.Poll(100);
    if (!polled.ok() && dash) return ReportError(kTool, polled.error());
    if (!polled.ok()) {
      Warn(kTool, polled.error().message + " (message ignored)");
    } else if (*polled) {
      idle_since = Clock::now();
    } else if (Millis(Clock::now() - idle_since) >= timeout * 1000.0) {
      if (!live.joined())
        return ReportError(kTool, MakeError(ErrorCode::kIo, name + ": no stream within " + Num(timeout) + " s"));
      stopped_idle = true;
      break;
    }
    auto& rx = live;
    if (rx.joined() && !have_skeleton) {
      auto sk = scene::SkeletonOfBbaModel(rx.model().type, rx.model().bytes.data(), rx.model().bytes.size());
      if (!sk.ok()) return ReportError(kTool, InFile(name, sk.error()));
      skeleton = std::move(*sk);
      auto mapped = scene::MapBbaBones(rx.header(), skeleton);
      if (!mapped.ok()) return ReportError(kTool, InFile(name, mapped.error()));
      target = std::move(*mapped);
      motion.frame_time = 1.0 / rx.header().frame_rate;
      have_skeleton = true;
    }
    while (!limit_reached() && rx.ReceiveFrame(&frame, &info)) {
      const uint64_t now_us = transport::WallClockMicros();
      if (first_frame_ms < 0) first_frame_ms = Millis(Clock::now() - t_start);
      if (info.capture_us > 0 && now_us >= info.capture_us) latency_ms.push_back(static_cast<double>(now_us - info.capture_us) / 1000.0);
      scene::Pose pose = scene::RestPose(skeleton);
      for (size_t i = 0; i < frame.bones.size(); ++i) pose[static_cast<size_t>(target[i])] = frame.bones[i];
      motion.frames.push_back(std::move(pose));
      frame_numbers.push_back(frame.frame_number);
      if (frame.concealed) concealed.push_back(frame.frame_number);
      if (frame.concealed && info.join_gap) held.push_back(frame.frame_number);
    }
    if (rx.ended() && !rx.ReceiveFrame(&frame, &info)) break;
  }
  const auto& rx = live;
  live.Close();
  if (!have_skeleton) return ReportError(kTool, MakeError(ErrorCode::kIo, name + ": the stream ended before a join message came"));
  if (motion.frames.empty()) return ReportError(kTool, MakeError(ErrorCode::kIo, name + ": no frame decoded"));
  if (stopped_idle) Warn(kTool, name + ": no message for " + Num(timeout) + " s: stopped");
  // concealed frame ranges, as bba_decode names them
  const std::set<uint32_t> held_set(held.begin(), held.end());
  for (size_t i = 0; i < concealed.size();) {
    size_t j = i;
    const bool h = held_set.count(concealed[i]) > 0;
    while (j + 1 < concealed.size() && concealed[j + 1] == concealed[j] + 1 && (held_set.count(concealed[j + 1]) > 0) == h) ++j;
    if (h) {
      if (!Quiet())
        std::fprintf(stderr, "%s: frames %u-%u: joined between intra units: the join frame held up to the next intra unit\n", kTool, concealed[i],
                     concealed[j]);
    } else {
      Warn(kTool, "frames " + std::to_string(concealed[i]) + "-" + std::to_string(concealed[j]) + " lost: concealed (last pose held)");
    }
    i = j + 1;
  }
  Status st;
  if (out_ext == "bvh") {
    if (decimals < 0) decimals = BvhDecimalsForHeader(rx.header());
    st = plan.Write(output, scene::FormatBvh(skeleton, motion, decimals));
  } else {
    nlohmann::json doc = MotionJson(skeleton, motion);
    doc["frame_numbers"] = frame_numbers;
    doc["concealed"] = concealed;
    doc["join_gap"] = held;
    st = plan.Write(output, doc.dump() + "\n");
  }
  if (!st.ok()) return ReportError(kTool, st.error());
  const double elapsed = Millis(Clock::now() - t_start) / 1000.0;
  const double stream_s = static_cast<double>(motion.frames.size()) * motion.frame_time;
  if (!stats_path.empty()) {
    nlohmann::json j = {{"frames", motion.frames.size()},
                        {"first_frame", frame_numbers.front()},
                        {"concealed_frames", concealed.size()},
                        {"join_gap_frames", held.size()},
                        {"time_to_first_frame_ms", first_frame_ms},
                        {"elapsed_s", elapsed},
                        {"latency", LatencyJson(latency_ms)}};
    rx.AddStats(&j, stream_s);
    st = WriteJson(stats_path, j, &plan);
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  if (!Quiet())
    std::fprintf(stderr, "%s: %s -> %s: %zu frames from frame %u (%zu concealed, %llu %s lost)\n", kTool, name.c_str(),
                 output.c_str(), motion.frames.size(), frame_numbers.front(), concealed.size(),
                 static_cast<unsigned long long>(rx.units_lost()), dash ? "segments" : "units");
  // frames held in the join gap are how a late MQTT join starts, not damage
  return concealed.size() == held.size() && rx.units_lost() == 0 ? kExitOk : kExitRecovered;
}
