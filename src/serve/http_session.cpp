// One HTTP connection: requests read with a limit on every part, checked (path, token,
// size), answered by the Service (on a worker for real work) or from the page's folder.
#include <array>
#include <boost/url.hpp>
#include <chrono>
#include <optional>

#include "serve/server_state.hpp"
#include "serve/static_files.hpp"

namespace talkhead::serve {
namespace {

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

// The request target's path and query, percent-decoded; nullopt when it is not a path.
struct Target {
  std::string path;
  Query query;
};
std::optional<Target> parse_target(beast::string_view target) {
  auto u = boost::urls::parse_origin_form(std::string_view(target.data(), target.size()));
  if (!u) return std::nullopt;
  Target t;
  t.path = std::string(u->path());
  for (const auto& p : u->params()) t.query[std::string(p.key)] = std::string(p.value);
  return t;
}

bool has_dot_dot(const std::string& path) {
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    if (path.compare(start, end - start, "..") == 0) return true;
    start = end + 1;
  }
  return false;
}

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(std::shared_ptr<ServerState> state, tcp::socket socket)
      : state_(std::move(state)), stream_(std::move(socket)) {
    ++state_->connections;
  }
  ~HttpSession() {
    done_reading();
    done_counting();
    --state_->connections;
  }

  void run() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->read_header(); });
  }

 private:
  const ServerOptions& options() const { return state_->options; }

  void read_header() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(options().max_header_bytes));
    parser_->body_limit(boost::none);  // set once the header passed its checks (413 comes after 401)
    // A first request must arrive within the read timeout; the next one on a kept-alive
    // connection within the idle timeout.
    stream_.expires_after(seconds(first_ ? options().read_timeout_s : options().idle_timeout_s));
    first_ = false;
    http::async_read_header(stream_, buffer_, *parser_,
                            [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_header(ec); });
  }

  void on_header(beast::error_code ec) {
    if (ec) return on_read_error(ec);
    ++state_->in_flight;  // from here to the end of its answer, stopping waits for it
    counted_ = true;
    const auto& req = parser_->get();
    const auto target = parse_target(req.target());
    if (!target) return reply(error_answer(400, "the request target is not a path"), false);
    target_ = *target;
    if (has_dot_dot(target_.path)) return reply(error_answer(400, "a path may not contain '..'"), false);
    if (state_->stopping) return reply(busy("the server is stopping"), false);
    const bool api = target_.path.rfind("/v1/", 0) == 0;
    if (api && !same_origin(req))
      return reply(error_answer(403, "requests from pages of another origin are refused (see --cors)"), false);
    // A preflight carries no credentials: answered before the token is asked for.
    if (req.method() == http::verb::options && !options().cors_origin.empty()) return reply(preflight(), false);
    if (api && !authorised(req)) return reply(unauthorised(), false);
    if (websocket::is_upgrade(req)) return upgrade();
    if (const auto length = parser_->content_length(); length && *length > options().max_body_bytes)
      return reply(too_large(), false);
    parser_->body_limit(options().max_body_bytes);
    if (Service::is_work(target_.path)) {  // a place in the queue is held while the body comes
      if (state_->reading_work + state_->work.pending() >= options().workers + options().queue)
        return reply(busy("every worker is busy and the queue is full"), false);
      ++state_->reading_work;
      reading_ = true;
    }
    // curl and others wait for "100 Continue" before sending a large body.
    if (beast::iequals(req[http::field::expect], "100-continue")) {
      auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, req.version());
      return http::async_write(stream_, *cont, [self = shared_from_this(), cont](beast::error_code e, std::size_t) {
        if (e) return self->close();
        self->read_body();
      });
    }
    read_body();
  }

  void read_body() {
    stream_.expires_after(seconds(options().read_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_body(ec); });
  }

  void on_read_error(beast::error_code ec) {
    if (ec == http::error::body_limit) return reply(too_large(), false);
    if (ec == http::error::header_limit)
      return reply(error_answer(431, "the request's header is over " + std::to_string(options().max_header_bytes) +
                                         " bytes"),
                   false);
    if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == net::error::operation_aborted ||
        ec == net::error::connection_reset || ec == net::error::eof)
      return close();  // the client left, or was too slow: nothing to answer
    return reply(error_answer(400, "malformed request: " + ec.message()), false);
  }

  void on_body(beast::error_code ec) {
    done_reading();
    if (ec) return on_read_error(ec);
    Request req = parser_->release();
    keep_alive_ = req.keep_alive();
    const std::string verb(req.method_string());
    if (target_.path.rfind("/v1/", 0) != 0) {
      if (verb != "GET") return reply(error_answer(405, "static files take GET"), keep_alive_);
      return reply(static_file(options().web_root, target_.path), keep_alive_);
    }
    if (!Service::is_work(target_.path))
      return reply(state_->service.answer(verb, target_.path, target_.query, std::move(req.body())), keep_alive_);
    auto job = [self = shared_from_this(), verb, body = std::move(req.body())]() mutable {
      Answer a = self->state_->abandon ? busy("the server is stopping")
                                       : self->state_->service.answer(verb, self->target_.path, self->target_.query,
                                                                      std::move(body), &self->state_->abandon);
      net::post(self->stream_.get_executor(),
                [self, a = std::move(a)]() mutable { self->reply(std::move(a), self->keep_alive_); });
    };
    if (!state_->work.try_submit(std::move(job))) {
      return reply(busy("every worker is busy and the queue is full"), keep_alive_);
    }
  }

  void upgrade() {
    if (target_.path != "/v1/stream") return reply(error_answer(404, "no WebSocket at " + target_.path), false);
    const auto method = target_.query.find("method");
    if (method != target_.query.end() && !method->second.empty() && method->second != "dnn-stream")
      return reply(error_answer(400, "method: live streams are animated by dnn-stream only, not '" + method->second +
                                         "'"),
                   false);
    if (!state_->service.animator().model().find_method("dnn-stream"))
      return reply(error_answer(409, "model: has no dnn-stream, so it cannot animate live audio"), false);
    if (state_->streams.fetch_add(1) >= options().max_streams) {
      --state_->streams;
      return reply(busy("already " + std::to_string(options().max_streams) + " live streams"), false);
    }
    stream_.expires_never();  // the WebSocket keeps its own timeouts
    done_counting();          // the stream is counted as a stream from here
    start_stream_session(state_, std::move(stream_), parser_->release());
  }

  // A browser names the page's origin on cross-origin requests and on every WebSocket: only
  // the server's own page, or the --cors origin, may use the API (no other site's page may
  // drive a loopback server, e.g. open all its streams).
  bool same_origin(const Request& req) const {
    const auto origin = req.find(http::field::origin);
    if (origin == req.end()) return true;  // not a browser, or a same-origin GET
    const std::string o(origin->value());
    if (!options().cors_origin.empty() && o == options().cors_origin) return true;
    const std::string host(req[http::field::host]);
    return !host.empty() && (o == "http://" + host || o == "https://" + host);
  }

  bool authorised(const Request& req) const {
    const std::string& token = options().token;
    if (token.empty()) return true;
    const std::string header(req[http::field::authorization]);
    if (equal_in_constant_time(header, "Bearer " + token)) return true;
    // Browsers cannot set a WebSocket's headers: the stream may carry the token in its query.
    const auto q = target_.query.find("token");
    return websocket::is_upgrade(req) && q != target_.query.end() && equal_in_constant_time(q->second, token);
  }

  static Answer busy(const std::string& why) {
    Answer a = error_answer(503, why);
    a.headers.push_back({"Retry-After", "1"});
    return a;
  }
  static Answer unauthorised() {
    Answer a = error_answer(401, "this server needs Authorization: Bearer TOKEN");
    a.headers.push_back({"WWW-Authenticate", "Bearer"});
    return a;
  }
  Answer too_large() const {
    return error_answer(413, "the body is over --max-body (" + std::to_string(options().max_body_bytes) + " bytes)");
  }
  Answer preflight() const {
    Answer a{204, "text/plain", "", {}};
    a.headers.push_back({"Access-Control-Allow-Methods", "GET, POST, OPTIONS"});
    a.headers.push_back({"Access-Control-Allow-Headers", "Authorization, Content-Type"});
    a.headers.push_back({"Access-Control-Max-Age", "600"});
    return a;
  }

  void reply(Answer a, bool keep_alive) {
    const bool open = keep_alive && !state_->stopping;
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(a.status), 11);
    res->set(http::field::server, std::string("talkhead/") + TALKHEAD_VERSION);
    res->set(http::field::content_type, a.content_type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    for (const auto& [k, v] : a.headers) res->set(k, v);
    if (!options().cors_origin.empty()) {
      res->set(http::field::access_control_allow_origin, options().cors_origin);
      res->set(http::field::vary, "Origin");
    }
    res->body() = std::move(a.body);
    res->keep_alive(open);
    res->prepare_payload();
    stream_.expires_after(seconds(options().read_timeout_s));  // a client that will not read is dropped too
    http::async_write(stream_, *res, [self = shared_from_this(), res, open](beast::error_code ec, std::size_t) {
      self->done_counting();
      if (ec || !open) return self->close();
      self->read_header();
    });
  }

  void done_counting() {
    if (counted_) --state_->in_flight;
    counted_ = false;
  }
  void done_reading() {
    if (reading_) --state_->reading_work;
    reading_ = false;
  }

  // Half-closes, then reads what the client still sends for a moment: a client cut off
  // while it sends (a body over the limit, a refused token) then reads the answer instead of
  // a reset.
  void close() {
    done_counting();
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.expires_after(std::chrono::seconds(2));
    drain();
  }
  void drain() {
    stream_.async_read_some(net::buffer(discard_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (!ec) self->drain();
    });
  }

  std::shared_ptr<ServerState> state_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  Target target_;
  bool first_ = true, keep_alive_ = false, counted_ = false, reading_ = false;
  std::array<char, 8192> discard_;
};

}  // namespace

void start_http_session(std::shared_ptr<ServerState> state, tcp::socket socket) {
  std::make_shared<HttpSession>(std::move(state), std::move(socket))->run();
}

}  // namespace talkhead::serve
