// A live BBA stream on an MQTT broker (conformance/SPEC.md §11.2): unit and end messages on
// TOPIC (QoS 0, not retained), join messages on TOPIC/join, retained, so that the broker hands
// the newest one to every new subscriber at once. At the end the retained join message is
// cleared (a zero-length retained message), so nobody joins a finished stream.
#pragma once

#include <memory>
#include <string>

#include "bonestream/codec/status.hpp"
#include "bonestream/transport/live_publisher.hpp"
#include "bonestream/transport/live_receiver.hpp"
#include "bonestream/transport/mqtt_client.hpp"
#include "bonestream/transport/mqtt_url.hpp"

namespace bonestream::transport {

class MqttLiveSink : public LiveMessageSink {
 public:
  MqttLiveSink(MqttClient* client, std::string topic) : client_(client), topic_(std::move(topic)) {}
  Status Send(LiveMessageType type, const std::vector<uint8_t>& message) override;

 private:
  MqttClient* client_;
  std::string topic_;
};

// A receiver on a broker: subscribes to TOPIC and TOPIC/join, passes every message to a
// LiveReceiver, and leaves TOPIC/join once joined (later join messages would only repeat
// intra units it already gets on TOPIC).
class MqttLiveReceiver {
 public:
  static Result<std::unique_ptr<MqttLiveReceiver>> Open(const MqttUrl& url, const std::string& client_id,
                                                        LiveReceiverOptions options = {}, int timeout_ms = 5000);
  // Waits up to timeout_ms for one message and hands it over. Returns false on a timeout;
  // an error for a malformed message (which is then ignored by the receiver).
  Result<bool> Poll(int timeout_ms);
  LiveReceiver& receiver() { return receiver_; }
  MqttClient& client() { return *client_; }

 private:
  MqttLiveReceiver(std::unique_ptr<MqttClient> client, std::string topic, LiveReceiverOptions options)
      : client_(std::move(client)), topic_(std::move(topic)), receiver_(options) {}
  std::unique_ptr<MqttClient> client_;
  std::string topic_;
  LiveReceiver receiver_;
  bool left_join_topic_ = false;
};

}  // namespace bonestream::transport
