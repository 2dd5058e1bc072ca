// `talkhead serve` as a client sees it: every format against the CLI's own output, live
// streams against `talkhead stream`, every bad input of the service's contract, its limits,
// its queue and its stop. The model is the trained_test_model fixture's (tests/support/train-test-model).
#include <gtest/gtest.h>

#include <future>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sys/socket.h>
#include <netinet/in.h>
#include <arpa/inet.h>

#include "cli_runner.hpp"
#include "media/media.hpp"
#include "serve/client.hpp"
#include "serve/server_process.hpp"
#include "serve/service.hpp"
#include "test_paths.hpp"

namespace talkhead::test {
namespace {

using serve::HttpClient;
using serve::StreamClient;
using serve::url_encode;

struct Fixture {
  std::filesystem::path model, wav, pcm;
  std::string name;  // the sentence of speech.wav
};

const Fixture& fixture() {
  static const Fixture f = [] {
    const auto dir = serve_fixture();
    Fixture x{dir / "m.thm", dir / "speech.wav", dir / "speech.s16le", ""};
    std::string name = slurp(dir / "speech.name");
    while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
    x.name = name;
    return x;
  }();
  return f;
}

std::filesystem::path sentence_video(const std::string& name) { return mini_video(name); }
std::string sentence_words(const std::string& name) {
  return serve::transcript_of_alignment(mini_corpus() / "align" / (name + ".align"));
}

// One server for the suite, with small limits so that each can be reached.
class Serve : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log_ = std::filesystem::temp_directory_path() / ("talkhead-serve-test-" + std::to_string(::getpid()) + ".log");
    try {
      server_ = new ServerProcess(fixture().model,
                                  {"--samples", mini_corpus().string(), "--max-body", "2", "--max-seconds", "5",
                                   "--read-timeout", "2", "--idle-timeout", "3", "--max-streams", "2"},
                                  log_);
    } catch (const std::exception& e) {
      setup_error_ = e.what();  // each test fails with it
    }
  }
  static void TearDownTestSuite() {
    if (!server_) return;
    EXPECT_EQ(server_->stop(), 0) << slurp(log_);
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(server_, nullptr) << "no server: " << setup_error_; }
  static unsigned short port() { return server_->port(); }
  static HttpClient client() { return HttpClient("127.0.0.1", port()); }
  // POST /v1/animate with `body` and the query.
  static serve::HttpReply animate(const std::string& body, const std::string& query) {
    return client().request("POST", "/v1/animate?" + query, body);
  }
  void TearDown() override {  // whatever a test did, the server still answers
    if (server_) {
      EXPECT_EQ(client().request("GET", "/v1/health").status, 200u) << slurp(log_);
    }
  }
  static inline ServerProcess* server_ = nullptr;
  static inline std::string setup_error_;
  static inline std::filesystem::path log_;
};

void expect_json_error(const serve::HttpReply& r, unsigned status, const std::string& mentions) {
  EXPECT_EQ(r.status, status) << r.body;
  EXPECT_EQ(r.headers.at("content-type"), "application/json");
  const auto j = nlohmann::json::parse(r.body, nullptr, false);
  ASSERT_TRUE(j.is_object() && j.contains("error")) << r.body;
  EXPECT_NE(j["error"].get<std::string>().find(mentions), std::string::npos) << r.body;
}

TEST_F(Serve, HealthAndMethodsAreWhatTheCliSays) {
  auto h = client().request("GET", "/v1/health");
  ASSERT_EQ(h.status, 200u);
  const auto health = nlohmann::json::parse(h.body);
  EXPECT_EQ(health["status"], "ok");
  EXPECT_TRUE(health["stream"].get<bool>());
  auto m = client().request("GET", "/v1/methods");
  ASSERT_EQ(m.status, 200u);
  const auto cli = run_talkhead("methods --json --model " + quote(fixture().model.string()));
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  auto expected = nlohmann::json::parse(cli.out);
  expected.erase("model");
  EXPECT_EQ(nlohmann::json::parse(m.body), expected);
  EXPECT_EQ(health["methods"], expected["methods"]);
}

