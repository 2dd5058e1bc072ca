// One live stream: 16 kHz s16le PCM in binary WebSocket messages, a text message per 40 ms
// frame out (talkhead stream's schema plus processing_ms), {"end": true} to flush.
#include <chrono>
#include <cstring>
#include <deque>
#include <functional>
#include <utility>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "pipeline/reports.hpp"
#include "pipeline/stream.hpp"
#include "serve/server_state.hpp"

namespace talkhead::serve {

class StreamSession : public std::enable_shared_from_this<StreamSession> {
 public:
  StreamSession(std::shared_ptr<ServerState> state, beast::tcp_stream stream)
      : state_(std::move(state)), ws_(std::move(stream)), give_up_(ws_.get_executor()) {}
  ~StreamSession() { --state_->streams; }

  void start(Request upgrade) {
    const ServerOptions& o = state_->options;
    websocket::stream_base::timeout t;
    t.handshake_timeout = std::chrono::seconds(10);
    t.idle_timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(o.idle_timeout_s));
    // No pings: a pong would count as the client's activity, and a silent stream is to end.
    t.keep_alive_pings = false;
    ws_.set_option(t);
    ws_.read_message_max(o.max_message_bytes);
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::server, std::string("talkhead/") + TALKHEAD_VERSION);
    }));
    try {
      animator_ = std::make_unique<StreamAnimator>(state_->service.animator().model());
    } catch (const std::exception&) {  // checked before the upgrade; kept for a damaged model
      return;
    }
    ws_.async_accept(upgrade, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->accepted_ = true;
      // Asked to close during the handshake (a stop's close, whose give-up is running): its
      // close frame goes now. A stop that began without this stream among the live ones
      // closes it here, with the same give-up.
      if (self->closed_) return self->send_close(websocket::close_code::going_away, "the server is stopping");
      if (self->state_->stopping) return self->close_and_give_up(websocket::close_code::going_away, "the server is stopping");
      self->read();
    });
  }

  // From any thread: a close frame with `code` (when the server stops). A peer that does not
  // answer it within kCloseWait (or a handshake still under way) is not waited for: its socket
  // is closed, which ends every operation pending on it. The close handshake's own timeout is
  // the handshake's 10 s, as long as the default grace period a stop has for everything.
  void close_from_outside(websocket::close_code code, const std::string& reason) {
    net::post(ws_.get_executor(), [self = shared_from_this(), code, reason] { self->close_and_give_up(code, reason); });
  }

 private:
  // close() once (a second close frame would leave its operation waiting for ever), and the
  // socket closed if the peer has not answered within kCloseWait.
  void close_and_give_up(websocket::close_code code, const std::string& reason) {
    close(code, reason);
    give_up_.expires_after(kCloseWait);
    give_up_.async_wait([weak = weak_from_this()](beast::error_code ec) {
      if (auto session = weak.lock(); session && !ec) beast::get_lowest_layer(session->ws_).close();
    });
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == websocket::error::closed || closing_) return;
    if (ec == websocket::error::message_too_big)
      return close(websocket::close_code::too_big,
                   "a message over " + std::to_string(state_->options.max_message_bytes) + " bytes");
    if (ec) return;  // the connection is gone (or timed out): nothing to say
    const std::string message = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    try {
      if (ws_.got_text()) return on_text(message);
      on_pcm(message);
    } catch (const InputError& e) {
      return close(websocket::close_code::bad_payload, e.what());
    } catch (const std::exception& e) {
      return close(websocket::close_code::internal_error, std::string("internal error: ") + e.what());
    }
    if (!closing_) read();
  }

  void on_text(const std::string& message) {
    const auto j = nlohmann::json::parse(message, nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.size() != 1 || !j.contains("end") || j["end"] != true)
      return close(websocket::close_code::policy_error, R"(text messages other than {"end": true} are not taken)");
    const auto t0 = std::chrono::steady_clock::now();
    send(animator_->finish(), t0);
    ended_ = true;  // the close follows the last frame out
    closing_ = true;
    if (outbox_.empty()) close(websocket::close_code::normal, "");
  }

  void on_pcm(const std::string& bytes) {
    if (bytes.size() % 2)
      return close(websocket::close_code::bad_payload, "odd-length PCM: samples are 16-bit (s16le)");
    const std::size_t limit = static_cast<std::size_t>(state_->options.max_seconds * animator_->sample_rate());
    samples_ += bytes.size() / 2;
    if (samples_ > limit)
      return close(websocket::close_code::policy_error,
                   "the stream is over " + std::to_string(static_cast<long>(state_->options.max_seconds)) + " s");
    const auto t0 = std::chrono::steady_clock::now();
    samples_of_s16le(bytes.data(), bytes.size() / 2, pcm_);  // as `talkhead stream` reads it
    send(animator_->push(pcm_.data(), pcm_.size()), t0);
  }

  // The frames as text messages, each stamped with the time since its audio arrived.
  void send(const std::vector<StreamFrame>& frames, std::chrono::steady_clock::time_point arrived) {
    if (closed_) return;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - arrived).count();
    for (const auto& f : frames) outbox_.push_back(stream_frame_json(f, ms));
    // A client that does not read its frames is not buffered for without bound.
    if (outbox_.size() > kMaxOutbox)
      return close(websocket::close_code::policy_error, "the client does not read its frames");
    if (!writing_) write();
  }

  void write() {
    if (outbox_.empty()) {
      if (ended_ && !closed_) {  // the last frame is out: the normal close
        closed_ = true;
        send_close(websocket::close_code::normal, "");
      }
      return;
    }
    writing_ = true;
    ws_.text(true);
    ws_.async_write(net::buffer(outbox_.front()), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      if (ec) return;  // the connection is gone: nothing more is sent
      self->outbox_.pop_front();
      if (self->close_after_write_) return self->send_close(self->close_code_, self->close_reason_);
      self->write();
    });
  }

  // Ends the stream with `code`: at once, or after the frame being written, or (during the
  // handshake) once the handshake is done; one write at a time on a WebSocket.
  void close(websocket::close_code code, std::string reason) {
    if (closed_) return;
    closing_ = closed_ = true;
    if (reason.size() > 123) reason.resize(123);  // a close frame's reason: at most 123 bytes
    // The frames not yet sent are dropped; one being written stays until its write ends.
    outbox_.erase(outbox_.begin() + (writing_ && !outbox_.empty() ? 1 : 0), outbox_.end());
    if (!accepted_) return;  // the handshake's completion sends it
    if (writing_) {
      close_after_write_ = true;
      close_code_ = code;
      close_reason_ = std::move(reason);
      return;
    }
    send_close(code, reason);
  }

  void send_close(websocket::close_code code, const std::string& reason) {
    ws_.async_close(websocket::close_reason(code, reason), [self = shared_from_this()](beast::error_code) {});
  }

  static constexpr std::size_t kMaxOutbox = 2000;  // 80 s of frames
  static constexpr std::chrono::seconds kCloseWait{2};

  std::shared_ptr<ServerState> state_;
  websocket::stream<beast::tcp_stream> ws_;
  net::steady_timer give_up_;  // a stop's close: how long the peer has to answer
  beast::flat_buffer buffer_;
  std::unique_ptr<StreamAnimator> animator_;
  std::vector<float> pcm_;
  std::deque<std::string> outbox_;
  std::size_t samples_ = 0;
  bool accepted_ = false, writing_ = false, ended_ = false, closing_ = false, closed_ = false;
  bool close_after_write_ = false;
  websocket::close_code close_code_ = websocket::close_code::normal;
  std::string close_reason_;
};

void start_stream_session(std::shared_ptr<ServerState> state, beast::tcp_stream stream, Request upgrade) {
  auto session = std::make_shared<StreamSession>(state, std::move(stream));
  {
    std::lock_guard lock(state->live_mutex);
    std::erase_if(state->live, [](const auto& w) { return w.expired(); });
    state->live.push_back(session);
  }
  session->start(std::move(upgrade));
}

void close_live_streams(ServerState& state, websocket::close_code code, const std::string& reason) {
  std::lock_guard lock(state.live_mutex);
  for (const auto& w : state.live)
    if (auto s = w.lock()) s->close_from_outside(code, reason);
}

}  // namespace talkhead::serve
