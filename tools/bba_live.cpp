// bba_live: play a clip (BVH, glTF) or BVH frames from standard input in real time through the
// live BBA encoder and publish every access unit on an MQTT topic, or write a live DASH
// presentation (init segment, media segments, dynamic MPD) into a folder that a web server
// serves (conformance/SPEC.md §11).
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "bba_stream_io.hpp"
#include "bvh_frame_reader.hpp"
#include "command_line.hpp"
#include "option_rules.hpp"
#include "output_plan.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/scene/bba_clip_codec.hpp"
#include "bonestream/transport/dash_live_writer.hpp"
#include "bonestream/transport/mqtt_live.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "bba_live";

struct LiveRun {
  transport::LivePublisher* publisher;
  const codec::BbaFrameMask* mask;
  uint64_t frames = 0;
};

Status Push(LiveRun& run, const scene::Pose& pose) {
  const auto frame = scene::BbaSourceFrameOf(*run.mask, pose, static_cast<uint32_t>(run.frames));
  ++run.frames;
  return run.publisher->PushFrame(frame, transport::WallClockMicros());
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Play motion in real time through the live BBA encoder and publish it on an MQTT broker (one message per "
               "access unit, the newest intra unit retained for receivers that join late) or as live DASH in a folder a web server "
               "serves (bba_recv)."};
  std::string input, url_text, dash_dir, latency = "low", mode = "predictive", record, stats_path, client_id;
  double rate = 1.0, seconds = 0.0, gltf_fps = 30.0;
  uint64_t max_frames = 0;
  bool loop = false;
  BbaEncodeSettings settings;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, true,
                   "  bba_live walk.bvh --mqtt mqtt://127.0.0.1:1883/avatar/walk\n"
                   "  bba_live walk.bvh --mqtt mqtt://127.0.0.1:1883/avatar/walk --loop --seconds 60 --latency normal\n"
                   "  capture_to_bvh | bba_live - --mqtt mqtt://127.0.0.1:1883/avatar/live\n"
                   "  bba_live walk.bvh --dash /var/www/live/walk --loop --seconds 600   # nginx serves /var/www/live: live.mpd");
  app.add_option("input", input, "motion: .bvh, .gltf/.glb (first animation); - = BVH frames on standard input, sent as they arrive")->required();
  auto* mqtt_opt = app.add_option("--mqtt", url_text, "where to publish: mqtt://HOST[:PORT]/TOPIC (join messages go to TOPIC/join, retained)");
  auto* dash_opt = app.add_option("--dash", dash_dir, "or: the folder (created when missing) to write live DASH into: live.mpd, init.mp4, seg-N.m4s");
  mqtt_opt->excludes(dash_opt);
  transport::DashLiveOptions dash_options;
  auto* segment_opt = app.add_option("--segment", dash_options.segment_seconds, "DASH: segment length in seconds (a segment ends at the first intra unit after it)")
                          ->check(CLI::Range(0.0, 60.0));
  auto* buffer_opt = app.add_option("--buffer", dash_options.time_shift_buffer_s, "DASH: seconds of segments kept (timeShiftBufferDepth); older ones are removed")
                         ->check(CLI::Range(0.5, 86400.0));
  auto* rate_opt = app.add_option("--rate", rate, "playback speed factor (2 = twice real time)")->check(CLI::Range(1e-3, 1e3));
  auto* loop_opt = app.add_flag("--loop", loop, "play the clip again and again (frame numbers go on); stop with --seconds / --frames");
  app.add_option("--seconds", seconds, "stop after this many seconds of stream time (0: the clip's end)")->check(CLI::NonNegativeNumber);
  app.add_option("--frames", max_frames, "stop after this many frames (0: no limit)");
  app.add_option("--latency", latency, "encoder latency: low (every unit out with its frame) or normal (one intra period late; DCT: 16 frames)")
      ->check(CLI::IsMember({"low", "normal"}));
  app.add_option("--mode", mode, "coding mode: predictive or dct (dct needs --latency normal)")->check(CLI::IsMember({"predictive", "dct"}));
  std::string coder = "fba";
  app.add_option("--entropy-coder", coder, "predictive: fba (MPEG-4 arithmetic coder, default) or rans (the fast profile's coder; "
                                           "--latency normal chains its states through each intra period, low writes them in every unit)")
      ->check(CLI::IsMember({"fba", "rans"}));
  app.add_option("--q", settings.quant, "global quantizer Q, 0..31")->check(CLI::Range(0, 31));
  app.add_option("--intra-period", settings.intra_period, "frames between intra units (-1: one second): how long a late joiner may wait at most")
      ->check(CLI::Range(-1, 1 << 30));
  auto* fps_opt = app.add_option("--gltf-fps", gltf_fps, "frame rate at which a glTF animation is sampled (glTF input)")->check(CLI::Range(1e-3, 1e4));
  auto* embed_opt = app.add_flag("--embed-model", settings.embed_model, "send the whole Skin&Bones model (.sbm) in the join message (glTF input)");
  app.add_option("--record", record, "also write the stream sent as a .bba file");
  app.add_option("--stats", stats_path, "write statistics as JSON (units, bytes, rates)");
  app.add_option("--client-id", client_id, "MQTT client identifier (default: chosen by the library)");
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;

  if (url_text.empty() && dash_dir.empty()) return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, "say where to publish: --mqtt URL or --dash DIR"));
  const bool from_stdin = IsStdio(input);
  const std::string in_ext = from_stdin ? "bvh" : Extension(input);
  OptionRules rules(kTool);
  rules.OnlyWith(rate_opt, !from_stdin, "standard input is sent as it arrives (the source sets the pace)");
  rules.OnlyWith(loop_opt, !from_stdin, "standard input cannot be played again");
  rules.OnlyWith(fps_opt, in_ext == "gltf" || in_ext == "glb", "it samples glTF animations; the input is ." + in_ext);
  rules.OnlyWith(embed_opt, in_ext == "gltf" || in_ext == "glb", "only a glTF input carries a skinned model");
  rules.Refuse(mode == "dct" && latency == "low", "--mode dct", "DCT segments are coded when 16 frames are known: use --latency normal",
               ErrorCode::kInvalidArgument);
  rules.Refuse(mode == "dct" && coder == "rans", "--entropy-coder rans", "the rANS coder is for the predictive mode (SPEC.md §10.1)",
               ErrorCode::kInvalidArgument);
  for (auto* o : {segment_opt, buffer_opt}) rules.OnlyWith(o, !dash_dir.empty(), "it shapes the DASH output (--dash)");
  if (!rules.ok()) return rules.exit_code();
  transport::MqttUrl mqtt_url;
  if (!url_text.empty()) {
    auto url = transport::ParseMqttUrl(url_text);
    if (!url.ok()) return ReportError(kTool, url.error());
    mqtt_url = *url;
  }
  const std::string destination = dash_dir.empty() ? mqtt_url.ToString() : dash_dir + "/" + dash_options.mpd_name;
  OutputPlan plan(kTool);
  plan.set_no_overwrite(common.no_overwrite);
  plan.AddInput(input);
  plan.AddOutput(record, "--record");
  plan.AddOutput(stats_path, "--stats");
  if (Status st = plan.Check(); !st.ok()) return ReportError(kTool, st.error());
  settings.mode = mode == "dct" ? codec::BbaCodingMode::kDct : codec::BbaCodingMode::kPredictive;
  settings.entropy_coder = coder == "rans" ? codec::BbaEntropyCoder::kRansChained : codec::BbaEntropyCoder::kFba;

  // the source: a whole clip, or the header of a BVH on standard input and its first frame
  SkeletalClip clip;
  BvhFrameReader reader(stdin, "standard input");
  scene::Pose pending;
  bool have_pending = false;
  if (from_stdin) {
    auto head = reader.ReadHeader();
    if (!head.ok()) return ReportError(kTool, head.error());
    clip.source = "standard input";
    clip.skeleton = std::move(head->skeleton);
    clip.motion.frame_time = head->motion.frame_time;
    auto first = reader.NextFrame(&pending, &clip.decimals);
    if (!first.ok()) return ReportError(kTool, first.error());
    if (!*first) return ReportError(kTool, MakeError(ErrorCode::kParse, "standard input: the motion has no frames"));
    have_pending = true;
  } else {
    auto loaded = LoadSkeletalClip(input, gltf_fps);
    if (!loaded.ok()) return ReportError(kTool, loaded.error());
    clip = std::move(*loaded);
    if (clip.motion.frames.empty()) return ReportError(kTool, MakeError(ErrorCode::kParse, input + ": the motion has no frames"));
  }
  for (const auto& w : clip.warnings) Warn(kTool, w);
  auto header = MakeBbaHeader(clip, settings);
  if (!header.ok()) return ReportError(kTool, header.error());
  auto model = ModelChunkOf(clip, settings);
  if (!model.ok()) return ReportError(kTool, model.error());

  std::unique_ptr<transport::MqttClient> client;
  std::unique_ptr<transport::LiveMessageSink> sink;
  transport::DashLiveWriter dash;
  transport::DashLiveSink* dash_sink = nullptr;
  codec::BbaEncoderOptions encoder_options;
  encoder_options.latency = latency == "low" ? codec::BbaLatency::kLow : codec::BbaLatency::kNormal;
  transport::LivePublisher publisher(encoder_options);
  if (dash_dir.empty()) {
    auto connected = transport::MqttClient::Connect(mqtt_url.host, mqtt_url.port, client_id);
    if (!connected.ok()) return ReportError(kTool, connected.error());
    client = std::move(*connected);
    sink = std::make_unique<transport::MqttLiveSink>(client.get(), mqtt_url.topic);
  } else {
    auto s = std::make_unique<transport::DashLiveSink>(&dash);
    dash_sink = s.get();
    sink = std::move(s);
  }
  if (Status st = publisher.Start(*header, *model, sink.get()); !st.ok()) return ReportError(kTool, InFile(clip.source, st.error()));
  if (dash_sink) {
    if (Status st = dash.Start(dash_dir, publisher.header(), *model, dash_options); !st.ok()) return ReportError(kTool, st.error());
  }
  codec::BbaMuxer muxer;
  std::vector<uint8_t> recorded;
  Status record_status = Status::Ok();
  if (!record.empty()) {
    if (Status st = muxer.Start(publisher.header(), *model, &recorded); !st.ok()) return ReportError(kTool, st.error());
    publisher.set_unit_observer([&](const codec::BbaAccessUnit& u, uint32_t) {
      if (record_status.ok()) record_status = muxer.WriteUnit(u, &recorded);
    });
  }
  const codec::BbaFrameMask mask = scene::AnimatedMask(clip.skeleton);
  LiveRun run{&publisher, &mask};
  const double fps = header->frame_rate;
  const uint64_t limit_by_time = seconds > 0 ? static_cast<uint64_t>(seconds * fps + 0.5) : 0;
  auto done = [&]() {
    return (max_frames > 0 && run.frames >= max_frames) || (limit_by_time > 0 && run.frames >= limit_by_time);
  };
  if (!Quiet()) std::fprintf(stderr, "%s: publishing %s on %s at %.4g fps\n", kTool, clip.source.c_str(), destination.c_str(), fps);
  const auto t0 = std::chrono::steady_clock::now();
  Status st = Status::Ok();
  if (from_stdin) {
    while (st.ok() && have_pending && !done()) {
      st = Push(run, pending);
      if (!st.ok()) break;
      auto next = reader.NextFrame(&pending);
      if (!next.ok()) st = next.status();
      else have_pending = *next;
    }
  } else {
    const size_t n = clip.motion.frames.size();
    while (st.ok() && !done() && (loop || run.frames < n)) {
      std::this_thread::sleep_until(t0 + std::chrono::duration<double>(static_cast<double>(run.frames) / (fps * rate)));
      st = Push(run, clip.motion.frames[run.frames % n]);
    }
  }
  if (dash_sink) dash_sink->set_end_frame(static_cast<uint32_t>(run.frames));
  if (st.ok()) st = publisher.Finish(transport::WallClockMicros());
  if (client) client->Disconnect();
  if (!st.ok()) return ReportError(kTool, InFile(clip.source, st.error()));
  const double duration = static_cast<double>(run.frames) / fps;
  const auto& s = publisher.stats();
  if (!record.empty()) {
    if (record_status.ok()) record_status = muxer.Finish(&recorded);
    if (record_status.ok()) record_status = plan.Write(record, recorded);
    if (!record_status.ok()) return ReportError(kTool, record_status.error());
  }
  // what leaves the publisher: MQTT PUBLISH packets, or the files written for the web server
  const uint64_t wire_bytes = client ? client->sent_wire_bytes() : dash.stats().init_bytes + dash.stats().segment_bytes;
  if (!stats_path.empty()) {
    const double d = duration > 0 ? duration : 1.0;
    st = WriteJson(stats_path,
                   {{"frames", run.frames},
                    {"fps", fps},
                    {"duration_s", duration},
                    {"units", s.units},
                    {"intra_units", s.intra_units},
                    {"unit_bytes", s.unit_bytes},
                    {"unit_message_bytes", s.unit_messages_bytes},
                    {"join_message_bytes", s.join_messages_bytes},
                    {"wire_bytes", wire_bytes},
                    {"dash_segments", dash.stats().segments},
                    {"dash_segment_bytes", dash.stats().segment_bytes},
                    {"stream_kbps", static_cast<double>(s.unit_bytes) * 8.0 / d / 1000.0},
                    {"wire_kbps", static_cast<double>(wire_bytes) * 8.0 / d / 1000.0}},
                   &plan);
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  if (!Quiet())
    std::fprintf(stderr, "%s: %llu frames, %llu units (%llu intra), %llu unit bytes (%.2f kbit/s) on %s\n", kTool,
                 static_cast<unsigned long long>(run.frames), static_cast<unsigned long long>(s.units),
                 static_cast<unsigned long long>(s.intra_units), static_cast<unsigned long long>(s.unit_bytes),
                 duration > 0 ? static_cast<double>(s.unit_bytes) * 8.0 / duration / 1000.0 : 0.0, destination.c_str());
  return kExitOk;
}
