// The virtual board: the ESP32 sketch itself (firmware/flyingbelt/flyingbelt.ino, its setup()
// and loop()) on the host. Its UART is a pseudo-terminal, its clock simulated, its motor a
// simulated stage with the hall sensor on the sketch's pin, its NVS a file.
//
//   fb_virtual_board [--flash FILE] [--link PATH] [--lockstep] [--trace FILE]
//
// Its two firmware slots are FILE.ota_0, FILE.ota_1 and FILE.otadata (RAM without --flash,
// lost at a restart: OR then boots the factory image again); at
// start the simulated boot loader picks the slot that runs (arduino/ota_board.h: a trial boot,
// the roll-back of one not validated, an image that does not verify never runs) and the factory
// image (this firmware's version) goes into ota_0 when nothing was ever flashed. esp_restart()
// (after OR) re-executes the program on the same pty: RAM is lost, the flash and the port stay,
// as on a board behind a USB-serial bridge. An image of another project boots but never answers
// (a firmware that does not speak this protocol), until the next power-on rolls it back.
//
// Prints "PORT <pty>" as its first line once it has booted, then runs until killed. --link
// makes PATH a symlink to the pty (a stable name across restarts). --lockstep advances the clock by one 10 ms tick
// per accepted target frame (T) and through homing after HOME, instead of in real time, for
// fast, deterministic tests. --trace writes "t_s,target_steps,shaped_steps,motor_steps,turns"
// every tick, steps unwrapped (value + turns·rev), motor_steps where the stage is at the tick's
// end.
//
// The UART is non-blocking both ways: what the host does not read stays in the sketch's
// bounded transmit ring until it is full, then the sketch drops and counts replies; nothing
// waits. When the pty's client goes away and a new one opens it, the half line and anything
// queued for the old client are forgotten (Controller::reset_link).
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

#include <algorithm>
#include <string>
#include <vector>

#include "fb_core.h"
#include "host_board.h"
#include "ota_board.h"

// the sketch (sketch.cpp)
void setup();
void loop();
extern fb::Controller controller;
extern AccelStepper motor;
extern char reply[];
extern uint32_t replies;
extern uint32_t last_tick_us;

namespace {

constexpr uint8_t kPinHall = 33;     // the sketch's hall-sensor pin: this board's wiring
constexpr uint64_t kTickUs = 10000;  // the sketch's tick
constexpr int kHomingTicks = 6000;   // lockstep: at most 60 s of homing

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

uint64_t wall_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return uint64_t(ts.tv_sec) * 1000000u + uint64_t(ts.tv_nsec) / 1000u;
}

struct Options {
  std::string flash, link, trace;
  bool lockstep = false;
  int master_fd = -1;  // after esp_restart(): the pty, kept open across exec
};

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--flash" && i + 1 < argc) o->flash = argv[++i];
    else if (a == "--link" && i + 1 < argc) o->link = argv[++i];
    else if (a == "--trace" && i + 1 < argc) o->trace = argv[++i];
    else if (a == "--lockstep") o->lockstep = true;
    else if (a == "--master-fd" && i + 1 < argc) o->master_fd = atoi(argv[++i]);
    else return false;
  }
  return true;
}

int open_pty(std::string* slave_name) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) return -1;
  *slave_name = ptsname(master);
  const int s = open(slave_name->c_str(), O_RDWR | O_NOCTTY);  // raw: no echo, no translation
  termios t{};
  tcgetattr(s, &t);
  cfmakeraw(&t);
  tcsetattr(s, TCSANOW, &t);
  close(s);
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  return master;
}

class Board {
 public:
  Board(int master, std::string slave, FILE* trace, bool lockstep)
      : master_(master), slave_(std::move(slave)), trace_(trace), lockstep_(lockstep) {}

