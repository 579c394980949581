// A small MQTT client on Debian's libmosquitto (MQTT 3.1.1): connect, publish, subscribe and
// take the messages that arrive from a queue. libmosquitto runs its network loop in a thread
// of its own (mosquitto_loop_start); Publish may be called from any thread. Errors are
// returned; nothing is printed.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"

struct mosquitto;
struct mosquitto_message;

namespace bonestream::transport {

struct MqttMessage {
  std::string topic;
  std::vector<uint8_t> payload;
  bool retained = false;  // delivered from the broker's retained store (a late join)
};

// Bytes of the MQTT PUBLISH packet that carries `payload_size` bytes on `topic` (fixed
// header, remaining length, topic, packet identifier when qos > 0): what the broker
// connection carries per message, TCP/IP headers not counted.
uint64_t MqttPublishPacketBytes(size_t topic_size, size_t payload_size, int qos);

class MqttClient {
 public:
  ~MqttClient();
  MqttClient(const MqttClient&) = delete;
  MqttClient& operator=(const MqttClient&) = delete;

  // Connects (clean session) and waits up to timeout_ms for the broker's CONNACK.
  static Result<std::unique_ptr<MqttClient>> Connect(const std::string& host, int port, const std::string& client_id,
                                                     int timeout_ms = 5000);

  Status Publish(const std::string& topic, const std::vector<uint8_t>& payload, bool retain, int qos = 0);
  // Subscribes and waits up to timeout_ms for the SUBACK.
  Status Subscribe(const std::vector<std::string>& topics, int qos = 0, int timeout_ms = 5000);
  Status Unsubscribe(const std::string& topic);
  // The next message that arrived; false when none came within timeout_ms.
  bool WaitMessage(MqttMessage* out, int timeout_ms);
  // Sends what is queued, then DISCONNECT, and stops the network thread.
  void Disconnect();
  bool connected() const;

  uint64_t received_messages() const;
  uint64_t received_wire_bytes() const;  // MqttPublishPacketBytes of every message received
  uint64_t sent_wire_bytes() const;      // ... of every message published

 private:
  MqttClient() = default;
  static void OnConnect(mosquitto*, void* self, int rc);
  static void OnDisconnect(mosquitto*, void* self, int rc);
  static void OnSubscribe(mosquitto*, void* self, int mid, int count, const int* granted);
  static void OnMessage(mosquitto*, void* self, const mosquitto_message* message);

  mosquitto* mosq_ = nullptr;
  bool loop_running_ = false;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  int connack_ = -1;  // -1: none yet
  bool connected_ = false;
  std::vector<int> subacks_;
  std::deque<MqttMessage> inbox_;
  uint64_t received_messages_ = 0;
  uint64_t received_wire_bytes_ = 0;
  uint64_t sent_wire_bytes_ = 0;
};

}  // namespace bonestream::transport
