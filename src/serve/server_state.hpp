// What the server's sessions share (internal to serve/): the service, the options, the
// worker queue, and the counters by which stopping waits for work in flight.
#pragma once
#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "serve/beast.hpp"
#include "serve/server.hpp"
#include "serve/work_queue.hpp"

namespace talkhead::serve {

using Request = http::request<http::string_body>;

class StreamSession;

struct ServerState {
  ServerState(const Service& s, ServerOptions o)
      : service(s), options(std::move(o)), work(options.workers, options.queue) {}

  const Service& service;
  const ServerOptions options;
  WorkQueue work;
  std::atomic<bool> stopping{false};   // no new requests; those in flight finish
  std::atomic<bool> abandon{false};    // the grace period is over: cancel what still runs
  std::atomic<std::size_t> in_flight{0};    // requests from their header to their answer's end
  std::atomic<std::size_t> reading_work{0}; // work requests whose body is being read
  std::atomic<std::size_t> streams{0};
  std::atomic<std::size_t> connections{0};

  std::mutex live_mutex;
  std::vector<std::weak_ptr<StreamSession>> live;  // to close when stopping
};

// Reads requests from `socket` and answers them until the client or the server closes.
void start_http_session(std::shared_ptr<ServerState> state, tcp::socket socket);

// Takes over a connection whose request `upgrade` asked for a WebSocket on /v1/stream
// (already checked: the server can stream and has room for one more).
void start_stream_session(std::shared_ptr<ServerState> state, beast::tcp_stream stream, Request upgrade);

// Sends a close frame with `code` to every live stream (when stopping).
void close_live_streams(ServerState& state, websocket::close_code code, const std::string& reason);

}  // namespace talkhead::serve
