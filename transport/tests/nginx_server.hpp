// An nginx of the test's own: a configuration in a temporary folder (one server on a free
// 127.0.0.1 port serving a temporary root; pid, logs and temp paths in the folder; daemon off,
// master_process off), started as a child process, ready when the port accepts connections,
// stopped when the object goes (also when the test fails or its process dies).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "mosquitto_broker.hpp"  // FreeLoopbackPort, PortAccepts, kSkipReturnCode
#include "test_process.hpp"

namespace transport_test {

inline std::string FindNginx() {
  for (const char* p : {"/usr/sbin/nginx", "/usr/bin/nginx", "/usr/local/sbin/nginx"})
    if (access(p, X_OK) == 0) return p;
  return "";
}

class NginxServer {
 public:
  bool Start(std::string* why) {
    const std::string program = FindNginx();
    if (program.empty()) {
      *why = "nginx is not installed";
      return false;
    }
    dir_ = std::filesystem::temp_directory_path() / ("bonestream_nginx_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_ / "root");
    port_ = FreeLoopbackPort();
    const std::string d = dir_.string();
    {
      std::ofstream c(dir_ / "nginx.conf");
      c << "daemon off;\nmaster_process off;\nworker_processes 1;\npid " << d << "/nginx.pid;\nerror_log " << d << "/error.log;\n"
        << "events { worker_connections 64; }\nhttp {\n  access_log " << d << "/access.log;\n"
        << "  client_body_temp_path " << d << "/body;\n  proxy_temp_path " << d << "/proxy;\n  fastcgi_temp_path " << d << "/fastcgi;\n"
        << "  uwsgi_temp_path " << d << "/uwsgi;\n  scgi_temp_path " << d << "/scgi;\n"
        << "  types { application/octet-stream bba; application/dash+xml mpd; application/mp4 mp4 m4s; }\n"
        << "  server {\n    listen 127.0.0.1:" << port_ << ";\n    root " << d << "/root;\n  }\n}\n";
    }
    if (!process_.Start({program, "-p", d, "-e", d + "/error.log", "-c", d + "/nginx.conf"})) {
      *why = "cannot fork";
      return false;
    }
    for (int i = 0; i < 500; ++i) {
      if (!process_.running()) {
        *why = "nginx exited at start";
        return false;
      }
      if (PortAccepts(port_)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    *why = "nginx did not listen within 10 s";
    return false;
  }
  ~NginxServer() {
    process_.Kill();
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  std::string Root() const { return (dir_ / "root").string(); }
  std::string Url(const std::string& path) const { return "http://127.0.0.1:" + std::to_string(port_) + "/" + path; }

 private:
  std::filesystem::path dir_;
  int port_ = 0;
  ChildProcess process_;
};

}  // namespace transport_test
