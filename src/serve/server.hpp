// `talkhead serve`: the HTTP and WebSocket server (Boost.Beast over Asio) in front of a
// Service (serve/service.hpp) and a live StreamAnimator per WebSocket.
//
//   talkhead::Animator animator = talkhead::Animator::load("model.thm");
//   talkhead::serve::Service service(animator, {});
//   talkhead::serve::Server server(service, {});       // binds 127.0.0.1:8080
//   server.run([](unsigned short port) { ... });       // until SIGINT/SIGTERM or stop()
//
// Contract: every read has a limit: a request's header (max_header_bytes) and body
// (max_body_bytes, 413 beyond), the time to read a whole request (read_timeout_s: a client
// sending a byte a second is dropped), idle keep-alive connections (idle_timeout_s), a
// WebSocket message (max_message_bytes) and a stream's audio (max_seconds), concurrent streams
// (max_streams; 503 beyond), open connections (max_connections). Work runs on `workers` threads
// behind a queue of `queue` requests (a request whose body is being read holds its place); beyond
// it, 503 with Retry-After, told before the body is read. A request carrying an Origin other
// than the server's own (or --cors's) is refused (403): another site's page cannot use it. With a token every /v1 request needs
// "Authorization: Bearer TOKEN" (compared in constant time; a WebSocket may give ?token=
// instead, as browsers cannot set its headers); the constructor refuses (InputError "--host")
// a host that is not loopback without one. Static files come from web_root only. On SIGINT or
// SIGTERM (or stop()) the server stops accepting, lets the requests in flight finish within
// grace_s, closes live streams with 1001 (going away; a peer not answering within 2 s is
// disconnected), and run() returns; a second signal
// stops at once.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "serve/service.hpp"

namespace talkhead::serve {

struct ServerOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;               // 0: any free port (run() reports it)
  std::string token;                        // empty: no authentication (loopback only)
  std::string cors_origin;                  // empty: no CORS headers
  std::filesystem::path web_root;           // the page's folder; empty: no page
  std::size_t max_body_bytes = 64u << 20;   // a request's body
  std::size_t max_header_bytes = 16u << 10; // a request's header
  std::size_t max_message_bytes = 1u << 20; // a WebSocket message (32 s of 16 kHz PCM)
  double max_seconds = 600;                 // a stream's audio (the Service bounds media)
  double read_timeout_s = 30;               // to read one whole request
  double idle_timeout_s = 15;               // a keep-alive connection between requests; a stream
  std::size_t workers = 2;                  // threads that animate
  std::size_t queue = 32;                   // requests waiting for a worker
  std::size_t max_streams = 8;              // concurrent WebSocket streams
  std::size_t max_connections = 256;        // open connections; beyond, new ones are closed at once
  double grace_s = 10;                      // for requests in flight when stopping
  void validate() const;                    // InputError naming the option
};

class Server {
 public:
  Server(const Service& service, ServerOptions options);
  ~Server();
  // Serves until a signal or stop(); `listening` is called once with the port bound.
  // Returns 0 when every request and stream in flight finished, 1 when the grace period (or a
  // second signal) cut some off. Every worker has ended when it returns.
  int run(const std::function<void(unsigned short port)>& listening = {});
  // From any thread: as SIGTERM.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whether `host` names the loopback interface (127.0.0.0/8, ::1, localhost).
bool is_loopback(const std::string& host);
// Equal strings, in time that depends on their lengths only.
bool equal_in_constant_time(const std::string& a, const std::string& b);

}  // namespace talkhead::serve
