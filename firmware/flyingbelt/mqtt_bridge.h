// The board's own MQTT end (firmware/MQTT.md, "Firmware over WiFi"): what the agent does for a
// board on USB, done on the board. A message on <root>/belt/<id>/cmd, ota or target is checked
// as the agent checks it (size, ASCII, the request id, the *HH checksum, the commands allowed
// on that topic), its protocol line handed whole to Controller::handle_line, and the reply
// published on ack as "<req> <reply>". Targets are not acknowledged; one not after the last
// (a duplicate, a replay) is dropped. No network here: publish() is the transport's
// (wifi_transport.h, PubSubClient), so the host tests drive this with a fake.
#pragma once
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "src/fb_core.h"

class MqttBridge {
 public:
  struct Publisher {
    virtual ~Publisher() = default;
    virtual bool publish(const char* topic, const char* payload, bool retained) = 0;
  };
  static constexpr size_t kMaxPayload = 256;  // target, cmd, ota payloads
  static constexpr int kPayload = 20, kTooBig = 21, kNotAllowed = 22;

  MqttBridge(fb::Controller* ctl, Publisher* out, const char* root, const char* belt)
      : ctl_(ctl), out_(out), root_(root), belt_(belt) {}

  void topic(const char* leaf, char* buf, size_t cap) const {
    snprintf(buf, cap, "%s/belt/%s/%s", root_, belt_, leaf);
  }
  // The last will, published by the broker when the board's connection dies.
  void will(char* buf, size_t cap) const {
    snprintf(buf, cap, "{\"online\": false, \"belt\": \"%s\", \"reason\": \"board lost\"}", belt_);
  }
  void new_connection() { last_t_us_ = 0; }  // a replayed target is judged afresh

  uint32_t refused() const { return refused_; }
  uint32_t stale() const { return stale_; }

  // One received message (the transport's callback).
  void on_message(const char* topic_name, const uint8_t* payload, unsigned len) {
    const char* leaf = strrchr(topic_name, '/');
    leaf = leaf == nullptr ? topic_name : leaf + 1;
    char text[kMaxPayload + 1];
    char req[41] = "-";
    request_id(payload, len, req);  // to address a refusal
    if (len > kMaxPayload) return refuse(leaf, req, kTooBig, "payload exceeds 256 bytes");
    memcpy(text, payload, len);
    text[len] = '\0';
    for (unsigned i = 0; i < len; ++i)
      if (uint8_t(text[i]) < 0x20 || uint8_t(text[i]) > 0x7e)
        return refuse(leaf, req, kPayload, "payload is not printable ASCII");
    char* rest = strchr(text, ' ');
    if (rest == nullptr) return refuse(leaf, req, kPayload, "payload is not <req> <line>");
    *rest++ = '\0';
    if (strcmp(leaf, "target") == 0) return on_target(text, rest);
    if (!valid_req(text)) return refuse(leaf, req, kPayload, "request id must be [A-Za-z0-9._:-]{1,40}");
    char name[8];
    const int bad = check_line(rest, name, sizeof name);
    if (bad != 0) return refuse(leaf, req, bad, bad == kTooBig ? "line over 200 bytes"
                                                               : "no or a wrong *HH checksum");
    const bool is_cmd = strcmp(leaf, "cmd") == 0, is_ota = strcmp(leaf, "ota") == 0;
    if (!(is_cmd && allowed(name, kCommands)) && !(is_ota && allowed(name, kOta)))
      return refuse(leaf, req, kNotAllowed, "not a command for this topic");
    forward(req, rest);
  }

  // The retained status: the board's own fields (a subset of the agent's).
  void status_json(char* buf, size_t cap, int32_t pos) const {
    static const char* names[] = {"HOMING", "RUN", "IDLE", "STOPPED"};
    const fb::State st = ctl_->state();
    snprintf(buf, cap,
             "{\"online\": true, \"belt\": \"%s\", \"board\": true, \"state\": \"%s\", "
             "\"fw\": \"%s\", \"crc\": \"%08lx\", \"taps\": %lu, \"homed\": %s, \"pos\": %ld, "
             "\"target\": %ld, \"frames\": %lu, \"gaps\": %lu, \"errors\": %lu, "
             "\"refused\": %lu, \"stale\": %lu, \"transport\": \"wifi\"}",
             belt_, names[int(st)], fb::kFirmwareVersion, (unsigned long)ctl_->store().crc(),
             (unsigned long)ctl_->store().size(),
             st == fb::State::kIdle || st == fb::State::kRun ? "true" : "false", long(pos),
             long(ctl_->target_steps()), (unsigned long)ctl_->frames(),
             (unsigned long)ctl_->gaps(), (unsigned long)ctl_->errors(),
             (unsigned long)refused_, (unsigned long)stale_);
  }

