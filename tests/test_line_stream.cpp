// The line source of `pavedem run --sensor-stream`: file, named pipe, TCP on 127.0.0.1 and standard input;
// partial and long lines; a destructor that returns while the writer is silent; specs that are refused.
// No test relies on a sleep for correctness: orderings that matter go through promises and wait().
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "pavedem/core/types.hpp"
#include "pavedem/fusion/line_stream.hpp"

using namespace std::chrono_literals;
using pavedem::InputError;
using pavedem::fusion::LineStream;
namespace fs = std::filesystem;

namespace {

using Lines = std::vector<LineStream::Line>;

/// Everything up to the end of the stream, or what came within `limit`.
Lines collect_to_end(LineStream& s, std::chrono::milliseconds limit = 5000ms) {
  Lines out;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!s.ended() && std::chrono::steady_clock::now() < deadline) {
    s.wait(200ms);
    s.drain(out);
  }
  return out;
}

std::vector<std::string> texts(const Lines& lines) {
  std::vector<std::string> t;
  for (const auto& l : lines) t.push_back(l.text);
  return t;
}

void expect_numbered(const Lines& lines) {
  for (std::size_t k = 0; k < lines.size(); ++k) EXPECT_EQ(lines[k].number, k + 1) << "line " << k;
}

void write_all(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ASSERT_GT(n, 0) << std::strerror(errno);
    done += static_cast<std::size_t>(n);
  }
}

int connect_loopback(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return -1;
  }
  return fd;
}

/// Destroys the stream and says how long that took.
std::chrono::milliseconds destroy_timed(std::unique_ptr<LineStream>& s) {
  const auto t0 = std::chrono::steady_clock::now();
  s.reset();
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
}

class LineStreamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "pavedem_line_stream_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string make_fifo() {
    const std::string path = (dir_ / "sensor.fifo").string();
    EXPECT_EQ(::mkfifo(path.c_str(), 0600), 0) << std::strerror(errno);
    return path;
  }
  std::string write_file(const std::string& name, const std::string& content) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << content;
    return path;
  }
  fs::path dir_;
};

/// Puts a pipe on standard input for one test and restores the original afterwards.
class StdinFromPipe {
 public:
  StdinFromPipe() {
    saved_ = ::dup(STDIN_FILENO);  // -1 when the test runs with stdin closed; restored as closed then
    int p[2];
    if (::pipe2(p, O_CLOEXEC) == 0) {
      ::dup2(p[0], STDIN_FILENO);
      ::close(p[0]);
      write_end_ = p[1];
    }
  }
  ~StdinFromPipe() {
    close_writer();
    if (saved_ >= 0) {
      ::dup2(saved_, STDIN_FILENO);
      ::close(saved_);
    } else {
      ::close(STDIN_FILENO);
    }
  }
  int writer() const { return write_end_; }
  void close_writer() {
    if (write_end_ >= 0) ::close(write_end_);
    write_end_ = -1;
  }

 private:
  int saved_ = -1, write_end_ = -1;
};

}  // namespace

TEST_F(LineStreamTest, RegularFileCrlfEmptyAndUnterminatedLines) {
  const auto path = write_file("rows.csv", "time,x\r\n0.0,1\n\n\r\n0.1,2\r\nlast,no newline");
  auto s = LineStream::open(path);
  EXPECT_EQ(s->describe(), "file " + path);
  EXPECT_EQ(s->port(), 0);
  const Lines lines = collect_to_end(*s);
  EXPECT_TRUE(s->ended());
  EXPECT_EQ(s->error(), "");
  EXPECT_EQ(texts(lines), (std::vector<std::string>{"time,x", "0.0,1", "", "", "0.1,2", "last,no newline"}));
  expect_numbered(lines);
  for (const auto& l : lines) EXPECT_FALSE(l.truncated);
}

TEST_F(LineStreamTest, EmptyFileEndsWithoutLines) {
  auto s = LineStream::open(write_file("empty.csv", ""));
  EXPECT_TRUE(collect_to_end(*s).empty());
  EXPECT_TRUE(s->ended());
  EXPECT_FALSE(s->wait(10ms));
}

