#include "serve/server.hpp"

#include <boost/url/src.hpp>  // Boost.URL compiled here, header-only
#include <csignal>
#include <thread>

#include "core/error.hpp"
#include "core/log.hpp"
#include "serve/server_state.hpp"

namespace talkhead::serve {

bool is_loopback(const std::string& host) {
  if (host == "localhost") return true;
  beast::error_code ec;
  const auto address = net::ip::make_address(host, ec);
  return !ec && address.is_loopback();
}

bool equal_in_constant_time(const std::string& a, const std::string& b) {
  // Every byte of the longer string is looked at, whatever differs first.
  const std::size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

void ServerOptions::validate() const {
  beast::error_code ec;
  if (host != "localhost") net::ip::make_address(host, ec);
  if (ec) throw InputError("--host", "'" + host + "' is not an IP address");
  if (!is_loopback(host) && token.empty())
    throw InputError("--host", host + " is not loopback: give --token so that strangers cannot use the server");
  if (workers < 1 || workers > 256) throw InputError("--workers", "must be in [1, 256]");
  if (queue < 1 || queue > 100000) throw InputError("--queue", "must be in [1, 100000]");
  if (max_connections < 1) throw InputError("--max-connections", "must be at least 1");
  if (max_body_bytes < 1024) throw InputError("--max-body", "must be at least 1 KB");
  if (!(max_seconds > 0)) throw InputError("--max-seconds", "must be positive");
  if (!(read_timeout_s > 0) || !(idle_timeout_s > 0) || !(grace_s >= 0))
    throw InputError("timeouts", "must be positive");
  if (!web_root.empty() && !std::filesystem::is_regular_file(web_root / "index.html"))
    throw InputError(web_root.string(), "holds no index.html (the web page's folder)");
}

struct Server::Impl {
  Impl(const Service& service, ServerOptions options)
      : state(std::make_shared<ServerState>(service, std::move(options))), control(io.get_executor()),
        acceptor(control), signals(control, SIGINT, SIGTERM), timer(control) {}

  void listen() {
    const auto& o = state->options;
    const tcp::endpoint at(o.host == "localhost" ? net::ip::make_address("127.0.0.1") : net::ip::make_address(o.host),
                           o.port);
    beast::error_code ec;
    acceptor.open(at.protocol(), ec);
    if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor.bind(at, ec);
    if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw InputError(o.host + ":" + std::to_string(o.port), "cannot listen (" + ec.message() + ")");
    port = acceptor.local_endpoint().port();
  }

  // On the control strand, as everything that touches the acceptor, the signals and the timer.
  void accept() {
    acceptor.async_accept(net::make_strand(io), [this](beast::error_code ec, tcp::socket socket) {
      if (state->stopping) return;
      if (ec) {  // out of descriptors, say: try again in a moment rather than spin
        timer.expires_after(std::chrono::milliseconds(100));
        return timer.async_wait([this](beast::error_code) { accept(); });
      }
      if (state->connections < state->options.max_connections) {
        start_http_session(state, std::move(socket));
      } else {
        beast::error_code ignored;  // over the cap: refused at once
        socket.close(ignored);
      }
      accept();
    });
  }

  void on_signal() {
    signals.async_wait([this](beast::error_code ec, int) {
      if (ec) return;
      if (!state->stopping) {
        begin_stop();
        on_signal();  // a second signal stops at once
        return;
      }
      logger().warn("serve: a second signal: stopping now");
      cut_off = true;
      state->abandon = true;
      io.stop();
    });
  }

  // Stops accepting, asks live streams to close, then waits for the work in flight.
  void begin_stop() {
    if (state->stopping.exchange(true)) return;
    logger().info("serve: stopping: {} request(s) and {} stream(s) in flight", state->in_flight.load(),
                  state->streams.load());
    beast::error_code ec;
    acceptor.close(ec);
    timer.cancel();
    close_live_streams(*state, websocket::close_code::going_away, "the server is stopping");
    deadline = std::chrono::steady_clock::now() +
               std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                   std::chrono::duration<double>(state->options.grace_s));
    wait_for_work();
  }

  void wait_for_work() {
    if (state->in_flight == 0 && state->streams == 0) return io.stop();
    if (std::chrono::steady_clock::now() >= deadline) {
      cut_off = true;
      state->abandon = true;  // what still runs is cancelled at its next stage
      logger().warn("serve: {} request(s) and {} stream(s) cut off by the grace period", state->in_flight.load(),
                    state->streams.load());
      return io.stop();
    }
    timer.expires_after(std::chrono::milliseconds(50));
    timer.async_wait([this](beast::error_code) { wait_for_work(); });
  }

  net::io_context io;
  std::shared_ptr<ServerState> state;  // outlives every session: none is destroyed on a worker
  net::strand<net::io_context::executor_type> control;
  tcp::acceptor acceptor;
  net::signal_set signals;
  net::steady_timer timer;  // accept back-off, then the drain's polling
  std::chrono::steady_clock::time_point deadline;
  unsigned short port = 0;
  bool cut_off = false;
};

Server::Server(const Service& service, ServerOptions options) {
  options.validate();
  impl_ = std::make_unique<Impl>(service, std::move(options));
  impl_->listen();
}

Server::~Server() = default;

int Server::run(const std::function<void(unsigned short)>& listening) {
  Impl& s = *impl_;
  net::dispatch(s.control, [&s] {
    s.on_signal();
    s.accept();
  });
  if (listening) listening(s.port);
  // Two threads read and write (their work is small); animation runs on the workers.
  std::thread second([&s] { s.io.run(); });
  s.io.run();
  second.join();
  s.state->abandon = true;
  s.state->work.join();  // what a worker still runs ends before the service it uses goes
  return s.cut_off ? 1 : 0;
}

void Server::stop() {
  net::post(impl_->control, [this] { impl_->begin_stop(); });
}

}  // namespace talkhead::serve
