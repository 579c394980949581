// The MP4 conformance streams (SPEC.md "MP4 files and DASH segments"): BBA streams of the
// positive .bba cases carried as an MP4 track — progressive (moov first, moov last) and
// fragmented (a fragment per intra unit) — whose expected output is the .bba's, and FBA
// streams of .fba cases as an MP4 FBA track (SPEC-FBA §10), expected output the .fba's. Used by
// generate_streams.cpp: AddMp4Cases<Case, Made>(&cases) after the .bba cases.
#pragma once

#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/fba_mp4_track.hpp"
#include "bonestream/codec/mp4_muxer.hpp"

namespace bonestream::conformance {

// The .bba stream `bba` as MP4 (its last unit lasts until `end_frame`).
inline Result<std::vector<uint8_t>> Mp4OfBbaStream(const std::vector<uint8_t>& bba, const codec::Mp4WriteOptions& options) {
  BS_ASSIGN_OR_RETURN(codec::BbaFile file, codec::ParseBbaFile(bba.data(), bba.size(), "mp4 source"));
  BS_ASSIGN_OR_RETURN(auto frames, codec::DecodeBbaUnits(file, 0));
  const uint32_t end_frame = frames.empty() ? 0 : frames.back().frame_number + 1;
  BS_ASSIGN_OR_RETURN(const codec::Mp4TrackInfo track, codec::BbaTrackInfo(file));
  return codec::WriteMp4(track, codec::BbaSamples(file, end_frame), options);
}

// The .fba stream `fba` as an MP4 FBA track: a sample per plane.
inline Result<std::vector<uint8_t>> Mp4OfFbaStream(const std::vector<uint8_t>& fba, const codec::Mp4WriteOptions& options) {
  BS_ASSIGN_OR_RETURN(const codec::FbaMp4Track t, codec::SplitFbaForMp4(fba.data(), fba.size()));
  return codec::WriteMp4(t.track, t.samples, options);
}

struct Mp4CaseSpec {
  const char* file;
  const char* source;  // the .bba case it carries
  const char* elements;
  codec::Mp4WriteOptions options;
  std::vector<std::string> required;
};

inline std::vector<Mp4CaseSpec> Mp4CaseSpecs() {
  return {
      {"mp4_intra_refresh.mp4", "intra_refresh.bba", "MP4 progressive, moov first: mp4s/esds (OTI 5, AFX code 7 + header), stss = intra units",
       {}, {"mp4", "intra_period=4"}},
      {"mp4_moov_last.mp4", "muscles.bba", "MP4 progressive, moov after mdat; muscles", {.faststart = false}, {"mp4"}},
      {"mp4_keyframe_gaps.mp4", "keyframe_slerp.bba", "MP4: KeyFrameIndex gaps as longer samples (stts runs)", {}, {"mp4"}},
      {"mp4_fragmented.mp4", "intra_refresh.bba", "fragmented MP4: mvex/trex, a moof/mdat per intra unit, tfdt, trun sample flags",
       {.fragment_seconds = 1e-6}, {"mp4", "mp4_fragmented"}},
      {"mp4_dct_fragmented.mp4", "dct_partial_segment.bba", "fragmented MP4 of a DCT stream: 16-frame samples, a shorter last one",
       {.fragment_seconds = 1e-6}, {"mp4", "mp4_fragmented", "mode=dct"}},
      {"mp4_fba.mp4", "fba_groups_mask_types.fba",
       "MP4 FBA track: vide/mp4v, esds streamType 4 + OTI 0x20, DSI 000001BA7F, a sample per plane, stss = intra planes, skip_frames as longer samples",
       {}, {"mp4", "fba"}},
      {"mp4_fba_fragmented.mp4", "fba_q31_intra_period.fba", "fragmented MP4 FBA track: a moof/mdat per intra plane",
       {.fragment_seconds = 1e-6}, {"mp4", "mp4_fragmented", "fba"}},
  };
}

// Appends the MP4 cases (Case: {file, elements, make}; Made: {bytes, required}).
template <typename Case, typename Made>
void AddMp4Cases(std::vector<Case>* cases) {
  for (const Mp4CaseSpec& spec : Mp4CaseSpecs()) {
    std::function<Result<Made>()> source;
    for (const Case& c : *cases)
      if (c.file == spec.source) source = c.make;
    cases->push_back({spec.file, spec.elements, [source, spec]() -> Result<Made> {
                        if (!source) return MakeError(ErrorCode::kInvalidArgument, std::string("no source case ") + spec.source);
                        BS_ASSIGN_OR_RETURN(Made m, source());
                        const std::string source_name = spec.source;
                        if (source_name.size() > 4 && source_name.compare(source_name.size() - 4, 4, ".fba") == 0) {
                          BS_ASSIGN_OR_RETURN(m.bytes, Mp4OfFbaStream(m.bytes, spec.options));
                        } else {
                          BS_ASSIGN_OR_RETURN(m.bytes, Mp4OfBbaStream(m.bytes, spec.options));
                        }
                        m.required = spec.required;
                        return m;
                      }});
  }
}

}  // namespace bonestream::conformance
