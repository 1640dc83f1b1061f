// The virtual board: the firmware core with a simulated clock, stepper and hall sensor,
// speaking the protocol on a pseudo-terminal, its "flash" a file.
//
//   fb_virtual_board [--flash FILE] [--link PATH] [--lockstep] [--trace FILE]
//
// Prints "PORT <pty>" as its first line, then runs until killed. --link makes PATH a symlink
// to the pty (a stable name across restarts). --lockstep advances the clock by one 10 ms tick
// per target frame (T) instead of in real time, for fast, deterministic tests. --trace writes
// "t_s,target_steps,shaped_steps,motor_steps" every tick.
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <string>

#include "fb_core.h"
#include "file_flash.h"
#include "sim_stepper.h"

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int) { g_stop = 1; }

static double now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

int main(int argc, char** argv) {
  std::string flash_path, link_path, trace_path;
  bool lockstep = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--flash" && i + 1 < argc) flash_path = argv[++i];
    else if (a == "--link" && i + 1 < argc) link_path = argv[++i];
    else if (a == "--trace" && i + 1 < argc) trace_path = argv[++i];
    else if (a == "--lockstep") lockstep = true;
    else {
      fprintf(stderr, "usage: %s [--flash FILE] [--link PATH] [--lockstep] [--trace FILE]\n",
              argv[0]);
      return 2;
    }
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) {
    perror("pty");
    return 1;
  }
  const char* slave = ptsname(master);
  {  // raw mode on the slave side so that nothing echoes or translates
    const int s = open(slave, O_RDWR | O_NOCTTY);
    termios t{};
    tcgetattr(s, &t);
    cfmakeraw(&t);
    tcsetattr(s, TCSANOW, &t);
    close(s);
  }
  if (!link_path.empty()) {
    unlink(link_path.c_str());
    if (symlink(slave, link_path.c_str()) != 0) perror("symlink");
  }
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  printf("PORT %s\n", link_path.empty() ? slave : link_path.c_str());
  fflush(stdout);

  fb::FileFlash flash(flash_path);
  fb::SimStepper stepper;
  static fb::Controller ctl(&stepper, &flash);  // static: the core's buffers are large
  ctl.boot();
  FILE* trace = trace_path.empty() ? nullptr : fopen(trace_path.c_str(), "w");
  if (trace != nullptr) fprintf(trace, "t_s,target_steps,shaped_steps,motor_steps\n");
  double sim_t = 0.0, next_tick = now_s();
  char line[fb::kMaxLine + 1];
  size_t len = 0;
  bool overflow = false;
  char reply[512];
  auto tick = [&]() {
    ctl.tick(fb::kTickSeconds);
    sim_t += fb::kTickSeconds;
    if (trace != nullptr)
      fprintf(trace, "%.2f,%ld,%.4f,%ld\n", sim_t, long(ctl.target_steps()),
              double(ctl.shaped_steps()), long(stepper.position()));
  };
  while (!g_stop) {
    pollfd p{master, POLLIN, 0};
    const double wait = lockstep ? 0.05 : next_tick - now_s();
    poll(&p, 1, wait > 0 ? int(wait * 1000) + 1 : 0);
    uint8_t buf[256];
    const ssize_t got = read(master, buf, sizeof buf);
    if (got < 0 && errno == EIO) usleep(2000);  // no client on the pty right now
    for (ssize_t i = 0; i < got; ++i) {
      const char c = char(buf[i]);
      if (c == '\n') {
        if (overflow) {
          snprintf(reply, sizeof reply, "ERR 2 TOO_LONG - line longer than the limit");
          const size_t n = strlen(reply);
          snprintf(reply + n, sizeof reply - n, "*%02X", fb::xor_checksum(reply, n));
        } else {
          ctl.handle_line(line, len, reply, sizeof reply);
          if (lockstep && len > 2 && line[0] == 'T' && line[1] == ' ' &&
              strncmp(reply, "OK", 2) == 0)
            tick();
          if (lockstep && strncmp(line, "HOME", 4) == 0)
            for (int k = 0; k < 6000 && ctl.state() == fb::State::kHoming; ++k) tick();
        }
        strcat(reply, "\n");
        for (size_t off = 0, n = strlen(reply); off < n;) {
          const ssize_t w = write(master, reply + off, n - off);
          if (w > 0) off += size_t(w);
          else if (errno == EAGAIN) usleep(200);
          else break;
        }
        len = 0;
        overflow = false;
      } else if (len < fb::kMaxLine) {
        line[len++] = c;
      } else {
        overflow = true;  // keep reading to the end of the line, then refuse it whole
      }
    }
    if (!lockstep) {
      for (int k = 0; k < 10 && now_s() >= next_tick; ++k) {
        tick();
        next_tick += fb::kTickSeconds;
      }
      if (now_s() > next_tick + 1.0) next_tick = now_s();  // never run a backlog
    }
  }
  if (trace != nullptr) fclose(trace);
  if (!link_path.empty()) unlink(link_path.c_str());
  return 0;
}
