// What each endpoint of `talkhead serve` answers, apart from the network: a request's
// method, path, query and body in, a status, headers and body out. The server
// (serve/server.hpp) reads requests, hands them here and writes the answers; the tests call
// this directly too.
//
// Contract: answer() never throws for bad input: every InputError or unknown path becomes a
// 4xx with a JSON body {"error": "..."}; an internal failure a 500 of the same shape. A
// Service is immutable after construction; answer() may run on many threads at once. The
// answers of /v1/animate are those of the CLI for the same input: `tsv` ... `ovr` byte for
// byte what `talkhead cues NAME --format F` prints, `mp4` synth's video.mp4, `mouth` synth's
// mouth.json.
#pragma once
#include <atomic>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <talkhead/talkhead.hpp>

namespace talkhead::serve {

struct Answer {
  unsigned status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // beyond Content-Type
};

// {"error": message} with `status`.
Answer error_answer(unsigned status, const std::string& message);

// Query parameters, percent-decoded; a name given twice keeps its last value.
using Query = std::map<std::string, std::string>;

struct ServiceOptions {
  double max_seconds = 600;                 // longest media a request may hold
  std::size_t max_body_bytes = 64u << 20;   // reported by /v1/health (the server enforces it)
  std::filesystem::path samples;            // a corpus whose sentences /v1/samples offers; empty: none
  std::filesystem::path temp_dir;           // where mp4 answers are made (removed after each)
};

class Service {
 public:
  // `animator` must outlive the service.
  Service(const Animator& animator, ServiceOptions options);

  // GET /v1/health, /v1/methods, /v1/samples, /v1/samples/NAME; POST /v1/animate. Other
  // paths: 404; a known path with another verb: 405. `stop` set: the work is cancelled (503).
  Answer answer(const std::string& verb, const std::string& path, const Query& query, std::string body,
                const std::atomic<bool>* stop = nullptr) const;

  // Whether `path` is an endpoint that does real work (runs on a worker, not the I/O thread).
  static bool is_work(const std::string& path) { return path == "/v1/animate"; }

  const Animator& animator() const { return animator_; }
  const ServiceOptions& options() const { return options_; }

  // The formats of /v1/animate: frames, the cue formats (tsv, json, xml, dat, ovr), mouth, mp4.
  static std::vector<std::string> formats();

 private:
  Answer health() const;
  Answer samples() const;
  Answer sample(const std::string& name) const;
  Answer animate(const Query& query, std::string body, const std::atomic<bool>* stop) const;

  const Animator& animator_;
  ServiceOptions options_;
  bool can_stream_ = false;
  struct Sample {
    std::string name, transcript;
    std::filesystem::path media;
  };
  std::vector<Sample> samples_;
};

// "bin blue at f two now": the words of a GRID alignment, without its silences.
std::string transcript_of_alignment(const std::filesystem::path& align);

}  // namespace talkhead::serve
