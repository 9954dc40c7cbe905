#pragma once
// A loopback TCP forwarder for scenario tests: the monitor talks to the control through it, and
// the test pulls the cable (cut(): every connection is reset and new ones are closed at once)
// and plugs it back in (restore()). The bytes are forwarded unchanged.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace drivecal::scenario {

class TcpProxy {
 public:
  // Listens on 127.0.0.1 at a free port and forwards every connection to target_host:port.
  TcpProxy(std::string target_host, std::uint16_t target_port);
  ~TcpProxy();
  TcpProxy(const TcpProxy&) = delete;
  TcpProxy& operator=(const TcpProxy&) = delete;

  std::uint16_t port() const noexcept { return port_; }
  // Resets every open connection; until restore(), new connections are closed when accepted.
  void cut();
  void restore();
  // Connections accepted and forwarded so far.
  int connections() const noexcept { return connections_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint16_t port_ = 0;
  std::atomic<int> connections_{0};
};

}  // namespace drivecal::scenario
