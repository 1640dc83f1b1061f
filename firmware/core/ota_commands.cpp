// The Controller's OTA lines (OB OC OE OA OR OV OS): handed to its OtaSession (ota_session.h).
#include "controller.h"

namespace fb {

Outcome Controller::cmd_ota(Fields& f, char* out, size_t cap) {
  if (!ota_.available()) return refuse(Err::kUnknown, "this board has no OTA slots");
  if (f.argv[0][1] == 'R' && !at_rest())  // OR restarts the board: never under a moving stage
    return refuse(Err::kBusy, "the stage is moving: STOP (or let it idle) before OR");
  return ota_.handle(f, out, cap);
}

bool Controller::at_rest() const {
  const float left = last_shaped_ - float(last_limited_);
  return (state_ == State::kStopped || state_ == State::kIdle) && follower_.v == 0.0f &&
         left > -0.5f && left < 0.5f;
}

}  // namespace fb
