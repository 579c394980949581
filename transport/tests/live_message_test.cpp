// The live message syntax of SPEC.md §11.1: bytes computed by hand, and the refusals.
#include <gtest/gtest.h>

#include "bonestream/codec/bba_demuxer.hpp"
#include "bonestream/transport/live_message.hpp"
#include "bonestream/transport/mqtt_client.hpp"
#include "bonestream/transport/mqtt_url.hpp"
#include "live_clip.hpp"

using namespace bonestream;
using namespace bonestream::transport;
using transport_test::LiveClip;
using transport_test::LoadLiveClip;

TEST(LiveMessage, UnitBytesByHand) {
  codec::BbaAccessUnit u{0x0A0B0C0D, true, {0x80, 0x01}};
  const auto m = SerializeUnitMessage(0x01020304, 0x1122334455667788ull, u);
  const std::vector<uint8_t> expected = {0x10, 0x01, 0x02, 0x03, 0x04, 0x11, 0x22, 0x33, 0x44, 0x55,
                                         0x66, 0x77, 0x88, 0x0A, 0x0B, 0x0C, 0x0D, 0x80, 0x01};
  EXPECT_EQ(m, expected);
  LiveMessage p;
  ASSERT_TRUE(ParseLiveMessage(m.data(), m.size(), &p).ok());
  EXPECT_EQ(p.type, LiveMessageType::kUnit);
  EXPECT_EQ(p.seq, 0x01020304u);
  EXPECT_EQ(p.capture_us, 0x1122334455667788ull);
  EXPECT_EQ(p.frame_number, 0x0A0B0C0Du);
  EXPECT_TRUE(p.intra);
  ASSERT_EQ(p.payload_size, 2u);
  EXPECT_EQ(p.payload[1], 0x01);
  // a predicted unit: the payload's first bit is 0
  const auto q = SerializeUnitMessage(7, 0, {9, false, {0x40}});
  ASSERT_TRUE(ParseLiveMessage(q.data(), q.size(), &p).ok());
  EXPECT_FALSE(p.intra);
  EXPECT_EQ(p.seq, 7u);
}

TEST(LiveMessage, EndBytesByHand) {
  const auto m = SerializeEndMessage(600, 1);
  const std::vector<uint8_t> expected = {0x12, 0x00, 0x00, 0x02, 0x58, 0, 0, 0, 0, 0, 0, 0, 0x01};
  EXPECT_EQ(m, expected);
}

TEST(LiveMessage, Refusals) {
  LiveMessage p;
  const std::vector<uint8_t> short_head = {0x10, 0, 0};
  auto st = ParseLiveMessage(short_head.data(), short_head.size(), &p);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("head needs 13"), std::string::npos) << st.error().message;
  std::vector<uint8_t> m = SerializeUnitMessage(1, 2, {3, true, {0x80}});
  m[0] = 0x20;  // version 2
  st = ParseLiveMessage(m.data(), m.size(), &p);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(st.error().message.find("version 2"), std::string::npos);
  m[0] = 0x13;  // type 3
  EXPECT_FALSE(ParseLiveMessage(m.data(), m.size(), &p).ok());
  m = SerializeUnitMessage(1, 2, {3, true, {0x80}});
  m.pop_back();  // no payload
  EXPECT_EQ(ParseLiveMessage(m.data(), m.size(), &p).error().code, ErrorCode::kTruncated);
  m = SerializeEndMessage(1, 2);
  m.push_back(0);
  EXPECT_EQ(ParseLiveMessage(m.data(), m.size(), &p).error().code, ErrorCode::kCorrupt);
}

TEST(LiveMessage, JoinIsABbaStreamPrefix) {
  const LiveClip clip = LoadLiveClip();
  codec::BbaEncoderOptions low;
  low.latency = codec::BbaLatency::kLow;  // every unit out with its frame
  codec::BbaEncoder enc(low);
  ASSERT_TRUE(enc.Start(clip.header).ok());
  std::vector<codec::BbaAccessUnit> units;
  for (size_t f = 0; f < 3; ++f) ASSERT_TRUE(enc.PushFrame(clip.frames[f], &units).ok());
  ASSERT_EQ(units.size(), 3u);
  JoinMessageBuilder join;
  EXPECT_FALSE(join.Start(4, 99, enc.header(), clip.model, units[1]).ok());  // predicted
  ASSERT_TRUE(join.Start(4, 99, enc.header(), clip.model, units[0]).ok());
  ASSERT_TRUE(join.Append(units[1]).ok());
  ASSERT_TRUE(join.Append(units[2]).ok());
  EXPECT_EQ(join.units(), 3u);
  LiveMessage p;
  ASSERT_TRUE(ParseLiveMessage(join.bytes().data(), join.bytes().size(), &p).ok());
  EXPECT_EQ(p.type, LiveMessageType::kJoin);
  EXPECT_EQ(p.seq, 4u);
  EXPECT_EQ(p.capture_us, 99u);
  // the payload is a .bba file cut short: the same bytes BbaMuxer writes for these records
  codec::BbaMuxer mux({.write_index = false, .repeat_model = false});
  std::vector<uint8_t> expected;
  ASSERT_TRUE(mux.Start(enc.header(), clip.model, &expected).ok());
  for (const auto& u : units) ASSERT_TRUE(mux.WriteUnit(u, &expected).ok());
  EXPECT_EQ(std::vector<uint8_t>(p.payload, p.payload + p.payload_size), expected);
  // and the demuxer reads it: header, model, three units
  codec::BbaDemuxer d;
  d.Push(p.payload, p.payload_size);
  codec::BbaDemuxEvent ev;
  std::vector<codec::BbaDemuxEventType> types;
  while (d.Next(&ev) == codec::BbaDemuxStatus::kEvent) types.push_back(ev.type);
  const std::vector<codec::BbaDemuxEventType> want = {codec::BbaDemuxEventType::kHeader, codec::BbaDemuxEventType::kModel,
                                                     codec::BbaDemuxEventType::kUnit, codec::BbaDemuxEventType::kUnit,
                                                     codec::BbaDemuxEventType::kUnit};
  EXPECT_EQ(types, want);
}

TEST(MqttUrl, Parse) {
  auto u = ParseMqttUrl("mqtt://127.0.0.1:1884/avatar/walk");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->host, "127.0.0.1");
  EXPECT_EQ(u->port, 1884);
  EXPECT_EQ(u->topic, "avatar/walk");
  EXPECT_EQ(ParseMqttUrl("mqtt://localhost/x")->port, 1883);
  for (const char* bad : {"http://h/x", "mqtt://h:0/x", "mqtt://h:99999/x", "mqtt://h:12a/x", "mqtt://h", "mqtt://h/", "mqtt://:1/x", "mqtt://h/a/#"}) {
    auto r = ParseMqttUrl(bad);
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_NE(r.error().message.find("mqtt://HOST[:PORT]/TOPIC"), std::string::npos);
    }
  }
}

TEST(MqttPacket, PublishBytesByHand) {
  // fixed header 1 + remaining length 1 + topic length 2 + "t" + 10 payload bytes
  EXPECT_EQ(MqttPublishPacketBytes(1, 10, 0), 1u + 1u + 2u + 1u + 10u);
  // QoS 1 adds the packet identifier; 127 remaining bytes still take one length byte, 128 two
  EXPECT_EQ(MqttPublishPacketBytes(1, 10, 1), 17u);
  EXPECT_EQ(MqttPublishPacketBytes(1, 124, 0), 1u + 1u + 127u);
  EXPECT_EQ(MqttPublishPacketBytes(1, 125, 0), 1u + 2u + 128u);
}
