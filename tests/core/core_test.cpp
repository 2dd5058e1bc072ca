#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/binary.hpp"
#include "core/error.hpp"
#include "core/text.hpp"
#include "test_paths.hpp"

using namespace talkhead;

TEST(AtomicFile, CommitReplacesTargetAndLeavesNoTemporary) {
  auto dir = test::temp_dir("core");
  write_file_atomic(dir / "a.txt", "hello");
  EXPECT_EQ(read_file(dir / "a.txt"), "hello");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
}

TEST(AtomicFile, UncommittedWriteLeavesNothing) {
  auto dir = test::temp_dir("core");
  {
    AtomicFile f(dir / "b.txt");
    std::ofstream(f.temp_path()) << "partial";
    EXPECT_TRUE(std::filesystem::exists(f.temp_path()));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(AtomicFile, WriteIntoMissingDirectoryIsInputError) {
  EXPECT_THROW(write_file_atomic("/nonexistent-dir/x.txt", "x"), InputError);
}

// The child is stopped while two writes are open, from the main thread and from another;
// the handler must remove both temporaries, leave no target, and exit with 128 + signal.
TEST(AtomicFile, SignalRemovesOpenTemporariesAndExits) {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    auto dir = test::temp_dir("core-signal-" + std::to_string(sig));
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      std::signal(sig, SIG_DFL);  // as for an interactive user (a CI shell may ignore SIGINT)
      install_signal_cleanup();
      AtomicFile a(dir / "a.bin");
      std::ofstream(a.temp_path()) << "half of a";
      std::thread writer([&] {
        AtomicFile b(dir / "b.bin");
        std::ofstream(b.temp_path()) << "half of b";
        ::kill(::getpid(), sig);
        for (;;) ::pause();
      });
      writer.join();
      ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 0);
  }
}

// nohup's promise holds: a signal ignored before the handlers are installed stays ignored.
TEST(AtomicFile, SignalIgnoredAtStartStaysIgnored) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGHUP, SIG_IGN);
    install_signal_cleanup();
    ::kill(::getpid(), SIGHUP);
    ::_exit(7);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 7);
}

TEST(ReadFile, MissingAndDirectoryAreInputErrors) {
  try {
    read_file("/no/such/file");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/no/such/file");
  }
  EXPECT_THROW(read_file("/"), InputError);
}

TEST(Text, ParseDoubleIsStrict) {
  EXPECT_EQ(parse_double("1.5"), 1.5);
  EXPECT_EQ(parse_double(" -2e3 "), -2000.0);
  EXPECT_FALSE(parse_double("1.5x"));
  EXPECT_FALSE(parse_double(""));
  EXPECT_FALSE(parse_double("nan"));
  EXPECT_FALSE(parse_double("inf"));
  EXPECT_FALSE(parse_double("1e999"));
  EXPECT_EQ(parse_int("42"), 42);
  EXPECT_FALSE(parse_int("4.2"));
}

TEST(Text, SplitAndLines) {
  EXPECT_EQ(split_ws("  a \t b  c "), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(split("a,,b", ','), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(lines_of("x\r\ny\n"), (std::vector<std::string>{"x", "y"}));
}

TEST(Text, Utf8Validation) {
  EXPECT_TRUE(is_valid_utf8("plain"));
  EXPECT_TRUE(is_valid_utf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"));
  EXPECT_FALSE(is_valid_utf8("\xff\xfe"));
  EXPECT_FALSE(is_valid_utf8("caf\xc3"));
  EXPECT_FALSE(is_valid_utf8("\xe2\x82"));
}

TEST(Text, Fnv1aKnownValues) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
}

TEST(Error, RequireFinite) {
  EXPECT_NO_THROW(require_finite(1.0, "x", "y"));
  EXPECT_THROW(require_finite(std::nan(""), "x", "y"), InputError);
}

// Fixed-shape targets accept only their shape: an empty or 2 x 3 matrix read where a row
// vector or a two-column shape is expected is a clean error, not undefined behaviour (found by
// fuzz_model_content in an SGPDM mean).
TEST(BinaryRecords, MatricesMustFitTheirTargetsShape) {
  BinaryWriter w;
  w.put_matrix(Eigen::MatrixXd(0, 0));
  w.put_matrix(Eigen::MatrixXd::Ones(2, 3));
  w.put_matrix(Eigen::RowVectorXd::Ones(4));
  w.put_matrix(Eigen::MatrixXd::Ones(5, 2));
  std::string record;
  write_record(record, "TESTREC", 1, w.bytes());
  std::size_t pos = 0;
  BinaryReader r = read_record(record, pos, "TESTREC", 1, "x.bin", "test record");
  Eigen::RowVectorXd row;
  EXPECT_THROW(r.matrix_into(row), InputError);  // 0 x 0
  Eigen::Matrix<double, Eigen::Dynamic, 2> two;
  EXPECT_THROW(r.matrix_into(two), InputError);  // 2 x 3
  r.matrix_into(row);
  EXPECT_EQ(row.size(), 4);
  r.matrix_into(two);
  EXPECT_EQ(two.rows(), 5);
}

TEST(OpenFile, ReadsAtOffsetsTheFileItOpened) {
  auto dir = test::temp_dir("open-file");
  write_file_atomic(dir / "f.bin", "0123456789");
  const OpenFile f(dir / "f.bin");
  EXPECT_EQ(f.size(), 10u);
  EXPECT_EQ(f.read(3, 4), "3456");
  EXPECT_EQ(MappedFile(f).bytes(), "0123456789");
  write_file_atomic(dir / "f.bin", "replaced");  // renamed over: the opened file stays readable
  EXPECT_EQ(f.read(0, 10), "0123456789");
  EXPECT_THROW(f.read(8, 5), InputError);  // past its end
  EXPECT_THROW(OpenFile(dir / "missing.bin"), InputError);
  EXPECT_THROW(OpenFile{dir}, InputError);
}
