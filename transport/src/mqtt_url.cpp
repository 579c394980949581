#include "bonestream/transport/mqtt_url.hpp"

#include <charconv>

namespace bonestream::transport {

std::string MqttUrl::ToString() const { return "mqtt://" + host + ":" + std::to_string(port) + "/" + topic; }

Result<MqttUrl> ParseMqttUrl(const std::string& url) {
  const std::string scheme = "mqtt://";
  auto bad = [&](const std::string& why) {
    return MakeError(ErrorCode::kInvalidArgument, url + ": " + why + " (expected mqtt://HOST[:PORT]/TOPIC)");
  };
  if (url.rfind(scheme, 0) != 0) return bad("not an mqtt:// address");
  const std::string rest = url.substr(scheme.size());
  const size_t slash = rest.find('/');
  if (slash == std::string::npos || slash + 1 >= rest.size()) return bad("no topic");
  MqttUrl out;
  std::string authority = rest.substr(0, slash);
  out.topic = rest.substr(slash + 1);
  if (out.topic.find_first_of("+#") != std::string::npos) return bad("the topic holds an MQTT wildcard");
  const size_t colon = authority.rfind(':');
  if (colon != std::string::npos) {
    const std::string port = authority.substr(colon + 1);
    int p = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
    if (ec != std::errc() || end != port.data() + port.size() || p < 1 || p > 65535) return bad("port '" + port + "' is not 1..65535");
    out.port = p;
    authority.resize(colon);
  }
  if (authority.empty()) return bad("no host");
  out.host = authority;
  return out;
}

}  // namespace bonestream::transport