  void step() {
    // sleep until input, or (real time) until the sketch's next tick is due
    const uint32_t since_tick = uint32_t(host_board::time_us()) - last_tick_us;
    const long wait_us = lockstep_ ? 50000 : long(kTickUs - std::min<uint64_t>(since_tick, kTickUs));
    const timespec timeout{0, client_ && inbox_.empty() ? wait_us * 1000 : 0};
    pollfd p{master_, POLLIN, 0};
    ppoll(&p, 1, &timeout, nullptr);
    receive();
    if (!client_) usleep(2000);  // nobody on the pty: no busy loop
    if (lockstep_) {
      pump_lockstep();
    } else {
      pump_realtime();
    }
    transmit();
  }

 private:
  // bytes from the pty into the inbox; EIO: no client; data or EAGAIN after EIO: a new one
  void receive() {
    uint8_t buf[1024];
    const ssize_t got = inbox_.size() < 65536 ? read(master_, buf, sizeof buf) : 0;
    if (got < 0 && errno == EIO) {
      if (client_) forget_unread();
      client_ = false;
      return;
    }
    if (!client_) {  // a new connection: what was half received or queued is for nobody
      client_ = true;
      controller.reset_link();
      host_board::serial_reset();
      inbox_.clear();
    }
    if (got > 0) inbox_.insert(inbox_.end(), buf, buf + got);
  }

  // The client went away: replies it did not read wait in the pty for whoever opens it next
  // (the kernel keeps them); open our side of the slave once to discard them.
  void forget_unread() {
    const int s = open(slave_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (s >= 0) tcflush(s, TCIFLUSH), close(s);
  }

  // the wire: the inbox into the UART's receive ring as far as it has room
  void to_uart(size_t max) {
    const size_t n = host_board::serial_receive(inbox_.data(), std::min(inbox_.size(), max));
    inbox_.erase(inbox_.begin(), inbox_.begin() + long(n));
  }

  void run_loop() {  // one pass of the sketch's loop(), and the trace row if it ticked
    const uint32_t before = last_tick_us;
    loop();
    if (last_tick_us != before && trace_ != nullptr) write_trace();
  }

  void tick() {  // lockstep: one 10 ms tick
    host_board::set_time_us(host_board::time_us() + kTickUs);
    run_loop();
  }

  void pump_realtime() {
    const uint64_t wall = wall_us() - start_us_;
    uint64_t now = host_board::time_us();
    if (wall > now + 1000000u) start_us_ += wall - now;  // stalled for a second: no backlog
    const uint64_t target = wall_us() - start_us_;
    do {
      now += target > now ? (target - now < kTickUs ? target - now : kTickUs) : 0;
      host_board::set_time_us(now);
      to_uart(inbox_.size());
      do run_loop(); while (host_board::serial_rx_pending() > 0 && !g_stop);
    } while (now < target);
  }

  void pump_lockstep() {
    while (!inbox_.empty()) {
      // one line at a time (what a host waiting for each reply sends), then its ticks
      const auto nl = std::find(inbox_.begin(), inbox_.end(), uint8_t('\n'));
      const size_t len = nl == inbox_.end() ? inbox_.size() : size_t(nl - inbox_.begin()) + 1;
      const uint32_t before = replies;
      to_uart(len);
      while (host_board::serial_rx_pending() > 0) run_loop();
      if (replies != before && strncmp(reply, "OK T ", 5) == 0) {
        tick();
      } else if (replies != before && strncmp(reply, "OK HOME", 7) == 0) {
        for (int k = 0; k < kHomingTicks && controller.state() == fb::State::kHoming; ++k) tick();
      }
      transmit();
    }
  }

  // the sketch's transmit ring onto the pty, as far as the pty takes it (never waiting)
  void transmit() {
    uint8_t buf[4096];
    const size_t n = host_board::serial_tx_peek(buf, sizeof buf);
    if (n == 0) return;
    if (!client_) return host_board::serial_tx_consume(n);  // sent into the void
    const ssize_t w = write(master_, buf, n);
    if (w > 0) host_board::serial_tx_consume(size_t(w));
  }

  void write_trace() {
    const double rev = fb::Units().steps_per_rev();
    const double turns = double(controller.turns());
    fb::SimStepper end = host_board::stage(motor);  // where this tick's speed takes the stage
    end.run_for(float(kTickUs) * 1e-6f);
    fprintf(trace_, "%.2f,%.0f,%.4f,%.0f,%ld\n", double(host_board::time_us()) * 1e-6,
            double(controller.target_steps()) + turns * rev,
            double(controller.shaped_steps()) + turns * rev, double(end.position()) + turns * rev,
            long(controller.turns()));
  }

  int master_;
  std::string slave_;
  FILE* trace_;
  bool lockstep_;
  bool client_ = false;
  std::vector<uint8_t> inbox_;
  uint64_t start_us_ = wall_us();
};

// esp_restart(): the reply that asked for it goes out, then the program starts again from
// main() on the same pty (a reset: RAM lost, the flash kept).
[[noreturn]] void restart(int master, int argc, char** argv) {
  uint8_t buf[4096];
  for (int tries = 0; tries < 200 && host_board::serial_tx_pending() > 0; ++tries) {
    const size_t n = host_board::serial_tx_peek(buf, sizeof buf);
    const ssize_t w = write(master, buf, n);
    if (w > 0) host_board::serial_tx_consume(size_t(w));
    else usleep(5000);
  }
  std::vector<std::string> args;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--master-fd") { ++i; continue; }
    args.push_back(argv[i]);
  }
  args.push_back("--master-fd");
  args.push_back(std::to_string(master));
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(&a[0]);
  cargs.push_back(nullptr);
  execv("/proc/self/exe", cargs.data());
  perror("restart");
  _exit(1);
}