TEST_F(Serve, CueFilesAreByteIdenticalToTalkheadCues) {
  const std::string name = "bbaf3s";
  const auto video = sentence_video(name);
  const std::string words = sentence_words(name), bytes = slurp(video);
  for (const std::string format : {"tsv", "json", "xml", "dat", "ovr"}) {
    const auto r = animate(bytes, "format=" + format + "&name=" + url_encode(video.string()) +
                                      "&transcript=" + url_encode(words));
    ASSERT_EQ(r.status, 200u) << format << ": " << r.body;
    const auto cli = run_talkhead("-q cues " + quote(video.string()) + " --transcript " + quote(words) +
                                  " --format " + format);
    ASSERT_EQ(cli.exit_code, 0) << cli.err;
    EXPECT_EQ(r.body, cli.out) << format;
  }
  // Following the model's mouth: as `cues --model`.
  const auto r = animate(bytes, "format=tsv&cues=model&transcript=" + url_encode(words));
  const auto cli = run_talkhead("-q cues " + quote(video.string()) + " --transcript " + quote(words) +
                                " --model " + quote(fixture().model.string()));
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(r.body, cli.out);
}

TEST_F(Serve, Mp4AndMouthAreByteIdenticalToSynth) {
  const std::string name = "bbal6n";
  const auto video = sentence_video(name);
  const std::string words = sentence_words(name), bytes = slurp(video);
  const auto dir = temp_dir("serve-synth");
  const auto cli = run_talkhead("-q synth --model " + quote(fixture().model.string()) + " " +
                                quote(video.string()) + " --transcript " + quote(words) + " --export mouth -o " +
                                quote((dir / "out").string()));
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  const auto mp4 = animate(bytes, "format=mp4&transcript=" + url_encode(words));
  ASSERT_EQ(mp4.status, 200u) << mp4.body;
  EXPECT_EQ(mp4.headers.at("content-type"), "video/mp4");
  EXPECT_TRUE(mp4.body == slurp(dir / "out/video.mp4")) << "video.mp4 differs (" << mp4.body.size() << " bytes)";
  const auto mouth = animate(bytes, "format=mouth&transcript=" + url_encode(words));
  ASSERT_EQ(mouth.status, 200u) << mouth.body;
  EXPECT_EQ(mouth.body, slurp(dir / "out/mouth.json"));
}

TEST_F(Serve, FramesHoldEveryFrameOfTheSynthesis) {
  const std::string name = "bbal8p";
  const auto video = sentence_video(name);
  const std::string words = sentence_words(name);
  const auto r = animate(slurp(video), "format=frames&method=dnn-window&transcript=" + url_encode(words));
  ASSERT_EQ(r.status, 200u) << r.body;
  const auto j = nlohmann::json::parse(r.body);
  const auto dir = temp_dir("serve-frames");
  const auto cli = run_talkhead("-q synth --model " + quote(fixture().model.string()) + " " +
                                quote(video.string()) + " --method dnn-window --transcript " + quote(words) +
                                " -o " + quote((dir / "out").string()));
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  const auto summary = nlohmann::json::parse(cli.out);
  EXPECT_EQ(j["frames"], summary["frames"]);
  EXPECT_EQ(j["method"], "dnn-window");
  EXPECT_EQ(j["method_chosen_by"], "--method");
  ASSERT_EQ(j["data"].size(), j["frames"].get<std::size_t>());
  for (const auto& f : j["data"]) {
    ASSERT_EQ(f["landmarks"].size(), j["landmark_ids"].size());
    ASSERT_EQ(f["cue"].get<std::string>().size(), 1u);
  }
  // The mouth opens and closes: the frames are not all one shape.
  std::set<std::string> cues;
  for (const auto& f : j["data"]) cues.insert(f["cue"].get<std::string>());
  EXPECT_GE(cues.size(), 3u);
}

