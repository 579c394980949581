// The MPEG-4 ASCII animation text formats: .bap (body, versions 3.1 / 3.2) and .fap (face,
// versions 2.0 / 2.1). Fact sheet §18.1 and ../shared/data/bap/SOURCE.md.
//
//   <version> <name> <fps> <nframes>     header ('#' lines are comments, anywhere)
//   0 0 1 0 ...                          mask line: one 0/1 per parameter
//   <frame> v1 v2 ...                    value line: frame number, one integer per set flag
//
// Mask lengths: 186 for BAP 3.1; 296 or 186 for 3.2 (VREng's "3.2" files carry 186, and a
// 186-token 3.2 mask means BAPs 187..296 unset); 68 for FAP. A frame whose mask line has
// another length (the VREng files have 184 and 188) is dropped with a warning naming the
// file, the line and the expected and found counts; with `strict` the file is rejected with
// that message. A value line whose count does not match its mask is always an error: values
// are never misaligned. FAP 1 carries 4 values and FAP 2 carries 6 (§18.1).
// CRLF / CR line ends and tabs are accepted.
#pragma once

#include <istream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

struct AnimTextHeader {
  std::string version;   // "3.1", "3.2", "2.0", "2.1"
  std::string name;      // free text (may differ from the file name)
  double fps = 25.0;
  int declared_frames = 0;
  int mask_tokens = 0;   // tokens per mask line as read (186/296/68); the writer's choice
};

struct BapText {
  AnimTextHeader header;
  std::vector<BapFrame> frames;
  BapSequence ToSequence() const { return BapSequence{header.fps, frames}; }
};

struct FapText {
  AnimTextHeader header;
  std::vector<FapFrame> frames;
};

struct TextReadOptions {
  bool strict = false;  // reject (instead of dropping) frames with a mask of the wrong length
};

// Reads a .bap text frame by frame from a stream (a file or a pipe): memory is two lines,
// never the clip. ParseBapText / ReadBapFile (and the .fap parser) are built on the same
// line and frame reader, so the errors and warnings are the same, with the same line numbers.
//   BapTextReader r(&in, "walk.bap", {}, &warnings);
//   BS_RETURN_IF_ERROR(r.ReadHeader());
//   BapFrame f;
//   for (;;) { BS_ASSIGN_OR_RETURN(bool got, r.Next(&f)); if (!got) break; ... }
// header().mask_tokens is final (the widest mask read) once Next has returned false; the
// warning on a declared frame count that differs from the file's is added then too.
class BapTextReader {
 public:
  BapTextReader(std::istream* in, std::string file_name, TextReadOptions options, std::vector<std::string>* warnings);
  ~BapTextReader();
  BapTextReader(const BapTextReader&) = delete;
  BapTextReader& operator=(const BapTextReader&) = delete;
  Status ReadHeader();
  const AnimTextHeader& header() const;
  // The next frame (frames with a wrong-length mask are dropped with a warning, or an error
  // when strict): true, or false at the end of the text. An error ends the reading.
  Result<bool> Next(BapFrame* frame);
  // The 1-based line number of the last line read (for progress and messages).
  int line() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// `file_name` only names the input in messages. Warnings ("file:12: ...") are appended to
// `warnings` when it is not null.
Result<BapText> ParseBapText(std::string_view text, const std::string& file_name, const TextReadOptions& options,
                             std::vector<std::string>* warnings);
Result<BapText> ReadBapFile(const std::string& path, const TextReadOptions& options, std::vector<std::string>* warnings);
Result<FapText> ParseFapText(std::string_view text, const std::string& file_name, const TextReadOptions& options,
                             std::vector<std::string>* warnings);
Result<FapText> ReadFapFile(const std::string& path, const TextReadOptions& options, std::vector<std::string>* warnings);

// Writes the text form. BAP: header.version (default "3.1"), 186 mask tokens unless
// header.mask_tokens is 296 or an extension BAP is set (then 296 and version "3.2");
// header.declared_frames is replaced by the number of frames. Lines end in '\n'.
std::string FormatBapText(const BapText& text);
std::string FormatFapText(const FapText& text);

}  // namespace bonestream::codec
