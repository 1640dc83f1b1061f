// The ESP32 sketch, compiled as C++ on the host against the Arduino stand-ins (arduino/).
// No Arduino preprocessing happens here: the sketch is also valid plain C++ (prototypes before
// use), which the host build checks.
#include "flyingbelt.ino"
