// LivePublisher -> messages -> LiveReceiver without a broker: joining at the start, late, with
// units that arrive before the join message, and with lost messages (SPEC.md §11.3).
#include <gtest/gtest.h>

#include <random>

#include "bonestream/transport/live_publisher.hpp"
#include "bonestream/transport/live_receiver.hpp"
#include "live_clip.hpp"
#include "live_reference.hpp"

using namespace bonestream;
using namespace bonestream::transport;
using namespace transport_test;

namespace {

struct Published {
  MemorySink sink;
  std::vector<codec::BbaAccessUnit> units;
  Reference ref;
  codec::BbaHeader header;  // as the encoder filled it in
  codec::BbaModelChunk model;
};

Published Publish(codec::BbaLatency latency) {
  Published p;
  const LiveClip clip = LoadLiveClip();
  codec::BbaEncoderOptions options;
  options.latency = latency;
  LivePublisher pub(options);
  pub.set_unit_observer([&](const codec::BbaAccessUnit& u, uint32_t seq) {
    EXPECT_EQ(seq, p.units.size());
    p.units.push_back(u);
  });
  EXPECT_TRUE(pub.Start(clip.header, clip.model, &p.sink).ok());
  uint64_t t = 1000;
  for (const auto& f : clip.frames) EXPECT_TRUE(pub.PushFrame(f, t++).ok());
  EXPECT_TRUE(pub.Finish(t).ok());
  p.ref = MakeReference(pub.header(), p.units);
  p.header = pub.header();
  p.model = clip.model;
  return p;
}

// Feeds the messages in order, from message `first` on, skipping those `drop` says.
template <typename Drop>
std::vector<FrameDigest> Receive(const std::vector<MemorySink::Sent>& messages, size_t first, Drop drop, LiveReceiver* rx) {
  std::vector<FrameDigest> frames;
  codec::BbaDecodedFrame f;
  LiveFrameInfo info;
  for (size_t i = first; i < messages.size(); ++i) {
    if (drop(i)) continue;
    EXPECT_TRUE(rx->OnMessage(messages[i].bytes).ok());
    while (rx->ReceiveFrame(&f, &info)) frames.push_back(DigestOf(f));
  }
  return frames;
}

}  // namespace

TEST(LiveReceiver, FromTheStartEqualsTheReconstruction) {
  for (auto latency : {codec::BbaLatency::kLow, codec::BbaLatency::kNormal}) {
    Published p = Publish(latency);
    ASSERT_EQ(p.sink.sent.front().type, LiveMessageType::kJoin);
    ASSERT_EQ(p.sink.sent.back().type, LiveMessageType::kEnd);
    LiveReceiver rx;
    const auto frames = Receive(p.sink.sent, 0, [](size_t) { return false; }, &rx);
    const auto r = CheckFrames("from start", frames, p.ref);
    EXPECT_EQ(r.first, 0u);
    EXPECT_EQ(r.exact, 600u);
    EXPECT_EQ(r.concealed, 0u);
    EXPECT_TRUE(rx.ended());
    EXPECT_EQ(rx.stats().units_lost, 0u);
    EXPECT_EQ(rx.stats().units, p.units.size());
  }
}

TEST(LiveReceiver, LateJoinerStartsAtTheJoinMessage) {
  Published p = Publish(codec::BbaLatency::kLow);
  // the first join message of the intra unit of frame 240 (one unit per frame: seq 240)
  size_t at = 0;
  for (size_t i = 0; i < p.sink.sent.size() && at == 0; ++i) {
    LiveMessage m;
    ASSERT_TRUE(ParseLiveMessage(p.sink.sent[i].bytes.data(), p.sink.sent[i].bytes.size(), &m).ok());
    if (m.type == LiveMessageType::kJoin && m.seq == 240) at = i;
  }
  ASSERT_GT(at, 0u);
  LiveReceiver rx;
  // late: some unit messages of before the join point come first (the broker's retained
  // message may come after live ones): they are kept, and those before the join dropped
  const auto frames = Receive(p.sink.sent, at - 5, [&](size_t i) { return p.sink.sent[i].type == LiveMessageType::kJoin && i != at; }, &rx);
  const auto r = CheckFrames("late", frames, p.ref);
  EXPECT_EQ(r.first, 240u);
  EXPECT_EQ(r.last, 599u);
  EXPECT_EQ(r.concealed, 0u);
  EXPECT_EQ(rx.stats().join_frame, 240u);
  EXPECT_EQ(rx.stats().units_lost, 0u);
}

