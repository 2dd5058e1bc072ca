// The service's parts that need no model: the worker queue, the page's files, the host and
// token rules, the options' checks.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "cli_runner.hpp"
#include "core/error.hpp"
#include "serve/client.hpp"
#include "serve/server.hpp"
#include "serve/static_files.hpp"
#include "serve/work_queue.hpp"
#include "test_paths.hpp"

namespace talkhead::test {
namespace {

TEST(WorkQueue, RefusesBeyondItsCapacityAndRunsEveryJobItTook) {
  std::atomic<int> done{0};
  std::atomic<bool> release{false};
  {
    serve::WorkQueue q(1, 2);
    EXPECT_TRUE(q.try_submit([&] {
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ++done;
    }));
    while (q.pending() != 1 || done != 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    // The worker is busy: two may wait, the third is refused.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_TRUE(q.try_submit([&] { ++done; }));
    EXPECT_TRUE(q.try_submit([&] { ++done; }));
    EXPECT_FALSE(q.try_submit([&] { ++done; }));
    release = true;
  }  // the destructor lets the queued jobs run
  EXPECT_EQ(done, 3);
}

// Submitted back to back, before the idle worker can take the first: the second still has
// its place (one running or about to, one waiting), the third has none.
TEST(WorkQueue, CountsAJobNotYetTakenAsTheWorkersOwn) {
  std::atomic<bool> release{false};
  std::atomic<int> done{0};
  {
    serve::WorkQueue q(1, 1);
    const auto job = [&] {
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ++done;
    };
    for (int round = 0; round < 50 && !HasFailure(); ++round) {
      release = false;
      EXPECT_TRUE(q.try_submit(job)) << "round " << round;
      EXPECT_TRUE(q.try_submit(job)) << "round " << round;
      EXPECT_FALSE(q.try_submit(job)) << "round " << round;
      release = true;
      while (q.pending() != 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  EXPECT_EQ(done, 100);
}

TEST(WorkQueue, RunsJobsInOrderAndRefusesWhenClosed) {
  std::vector<int> order;
  std::mutex m;
  {
    serve::WorkQueue q(1, 10);
    for (int i = 0; i < 5; ++i)
      ASSERT_TRUE(q.try_submit([&, i] {
        std::lock_guard lock(m);
        order.push_back(i);
      }));
    q.close();
    EXPECT_FALSE(q.try_submit([] {}));
  }
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(StaticFiles, ServesOnlyPlainNamesOfKnownTypesFromItsFolder) {
  const auto dir = temp_dir("static");
  put(dir / "web/index.html", "<html></html>");
  put(dir / "web/app.js", "let x = 1;");
  put(dir / "web/.secret.js", "no");
  put(dir / "web/notes.md", "no");
  put(dir / "outside.html", "no");
  const auto root = dir / "web";
  auto index = serve::static_file(root, "/");
  EXPECT_EQ(index.status, 200u);
  EXPECT_EQ(index.body, "<html></html>");
  EXPECT_EQ(index.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(serve::static_file(root, "/app.js").content_type, "text/javascript; charset=utf-8");
  for (const char* p : {"/.secret.js", "/notes.md", "/../outside.html", "/sub/app.js", "/missing.js", "", "app.js",
                        "/app.js%00"})
    EXPECT_EQ(serve::static_file(root, p).status, 404u) << p;
  EXPECT_EQ(serve::static_file({}, "/").status, 404u);
}

TEST(ServerRules, LoopbackHostsAndTokens) {
  EXPECT_TRUE(serve::is_loopback("127.0.0.1"));
  EXPECT_TRUE(serve::is_loopback("127.1.2.3"));
  EXPECT_TRUE(serve::is_loopback("::1"));
  EXPECT_TRUE(serve::is_loopback("localhost"));
  EXPECT_FALSE(serve::is_loopback("0.0.0.0"));
  EXPECT_FALSE(serve::is_loopback("192.168.1.4"));
  EXPECT_FALSE(serve::is_loopback("example.com"));
  EXPECT_TRUE(serve::equal_in_constant_time("Bearer abc", "Bearer abc"));
  EXPECT_FALSE(serve::equal_in_constant_time("Bearer abc", "Bearer abd"));
  EXPECT_FALSE(serve::equal_in_constant_time("Bearer ab", "Bearer abc"));
  EXPECT_FALSE(serve::equal_in_constant_time("", "x"));
  EXPECT_TRUE(serve::equal_in_constant_time("", ""));
}

TEST(ServerRules, OptionsAreChecked) {
  serve::ServerOptions o;
  EXPECT_NO_THROW(o.validate());
  o.host = "0.0.0.0";
  EXPECT_THROW(o.validate(), InputError);
  o.token = "t";
  EXPECT_NO_THROW(o.validate());
  o.host = "not-an-address";
  EXPECT_THROW(o.validate(), InputError);
  o = {};
  o.workers = 0;
  EXPECT_THROW(o.validate(), InputError);
  o = {};
  o.web_root = temp_dir("no-page");
  EXPECT_THROW(o.validate(), InputError);
}

TEST(Client, UrlEncoding) {
  EXPECT_EQ(serve::url_encode("bin blue at f two now"), "bin%20blue%20at%20f%20two%20now");
  EXPECT_EQ(serve::url_encode("a&b=c/d"), "a%26b%3Dc%2Fd");
  EXPECT_EQ(serve::url_encode("A-z_0.9~"), "A-z_0.9~");
}

}  // namespace
}  // namespace talkhead::test
