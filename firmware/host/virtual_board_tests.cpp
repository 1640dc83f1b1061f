// The virtual board as a program on its pty (ctest): what its main() promises. A new
// connection forgets the old one's half line and replies; a host that does not read never
// stops the board (replies dropped and counted, the 100 Hz tick on time); in lockstep one tick
// per accepted frame, the trace with the contract's columns.
//   fb_virtual_board_tests <path of fb_virtual_board>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <string>
#include <vector>

#include "fb_core.h"

#include "check.h"

static const char* g_exe = nullptr;

struct Board {
  pid_t pid = -1;
  std::string port;
};

static Board start(const std::vector<std::string>& flags) {
  int out[2];
  if (pipe(out) != 0) return {};
  Board b;
  b.pid = fork();
  if (b.pid == 0) {
    dup2(out[1], 1);
    close(out[0]);
    std::vector<char*> argv{const_cast<char*>(g_exe)};
    for (const auto& f : flags) argv.push_back(const_cast<char*>(f.c_str()));
    argv.push_back(nullptr);
    execv(g_exe, argv.data());
    _exit(127);
  }
  close(out[1]);
  char line[256] = {0};
  FILE* f = fdopen(out[0], "r");
  if (fgets(line, sizeof line, f) != nullptr && strncmp(line, "PORT ", 5) == 0) {
    b.port = std::string(line + 5, strcspn(line + 5, "\n"));
  }
  fclose(f);
  return b;
}

static void stop(Board& b) {
  kill(b.pid, SIGTERM);
  int status = 0;
  waitpid(b.pid, &status, 0);
}

static int open_port(const std::string& port) {
  const int fd = open(port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  termios t{};
  tcgetattr(fd, &t);
  cfmakeraw(&t);
  tcsetattr(fd, TCSANOW, &t);
  return fd;
}

static double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// What arrives within ms (or up to the first n newlines)
static std::string read_for(int fd, int ms, int lines = 1 << 30) {
  std::string s;
  const double end = now_s() + ms * 1e-3;
  while (now_s() < end && lines > 0) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 10) <= 0) continue;
    char buf[4096];
    const ssize_t r = read(fd, buf, sizeof buf);
    for (ssize_t i = 0; i < r; ++i) lines -= buf[i] == '\n';
    if (r > 0) s.append(buf, size_t(r));
  }
  return s;
}

static void put(int fd, const std::string& s) {
  for (size_t off = 0; off < s.size();) {
    const ssize_t w = write(fd, s.data() + off, s.size() - off);
    if (w > 0) off += size_t(w);
    else usleep(1000);
  }
}

static std::string ck(const std::string& s) {
  char b[8];
  snprintf(b, sizeof b, "*%02X", fb::xor_checksum(s.data(), s.size()));
  return s + b + "\n";
}

static std::string ask(int fd, const std::string& line) {
  put(fd, line);
  return read_for(fd, 2000, 1);
}

static bool whole_lines(const std::string& s) {  // every line "...*HH\n" with a right checksum
  for (size_t a = 0, b; a < s.size(); a = b + 1) {
    b = s.find('\n', a);
    if (b == std::string::npos || b < a + 4 || s[b - 3] != '*') return false;
    if (strtoul(s.substr(b - 2, 2).c_str(), nullptr, 16) != fb::xor_checksum(s.data() + a, b - 3 - a))
      return false;
  }
  return true;
}

static long field(const std::string& status, const char* name) {
  const size_t at = status.find(std::string(" ") + name + "=");
  return at == std::string::npos ? -1 : atol(status.c_str() + at + strlen(name) + 2);
}

