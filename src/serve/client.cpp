#include "serve/client.hpp"

#include <boost/url.hpp>
#include <boost/url/rfc/unreserved_chars.hpp>
#include <cctype>
#include <stdexcept>

#include "serve/beast.hpp"

namespace talkhead::serve {

std::string url_encode(const std::string& text) {
  return boost::urls::encode(text, boost::urls::unreserved_chars);  // RFC 3986, upper-case hex
}

struct HttpClient::Impl {
  std::string host;
  unsigned short port;
  net::io_context io;
  std::optional<beast::tcp_stream> stream;
  beast::flat_buffer buffer;

  void connect() {
    stream.emplace(io);
    tcp::resolver resolver(io);
    stream->connect(resolver.resolve(host, std::to_string(port)));
  }

  HttpReply once(const http::request<http::string_body>& req) {
    if (!stream) connect();
    http::write(*stream, req);
    http::response_parser<http::string_body> parser;
    parser.body_limit(std::numeric_limits<std::uint64_t>::max());
    http::read(*stream, buffer, parser);
    auto res = parser.release();
    HttpReply r;
    r.status = res.result_int();
    for (const auto& f : res) {
      std::string name(f.name_string());
      for (auto& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      r.headers[name] = std::string(f.value());
    }
    r.body = std::move(res.body());
    if (!res.keep_alive()) stream.reset();
    return r;
  }
};

HttpClient::HttpClient(std::string host, unsigned short port) : impl_(std::make_unique<Impl>()) {
  impl_->host = std::move(host);
  impl_->port = port;
}
HttpClient::~HttpClient() = default;

HttpReply HttpClient::request(const std::string& verb, const std::string& target, const std::string& body,
                              const std::map<std::string, std::string>& headers) {
  http::request<http::string_body> req(http::string_to_verb(verb), target, 11);
  req.set(http::field::host, impl_->host);
  for (const auto& [k, v] : headers) req.set(k, v);
  req.body() = body;
  req.prepare_payload();
  if (impl_->stream) {  // a kept-alive connection: the server may have closed it meanwhile
    try {
      return impl_->once(req);
    } catch (const boost::system::system_error&) {
      impl_->stream.reset();
      impl_->buffer.clear();
    }
  }
  try {
    return impl_->once(req);
  } catch (const boost::system::system_error& e) {
    throw std::runtime_error(verb + " " + target + ": " + e.what());
  }
}

struct StreamClient::Impl {
  net::io_context io;
  websocket::stream<tcp::socket> ws{io};
  beast::flat_buffer buffer;
  bool closed = false;
};

StreamClient::StreamClient(const std::string& host, unsigned short port, const std::string& target,
                           const std::map<std::string, std::string>& headers)
    : impl_(std::make_unique<Impl>()) {
  tcp::resolver resolver(impl_->io);
  net::connect(impl_->ws.next_layer(), resolver.resolve(host, std::to_string(port)));
  impl_->ws.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
    for (const auto& [k, v] : headers) req.set(k, v);
  }));
  websocket::response_type res;
  beast::error_code ec;
  impl_->ws.handshake(res, host + ":" + std::to_string(port), target, ec);
  if (ec)
    throw std::runtime_error("WebSocket " + target + " refused: HTTP " + std::to_string(res.result_int()) + " " +
                             res.body());
}
StreamClient::~StreamClient() = default;

void StreamClient::send_pcm(const std::int16_t* samples, std::size_t count) {
  send_binary(std::string(reinterpret_cast<const char*>(samples), count * 2));
}

void StreamClient::send_binary(const std::string& bytes) {
  impl_->ws.binary(true);
  impl_->ws.write(net::buffer(bytes));
}

void StreamClient::send_text(const std::string& text) {
  impl_->ws.text(true);
  impl_->ws.write(net::buffer(text));
}

std::optional<std::string> StreamClient::read() {
  if (impl_->closed) return std::nullopt;
  beast::error_code ec;
  impl_->buffer.clear();
  impl_->ws.read(impl_->buffer, ec);
  if (ec == websocket::error::closed) {
    impl_->closed = true;
    return std::nullopt;
  }
  if (ec) throw std::runtime_error("WebSocket read: " + ec.message());
  return beast::buffers_to_string(impl_->buffer.data());
}

int StreamClient::close_code() const { return static_cast<int>(impl_->ws.reason().code); }
std::string StreamClient::close_reason() const { return std::string(impl_->ws.reason().reason.c_str()); }

}  // namespace talkhead::serve
