// A lossy relay for the loss tests: subscribes to a stream's topics on a broker and publishes
// every message again under another topic, dropping a fixed fraction of the unit messages
// (std::mt19937 with a fixed seed, so a run is repeatable); join and end messages always pass.
// It runs in a thread of its own until Stop().
#pragma once

#include <atomic>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include "bonestream/transport/live_message.hpp"
#include "bonestream/transport/mqtt_client.hpp"
#include "bonestream/transport/mqtt_url.hpp"

namespace transport_test {

class LossyRelay {
 public:
  // false when it cannot connect or subscribe.
  bool Start(int port, const std::string& from, const std::string& to, double drop_fraction, uint32_t seed) {
    using bonestream::transport::JoinTopic;
    auto in = bonestream::transport::MqttClient::Connect("127.0.0.1", port, "relay-in-" + to);
    auto out = bonestream::transport::MqttClient::Connect("127.0.0.1", port, "relay-out-" + to);
    if (!in.ok() || !out.ok()) return false;
    in_ = std::move(*in);
    out_ = std::move(*out);
    if (!in_->Subscribe({from, JoinTopic(from)}).ok()) return false;
    thread_ = std::thread([this, from, to, drop_fraction, seed] {
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      bonestream::transport::MqttMessage m;
      while (!stop_) {
        if (!in_->WaitMessage(&m, 50)) continue;
        const bool join = m.topic != from;
        bonestream::transport::LiveMessage lm;
        const bool unit = !join && bonestream::transport::ParseLiveMessage(m.payload.data(), m.payload.size(), &lm).ok() &&
                          lm.type == bonestream::transport::LiveMessageType::kUnit;
        if (unit && u(rng) < drop_fraction) {
          ++dropped_;
          continue;
        }
        (void)out_->Publish(join ? JoinTopic(to) : to, m.payload, join);
        ++relayed_;
      }
    });
    return true;
  }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (out_) out_->Disconnect();
    if (in_) in_->Disconnect();
  }
  ~LossyRelay() { Stop(); }
  uint64_t dropped() const { return dropped_; }
  uint64_t relayed() const { return relayed_; }

 private:
  std::unique_ptr<bonestream::transport::MqttClient> in_, out_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> dropped_{0}, relayed_{0};
};

}  // namespace transport_test
