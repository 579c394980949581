#include "bonestream/transport/mqtt_live.hpp"

namespace bonestream::transport {

Status MqttLiveSink::Send(LiveMessageType type, const std::vector<uint8_t>& message) {
  if (type == LiveMessageType::kJoin) return client_->Publish(JoinTopic(topic_), message, true);
  BS_RETURN_IF_ERROR(client_->Publish(topic_, message, false));
  if (type == LiveMessageType::kEnd) return client_->Publish(JoinTopic(topic_), {}, true);  // clears the retained join
  return Status::Ok();
}

Result<std::unique_ptr<MqttLiveReceiver>> MqttLiveReceiver::Open(const MqttUrl& url, const std::string& client_id,
                                                                 LiveReceiverOptions options, int timeout_ms) {
  BS_ASSIGN_OR_RETURN(auto client, MqttClient::Connect(url.host, url.port, client_id, timeout_ms));
  std::unique_ptr<MqttLiveReceiver> r(new MqttLiveReceiver(std::move(client), url.topic, options));
  BS_RETURN_IF_ERROR(r->client_->Subscribe({url.topic, JoinTopic(url.topic)}, 0, timeout_ms));
  return r;
}

Result<bool> MqttLiveReceiver::Poll(int timeout_ms) {
  MqttMessage m;
  if (!client_->WaitMessage(&m, timeout_ms)) return false;
  if (m.payload.empty()) return true;  // a cleared retained join message
  const bool from_join_topic = m.topic != topic_;
  if (from_join_topic && receiver_.joined()) return true;
  const Status st = receiver_.OnMessage(m.payload);
  if (!st.ok()) return MakeError(st.error().code, m.topic + ": " + st.error().message);
  if (receiver_.joined() && !left_join_topic_) {
    left_join_topic_ = true;
    BS_RETURN_IF_ERROR(client_->Unsubscribe(JoinTopic(topic_)));
  }
  return true;
}

}  // namespace bonestream::transport