 private:
  static constexpr const char* kCommands[] = {"HOME", "STOP", "IDLE", "LIMITS", "UB",
                                              "UC",   "UE",   "STATUS", nullptr};
  static constexpr const char* kOta[] = {"OB", "OC", "OE", "OA", "OR", "OV", "OS", nullptr};

  static bool allowed(const char* name, const char* const* list) {
    for (; *list != nullptr; ++list)
      if (strcmp(name, *list) == 0) return true;
    return false;
  }
  static bool valid_req(const char* s) {
    const size_t n = strlen(s);
    if (n == 0 || n > 40) return false;
    for (size_t i = 0; i < n; ++i) {
      const char c = s[i];
      if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
            c == '.' || c == '_' || c == ':' || c == '-'))
        return false;
    }
    return true;
  }
  static void request_id(const uint8_t* p, unsigned len, char* req) {
    char head[41];
    unsigned n = 0;
    while (n < len && n < 40 && p[n] != ' ') head[n] = char(p[n]), ++n;
    head[n] = '\0';
    if (valid_req(head)) memcpy(req, head, n + 1);
  }
  // 0 if the line carries a right *HH and single spaces; its command into name
  static int check_line(const char* line, char* name, size_t cap) {
    const size_t n = strlen(line);
    if (n + 1 > fb::kMaxLine) return kTooBig;
    const char* star = strrchr(line, '*');
    if (star == nullptr || strlen(star) != 3 || fb::hex_digit(star[1]) < 0 ||
        fb::hex_digit(star[2]) < 0)
      return kPayload;
    const uint8_t want = uint8_t(fb::hex_digit(star[1]) << 4 | fb::hex_digit(star[2]));
    if (star == line || fb::xor_checksum(line, size_t(star - line)) != want) return kPayload;
    for (const char* c = line; c < star; ++c)
      if (*c == ' ' && (c == line || c[1] == ' ' || c + 1 == star)) return kPayload;
    size_t k = 0;
    while (line + k < star && line[k] != ' ' && k + 1 < cap) name[k] = line[k], ++k;
    name[k] = '\0';
    return 0;
  }

  void on_target(const char* stamp, const char* line) {
    const size_t n = strlen(stamp);
    bool digits = n > 0 && n <= 17;
    for (size_t i = 0; i < n && digits; ++i) digits = stamp[i] >= '0' && stamp[i] <= '9';
    char name[8];
    if (!digits || check_line(line, name, sizeof name) != 0 || strcmp(name, "T") != 0)
      return refuse("target", "-", kPayload, "a target is <t_us> T <seq> <deg>*HH");
    const unsigned long long t = strtoull(stamp, nullptr, 10);
    if (t <= last_t_us_) {  // out of order: a duplicate, a replay
      fb::count(stale_);
      return;
    }
    last_t_us_ = t;
    char reply[fb::kMaxReply];
    ctl_->handle_line(line, strlen(line), reply, sizeof reply);
  }

  void forward(const char* req, const char* line) {
    char reply[fb::kMaxReply];
    ctl_->handle_line(line, strlen(line), reply, sizeof reply);
    ack(req, reply);
  }

  void ack(const char* req, const char* reply) {
    char t[96], msg[fb::kMaxReply + 48];
    topic("ack", t, sizeof t);
    snprintf(msg, sizeof msg, "%s %s", req, reply);
    out_->publish(t, msg, false);
  }

  void refuse(const char* leaf, const char* req, int code, const char* why) {
    fb::count(refused_);
    if (strcmp(leaf, "target") == 0 || strcmp(req, "-") == 0) return;  // nobody to tell
    static const char* names[] = {"PAYLOAD", "TOO_BIG", "NOT_ALLOWED"};
    char body[160];
    snprintf(body, sizeof body, "ERR %d %s - %s", code, names[code - kPayload], why);
    char line[176];
    snprintf(line, sizeof line, "%s*%02X", body, fb::xor_checksum(body, strlen(body)));
    ack(req, line);
  }

  fb::Controller* ctl_;
  Publisher* out_;
  const char* root_;
  const char* belt_;
  unsigned long long last_t_us_ = 0;
  uint32_t refused_ = 0, stale_ = 0;
};
