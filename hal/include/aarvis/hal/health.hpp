#pragma once
// Health output: a watchdog the executive kicks once per cycle, and a
// discrete "healthy" line a board may drive (LED, GPIO, systemd notify).
namespace aarvis::hal {

class Health {
 public:
  virtual ~Health() = default;
  // Interfaces are used through references to one board-owned object.
  Health(const Health&) = delete;
  Health& operator=(const Health&) = delete;
  Health(Health&&) = delete;
  Health& operator=(Health&&) = delete;

 protected:
  Health() = default;

 public:
  virtual void kick_watchdog() noexcept = 0;
  virtual void set_healthy(bool healthy) noexcept = 0;
};

}  // namespace aarvis::hal
