// A .bba file that carries the whole Skin&Bones model (.sbm) as its model chunk.
#include <gtest/gtest.h>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/scene/sbm_io.hpp"

using namespace bonestream;
using namespace bonestream::tools;

TEST(BbaModelChunk, GltfClipCarriesItsSbmModel) {
  auto clip = LoadSkeletalClip(BONESTREAM_SHARED_DATA "/gltf/simple_skin.gltf", 24.0);
  ASSERT_TRUE(clip.ok()) << clip.error().ToString();
  ASSERT_TRUE(clip->model);
  BbaEncodeSettings s;
  s.embed_model = true;
  auto r = EncodeClipToBba(*clip, s);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->file.model.type, codec::BbaModelType::kSbm);
  const auto bytes = codec::SerializeBbaFile(r->file);
  auto file = codec::ParseBbaFile(bytes.data(), bytes.size(), "skin.bba");
  ASSERT_TRUE(file.ok());
  auto model = scene::DecodeSbm(file->model.bytes);
  ASSERT_TRUE(model.ok()) << model.error().ToString();
  EXPECT_EQ(model->skin_coord.size(), clip->model->skin_coord.size());
  auto decoded = DecodeBbaToClip(*file);
  ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
  EXPECT_EQ(decoded->motion.frames.size(), clip->motion.frames.size());
  const MotionError e = CompareMotions(clip->skeleton, clip->motion, decoded->motion);
  EXPECT_LT(e.err_pct_height, 0.05);
  // the same clip without --embed-model carries the skeleton record only
  s.embed_model = false;
  auto plain = EncodeClipToBba(*clip, s);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->file.model.type, codec::BbaModelType::kSkeleton);
  EXPECT_LT(plain->file.model.bytes.size(), r->file.model.bytes.size());
}

TEST(BbaModelChunk, BvhHasNoModelToEmbed) {
  auto clip = LoadSkeletalClip(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
  ASSERT_TRUE(clip.ok());
  BbaEncodeSettings s;
  s.embed_model = true;
  auto r = EncodeClipToBba(*clip, s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("--embed-model"), std::string::npos);
}
