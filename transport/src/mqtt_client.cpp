#include "bonestream/transport/mqtt_client.hpp"

#include <mosquitto.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>

namespace bonestream::transport {
namespace {

std::once_flag g_lib_once;

Error MosqError(const std::string& what, int rc) {
  return MakeError(rc == MOSQ_ERR_ERRNO || rc == MOSQ_ERR_NO_CONN || rc == MOSQ_ERR_CONN_LOST ? ErrorCode::kIo : ErrorCode::kInvalidArgument,
                   what + ": " + mosquitto_strerror(rc));
}

}  // namespace

uint64_t MqttPublishPacketBytes(size_t topic_size, size_t payload_size, int qos) {
  const uint64_t remaining = 2 + topic_size + (qos > 0 ? 2 : 0) + payload_size;
  uint64_t length_bytes = 1;
  for (uint64_t r = remaining; r >= 128; r /= 128) ++length_bytes;
  return 1 + length_bytes + remaining;
}

MqttClient::~MqttClient() {
  Disconnect();
  if (mosq_) mosquitto_destroy(mosq_);
}

Result<std::unique_ptr<MqttClient>> MqttClient::Connect(const std::string& host, int port, const std::string& client_id, int timeout_ms) {
  std::call_once(g_lib_once, [] {
    mosquitto_lib_init();
    std::atexit([] { mosquitto_lib_cleanup(); });  // the library's global state (sanitizer leak checks)
  });
  std::unique_ptr<MqttClient> c(new MqttClient());
  c->mosq_ = mosquitto_new(client_id.empty() ? nullptr : client_id.c_str(), true, c.get());
  if (!c->mosq_) return MakeError(ErrorCode::kIo, "mosquitto_new failed (out of memory or a bad client id)");
  mosquitto_connect_callback_set(c->mosq_, &MqttClient::OnConnect);
  mosquitto_disconnect_callback_set(c->mosq_, &MqttClient::OnDisconnect);
  mosquitto_subscribe_callback_set(c->mosq_, &MqttClient::OnSubscribe);
  mosquitto_message_callback_set(c->mosq_, &MqttClient::OnMessage);
  const std::string where = "mqtt://" + host + ":" + std::to_string(port);
  int rc = mosquitto_connect(c->mosq_, host.c_str(), port, 30);
  if (rc != MOSQ_ERR_SUCCESS) return MosqError(where + ": cannot connect", rc);
  rc = mosquitto_loop_start(c->mosq_);
  if (rc != MOSQ_ERR_SUCCESS) return MosqError(where + ": cannot start the network thread", rc);
  c->loop_running_ = true;
  std::unique_lock<std::mutex> lock(c->mutex_);
  if (!c->cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return c->connack_ >= 0; }))
    return MakeError(ErrorCode::kIo, where + ": no CONNACK from the broker within " + std::to_string(timeout_ms) + " ms");
  if (c->connack_ != 0) return MakeError(ErrorCode::kIo, where + ": the broker refused the connection: " + mosquitto_connack_string(c->connack_));
  lock.unlock();
  return c;
}

void MqttClient::OnConnect(mosquitto*, void* self, int rc) {
  auto* c = static_cast<MqttClient*>(self);
  std::lock_guard<std::mutex> lock(c->mutex_);
  c->connack_ = rc;
  c->connected_ = rc == 0;
  c->cv_.notify_all();
}

void MqttClient::OnDisconnect(mosquitto*, void* self, int) {
  auto* c = static_cast<MqttClient*>(self);
  std::lock_guard<std::mutex> lock(c->mutex_);
  c->connected_ = false;
  c->cv_.notify_all();
}

void MqttClient::OnSubscribe(mosquitto*, void* self, int mid, int, const int*) {
  auto* c = static_cast<MqttClient*>(self);
  std::lock_guard<std::mutex> lock(c->mutex_);
  c->subacks_.push_back(mid);
  c->cv_.notify_all();
}

void MqttClient::OnMessage(mosquitto*, void* self, const mosquitto_message* m) {
  auto* c = static_cast<MqttClient*>(self);
  MqttMessage msg;
  msg.topic = m->topic ? m->topic : "";
  const auto* p = static_cast<const uint8_t*>(m->payload);
  msg.payload.assign(p, p + m->payloadlen);
  msg.retained = m->retain;
  std::lock_guard<std::mutex> lock(c->mutex_);
  ++c->received_messages_;
  c->received_wire_bytes_ += MqttPublishPacketBytes(msg.topic.size(), msg.payload.size(), m->qos);
  c->inbox_.push_back(std::move(msg));
  c->cv_.notify_all();
}

Status MqttClient::Publish(const std::string& topic, const std::vector<uint8_t>& payload, bool retain, int qos) {
  const int rc = mosquitto_publish(mosq_, nullptr, topic.c_str(), static_cast<int>(payload.size()),
                                   payload.empty() ? nullptr : payload.data(), qos, retain);
  if (rc != MOSQ_ERR_SUCCESS) return MosqError("publish on " + topic, rc);
  std::lock_guard<std::mutex> lock(mutex_);
  sent_wire_bytes_ += MqttPublishPacketBytes(topic.size(), payload.size(), qos);
  return Status::Ok();
}

Status MqttClient::Subscribe(const std::vector<std::string>& topics, int qos, int timeout_ms) {
  std::vector<char*> subs;
  for (const auto& t : topics) subs.push_back(const_cast<char*>(t.c_str()));
  int mid = 0;
  const int rc = mosquitto_subscribe_multiple(mosq_, &mid, static_cast<int>(subs.size()), subs.data(), qos, 0, nullptr);
  if (rc != MOSQ_ERR_SUCCESS) return MosqError("subscribe to " + topics.front(), rc);
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                    [&] { return std::find(subacks_.begin(), subacks_.end(), mid) != subacks_.end(); }))
    return MakeError(ErrorCode::kIo, "subscribe to " + topics.front() + ": no SUBACK within " + std::to_string(timeout_ms) + " ms");
  return Status::Ok();
}

Status MqttClient::Unsubscribe(const std::string& topic) {
  const int rc = mosquitto_unsubscribe(mosq_, nullptr, topic.c_str());
  if (rc != MOSQ_ERR_SUCCESS) return MosqError("unsubscribe from " + topic, rc);
  return Status::Ok();
}

bool MqttClient::WaitMessage(MqttMessage* out, int timeout_ms) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return !inbox_.empty(); })) return false;
  *out = std::move(inbox_.front());
  inbox_.pop_front();
  return true;
}

void MqttClient::Disconnect() {
  if (!mosq_ || !loop_running_) return;
  mosquitto_disconnect(mosq_);  // queued after every packet published before it
  mosquitto_loop_stop(mosq_, false);
  loop_running_ = false;
}

bool MqttClient::connected() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return connected_;
}
uint64_t MqttClient::received_messages() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_messages_;
}
uint64_t MqttClient::received_wire_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_wire_bytes_;
}
uint64_t MqttClient::sent_wire_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_wire_bytes_;
}

}  // namespace bonestream::transport
