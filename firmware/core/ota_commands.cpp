// The Controller's OTA lines (OB OC OE OA OR OV OS): handed to its OtaSession (ota_session.h).
#include "controller.h"

namespace fb {

Outcome Controller::cmd_ota(Fields& f, char* out, size_t cap) {
  if (!ota_.available()) return refuse(Err::kUnknown, "this board has no OTA slots");
  return ota_.handle(f, out, cap);
}

}  // namespace fb
