// Host stand-in for the ESP32 build's sdkconfig.h: the options the sketch looks at. The host's
// simulated boot loader rolls back a trial that was not validated, as an ESP-IDF boot loader
// built with CONFIG_BOOTLOADER_APP_ROLLBACK_ENABLE does.
#pragma once
#define CONFIG_BOOTLOADER_APP_ROLLBACK_ENABLE 1
