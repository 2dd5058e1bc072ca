// A small blocking client of `talkhead serve`, for the tests and the load tool (bench/):
// HTTP requests on one kept-alive connection, and a live stream over a WebSocket.
//
// Contract: connection and protocol failures throw std::runtime_error naming what failed;
// an HTTP error status is an answer, not an exception. Not thread-safe: one per thread.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace talkhead::serve {

struct HttpReply {
  unsigned status = 0;
  std::string body;
  std::map<std::string, std::string> headers;  // names in lower case
};

class HttpClient {
 public:
  HttpClient(std::string host, unsigned short port);
  ~HttpClient();
  // `headers`: extra request headers. On a kept-alive connection that fails, tries once more on
  // a new one (the server may have closed it while idle); a new connection's failure is thrown.
  HttpReply request(const std::string& verb, const std::string& target, const std::string& body = "",
                    const std::map<std::string, std::string>& headers = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class StreamClient {
 public:
  // Opens the WebSocket at `target` (e.g. "/v1/stream"); throws when the upgrade is refused
  // (the message holds the HTTP status).
  StreamClient(const std::string& host, unsigned short port, const std::string& target,
               const std::map<std::string, std::string>& headers = {});
  ~StreamClient();
  void send_pcm(const std::int16_t* samples, std::size_t count);
  void send_binary(const std::string& bytes);
  void send_text(const std::string& text);
  // The next text message; nullopt once the server closed (then close_code()/close_reason()).
  std::optional<std::string> read();
  int close_code() const;
  std::string close_reason() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "a%20b": `text` percent-encoded for a query parameter.
std::string url_encode(const std::string& text);

}  // namespace talkhead::serve
