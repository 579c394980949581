// XMT-A (sb_xmt.hpp): writer -> reader gives exactly what the BT round trip gives, on every
// model here; GPAC-style XMT (IOD with binaryIDs, OD updates, url="od:5"); errors name the XML
// line.
#include <string>

#include <gtest/gtest.h>

#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sb_xmt.hpp"

namespace bs = bonestream::scene;

namespace {

const std::string kScenes = std::string(BONESTREAM_SOURCE_DIR) + "/tests/data/scenes/";
const std::string kGltf = std::string(BONESTREAM_SHARED_DATA) + "/gltf/";

void ExpectRoundTrip(const bs::SBScene& scene, const std::string& what) {
  SCOPED_TRACE(what);
  auto xmt = bs::FormatSBXmt(scene);
  ASSERT_TRUE(xmt.ok()) << xmt.error().ToString();
  EXPECT_EQ(xmt->rfind("<?xml", 0), 0u);
  EXPECT_NE(xmt->find("<XMT-A xmlns=\"urn:mpeg:mpeg4:xmta:schema:2002\">"), std::string::npos);
  auto back = bs::ParseSBXmt(*xmt, what + ".xmt");
  ASSERT_TRUE(back.ok()) << back.error().ToString() << "\n" << xmt->substr(0, 3000);
  auto bt = bs::ParseSBScene(bs::FormatSBScene(scene), what + ".bt");
  ASSERT_TRUE(bt.ok());
  EXPECT_TRUE(back->model == bt->model);
  EXPECT_EQ(back->other_skin, bt->other_skin);
  EXPECT_EQ(back->animations, bt->animations);
  // Writing what was read gives the same XML.
  auto again = bs::FormatSBXmt(*back);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, *xmt);
}

TEST(SbXmt, RoundTripOnEveryModel) {
  for (const char* f : {"Testwuson.glb", "animation_with_skeleton.glb", "simple_skin.gltf"}) {
    auto g = bs::ReadGltf(kGltf + f);
    ASSERT_TRUE(g.ok());
    bs::SBScene s;
    s.model = g->model;
    ExpectRoundTrip(s, f);
  }
  for (const char* f : {"arm.bt", "paper_nurbs.wrl", "gpac_style.bt"}) {
    auto s = bs::ReadSBScene(kScenes + f);
    ASSERT_TRUE(s.ok()) << s.error().ToString();
    ExpectRoundTrip(*s, f);
  }
  // Strings with quotes, backslashes and XML specials survive.
  auto arm = bs::ReadSBScene(kScenes + "arm.bt");
  ASSERT_TRUE(arm.ok());
  arm->model.name = "a \"quoted\" <arm> & \\ back";
  arm->model.segments[0].name = "h'and";
  arm->model.skin[0].material.texture_url = "dir with space/skin \"1\".png";
  ExpectRoundTrip(*arm, "specials");
  auto back = bs::ParseSBXmt(*bs::FormatSBXmt(*arm), "s.xmt");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->model.name, arm->model.name);
  EXPECT_EQ(back->model.skin[0].material.texture_url, arm->model.skin[0].material.texture_url);
}