TEST_F(Serve, StreamGivesTheFramesOfTalkheadStream) {
  const std::string pcm = slurp(fixture().pcm);
  ASSERT_GT(pcm.size(), 16000u);
  const auto cli = run_talkhead("stream --model " + quote(fixture().model.string()), fixture().pcm);
  ASSERT_EQ(cli.exit_code, 0) << cli.err;
  StreamClient s("127.0.0.1", port(), "/v1/stream");
  // In uneven pieces, none of a whole frame's size: the frames may not depend on the cuts.
  for (std::size_t at = 0; at < pcm.size();) {
    const std::size_t n = std::min<std::size_t>(pcm.size() - at, 2 * 777);
    s.send_binary(pcm.substr(at, n));
    at += n;
  }
  s.send_text(R"({"end": true})");
  std::string got;
  while (auto m = s.read()) {
    auto j = nlohmann::json::parse(*m);
    ASSERT_TRUE(j.contains("processing_ms"));
    EXPECT_GE(j["processing_ms"].get<double>(), 0.0);
    const auto cut = m->rfind(",\"processing_ms\"");
    got += m->substr(0, cut) + "}\n";
  }
  EXPECT_EQ(s.close_code(), 1000);
  EXPECT_EQ(got, cli.out);
}

TEST_F(Serve, BadStreamsAreClosedWithACodeAndAReason) {
  {
    StreamClient s("127.0.0.1", port(), "/v1/stream");
    s.send_text("hello");
    while (s.read()) {
    }
    EXPECT_EQ(s.close_code(), 1008);
    EXPECT_NE(s.close_reason().find("end"), std::string::npos);
  }
  {
    StreamClient s("127.0.0.1", port(), "/v1/stream");
    s.send_binary(std::string(3, '\0'));
    while (s.read()) {
    }
    EXPECT_EQ(s.close_code(), 1007);
    EXPECT_NE(s.close_reason().find("odd-length"), std::string::npos);
  }
  {  // over --max-seconds 5: 6 s of samples
    StreamClient s("127.0.0.1", port(), "/v1/stream");
    const std::string second(32000, '\0');
    bool closed = false;
    for (int k = 0; k < 6 && !closed; ++k) {
      try {
        s.send_binary(second);
      } catch (const std::exception&) {
        closed = true;  // the server closed first
      }
    }
    while (s.read()) {
    }
    EXPECT_EQ(s.close_code(), 1008);
    EXPECT_NE(s.close_reason().find("over 5 s"), std::string::npos) << s.close_reason();
  }
  // An unknown method is refused before the upgrade.
  EXPECT_THROW(StreamClient("127.0.0.1", port(), "/v1/stream?method=dnn-window"), std::runtime_error);
}

// A stream whose client sends nothing ends after the idle timeout (3 s here): it holds a slot.
TEST_F(Serve, ASilentStreamIsClosed) {
  StreamClient s("127.0.0.1", port(), "/v1/stream");
  const auto t0 = std::chrono::steady_clock::now();
  bool ended = false;
  try {
    ended = !s.read();  // no frame can come: the read ends when the server drops the stream
  } catch (const std::runtime_error&) {
    ended = true;
  }
  EXPECT_TRUE(ended);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
}

TEST_F(Serve, StreamsBeyondTheLimitAreRefused) {
  StreamClient a("127.0.0.1", port(), "/v1/stream"), b("127.0.0.1", port(), "/v1/stream");
  try {
    StreamClient c("127.0.0.1", port(), "/v1/stream");
    FAIL() << "a third stream was accepted with --max-streams 2";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("503"), std::string::npos) << e.what();
  }
}

TEST_F(Serve, BadRequestsGetOneClearAnswer) {
  const std::string good = slurp(sentence_video("bbaf3s"));
  expect_json_error(animate("this is not audio", "format=tsv&name=notes.txt"), 422, "notes.txt");
  const std::string wav = slurp(fixture().wav);
  expect_json_error(animate(wav.substr(0, 30), "format=tsv&name=cut.wav"), 422, "cut.wav");
  Audio six;
  six.samples.assign(6 * 16000, 0.1f);
  expect_json_error(animate(encode_wav(six), "format=tsv&name=six.wav"), 422, "six.wav");
  expect_json_error(animate(std::string(3u << 20, 'x'), "format=tsv"), 413, "--max-body");
  expect_json_error(animate(good, "format=tsv&transcript=" + url_encode("bin blue zzqxv")), 422, "zzqxv");
  expect_json_error(animate(good, "format=gif"), 400, "format");
  expect_json_error(animate(good, "method=no-such-method"), 400, "method");
  expect_json_error(animate(good, "cues=maybe"), 400, "cues");
  expect_json_error(animate("", "format=tsv"), 400, "body");
  expect_json_error(client().request("GET", "/v1/animate"), 405, "POST");
  expect_json_error(client().request("GET", "/v1/no-such-thing"), 404, "/v1/no-such-thing");
  expect_json_error(client().request("GET", "/../etc/passwd"), 400, "..");
  expect_json_error(client().request("GET", "/v1/samples/..%2F..%2Fetc"), 400, "..");
  expect_json_error(client().request("GET", "/.hidden"), 404, "no file");
}