TEST(LiveReceiver, JoinMessagesGoOutAtIntraUnitsOnly) {
  Published p = Publish(codec::BbaLatency::kLow);
  size_t joins = 0;
  for (size_t i = 0; i + 1 < p.sink.sent.size(); ++i) {
    if (p.sink.sent[i].type != LiveMessageType::kJoin) continue;
    ++joins;
    LiveMessage j, next;
    ASSERT_TRUE(ParseLiveMessage(p.sink.sent[i].bytes.data(), p.sink.sent[i].bytes.size(), &j).ok());
    ASSERT_TRUE(ParseLiveMessage(p.sink.sent[i + 1].bytes.data(), p.sink.sent[i + 1].bytes.size(), &next).ok());
    // right before the unit message of the same intra unit
    EXPECT_EQ(next.type, LiveMessageType::kUnit);
    EXPECT_TRUE(next.intra);
    EXPECT_EQ(next.seq, j.seq);
  }
  EXPECT_EQ(joins, 5u);  // intra frames 0, 120, 240, 360, 480
}

TEST(LiveReceiver, LateJoinerHoldsTheJoinFrameUntilTheNextIntraUnit) {
  Published p = Publish(codec::BbaLatency::kLow);
  // subscribed at frame 300: the retained join message is the one of intra frame 240, the
  // first live unit the one of frame 300
  size_t join = 0, live = 0;
  for (size_t i = 0; i < p.sink.sent.size(); ++i) {
    LiveMessage m;
    ASSERT_TRUE(ParseLiveMessage(p.sink.sent[i].bytes.data(), p.sink.sent[i].bytes.size(), &m).ok());
    if (m.type == LiveMessageType::kJoin && m.seq == 240) join = i;
    if (m.type == LiveMessageType::kUnit && m.frame_number == 300) live = i;
  }
  ASSERT_GT(join, 0u);
  ASSERT_GT(live, join);
  for (bool join_first : {true, false}) {  // the broker may hand the retained message after live ones
    std::vector<MemorySink::Sent> order;
    if (join_first) order.push_back(p.sink.sent[join]);
    for (size_t i = live; i < live + 3; ++i) order.push_back(p.sink.sent[i]);
    if (!join_first) order.push_back(p.sink.sent[join]);
    for (size_t i = live + 3; i < p.sink.sent.size(); ++i)
      if (p.sink.sent[i].type != LiveMessageType::kJoin) order.push_back(p.sink.sent[i]);
    LiveReceiver rx;
    std::vector<FrameDigest> frames;
    size_t gap_frames = 0;
    codec::BbaDecodedFrame f;
    LiveFrameInfo info;
    for (const auto& m : order) {
      ASSERT_TRUE(rx.OnMessage(m.bytes).ok());
      while (rx.ReceiveFrame(&f, &info)) {
        frames.push_back(DigestOf(f));
        EXPECT_EQ(info.join_gap, f.frame_number > 240 && f.frame_number < 360) << f.frame_number;
        gap_frames += info.join_gap;
      }
    }
    const auto r = CheckFrames("late", frames, p.ref);
    EXPECT_EQ(r.first, 240u);
    EXPECT_EQ(r.last, 599u);
    EXPECT_EQ(r.concealed, 119u);  // 241..359: the join frame held
    EXPECT_EQ(gap_frames, 119u);
    EXPECT_EQ(r.exact, 1u + 240u);  // 240, then 360..599
    EXPECT_EQ(rx.stats().join_gap_units, 59u);  // 241..299 were published before it subscribed
    EXPECT_EQ(rx.stats().units_lost, 0u);
  }
}