// A firmware of another project booted: it never answers on this link (the pty stays open).
int run_silent() {
  while (!g_stop) usleep(20000);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, &o)) {
    fprintf(stderr, "usage: %s [--flash FILE] [--link PATH] [--lockstep] [--trace FILE]\n",
            argv[0]);
    return 2;
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  const bool restarted = o.master_fd >= 0;
  std::string slave;
  const int master = restarted ? o.master_fd : open_pty(&slave);
  if (master < 0) {
    perror("pty");
    return 1;
  }
  if (restarted) slave = ptsname(master);
  if (!o.link.empty() && !restarted) {
    unlink(o.link.c_str());
    if (symlink(slave.c_str(), o.link.c_str()) != 0) perror("symlink");
  }

  FILE* trace = o.trace.empty() ? nullptr : fopen(o.trace.c_str(), restarted ? "a" : "w");
  if (trace != nullptr && !restarted)
    fprintf(trace, "t_s,target_steps,shaped_steps,motor_steps,turns\n");
  host_board::set_flash(o.flash);
  host_board::set_ota(o.flash);
  host_board::install_factory(fb::kFirmwareVersion);
  const int slot = host_board::boot();
  if (slot < 0) {
    fprintf(stderr, "no bootable firmware in either slot\n");
    return 3;
  }
  if (!restarted) {  // booted (the boot loader's otadata written): the board is up
    printf("PORT %s\n", o.link.empty() ? slave.c_str() : o.link.c_str());
    fflush(stdout);
  }
  if (host_board::project_of(slot) != "flyingbelt") return run_silent();
  host_board::set_restart_hook([master, argc, argv] { restart(master, argc, argv); });
  fb::SimStepper& stage = host_board::stage(motor);
  host_board::wire_input(kPinHall, [&stage]() { return stage.hall() ? LOW : HIGH; });
  host_board::set_time_us(0);
  setup();
  Board board(master, slave, trace, o.lockstep);
  while (!g_stop) board.step();
  if (trace != nullptr) fclose(trace);
  if (!o.link.empty()) unlink(o.link.c_str());
  return 0;
}