// Another site's page may not drive the server (a loopback server has no token).
TEST_F(Serve, PagesOfAnotherOriginAreRefused) {
  const std::string host = "127.0.0.1:" + std::to_string(port());
  expect_json_error(client().request("GET", "/v1/health", "", {{"Origin", "http://evil.example"}}), 403, "origin");
  EXPECT_EQ(client().request("GET", "/v1/health", "", {{"Origin", "http://" + host}, {"Host", host}}).status, 200u);
  EXPECT_THROW(StreamClient("127.0.0.1", port(), "/v1/stream", {{"Origin", "http://evil.example"}}),
               std::runtime_error);
  EXPECT_EQ(client().request("GET", "/", "", {{"Origin", "http://evil.example"}}).status, 200u)
      << "the page itself holds nothing and is served to anyone";
}

TEST_F(Serve, SamplesAreTheCorpusSentences) {
  const auto list = nlohmann::json::parse(client().request("GET", "/v1/samples").body);
  ASSERT_GE(list["samples"].size(), 10u);
  EXPECT_NE(list["attribution"].get<std::string>().find("CC BY 4.0"), std::string::npos);
  const std::string name = list["samples"][0]["name"];
  EXPECT_EQ(list["samples"][0]["transcript"], sentence_words(name));
  const auto media = client().request("GET", "/v1/samples/" + name);
  ASSERT_EQ(media.status, 200u);
  EXPECT_TRUE(media.body == slurp(sentence_video(name)));
}

// A client sending a byte a second is dropped by the read timeout (2 s here).
TEST_F(Serve, ASlowClientIsDropped) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_port = htons(port());
  ::inet_pton(AF_INET, "127.0.0.1", &at.sin_addr);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&at), sizeof at), 0);
  const std::string request = "GET /v1/health HTTP/1.1\r\nHost: x\r\n";
  bool dropped = false;
  for (std::size_t i = 0; i < request.size() && !dropped; ++i) {
    if (::send(fd, &request[i], 1, MSG_NOSIGNAL) != 1) dropped = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    char c;
    if (::recv(fd, &c, 1, MSG_DONTWAIT) == 0) dropped = true;  // the server closed
  }
  ::close(fd);
  EXPECT_TRUE(dropped) << "a client sending 2 bytes a second kept its connection for " << request.size() / 2 << " s";
}

TEST(ServeStart, ANonLoopbackHostNeedsAToken) {
  const auto r = run_talkhead("serve --model " + quote(fixture().model.string()) + " --host 0.0.0.0 --port 0");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--token"), std::string::npos) << r.err;
}

TEST(ServeToken, EveryApiRequestNeedsTheToken) {
  const auto log = temp_dir("serve-token") / "server.log";
  ServerProcess server(fixture().model, {"--token", "s3cret"}, log);
  HttpClient c("127.0.0.1", server.port());
  expect_json_error(c.request("GET", "/v1/health"), 401, "Bearer");
  expect_json_error(c.request("GET", "/v1/health", "", {{"Authorization", "Bearer wrong"}}), 401, "Bearer");
  EXPECT_EQ(c.request("GET", "/v1/health", "", {{"Authorization", "Bearer s3cret"}}).status, 200u);
  EXPECT_THROW(StreamClient("127.0.0.1", server.port(), "/v1/stream"), std::runtime_error);
  StreamClient ok("127.0.0.1", server.port(), "/v1/stream?token=s3cret");
  ok.send_text(R"({"end": true})");
  while (ok.read()) {
  }
  // No speech at all: the stream says so in its close.
  EXPECT_EQ(ok.close_code(), 1007);
  EXPECT_EQ(server.stop(), 0) << slurp(log);
}