TEST(LiveReceiver, JoinMessagesMayHoldTheUnitsSinceTheirIntraUnit) {
  // SPEC.md §11.1 allows a join message with units after its intra unit (another publisher, or
  // a relay that keeps a GOP): intra frame 120 and units 121..130, after ten live units
  Published p = Publish(codec::BbaLatency::kLow);
  JoinMessageBuilder jb;
  ASSERT_TRUE(jb.Start(120, 0, p.header, p.model, p.units[120]).ok());
  for (size_t k = 121; k <= 130; ++k) ASSERT_TRUE(jb.Append(p.units[k]).ok());
  std::vector<std::vector<uint8_t>> order;
  std::vector<std::vector<uint8_t>> units;  // the unit messages by seq
  for (const auto& m : p.sink.sent)
    if (m.type == LiveMessageType::kUnit) units.push_back(m.bytes);
  for (size_t k = 131; k < 141; ++k) order.push_back(units[k]);
  order.push_back(jb.bytes());
  for (size_t k = 141; k < units.size(); ++k) order.push_back(units[k]);
  order.push_back(p.sink.sent.back().bytes);  // end
  LiveReceiver rx;
  std::vector<FrameDigest> frames;
  codec::BbaDecodedFrame f;
  LiveFrameInfo info;
  for (const auto& m : order) {
    ASSERT_TRUE(rx.OnMessage(m).ok());
    while (rx.ReceiveFrame(&f, &info)) frames.push_back(DigestOf(f));
  }
  const auto r = CheckFrames("replayed", frames, p.ref);
  EXPECT_EQ(r.first, 120u);
  EXPECT_EQ(r.last, 599u);
  EXPECT_EQ(r.exact, 480u);
  EXPECT_EQ(r.concealed, 0u);
  EXPECT_EQ(rx.stats().units_lost, 0u);
  EXPECT_EQ(rx.stats().join_gap_units, 0u);
}

TEST(LiveReceiver, LostUnitsAreConcealedToTheNextIntraUnit) {
  Published p = Publish(codec::BbaLatency::kLow);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<bool> drop(p.sink.sent.size(), false);
  size_t dropped = 0;
  for (size_t i = 1; i < p.sink.sent.size(); ++i)
    if (p.sink.sent[i].type == LiveMessageType::kUnit && u(rng) < 0.05) drop[i] = true, ++dropped;
  ASSERT_GT(dropped, 10u);
  LiveReceiver rx;
  const auto frames = Receive(p.sink.sent, 0, [&](size_t i) { return drop[i]; }, &rx);
  const auto r = CheckFrames("lossy", frames, p.ref);
  EXPECT_GT(r.concealed, 0u);
  EXPECT_GT(r.exact, 0u);
  EXPECT_EQ(rx.stats().units_lost, dropped);
  EXPECT_EQ(r.concealed, rx.concealed_frames());
}

TEST(LiveReceiver, LostLastUnitsConcealNothing) {
  Published p = Publish(codec::BbaLatency::kLow);
  const size_t n = p.sink.sent.size();  // ..., unit 598, unit 599, end
  LiveReceiver rx;
  const auto frames = Receive(p.sink.sent, 0, [&](size_t i) { return i == n - 2 || i == n - 3; }, &rx);
  const auto r = CheckFrames("tail lost", frames, p.ref);
  EXPECT_EQ(r.last, 597u);
  EXPECT_EQ(r.concealed, 0u);
  EXPECT_EQ(rx.stats().units_lost, 2u);
  EXPECT_TRUE(rx.ended());
}

TEST(LiveReceiver, MalformedMessagesChangeNothing) {
  Published p = Publish(codec::BbaLatency::kLow);
  LiveReceiver rx;
  const std::vector<uint8_t> junk = {0x10, 1, 2};
  EXPECT_FALSE(rx.OnMessage(junk).ok());
  auto bad_join = p.sink.sent[0].bytes;
  bad_join[bad_join.size() - 1] ^= 0xFF;  // the intra unit's CRC
  EXPECT_FALSE(rx.OnMessage(bad_join).ok());
  EXPECT_FALSE(rx.joined());
  const auto frames = Receive(p.sink.sent, 0, [](size_t) { return false; }, &rx);
  EXPECT_EQ(CheckFrames("after junk", frames, p.ref).exact, 600u);
}