TEST_F(LineStreamTest, LongLinesAreCutAndLaterLinesKeepTheirNumbers) {
  const std::size_t max = LineStream::kMaxLineBytes;
  const std::string exact(max, 'e');          // exactly the limit, sent with CRLF: kept whole
  const std::string over(max + 1, 'o');       // one byte over
  const std::string huge(3 * max + 17, 'h');  // spans many reads
  const std::string content = exact + "\r\n" + over + "\n" + "ok,1\n" + huge + "\n" + "ok,2\n" + huge;
  auto s = LineStream::open(write_file("long.csv", content));
  const Lines lines = collect_to_end(*s);
  ASSERT_EQ(lines.size(), 6u);
  expect_numbered(lines);
  EXPECT_EQ(lines[0].text, exact);
  EXPECT_FALSE(lines[0].truncated);
  EXPECT_EQ(lines[1].text, std::string(max, 'o'));
  EXPECT_TRUE(lines[1].truncated);
  EXPECT_EQ(lines[2].text, "ok,1");
  EXPECT_FALSE(lines[2].truncated);
  EXPECT_EQ(lines[3].text, std::string(max, 'h'));
  EXPECT_TRUE(lines[3].truncated);
  EXPECT_EQ(lines[4].text, "ok,2");
  EXPECT_EQ(lines[5].text, std::string(max, 'h'));  // the unterminated last line is cut too
  EXPECT_TRUE(lines[5].truncated);
  EXPECT_TRUE(s->ended());
}

TEST_F(LineStreamTest, FifoWriterWithPausesAndASplitLine) {
  const auto path = make_fifo();
  auto s = LineStream::open(path);  // no writer yet: must not block
  EXPECT_EQ(s->describe(), "named pipe " + path);
  std::promise<void> go;
  auto go_future = go.get_future();
  std::thread writer([&] {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);  // the reader is open, so this returns at once
    ASSERT_GE(fd, 0) << std::strerror(errno);
    write_all(fd, "row,1\npar");  // the second line is cut in the middle
    if (go_future.wait_for(10s) == std::future_status::ready) {
      write_all(fd, "tial,2\r\n");
      std::this_thread::sleep_for(5ms);  // a pause, as a sensor makes; nothing depends on its length
      write_all(fd, "row,3\nrow,");
      write_all(fd, "4");
    }
    ::close(fd);
  });

  Lines lines;
  ASSERT_TRUE(s->wait(5000ms));
  s->drain(lines);
  ASSERT_EQ(texts(lines), std::vector<std::string>{"row,1"});
  EXPECT_FALSE(s->wait(30ms));  // "par" is not a line until its '\n' comes
  EXPECT_FALSE(s->ended());
  go.set_value();
  const Lines rest = collect_to_end(*s);
  writer.join();
  lines.insert(lines.end(), rest.begin(), rest.end());
  EXPECT_EQ(texts(lines), (std::vector<std::string>{"row,1", "partial,2", "row,3", "row,4"}));
  expect_numbered(lines);
  EXPECT_TRUE(s->ended());
  EXPECT_EQ(s->error(), "");
}

TEST_F(LineStreamTest, FifoWithoutWriterOpensAndClosesPromptly) {
  const auto path = make_fifo();
  const auto t0 = std::chrono::steady_clock::now();
  auto s = LineStream::open(path);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  EXPECT_FALSE(s->wait(20ms));
  EXPECT_FALSE(s->ended());  // no writer yet is not the end
  EXPECT_LT(destroy_timed(s), 2000ms);
}

TEST_F(LineStreamTest, TcpPortZeroOneClientInChunks) {
  auto s = LineStream::open("tcp:0");
  ASSERT_NE(s->port(), 0);
  EXPECT_EQ(s->describe(), "tcp 127.0.0.1:" + std::to_string(s->port()));
  std::promise<void> go;
  auto go_future = go.get_future();
  std::thread client([&, port = s->port()] {
    const int fd = connect_loopback(port);
    ASSERT_GE(fd, 0) << std::strerror(errno);
    write_all(fd, "t,1\nt,");
    if (go_future.wait_for(10s) == std::future_status::ready) {
      write_all(fd, "2\r\n");
      write_all(fd, "t,3\n\nt,5");
    }
    ::close(fd);
  });

  Lines lines;
  ASSERT_TRUE(s->wait(5000ms));
  s->drain(lines);
  ASSERT_EQ(texts(lines), std::vector<std::string>{"t,1"});
  // One client only: the listener closed when it accepted the first.
  const int second = connect_loopback(s->port());
  const int second_errno = errno;
  EXPECT_LT(second, 0);
  if (second >= 0)
    ::close(second);
  else
    EXPECT_EQ(second_errno, ECONNREFUSED);
  go.set_value();
  const Lines rest = collect_to_end(*s);
  client.join();
  lines.insert(lines.end(), rest.begin(), rest.end());
  EXPECT_EQ(texts(lines), (std::vector<std::string>{"t,1", "t,2", "t,3", "", "t,5"}));
  expect_numbered(lines);
  EXPECT_TRUE(s->ended());
  EXPECT_EQ(s->error(), "");
}