// With --cors and a token: the preflight is answered without the token, the request needs it.
TEST(ServeCors, ThePreflightNeedsNoTokenAndTheRequestDoes) {
  const auto log = temp_dir("serve-cors") / "server.log";
  ServerProcess server(fixture().model, {"--token", "t0k", "--cors", "https://app.example"}, log);
  HttpClient c("127.0.0.1", server.port());
  const std::map<std::string, std::string> from_app{{"Origin", "https://app.example"}};
  const auto pre = c.request("OPTIONS", "/v1/animate", "", from_app);
  EXPECT_EQ(pre.status, 204u);
  EXPECT_EQ(pre.headers.at("access-control-allow-origin"), "https://app.example");
  EXPECT_NE(pre.headers.at("access-control-allow-headers").find("Authorization"), std::string::npos);
  expect_json_error(c.request("GET", "/v1/health", "", from_app), 401, "Bearer");
  auto with_token = from_app;
  with_token["Authorization"] = "Bearer t0k";
  const auto ok = c.request("GET", "/v1/health", "", with_token);
  EXPECT_EQ(ok.status, 200u);
  EXPECT_EQ(ok.headers.at("access-control-allow-origin"), "https://app.example");
  EXPECT_EQ(server.stop(), 0) << slurp(log);
}

// One worker and a queue of one: of four lines at once, two wait or run, the others are told
// to come back (503 with Retry-After) at once; the server goes on.
TEST(ServeQueue, RequestsBeyondTheQueueGet503) {
  const auto log = temp_dir("serve-queue") / "server.log";
  ServerProcess server(fixture().model, {"--workers", "1", "--queue", "1"}, log);
  const std::string body = slurp(sentence_video("bbaf3s"));
  std::vector<std::future<serve::HttpReply>> replies;
  for (int k = 0; k < 4; ++k)
    replies.push_back(std::async(std::launch::async, [&] {
      return HttpClient("127.0.0.1", server.port()).request("POST", "/v1/animate?format=mp4", body);
    }));
  int ok = 0, busy = 0;
  for (auto& f : replies) {
    const auto r = f.get();
    if (r.status == 200) ++ok;
    if (r.status == 503) {
      ++busy;
      EXPECT_EQ(r.headers.count("retry-after"), 1u);
    }
  }
  EXPECT_EQ(ok + busy, 4);
  EXPECT_GE(ok, 2);
  EXPECT_GE(busy, 1);
  EXPECT_EQ(server.stop(), 0) << slurp(log);
}

// SIGTERM while a line is animated: the line is answered, then the server exits 0 and leaves
// no scratch files.
TEST(ServeStop, SigtermLetsTheRequestInFlightFinish) {
  const auto log = temp_dir("serve-stop") / "server.log";
  ServerProcess server(fixture().model, {}, log);
  const std::string body = slurp(sentence_video("bbaf3s"));
  auto reply = std::async(std::launch::async, [&] {
    return HttpClient("127.0.0.1", server.port()).request("POST", "/v1/animate?format=mp4", body);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the line is being animated
  ::kill(server.pid(), SIGTERM);
  const auto r = reply.get();
  EXPECT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(r.headers.at("content-type"), "video/mp4");
  EXPECT_EQ(server.stop(0, 30), 0) << slurp(log);  // no second signal: wait for the exit
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    EXPECT_NE(e.path().filename().string().find("answer-" + std::to_string(server.pid()) + "-"), 0u) << e.path();
}

// A stream's client that never reads (so never answers the close frame) has 2 s to do so when
// the server stops, not the whole grace period: the stop still ends cleanly (exit 0).
TEST(ServeStop, AStreamThatNeverAnswersTheCloseDoesNotHoldTheStop) {
  const auto log = temp_dir("serve-stop-stream") / "server.log";
  ServerProcess server(fixture().model, {"--grace", "6"}, log);
  StreamClient deaf("127.0.0.1", server.port(), "/v1/stream");  // the handshake, then nothing
  EXPECT_EQ(server.stop(), 0) << slurp(log);
}

}  // namespace
}  // namespace talkhead::test
