// A mosquitto broker of the test's own: a configuration file in a temporary folder (a TCP and
// a WebSocket listener on free 127.0.0.1 ports, no persistence, anonymous clients), started
// as a child process, ready when its TCP port accepts connections, stopped (SIGTERM, then
// SIGKILL) when the object goes — also when the test fails or the test process dies.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include "test_process.hpp"

namespace transport_test {

// ctest SKIP_RETURN_CODE of the broker tests.
inline constexpr int kSkipReturnCode = 77;

// The mosquitto program (Debian installs it in /usr/sbin; $BONESTREAM_MOSQUITTO overrides), or
// "" when absent.
inline std::string FindMosquitto() {
  if (const char* env = std::getenv("BONESTREAM_MOSQUITTO")) return access(env, X_OK) == 0 ? env : "";
  for (const char* p : {"/usr/sbin/mosquitto", "/usr/bin/mosquitto", "/usr/local/sbin/mosquitto"})
    if (access(p, X_OK) == 0) return p;
  return "";
}

// A free TCP port on 127.0.0.1 (bound to port 0, read back, closed).
inline int FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = -1;
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  close(fd);
  return port;
}

inline bool PortAccepts(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

class MosquittoBroker {
 public:
  // false (with *why) when the broker does not start within 10 s.
  bool Start(std::string* why) {
    const std::string program = FindMosquitto();
    if (program.empty()) {
      *why = "mosquitto is not installed";
      return false;
    }
    dir_ = std::filesystem::temp_directory_path() / ("bonestream_mosquitto_" + std::to_string(getpid()) + "_" + std::to_string(++count_));
    std::filesystem::create_directories(dir_);
    // mosquitto started as root runs as user mosquitto: it must be able to write its log here
    std::filesystem::permissions(dir_, std::filesystem::perms::all);
    port_ = FreeLoopbackPort();
    ws_port_ = FreeLoopbackPort();
    while (ws_port_ == port_) ws_port_ = FreeLoopbackPort();
    const std::string conf = (dir_ / "mosquitto.conf").string();
    {
      std::ofstream c(conf);
      c << "# bonestream transport test broker (loopback only)\n"
        << "persistence false\n"
        << "allow_anonymous true\n"
        << "log_dest file " << (dir_ / "mosquitto.log").string() << "\n"
        << "max_queued_messages 0\n"
        << "listener " << port_ << " 127.0.0.1\n"
        << "listener " << ws_port_ << " 127.0.0.1\n"
        << "protocol websockets\n";
    }
    if (!process_.Start({program, "-c", conf})) {
      *why = "cannot fork";
      return false;
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      if (!process_.running()) {
        *why = "mosquitto exited at start (log: " + Log() + ")";
        return false;
      }
      if (PortAccepts(port_) && PortAccepts(ws_port_)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    *why = "mosquitto did not listen on 127.0.0.1:" + std::to_string(port_) + " within 10 s";
    return false;
  }
  ~MosquittoBroker() {
    process_.Kill();
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  int port() const { return port_; }
  int ws_port() const { return ws_port_; }
  std::string Url(const std::string& topic) const { return "mqtt://127.0.0.1:" + std::to_string(port_) + "/" + topic; }
  std::string Log() const {
    std::ifstream in(dir_ / "mosquitto.log");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

 private:
  static inline int count_ = 0;
  std::filesystem::path dir_;
  int port_ = 0, ws_port_ = 0;
  ChildProcess process_;
};

// The main() of a broker test: exit 77 with a message when mosquitto is not installed, 1 when
// it does not start; otherwise `run` with the broker (stopped when it returns).
inline int RunWithBroker(const char* program, const std::function<int(MosquittoBroker&)>& run) {
  if (FindMosquitto().empty()) {
    std::printf("SKIP: mosquitto is not installed (Debian package mosquitto, scripts/install-deps.sh): %s needs a broker\n", program);
    return kSkipReturnCode;
  }
  MosquittoBroker broker;
  std::string why;
  if (!broker.Start(&why)) {
    std::fprintf(stderr, "%s: cannot start the test broker: %s\n", program, why.c_str());
    return 1;
  }
  return run(broker);
}

}  // namespace transport_test