TEST(SbXmt, ReadsGpacStyleXmt) {
  const std::string xmt =
      "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
      "<XMT-A xmlns=\"urn:mpeg:mpeg4:xmta:schema:2002\">\n"
      " <Header>\n"
      "  <InitialObjectDescriptor objectDescriptorID=\"od1\" binaryID=\"1\">\n"
      "   <Profiles audioProfileLevelIndication=\"255\" visualProfileLevelIndication=\"254\"/>\n"
      "   <Descr><esDescr>\n"
      "    <ES_Descriptor ES_ID=\"es1\" binaryID=\"1\">\n"
      "     <decConfigDescr><DecoderConfigDescriptor streamType=\"3\" objectTypeIndication=\"2\">\n"
      "      <decSpecificInfo><BIFSConfig isCommandStream=\"true\" pixelMetric=\"false\"/></decSpecificInfo>\n"
      "     </DecoderConfigDescriptor></decConfigDescr>\n"
      "    </ES_Descriptor>\n"
      "   </esDescr></Descr>\n"
      "  </InitialObjectDescriptor>\n"
      " </Header>\n"
      " <Body>\n"
      "  <OD><ObjectDescriptorUpdate>\n"
      "   <ObjectDescriptor objectDescriptorID=\"od5\" binaryID=\"5\">\n"
      "    <Descr><esDescr><ES_Descriptor ES_ID=\"es7\" binaryID=\"7\">\n"
      "     <decConfigDescr><DecoderConfigDescriptor streamType=\"4\" objectTypeIndication=\"108\"/></decConfigDescr>\n"
      "    </ES_Descriptor></esDescr></Descr>\n"
      "   </ObjectDescriptor>\n"
      "  </ObjectDescriptorUpdate></OD>\n"
      "  <Replace><Scene><OrderedGroup><children>\n"
      "   <SBSkinnedModel DEF=\"M\" name=\"xmt arm\">\n"
      "    <skinCoord><Coordinate DEF=\"C\" point=\"0 0 0 1 0 0 0 1 0\"/></skinCoord>\n"
      "    <skin><Shape>\n"
      "     <appearance><Appearance><texture><ImageTexture url=\"od:5\"/></texture></Appearance></appearance>\n"
      "     <geometry><IndexedFaceSet solid=\"false\" coordIndex=\"0 1 2 -1\"><coord><Coordinate USE=\"C\"/></coord></IndexedFaceSet></geometry>\n"
      "    </Shape></skin>\n"
      "    <skeleton><SBBone DEF=\"B\" boneID=\"3\" skinCoordIndex=\"0 1 2\" skinCoordWeight=\"1 1 1\"/></skeleton>\n"
      "    <bones><SBBone USE=\"B\"/></bones>\n"
      "   </SBSkinnedModel>\n"
      "   <SBVCAnimation url='\"walk.bba\"'><virtualCharacters><SBSkinnedModel USE=\"M\"/></virtualCharacters></SBVCAnimation>\n"
      "  </children></OrderedGroup></Scene></Replace>\n"
      "  <par begin=\"2\"><Replace atNode=\"B\" atField=\"translation\" value=\"0 1 0\"/></par>\n"
      " </Body>\n"
      "</XMT-A>\n";
  auto s = bs::ParseSBXmt(xmt, "g.xmt");
  ASSERT_TRUE(s.ok()) << s.error().ToString();
  EXPECT_EQ(s->model.name, "xmt arm");
  ASSERT_EQ(s->model.bones.size(), 1u);
  EXPECT_EQ(s->model.bones[0].bone_id, 3);
  EXPECT_EQ(s->model.bones[0].name, "B");
  EXPECT_EQ(s->model.skin[0].indices, (std::vector<int32_t>{0, 1, 2}));
  EXPECT_EQ(s->model.skin[0].material.texture_url, "od:5");
  ASSERT_EQ(s->streams.size(), 2u);
  EXPECT_EQ(s->streams[0], (bs::SBStreamInfo{1, true, 1, 3, 2, ""}));
  EXPECT_EQ(s->streams[1], (bs::SBStreamInfo{5, false, 7, 4, 108, ""}));
  ASSERT_EQ(s->animations.size(), 1u);
  EXPECT_EQ(s->animations[0].url, std::vector<std::string>{"walk.bba"});
  EXPECT_TRUE(s->animations[0].animates_model);
  bool noted = false;
  for (const auto& n : s->notes) noted = noted || n.find("g.xmt:35: <Replace> command skipped") != std::string::npos;
  EXPECT_TRUE(noted) << ::testing::PrintToString(s->notes);
}

TEST(SbXmt, ErrorsNameTheXmlLine) {
  auto expect = [](const std::string& body, const std::string& what) {
    const std::string xmt = "<XMT-A>\n<Body>\n<Replace>\n<Scene>\n" + body + "\n</Scene>\n</Replace>\n</Body>\n</XMT-A>\n";
    auto r = bs::ParseSBXmt(xmt, "e.xmt");
    ASSERT_FALSE(r.ok()) << body;
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  };
  expect("<SBSkinnedModel>\n<skeleton>\n<SBBone boneID=\"1.5\"/>\n</skeleton>\n</SBSkinnedModel>",
         "e.xmt:7: SBBone.boneID: expected an integer");
  expect("<SBSkinnedModel>\n<skeleton>\n<SBBone\n bogusField=\"1\"/>\n</skeleton>\n</SBSkinnedModel>",
         "e.xmt:8: SBBone.bogusField: unknown field");
  expect("<SBSkinnedModel name=\"x\">\n<bones><SBBone USE=\"nope\"/></bones>\n</SBSkinnedModel>", "e.xmt:6: USE nope");
  expect("<SBSkinnedModel center=\"0 1 {\"/>", "e.xmt:5: SBSkinnedModel.center: unexpected character");
  expect("<SBSkinnedModel>\n<skin>", "e.xmt:");  // malformed XML
  auto not_xmt = bs::ParseSBXmt("<X3D/>", "x.xmt");
  ASSERT_FALSE(not_xmt.ok());
  EXPECT_NE(not_xmt.error().message.find("x.xmt:1: expected an XMT-A document"), std::string::npos);
  // Every prefix of a valid file fails cleanly or parses.
  auto arm = bs::ReadSBScene(kScenes + "arm.bt");
  ASSERT_TRUE(arm.ok());
  const std::string full = *bs::FormatSBXmt(*arm);
  for (size_t n = 0; n < full.size(); n += 7) (void)bs::ParseSBXmt(full.substr(0, n), "p.xmt");
}

}  // namespace
