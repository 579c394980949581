// mqtt://HOST[:PORT]/TOPIC addresses (port 1883 when absent; the topic may hold '/' but no
// MQTT wildcard, '+' or '#').
#pragma once

#include <string>

#include "bonestream/codec/status.hpp"

namespace bonestream::transport {

struct MqttUrl {
  std::string host;
  int port = 1883;
  std::string topic;
  std::string ToString() const;
};

Result<MqttUrl> ParseMqttUrl(const std::string& url);

// The topic of a stream's join messages (retained): TOPIC/join.
inline std::string JoinTopic(const std::string& topic) { return topic + "/join"; }

}  // namespace bonestream::transport
