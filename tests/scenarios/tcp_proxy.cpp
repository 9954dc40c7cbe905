#include "tcp_proxy.hpp"

#include <asio.hpp>
#include <list>

namespace drivecal::scenario {

namespace {
using asio::ip::tcp;

// One forwarded connection: two threads copying bytes until either side ends.
struct Link {
  tcp::socket client;
  tcp::socket server;
  std::thread up, down;
  explicit Link(asio::io_context& io) : client(io), server(io) {}
  void close() {
    asio::error_code ignored;
    client.shutdown(tcp::socket::shutdown_both, ignored);
    server.shutdown(tcp::socket::shutdown_both, ignored);
  }
};

void pump(tcp::socket& from, tcp::socket& to) {
  std::vector<char> buffer(16384);
  asio::error_code ec;
  for (;;) {
    const std::size_t n = from.read_some(asio::buffer(buffer), ec);
    if (ec || n == 0) break;
    asio::write(to, asio::buffer(buffer.data(), n), ec);
    if (ec) break;
  }
  asio::error_code ignored;
  from.shutdown(tcp::socket::shutdown_both, ignored);
  to.shutdown(tcp::socket::shutdown_both, ignored);
}
}  // namespace

struct TcpProxy::Impl {
  asio::io_context io;
  tcp::acceptor acceptor{io};
  tcp::endpoint target;
  std::thread accept_thread;
  std::mutex mutex;
  std::list<std::unique_ptr<Link>> links;
  bool cut = false;
  std::atomic<bool> stopping{false};
};

TcpProxy::TcpProxy(std::string target_host, std::uint16_t target_port)
    : impl_(std::make_unique<Impl>()) {
  impl_->target = tcp::endpoint(asio::ip::make_address(target_host), target_port);
  const tcp::endpoint local(asio::ip::make_address("127.0.0.1"), 0);
  impl_->acceptor.open(local.protocol());
  impl_->acceptor.set_option(tcp::acceptor::reuse_address(true));
  impl_->acceptor.bind(local);
  impl_->acceptor.listen();
  port_ = impl_->acceptor.local_endpoint().port();
  impl_->accept_thread = std::thread([this] {
    for (;;) {
      auto link = std::make_unique<Link>(impl_->io);
      asio::error_code ec;
      impl_->acceptor.accept(link->client, ec);
      if (impl_->stopping) break;
      if (ec) continue;
      std::lock_guard lock(impl_->mutex);
      if (impl_->cut) {
        link->client.close(ec);
        continue;
      }
      link->server.connect(impl_->target, ec);
      if (ec) {
        link->client.close(ec);
        continue;
      }
      ++connections_;
      Link* l = link.get();
      l->up = std::thread([l] { pump(l->client, l->server); });
      l->down = std::thread([l] { pump(l->server, l->client); });
      impl_->links.push_back(std::move(link));
    }
  });
}

TcpProxy::~TcpProxy() {
  impl_->stopping = true;
  asio::error_code ignored;
  {
    // Wake the blocking accept by connecting once; it sees `stopping` and ends.
    tcp::socket poke(impl_->io);
    poke.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port_), ignored);
  }
  if (impl_->accept_thread.joinable()) impl_->accept_thread.join();
  impl_->acceptor.close(ignored);
  std::lock_guard lock(impl_->mutex);
  for (auto& link : impl_->links) {
    link->close();
    if (link->up.joinable()) link->up.join();
    if (link->down.joinable()) link->down.join();
  }
}

void TcpProxy::cut() {
  std::lock_guard lock(impl_->mutex);
  impl_->cut = true;
  for (auto& link : impl_->links) link->close();
}

void TcpProxy::restore() {
  std::lock_guard lock(impl_->mutex);
  impl_->cut = false;
}

}  // namespace drivecal::scenario
