// bs_fba_decoder_receive_face (the FAP part of FBA planes through the C API) against the C++
// FbaDecoder on the conformance streams with faces, fed 5 bytes at a time: the BAP part equals
// bs_fba_decoder_receive's, the FAP part equals FbaDecoded::face_frames field by field; a
// stream without FAPs gives empty FAP masks; a null face is bs_fba_decoder_receive.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "bonestream/bonestream.h"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/file_io.hpp"

using namespace bonestream::codec;

namespace {

const std::string kStreams = std::string(BONESTREAM_SOURCE_DIR) + "/conformance/streams";

struct Planes {
  std::vector<bs_fba_frame> bap;
  std::vector<bs_fap_frame> fap;
};

Planes DecodeWithFaces(const std::vector<uint8_t>& bytes, bool with_face) {
  Planes out;
  bs_fba_decoder* d = nullptr;
  EXPECT_EQ(bs_fba_decoder_create(nullptr, &d), BS_OK);
  bs_fba_frame f;
  bs_fap_frame face;
  bs_status s = BS_OK;
  for (size_t at = 0; at <= bytes.size() && s >= 0; at += 5) {
    s = at < bytes.size() ? bs_fba_decoder_send(d, bytes.data() + at, std::min<size_t>(5, bytes.size() - at)) : bs_fba_decoder_flush(d);
    while (s >= 0 && (s = bs_fba_decoder_receive_face(d, &f, with_face ? &face : nullptr)) == BS_OK) {
      out.bap.push_back(f);
      if (with_face) out.fap.push_back(face);
    }
  }
  EXPECT_EQ(s, BS_END) << bs_fba_decoder_last_error(d);
  bs_fba_decoder_destroy(d);
  return out;
}

}  // namespace

TEST(CApiFap, FacePartEqualsCppDecoder) {
  for (const char* name : {"fba_faces.fba", "fba_face_body.fba"}) {
    auto bytes = bonestream::ReadFileBytes(kStreams + "/" + name);
    ASSERT_TRUE(bytes.ok()) << name;
    auto want = FbaDecoder().Decode(*bytes);
    ASSERT_TRUE(want.ok()) << name;
    ASSERT_FALSE(want->face_frames.empty()) << name;
    const Planes got = DecodeWithFaces(*bytes, true);
    ASSERT_EQ(got.fap.size(), want->face_frames.size()) << name;
    size_t faps_set = 0;
    for (size_t i = 0; i < got.fap.size(); ++i) {
      const FapFrame& w = want->face_frames[i];
      const bs_fap_frame& g = got.fap[i];
      EXPECT_TRUE(std::equal(w.mask.begin(), w.mask.end(), g.mask)) << name << " plane " << i;
      EXPECT_TRUE(std::equal(w.value.begin(), w.value.end(), g.value)) << name << " plane " << i;
      EXPECT_TRUE(std::equal(w.viseme.begin(), w.viseme.end(), g.viseme)) << name << " plane " << i;
      EXPECT_TRUE(std::equal(w.expression.begin(), w.expression.end(), g.expression)) << name << " plane " << i;
      faps_set += static_cast<size_t>(std::count_if(g.mask, g.mask + BS_FBA_NUM_FAPS, [](uint8_t m) { return m != 0; }));
      EXPECT_TRUE(std::equal(want->frames[i].mask.begin(), want->frames[i].mask.end(), got.bap[i].mask)) << name << " plane " << i;
    }
    EXPECT_GT(faps_set, 0u) << name;
    // without a face: the same BAP planes
    const Planes plain = DecodeWithFaces(*bytes, false);
    ASSERT_EQ(plain.bap.size(), got.bap.size());
    for (size_t i = 0; i < plain.bap.size(); ++i) {
      EXPECT_EQ(plain.bap[i].number, got.bap[i].number);
      EXPECT_TRUE(std::equal(plain.bap[i].value, plain.bap[i].value + BS_FBA_NUM_BAPS, got.bap[i].value));
    }
  }
}

TEST(CApiFap, BodyOnlyStreamHasEmptyFaceMasks) {
  auto bytes = bonestream::ReadFileBytes(kStreams + "/fba_q0.fba");
  ASSERT_TRUE(bytes.ok());
  const Planes got = DecodeWithFaces(*bytes, true);
  ASSERT_FALSE(got.fap.empty());
  for (const bs_fap_frame& g : got.fap) EXPECT_TRUE(std::all_of(g.mask, g.mask + BS_FBA_NUM_FAPS, [](uint8_t m) { return m == 0; }));
}

TEST(CApiFap, NullArgumentsAreStatuses) {
  bs_fap_frame face;
  EXPECT_EQ(bs_fba_decoder_receive_face(nullptr, nullptr, &face), BS_ERR_INVALID_ARGUMENT);
  bs_fba_decoder* d = nullptr;
  ASSERT_EQ(bs_fba_decoder_create(nullptr, &d), BS_OK);
  EXPECT_EQ(bs_fba_decoder_receive_face(d, nullptr, &face), BS_ERR_INVALID_ARGUMENT);
  bs_fba_decoder_destroy(d);
}
