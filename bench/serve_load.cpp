// Load on a running `talkhead serve`, from its own loopback clients, bounded in count and time:
//
//   build/bin/serve_load --port P --lines LIST [--clients 16] [--seconds 60] [--streams 4]
//                        [--pcm FILE.s16le] [--format mp4] [--server-pid PID] [--max-requests N]
//
// LIST is a batch list (`synth --batch`'s: MEDIA<TAB>TRANSCRIPT per line). `clients` threads
// each post lines one after another (round robin over LIST) for `seconds`; meanwhile
// `streams` WebSocket streams each send FILE's 16 kHz PCM in 40 ms messages at real time
// (each message when the last of its audio would have been heard), again and again. Prints one JSON object: lines answered, lines per second, latency p50/p99,
// errors (any status but 200, a 503 too), live frames, the frames' lag behind real time
// (p50/p99: from the moment the end of a frame's audio was heard to its message's arrival:
// the look-ahead, the 40 ms of a message, the processing and the wait behind the others) and
// the server's peak RSS over the first and the last 20 s (from /proc/PID/status).
#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "pipeline/batch.hpp"
#include "serve/client.hpp"

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::string host = "127.0.0.1", lines, pcm, format = "mp4";
  unsigned short port = 0;
  int clients = 16, streams = 4, server_pid = 0;
  double seconds = 60;
  long max_requests = 100000;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

long rss_kb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  long value = 0;
  while (in >> key) {
    if (key == "VmRSS:") {
      in >> value;
      return value;
    }
    in.ignore(1 << 20, '\n');
  }
  return 0;
}

struct Line {
  std::string body, query;
};

struct Results {
  std::mutex mutex;
  std::vector<double> latency_s;
  long ok = 0, errors = 0;
  std::vector<std::string> first_errors;
  void add(unsigned status, double seconds, const std::string& body) {
    std::lock_guard lock(mutex);
    if (status == 200) {
      ++ok;
      latency_s.push_back(seconds);
    } else {
      ++errors;
      if (first_errors.size() < 5) first_errors.push_back(fmt::format("{} {}", status, body.substr(0, 200)));
    }
  }
};

// One client: lines one after another until the deadline.
void post_lines(const Options& o, const std::vector<Line>& lines, std::atomic<long>& next, Clock::time_point end,
                Results& results) {
  talkhead::serve::HttpClient client(o.host, o.port);
  while (Clock::now() < end) {
    const long k = next++;
    if (k >= o.max_requests) return;
    const Line& line = lines[static_cast<std::size_t>(k) % lines.size()];
    const auto t0 = Clock::now();
    try {
      const auto r = client.request("POST", "/v1/animate?" + line.query, line.body);
      results.add(r.status, std::chrono::duration<double>(Clock::now() - t0).count(), r.body);
    } catch (const std::exception& e) {
      results.add(0, 0, e.what());
    }
  }
}

// A live stream paced at real time, repeated until the deadline: a timer sends 40 ms of PCM,
// a read loop takes the frames and measures each one's lag.
struct LiveStats {
  std::vector<double> lag_ms, processing_ms;
  long frames = 0, errors = 0, takes = 0;
};

class PacedStream : public std::enable_shared_from_this<PacedStream> {
 public:
  PacedStream(net::io_context& io, const Options& o, const std::string& pcm, Clock::time_point end, LiveStats& stats)
      : io_(io), ws_(io), timer_(io), o_(o), pcm_(pcm), end_(end), stats_(stats) {}

  void start() {
    tcp::resolver resolver(ws_.get_executor());
    net::connect(ws_.next_layer(), resolver.resolve(o_.host, std::to_string(o_.port)));
    ws_.handshake(o_.host, "/v1/stream");
    ws_.binary(true);
    start_ = Clock::now();
    sent_ = 0;
    read();
    wait_for_next_piece();
  }

 private:
  static constexpr std::size_t kPiece = 640;  // 40 ms at 16 kHz

