#pragma once
// Health output: a watchdog the executive kicks once per cycle, and a
// discrete "healthy" line a board may drive (LED, GPIO, systemd notify).
namespace aarvis::hal {

class Health {
 public:
  virtual ~Health() = default;
  virtual void kick_watchdog() noexcept = 0;
  virtual void set_healthy(bool healthy) noexcept = 0;
};

}  // namespace aarvis::hal
