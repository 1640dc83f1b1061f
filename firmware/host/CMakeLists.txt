cmake_minimum_required(VERSION 3.16)
project(flyingbelt_host CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CORE ${CMAKE_CURRENT_SOURCE_DIR}/../core)
set(SKETCH ${CMAKE_CURRENT_SOURCE_DIR}/../flyingbelt)
# -ffp-contract=off: no fused multiply-add, so the FIR sums in float32 exactly as the Python
# ShaperStream does (and as the ESP32's FPU, which has none for this code path).
add_compile_options(-Wall -Wextra -Wno-unused-parameter -ffp-contract=off)
# every .cpp of the core: one concept per file
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CORE}/*.cpp)
add_library(fbcore STATIC ${CORE_SOURCES})
target_include_directories(fbcore PUBLIC ${CORE} ${CMAKE_CURRENT_SOURCE_DIR})
add_library(hostfiles STATIC durable_file.cpp)  # files written the careful way (FileFlash)
target_link_libraries(fbcore PUBLIC hostfiles)
add_executable(fb_core_tests core_tests.cpp)
target_link_libraries(fb_core_tests fbcore)
add_executable(fb_tick_bench tick_bench.cpp)
target_link_libraries(fb_tick_bench fbcore)

# ---- the ESP32 sketch on the host ------------------------------------------------------------
# The core exactly as the sketch's build sees it: every .cpp reachable through
# firmware/flyingbelt/src/ (arduino-cli and PlatformIO compile that folder). A core file missing
# there fails this build (undefined references), as it would fail the ESP32's.
file(GLOB SKETCH_CORE_SOURCES CONFIGURE_DEPENDS ${SKETCH}/src/*.cpp)
add_library(fbsketchcore STATIC ${SKETCH_CORE_SOURCES})
target_include_directories(fbsketchcore PUBLIC ${SKETCH}/src)
# stand-ins for Arduino (ESP32 core 3.x), Preferences and AccelStepper 1.64, and the simulated
# board behind them (clock, UART, pins, stage, flash files written the careful way)
add_library(arduino_host STATIC arduino/clock_and_pins.cpp arduino/hardware_serial.cpp
            arduino/accelstepper_host.cpp
            arduino/preferences_host.cpp arduino/esp_ota_host.cpp)
target_include_directories(arduino_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/arduino
                           ${CMAKE_CURRENT_SOURCE_DIR} ${SKETCH}/src)
target_link_libraries(arduino_host PUBLIC hostfiles fbsketchcore)
# the real flyingbelt.ino, compiled as C++ (sketch.cpp includes it)
add_library(sketch STATIC sketch.cpp)
target_include_directories(sketch PRIVATE ${SKETCH})
target_link_libraries(sketch PUBLIC arduino_host fbsketchcore)
add_executable(fb_virtual_board virtual_board.cpp)
target_link_libraries(fb_virtual_board sketch)
# tests that run the sketch's own setup()/loop() (each includes flyingbelt.ino itself)
foreach(t sketch_tests power_cut_tests ota_tests)
  add_executable(fb_${t} ${t}.cpp)
  target_include_directories(fb_${t} PRIVATE ${SKETCH})
  target_link_libraries(fb_${t} arduino_host fbsketchcore)
endforeach()

# the sketch with its WiFi + MQTT transport (FB_WIFI=1): stand-ins for WiFi.h and PubSubClient
# over a fake network, so that CI compiles that build and tests its message handling
add_library(wifi_host STATIC arduino/wifi_host.cpp)
target_include_directories(wifi_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/arduino)
add_executable(fb_wifi_tests wifi_tests.cpp)
target_compile_definitions(fb_wifi_tests PRIVATE FB_WIFI=1)
target_include_directories(fb_wifi_tests PRIVATE ${SKETCH} ${CMAKE_CURRENT_SOURCE_DIR}/wifi_secrets)
target_link_libraries(fb_wifi_tests wifi_host arduino_host fbsketchcore)

# the virtual board as a program on its pty
add_executable(fb_virtual_board_tests virtual_board_tests.cpp)
target_link_libraries(fb_virtual_board_tests fbcore)

enable_testing()
add_test(NAME core COMMAND fb_core_tests ${CMAKE_CURRENT_SOURCE_DIR}/../../data/vectors)
# the core's tests by concept: the link (framing, sessions), the store, months of turning
foreach(t link store turns router)
  add_executable(fb_${t}_tests ${t}_tests.cpp)
  target_link_libraries(fb_${t}_tests fbcore)
  add_test(NAME ${t} COMMAND fb_${t}_tests)
endforeach()
add_test(NAME sketch COMMAND fb_sketch_tests)
add_test(NAME power_cut COMMAND fb_power_cut_tests)
add_test(NAME ota COMMAND fb_ota_tests)
add_test(NAME wifi COMMAND fb_wifi_tests)
add_test(NAME virtual_board COMMAND fb_virtual_board_tests $<TARGET_FILE:fb_virtual_board>)