  void tick() {
    if (sent_ >= pcm_.size() / 2) {  // the take is over: flush, and a new stream follows
      ws_.text(true);
      ws_.async_write(net::buffer(end_message_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
        if (ec) ++self->stats_.errors;
      });
      return;
    }
    const std::size_t n = std::min(kPiece, pcm_.size() / 2 - sent_);
    piece_.assign(pcm_.data() + 2 * sent_, 2 * n);
    sent_ += n;
    ws_.binary(true);
    ws_.async_write(net::buffer(piece_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        ++self->stats_.errors;
        return;
      }
      self->wait_for_next_piece();
    });
  }

  // A piece is sent once all its audio would have been heard, as a microphone delivers it.
  void wait_for_next_piece() {
    const std::size_t end = std::min(sent_ + kPiece, pcm_.size() / 2);
    timer_.expires_at(start_ + std::chrono::microseconds(end * 1000000 / 16000));
    timer_.async_wait([self = shared_from_this()](beast::error_code) { self->tick(); });
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == websocket::error::closed) {
      ++stats_.takes;
      if (ws_.reason().code != websocket::close_code::normal) ++stats_.errors;
      if (Clock::now() < end_) std::make_shared<PacedStream>(io_, o_, pcm_, end_, stats_)->start();
      return;
    }
    if (ec) {
      ++stats_.errors;
      return;
    }
    const auto j = nlohmann::json::parse(beast::buffers_to_string(buffer_.data()));
    buffer_.consume(buffer_.size());
    ++stats_.frames;
    // The frame's end was heard when its samples were sent: start + (index + 1) * 40 ms.
    const auto heard = start_ + std::chrono::milliseconds(40 * (j["frame"].get<long>() + 1));
    stats_.lag_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - heard).count());
    stats_.processing_ms.push_back(j["processing_ms"].get<double>());
    read();
  }

  net::io_context& io_;
  websocket::stream<tcp::socket> ws_;
  net::steady_timer timer_;
  const Options& o_;
  const std::string& pcm_;
  Clock::time_point end_, start_;
  std::size_t sent_ = 0;
  std::string piece_, end_message_ = R"({"end": true})";
  beast::flat_buffer buffer_;
  LiveStats& stats_;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--host") o.host = v;
    else if (k == "--port") o.port = static_cast<unsigned short>(std::stoi(v));
    else if (k == "--lines") o.lines = v;
    else if (k == "--pcm") o.pcm = v;
    else if (k == "--format") o.format = v;
    else if (k == "--clients") o.clients = std::stoi(v);
    else if (k == "--streams") o.streams = std::stoi(v);
    else if (k == "--seconds") o.seconds = std::stod(v);
    else if (k == "--server-pid") o.server_pid = std::stoi(v);
    else if (k == "--max-requests") o.max_requests = std::stol(v);
    else throw std::runtime_error("unknown option " + k);
  }
  if (!o.port || o.lines.empty()) throw std::runtime_error("give --port and --lines");
  if (o.streams && o.pcm.empty()) throw std::runtime_error("--streams needs --pcm");
  if (o.clients < 0 || o.clients > 256 || o.streams < 0 || o.streams > 64 || !(o.seconds > 0 && o.seconds <= 3600))
    throw std::runtime_error("--clients in [0, 256], --streams in [0, 64], --seconds in (0, 3600]");
  return o;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  std::vector<Line> lines;
  for (const auto& b : talkhead::read_batch(o.lines)) {
    std::string q = "format=" + o.format + "&name=" + talkhead::serve::url_encode(b.media.filename().string());
    if (b.labels.kind == talkhead::LabelSource::Kind::transcript)
      q += "&transcript=" + talkhead::serve::url_encode(b.labels.value);
    lines.push_back({slurp(b.media.string()), q});
  }
  const std::string pcm = o.pcm.empty() ? "" : slurp(o.pcm);
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));

  std::atomic<bool> sampling{true};
  std::vector<std::pair<double, long>> rss;  // (seconds since start, kB)
  std::thread sampler([&] {
    while (sampling && o.server_pid) {
      rss.emplace_back(std::chrono::duration<double>(Clock::now() - start).count(), rss_kb(o.server_pid));
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  });

  net::io_context io;
  std::vector<LiveStats> streams(static_cast<std::size_t>(o.streams));
  for (auto& stats : streams) std::make_shared<PacedStream>(io, o, pcm, end, stats)->start();
  std::thread live([&] { io.run(); });

  Results results;
  std::atomic<long> next{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < o.clients; ++c)
    clients.emplace_back([&] { post_lines(o, lines, next, end, results); });
  for (auto& t : clients) t.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  live.join();  // the streams end with the take that runs past the deadline
  sampling = false;
  sampler.join();

  nlohmann::json j = {{"clients", o.clients},
                      {"streams", o.streams},
                      {"format", o.format},
                      {"seconds", elapsed},
                      {"lines", results.ok},
                      {"lines_per_s", static_cast<double>(results.ok) / elapsed},
                      {"latency_p50_s", percentile(results.latency_s, 0.5)},
                      {"latency_p99_s", percentile(results.latency_s, 0.99)},
                      {"errors", results.errors},
                      {"first_errors", results.first_errors}};
  std::vector<double> lag, processing;
  long frames = 0, stream_errors = 0, takes = 0;
  for (const auto& s : streams) {
    lag.insert(lag.end(), s.lag_ms.begin(), s.lag_ms.end());
    processing.insert(processing.end(), s.processing_ms.begin(), s.processing_ms.end());
    frames += s.frames;
    stream_errors += s.errors;
    takes += s.takes;
  }
  j["live"] = {{"frames", frames},
               {"takes", takes},
               {"errors", stream_errors},
               {"lag_p50_ms", percentile(lag, 0.5)},
               {"lag_p99_ms", percentile(lag, 0.99)},
               {"processing_p50_ms", percentile(processing, 0.5)},
               {"processing_p99_ms", percentile(processing, 0.99)}};
  if (o.server_pid) {
    long first = 0, last = 0;
    for (const auto& [t, kb] : rss) {
      if (t <= 20) first = std::max(first, kb);
      if (t >= elapsed - 20) last = std::max(last, kb);
    }
    j["server_rss_mb"] = {{"first_20s_peak", first / 1024.0}, {"last_20s_peak", last / 1024.0}};
  }
  std::cout << j.dump(2) << "\n";
  return results.errors || stream_errors ? 1 : 0;
} catch (const std::exception& e) {
  std::cerr << "serve_load: " << e.what() << "\n";
  return 2;
}