TEST_F(LineStreamTest, TcpLoopbackSpellings) {
  auto a = LineStream::open("tcp://127.0.0.1:0");
  EXPECT_NE(a->port(), 0);
  auto b = LineStream::open("tcp://localhost:0");
  EXPECT_NE(b->port(), 0);
  EXPECT_EQ(b->describe(), "tcp 127.0.0.1:" + std::to_string(b->port()));
}

TEST_F(LineStreamTest, TcpConnectionResetEndsWithAnError) {
  auto s = LineStream::open("tcp:0");
  const int fd = connect_loopback(s->port());
  ASSERT_GE(fd, 0) << std::strerror(errno);
  write_all(fd, "r,1\n");
  Lines lines;
  ASSERT_TRUE(s->wait(5000ms));  // so the server has accepted and read before the reset
  s->drain(lines);
  const linger hard{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
  ::close(fd);  // sends RST rather than FIN
  const Lines rest = collect_to_end(*s);
  EXPECT_TRUE(rest.empty());
  EXPECT_TRUE(s->ended());
  EXPECT_NE(s->error().find("reset"), std::string::npos) << s->error();
  EXPECT_EQ(texts(lines), std::vector<std::string>{"r,1"});
}

TEST_F(LineStreamTest, TcpWithoutClientOrWithASilentClientClosesPromptly) {
  auto s = LineStream::open("tcp:0");
  EXPECT_FALSE(s->wait(20ms));
  EXPECT_LT(destroy_timed(s), 2000ms);

  s = LineStream::open("tcp:0");
  const int fd = connect_loopback(s->port());
  ASSERT_GE(fd, 0);
  EXPECT_FALSE(s->wait(20ms));
  EXPECT_FALSE(s->ended());
  EXPECT_LT(destroy_timed(s), 2000ms);
  ::close(fd);
}

TEST_F(LineStreamTest, PortInUseIsAnInputError) {
  auto first = LineStream::open("tcp:0");
  try {
    LineStream::open("tcp:" + std::to_string(first->port()));
    FAIL() << "a second listener on the same port was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(first->port())),
              std::string::npos)
        << e.what();
  }
}

TEST_F(LineStreamTest, StandardInputFromAPipe) {
  StdinFromPipe in;
  ASSERT_GE(in.writer(), 0);
  auto s = LineStream::open("-");
  EXPECT_EQ(s->describe(), "standard input");
  write_all(in.writer(), "s,1\ns,");
  ASSERT_TRUE(s->wait(5000ms));
  write_all(in.writer(), "2\ns,3");
  in.close_writer();
  Lines lines;
  s->drain(lines);
  const Lines rest = collect_to_end(*s);
  lines.insert(lines.end(), rest.begin(), rest.end());
  EXPECT_EQ(texts(lines), (std::vector<std::string>{"s,1", "s,2", "s,3"}));
  expect_numbered(lines);
  EXPECT_TRUE(s->ended());
  s.reset();
  EXPECT_GE(::fcntl(STDIN_FILENO, F_GETFD), 0);  // standard input is not ours to close
}

TEST_F(LineStreamTest, StandardInputWithASilentWriterClosesPromptly) {
  StdinFromPipe in;
  ASSERT_GE(in.writer(), 0);
  auto s = LineStream::open("-");
  EXPECT_FALSE(s->wait(20ms));
  EXPECT_FALSE(s->ended());
  EXPECT_LT(destroy_timed(s), 2000ms);
}

TEST_F(LineStreamTest, BadSpecsAreInputErrors) {
  const auto expect_refused = [](const std::string& spec, const std::string& says) {
    try {
      LineStream::open(spec);
      ADD_FAILURE() << "'" << spec << "' was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << spec << ": " << e.what();
    }
  };
  expect_refused("", "is empty");
  expect_refused("tcp:99999", "port '99999' is not a number in 0..65535");
  expect_refused("tcp:", "port '' is not a number");
  expect_refused("tcp:50x", "port '50x'");
  expect_refused("tcp:-1", "port '-1'");
  expect_refused("tcp://10.0.0.1:5000", "binds 127.0.0.1 only, so host '10.0.0.1' is refused");
  expect_refused("tcp://0.0.0.0:5000", "host '0.0.0.0' is refused");
  expect_refused("tcp://127.0.0.1", "give tcp:PORT or tcp://127.0.0.1:PORT");
  expect_refused((dir_ / "missing.fifo").string(), "no such file or named pipe");
  expect_refused(dir_.string(), "is a directory");
  expect_refused("/dev/null", "neither a regular file nor a named pipe");
}
