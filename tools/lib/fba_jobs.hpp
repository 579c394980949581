// The FBA (MPEG-4 body animation) jobs of bap_encode, bba_decode and bba_info: .bap ->
// .fba, .bap -> .bba (through the default H-Anim body), .fba -> .bap/.bvh/.json, and the
// description of an .fba stream. The Run* entry points do everything (read, encode or
// decode, write atomically, stats JSON) and print errors and warnings themselves, returning
// the exit code; the other functions return errors for tests and benchmarks.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bba_jobs.hpp"
#include "bvh_stream_encode.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/mp4_muxer.hpp"
#include "bonestream/codec/status.hpp"
#include "output_plan.hpp"

namespace bonestream::tools {

struct FbaEncodeOptions {
  std::string tool = "bap_encode";  // prefix of messages
  std::string input;                // .bap
  std::string output;               // .fba or .bba
  std::string stats;                // JSON file ("" = none)
  std::string recon;                // .bap file with the encoder's reconstruction ("" = none)
  int quant = 1;                    // bap_quant 0..31
  int intra_period = 0;             // FBA: 0 = intra frames only when needed
  bool strict = false;              // reject .bap frames with a malformed mask
  bool standard_bqp = false;        // quantize with the "standard" BQP table (default: active)
  bool union_mask = false;          // one mask for the clip, unset BAPs hold (codec option)
  bool dct = false;                 // FBA DCT mode (coding_type 1, SPEC-FBA.md §7)
  bool mp4 = false;                 // write the stream as an MP4 FBA track (SPEC-FBA §10)
  codec::Mp4WriteOptions mp4_options;
  OutputPlan* outputs = nullptr;    // stages output, recon and stats (nullptr: write directly)
};

// Error measures of a reconstruction against the source, over every BAP each source frame
// sets, in BAP units (1e-5 rad, 1e-3 model unit for 181..183).
struct BapError {
  double max_err = 0;
  double mean_err = 0;
  double mse = 0;  // mean squared error over the parameter values (paper eq. 5)
  long values = 0;
};
BapError CompareBaps(const std::vector<codec::BapFrame>& source, const std::vector<codec::BapFrame>& recon);

struct FbaEncodeResult {
  codec::BapText source;
  std::vector<std::string> warnings;
  codec::FbaEncoded encoded;
  BapError error;
  double duration_s = 0;  // (last frame number + 1) / fps
  double kbps = 0;        // bytes * 8 / duration / 1000
  nlohmann::json stats;   // frames, fps, duration_s, bytes, kbps, max_err, mean_err, ...
};
Result<FbaEncodeResult> EncodeBapToFba(const FbaEncodeOptions& options);

// The .bap source as a skeletal clip of the default H-Anim body (what .bap -> .bba encodes).
Result<SkeletalClip> LoadBapClip(const std::string& path, bool strict, std::vector<std::string>* warnings);

// The stats JSON of a .bap -> .fba encode (bap_encode --stats).
nlohmann::json FbaStatsJson(const FbaEncodeOptions& o, size_t frames, double fps, double duration_s, size_t bytes, double kbps,
                            const BapError& error, size_t dropped, const codec::FbaEncodeStats& s);

// .bap -> .fba frame by frame (what bap_encode runs): the .bap file, or standard input
// ("-"), read with codec::BapTextReader into codec::FbaStreamEncoder. Memory: the encoder's
// (one intra run, SPEC-FBA §5.5) plus the output stream; `recon` (optional) gets the whole
// reconstruction. --union-mask reads a file twice (the union first) and refuses "-".
// The same bytes, stats and errors as EncodeBapToFba, which reads the clip whole.
struct FbaStreamEncodeResult {
  std::vector<uint8_t> bytes;
  std::vector<std::string> warnings;
  size_t frames = 0;
  double fps = 0;
  BapError error;
  double duration_s = 0;
  double kbps = 0;
  codec::FbaEncodeStats encoded_stats;
  nlohmann::json stats;
};
Result<FbaStreamEncodeResult> EncodeBapStreamToFba(const FbaEncodeOptions& options, std::vector<codec::BapFrame>* recon);

int RunBapToFba(const FbaEncodeOptions& options);

// An FBA stream's body animation as a clip of the default H-Anim body (sb_pose --stream on
// an MP4 FBA track). Error for a FAP-only stream.
Result<scene::DecodedClip> DecodeFbaToClip(const std::vector<uint8_t>& fba, const std::string& name);

// .fap -> .fba (FAP-only stream, SPEC-FBA §9): options.quant is the fap_quant; --recon
// writes a .fap file. The error is measured in FAP units over every low-level FAP and the
// viseme blend / expression intensities the source sets.
struct FapEncodeResult {
  codec::FapText source;
  std::vector<std::string> warnings;
  codec::FbaEncoded encoded;
  double max_err = 0;
  double duration_s = 0;
  double kbps = 0;
  nlohmann::json stats;
};
Result<FapEncodeResult> EncodeFapToFba(const FbaEncodeOptions& options);
int RunFapToFba(const FbaEncodeOptions& options);
// Uses `settings` for the BBA encoder (quant etc. are taken from there). The whole clip in
// memory (what --keyframe-tolerance, --recon and a whole-clip encode of standard input need).
int RunBapToBba(const FbaEncodeOptions& options, const BbaEncodeSettings& settings);

// .bap -> .bba frame by frame: the .bap as a motion source of the default H-Anim body
// (BAP values -> joint rotations, scene::BapFrameToPose; a gap holds the pose) feeding the
// BBA streaming encoder the way BVH input does (bvh_stream_encode.hpp): a file is read
// once for the BAPs it sets (the animated components) and its length, then as the encode
// needs (two passes for whole-clip ranges); standard input only live (--latency, Q > 0),
// with every component a BAP drives marked animated. Same bytes as RunBapToBba for a file.
bool BapStreamEncodable(const FbaEncodeOptions& options, const BbaEncodeSettings& settings);
Result<MotionPass> BapMotionPass(const std::string& path, bool strict);
int RunBapStreamToBba(const FbaEncodeOptions& options, const BbaEncodeSettings& settings, const codec::BbaMuxerOptions& mux);

struct FbaDecodeOptions {
  std::string tool = "bba_decode";
  std::string input;   // .fba, or an MP4 file with an FBA track
  std::string output;  // .bap, .bvh, .json, or .fap (streams with FAPs)
  std::string format;  // the output format when `output` names none ("-"): bap, bvh, json, fap
  std::string stats;
  int decimals = 6;    // BVH
  // Output from the last intra frame at or before this one (the stream is decoded from its
  // start: an .fba is one buffer; the frames are those a seek would give).
  uint32_t from_frame = 0;
  bool standard_bqp = false;
  OutputPlan* outputs = nullptr;  // stages output and stats (nullptr: write directly)
};
// The decoded frames as JSON: {"fps", "frames": [{"frame", "baps": {"38": -1234, ...}}]};
// streams with FAPs add "faps": {"3": 12, ...} (FAP 1: [select1, select2, blend, def],
// FAP 2: [select1, intensity1, select2, intensity2, init_face, def]) to every frame.
nlohmann::json FbaFramesJson(const codec::FbaDecoded& decoded);
int RunFbaDecode(const FbaDecodeOptions& options);

struct FbaInfoOptions {
  std::string tool = "bba_info";
  std::string input;
  bool json = false;
  bool frames = false;
};
Result<nlohmann::json> DescribeFba(const std::string& path);
int RunFbaInfo(const FbaInfoOptions& options);

}  // namespace bonestream::tools
