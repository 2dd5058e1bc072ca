// talkhead serve: the HTTP and WebSocket service and its web page (docs/service.md).
#include <fmt/format.h>

#include <cstdio>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/installed.hpp"
#include "core/error.hpp"
#include "serve/server.hpp"
#include <talkhead/talkhead.hpp>

namespace talkhead::cli {
namespace {

struct ServeCommand {
  std::string model, web, samples;
  double max_body_mb = 64;
  serve::ServerOptions server;
};

int run_serve(ServeCommand c) {
  if (!(c.max_body_mb > 0 && c.max_body_mb <= 4096)) throw UsageError("--max-body must be in (0, 4096] MB");
  c.server.max_body_bytes = static_cast<std::size_t>(c.max_body_mb * (1 << 20));
  c.server.web_root = c.web.empty() ? installed_data("web") : std::filesystem::path(c.web);
  if (c.web.empty() && !std::filesystem::is_regular_file(c.server.web_root / "index.html")) c.server.web_root.clear();
  check_options([&] { c.server.validate(); });
  serve::ServiceOptions service_options;
  service_options.max_seconds = c.server.max_seconds;
  service_options.max_body_bytes = c.server.max_body_bytes;
  service_options.samples = c.samples.empty() ? installed_data("grid-s1-mini") : std::filesystem::path(c.samples);
  if (c.samples.empty() && !std::filesystem::is_directory(service_options.samples)) service_options.samples.clear();
  const Animator animator = Animator::load(c.model, FrontEndOptions{});
  const serve::Service service(animator, service_options);
  serve::Server server(service, c.server);
  return server.run([&](unsigned short port) {
    // One line on stdout, flushed: scripts and tests wait for it.
    std::cout << fmt::format("listening on http://{}:{}/", c.server.host, port) << std::endl;
    if (c.server.web_root.empty()) std::cerr << "talkhead: warning: no web page folder found; give --web DIR\n";
  });
}

}  // namespace

void add_serve_command(CLI::App& app, Actions& actions) {
  auto c = std::make_shared<ServeCommand>();
  serve::ServerOptions& s = c->server;
  auto* cmd = app.add_subcommand("serve", "HTTP and WebSocket service with a web page (docs/service.md)");
  cmd->add_option("--model", c->model, "Model file (trained by talkhead train)")->required();
  cmd->add_option("--host", s.host, "Address to listen on (not loopback: --token is required)")->capture_default_str();
  cmd->add_option("--port", s.port, "Port (0: any free one, printed)")->capture_default_str();
  cmd->add_option("--token", s.token, "Every /v1 request needs 'Authorization: Bearer TOKEN'");
  cmd->add_option("--cors", s.cors_origin, "Allow this origin's pages to call the API (CORS)");
  cmd->add_option("--max-body", c->max_body_mb, "Largest request body, MB")->capture_default_str();
  cmd->add_option("--max-seconds", s.max_seconds, "Longest audio a request or a stream may hold, seconds")
      ->capture_default_str();
  cmd->add_option("--workers", s.workers, "Threads that animate")->capture_default_str();
  cmd->add_option("--queue", s.queue, "Requests that may wait for a worker (beyond: 503)")->capture_default_str();
  cmd->add_option("--max-streams", s.max_streams, "Concurrent live WebSocket streams")->capture_default_str();
  cmd->add_option("--max-connections", s.max_connections, "Open connections (beyond: closed at once)")
      ->capture_default_str();
  cmd->add_option("--read-timeout", s.read_timeout_s, "Seconds to read a request's header, and its body")
      ->capture_default_str();
  cmd->add_option("--idle-timeout", s.idle_timeout_s, "Seconds a kept-alive connection or a silent stream may idle")
      ->capture_default_str();
  cmd->add_option("--grace", s.grace_s, "Seconds given to requests in flight on SIGTERM")->capture_default_str();
  cmd->add_option("--web", c->web, "The web page's folder (default: the installed one)");
  cmd->add_option("--samples", c->samples, "Corpus whose sentences the page offers (default: the embedded one)");
  actions.push_back({cmd, [c] { return run_serve(*c); }});
}

}  // namespace talkhead::cli