static void test_reconnect() {
  Board b = start({"--lockstep"});
  CHECK(!b.port.empty());
  int fd = open_port(b.port);
  put(fd, "STATUS\nSTATUS\nHEL");  // replies never read, a half line, then the client goes
  usleep(300000);
  close(fd);
  usleep(300000);  // the board sees the hang-up
  fd = open_port(b.port);
  const std::string stale = read_for(fd, 200);
  CHECK(stale.empty());  // nothing of the old connection's
  if (!stale.empty()) fprintf(stderr, "stale: %s\n", stale.c_str());
  const std::string r = ask(fd, "LO 1\n");
  CHECK(r.rfind("ERR 3 UNKNOWN LO ", 0) == 0);  // "HEL" was forgotten, not glued to "LO 1"
  CHECK(ask(fd, "HELLO 1\n").rfind("OK HELLO 1 flyingbelt", 0) == 0);
  close(fd);
  stop(b);
}

static void test_host_not_reading() {
  char trace[] = "/tmp/fb_vb_trace_XXXXXX";
  close(mkstemp(trace));
  Board b = start({"--trace", trace});  // real time
  const int fd = open_port(b.port);
  const double t0 = now_s();
  for (int i = 0; i < 3000; ++i) put(fd, "STATUS\n");  // about 900 kB of replies, unread
  usleep(1000000);
  const std::string got = read_for(fd, 500);
  CHECK(whole_lines(got));  // what got out came out whole
  const std::string st = ask(fd, "STATUS\n");
  CHECK(st.rfind("OK STATUS", 0) == 0);
  const long dropped = field(st, "dropped");
  CHECK(dropped > 0);
  // every STATUS reply either arrived or was counted as dropped
  const size_t arrived = size_t(std::count(got.begin(), got.end(), '\n'));
  CHECK(arrived < 3000 && dropped >= long(3000 - arrived) * 200);
  stop(b);
  const double seconds = now_s() - t0;
  FILE* f = fopen(trace, "r");
  int rows = -1;
  for (char line[256]; f != nullptr && fgets(line, sizeof line, f) != nullptr;) ++rows;
  if (f != nullptr) fclose(f);
  unlink(trace);
  printf("not reading: %zu of 3000 replies arrived, %ld bytes dropped, %d ticks in %.2f s\n",
         arrived, dropped, rows, seconds);
  CHECK(rows >= int(seconds * 100 * 0.75));  // the tick kept its 100 Hz
}

static void test_lockstep_trace() {
  char trace[] = "/tmp/fb_vb_trace_XXXXXX";
  close(mkstemp(trace));
  Board b = start({"--lockstep", "--trace", trace});
  const int fd = open_port(b.port);
  CHECK(ask(fd, ck("HOME")).rfind("OK HOME", 0) == 0);
  CHECK(field(ask(fd, "STATUS\n"), "pos") == 0);  // homing ran to its end
  for (int k = 0; k < 5; ++k) CHECK(ask(fd, ck("T " + std::to_string(k) + " 36")).rfind("OK T", 0) == 0);
  CHECK(ask(fd, ck("T 5 nan")).rfind("ERR 5", 0) == 0);  // refused: no tick
  close(fd);
  stop(b);
  FILE* f = fopen(trace, "r");
  std::vector<std::string> rows;
  for (char line[256]; f != nullptr && fgets(line, sizeof line, f) != nullptr;) rows.push_back(line);
  if (f != nullptr) fclose(f);
  unlink(trace);
  CHECK(!rows.empty() && rows[0] == "t_s,target_steps,shaped_steps,motor_steps,turns\n");
  CHECK(rows.size() > 7);
  if (rows.size() > 7) {
    double t[2], target = 0;
    sscanf(rows[rows.size() - 2].c_str(), "%lf", &t[0]);
    sscanf(rows.back().c_str(), "%lf,%lf", &t[1], &target);
    CHECK(fabs(t[1] - t[0] - 0.01) < 1e-9);  // one 10 ms tick per frame
    CHECK(target == 1000.0);                 // 36° = 1000 steps
  }
}

int main(int argc, char** argv) {
  if (argc < 2) return fprintf(stderr, "usage: %s <fb_virtual_board>\n", argv[0]), 2;
  g_exe = argv[1];
  signal(SIGPIPE, SIG_IGN);
  test_reconnect();
  test_host_not_reading();
  test_lockstep_trace();
  printf("virtual_board: %d checks, %d failed\n", g_checks, g_failed);
  return g_failed == 0 ? 0 : 1;
}
