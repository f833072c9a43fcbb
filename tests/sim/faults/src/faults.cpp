#include "aarvis/sim/faults.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <string>

#include "aarvis/icd/messages.hpp"

namespace aarvis::sim {

namespace {

struct KindName {
  FaultKind kind;
  const char* name;
};
constexpr KindName kKinds[kFaultKindCount] = {
    {FaultKind::CameraTimeout, "camera_timeout"},
    {FaultKind::DropFrames, "drop_frames"},
    {FaultKind::RepeatFrame, "repeat_frame"},
    {FaultKind::WrongSize, "wrong_size"},
    {FaultKind::BlackFrame, "black_frame"},
    {FaultKind::SaturatedFrame, "saturated_frame"},
    {FaultKind::FlashFrame, "flash_frame"},
    {FaultKind::CanTxQueueFull, "can_tx_queue_full"},
    {FaultKind::CanErrorPassive, "can_error_passive"},
    {FaultKind::CanBusOff, "can_bus_off"},
    {FaultKind::SlowStage, "slow_stage"},
    {FaultKind::CommandBadCrc, "command_bad_crc"},
    {FaultKind::CommandOldCounter, "command_old_counter"},
    {FaultKind::CommandBadMode, "command_bad_mode"},
};

int index_of(FaultKind k) noexcept { return static_cast<int>(k); }

// Parses an unsigned decimal token in [lo, hi].
bool parse_uint(const std::string& tok, unsigned long lo, unsigned long hi, std::uint32_t& out) {
  if (tok.empty() || tok[0] < '0' || tok[0] > '9') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long v = std::strtoul(tok.c_str(), &end, 10);
  if (errno != 0 || end == nullptr || *end != '\0' || v < lo || v > hi) return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}

bool is_command(FaultKind k) noexcept {
  return k == FaultKind::CommandBadCrc || k == FaultKind::CommandOldCounter ||
         k == FaultKind::CommandBadMode;
}

}  // namespace

const char* to_string(FaultKind kind) noexcept {
  const int i = index_of(kind);
  return i >= 0 && i < kFaultKindCount ? kKinds[i].name : "unknown";
}

bool parse_fault_script(const char* text, const char* name, FaultScript& out,
                        io::ErrorText& error) noexcept {
  FaultScript s;
  const std::string all = text;
  std::size_t pos = 0;
  int line_no = 0;
  while (pos <= all.size()) {
    std::size_t eol = all.find('\n', pos);
    if (eol == std::string::npos) eol = all.size();
    std::string line = all.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::string tok[5];
    int n = 0;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i >= line.size()) break;
      const std::size_t b = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
      if (n == 5) {
        error.set("%s:%d: too many fields (fault start-frame count [stall-ms])", name, line_no);
        return false;
      }
      tok[n++] = line.substr(b, i - b);
    }
    if (n == 0) continue;
    const KindName* kind = std::find_if(std::begin(kKinds), std::end(kKinds),
                                        [&tok](const KindName& k) { return tok[0] == k.name; });
    if (kind == std::end(kKinds)) kind = nullptr;
    if (kind == nullptr) {
      std::string names;
      for (const KindName& k : kKinds) names += std::string(names.empty() ? "" : ", ") + k.name;
      error.set("%s:%d: unknown fault '%s' (one of %s)", name, line_no, tok[0].c_str(),
                names.c_str());
      return false;
    }
    Fault f;
    f.kind = kind->kind;
    f.line = line_no;
    if (n < 3) {
      error.set("%s:%d: %s needs a start frame and a count", name, line_no, kind->name);
      return false;
    }
    if (!parse_uint(tok[1], 0, 10'000'000, f.start_frame)) {
      error.set("%s:%d: %s: start frame '%s' is not an integer in [0, 10000000]", name, line_no,
                kind->name, tok[1].c_str());
      return false;
    }
    if (!parse_uint(tok[2], 1, 100'000, f.count)) {
      error.set("%s:%d: %s: count '%s' is not an integer in [1, 100000]", name, line_no, kind->name,
                tok[2].c_str());
      return false;
    }
    if (f.kind == FaultKind::SlowStage) {
      char* end = nullptr;
      const double ms = n == 4 ? std::strtod(tok[3].c_str(), &end) : 0.0;
      if (n != 4 || end == nullptr || *end != '\0' || !std::isfinite(ms) || ms <= 0.0 ||
          ms > 1000.0) {
        error.set("%s:%d: slow_stage needs a stall in ms in (0, 1000] as its 4th field", name,
                  line_no);
        return false;
      }
      f.stall_ms = ms;
    } else if (n != 3) {
      error.set("%s:%d: %s takes 3 fields (fault start-frame count)", name, line_no, kind->name);
      return false;
    }
    if (is_command(f.kind) && f.count > 32) {
      error.set("%s:%d: %s: at most 32 bad COMMAND frames per line", name, line_no, kind->name);
      return false;
    }
    if (s.count == FaultScript::kMaxFaults) {
      error.set("%s:%d: more than %d faults", name, line_no, FaultScript::kMaxFaults);
      return false;
    }
    s.faults[s.count++] = f;
  }
  out = s;
  return true;
}

bool load_fault_script(const char* path, FaultScript& out, io::ErrorText& error) noexcept {
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) {
    error.set("%s: cannot open the fault script", path);
    return false;
  }
  std::string text;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0 && text.size() < (1U << 20)) {
    text.append(buf, n);
  }
  (void)std::fclose(f);
  if (text.size() >= (1U << 20)) {
    error.set("%s: fault script larger than 1 MiB", path);
    return false;
  }
  if (text.find('\0') != std::string::npos) {
    error.set("%s: fault script holds a NUL byte (not a text file)", path);
    return false;
  }
  return parse_fault_script(text.c_str(), path, out, error);
}

// ---- FaultState ---------------------------------------------------------------

const Fault* FaultState::active(FaultKind kind, std::int64_t k) const noexcept {
  if (k < 0) return nullptr;
  for (int i = 0; i < script_.count; ++i) {
    const Fault& f = script_.faults[i];
    if (f.kind != kind) continue;
    const std::int64_t s = f.start_frame;
    if (k >= s && k < s + static_cast<std::int64_t>(f.count)) return &f;
  }
  return nullptr;
}

void FaultState::note(FaultKind kind) noexcept {
  const int i = index_of(kind);
  if (noted_frame_[i] == frame_) return;
  noted_frame_[i] = frame_;
  ++tally_.injected[i];
}

// ---- FaultyCamera ---------------------------------------------------------------

FaultyCamera::FaultyCamera(hal::Camera& inner, hal::Clock& clock, FaultState& state, int max_pixels)
    : inner_(inner),
      clock_(clock),
      state_(state),
      image_(static_cast<std::size_t>(max_pixels > 0 ? max_pixels : 1), 0) {}

hal::CameraStatus FaultyCamera::start() noexcept { return inner_.start(); }

void FaultyCamera::stop() noexcept {
  if (have_kept_) inner_.release(kept_);
  have_kept_ = false;
  inner_.stop();
}

hal::CameraStatus FaultyCamera::fail_cycle(const hal::Frame& f, std::int64_t timeout_ns) noexcept {
  inner_.release(f);
  ++extra_timeouts_;
  // A real driver waits its timeout for the frame that does not come.
  clock_.sleep_until(clock_.now_ns() + timeout_ns);
  return hal::CameraStatus::Timeout;
}

void FaultyCamera::rewrite(hal::Frame& f, FaultKind kind) noexcept {
  const std::size_t need = static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height);
  if (need > image_.size() || f.luma == nullptr) return;  // larger than configured: leave it
  for (int y = 0; y < f.height; ++y) {
    const std::uint8_t* row = f.luma + static_cast<std::ptrdiff_t>(y) * f.stride_bytes;
    std::uint8_t* dst = image_.data() + static_cast<std::ptrdiff_t>(y) * f.width;
    for (int x = 0; x < f.width; ++x) {
      const int p = row[static_cast<std::ptrdiff_t>(x) * f.pixel_step];
      int v = p;
      if (kind == FaultKind::BlackFrame) v = 0;
      if (kind == FaultKind::SaturatedFrame) v = 255;
      if (kind == FaultKind::FlashFrame) v = 2 * p + 80 > 255 ? 255 : 2 * p + 80;
      dst[x] = static_cast<std::uint8_t>(v);
    }
  }
  f.luma = image_.data();
  f.stride_bytes = f.width;
  f.pixel_step = 1;
  f.format = hal::PixelFormat::Grey8;
}

hal::CameraStatus FaultyCamera::acquire_latest(hal::Frame& out, std::int64_t timeout_ns) noexcept {
  hal::Frame f;
  const hal::CameraStatus st = inner_.acquire_latest(f, timeout_ns);
  if (st != hal::CameraStatus::Ok) return st;
  const std::int64_t k = f.sequence;  // the scenario's frame number
  state_.set_frame(k);
  if (state_.active(FaultKind::CameraTimeout, k) != nullptr) {
    state_.note(FaultKind::CameraTimeout);
    ++stalled_;  // the sensor made no frame: its counter does not advance
    return fail_cycle(f, timeout_ns);
  }
  if (state_.active(FaultKind::DropFrames, k) != nullptr) {
    state_.note(FaultKind::DropFrames);
    ++extra_dropped_;
    return fail_cycle(f, timeout_ns);
  }
  f.sequence = static_cast<std::uint32_t>(k) - stalled_;
  if (state_.active(FaultKind::RepeatFrame, k) != nullptr && have_kept_) {
    state_.note(FaultKind::RepeatFrame);
    inner_.release(f);
    out = kept_;  // the frame already processed, again
    return hal::CameraStatus::Ok;
  }
  if (state_.active(FaultKind::WrongSize, k) != nullptr) {
    state_.note(FaultKind::WrongSize);
    f.width /= 2;
    f.height /= 2;
  } else {
    const FaultKind image_faults[] = {FaultKind::BlackFrame, FaultKind::SaturatedFrame,
                                      FaultKind::FlashFrame};
    for (FaultKind kind : image_faults) {
      if (state_.active(kind, k) == nullptr) continue;
      state_.note(kind);
      rewrite(f, kind);
      break;
    }
  }
  out = f;
  return hal::CameraStatus::Ok;
}

void FaultyCamera::release(const hal::Frame& frame) noexcept {
  // Keep the last released frame one cycle longer (repeat_frame hands it out
  // again); give the one kept before back to the driver.
  if (have_kept_ && kept_.buffer_index == frame.buffer_index) return;
  if (have_kept_) inner_.release(kept_);
  kept_ = frame;
  have_kept_ = true;
}

hal::CameraCounters FaultyCamera::counters() const noexcept {
  hal::CameraCounters c = inner_.counters();
  c.timeouts += extra_timeouts_;
  c.dropped += extra_dropped_;
  return c;
}

// ---- FaultyCanBus ---------------------------------------------------------------

FaultyCanBus::FaultyCanBus(hal::CanBus& inner, hal::Clock& clock, FaultState& state,
                           std::uint32_t base_id) noexcept
    : inner_(inner), clock_(clock), state_(state), base_id_(base_id) {}

hal::CanTxResult FaultyCanBus::send(const hal::CanFrame& frame) noexcept {
  const std::int64_t k = state_.frame();
  FaultTally& t = state_.tally();
  if (state_.active(FaultKind::CanErrorPassive, k) != nullptr) {
    state_.note(FaultKind::CanErrorPassive);
  }
  if (state_.active(FaultKind::CanBusOff, k) != nullptr) {
    state_.note(FaultKind::CanBusOff);
    if (!in_bus_off_) ++t.bus_off_events;
    in_bus_off_ = true;
    ++t.can_refused;
    last_full_ = false;
    return hal::CanTxResult::BusOff;
  }
  in_bus_off_ = false;  // recovered (the controller's automatic bus-off recovery)
  const FaultScript& s = state_.script();
  for (int i = 0; i < s.count; ++i) {
    const Fault& f = s.faults[i];
    if (f.kind != FaultKind::CanTxQueueFull || k < static_cast<std::int64_t>(f.start_frame) ||
        queue_full_used_[i] >= f.count) {
      continue;
    }
    ++queue_full_used_[i];
    ++t.injected[static_cast<int>(FaultKind::CanTxQueueFull)];
    ++t.can_refused;
    last_full_ = true;
    return hal::CanTxResult::QueueFull;
  }
  last_full_ = false;
  return inner_.send(frame);
}

hal::CanStatus FaultyCanBus::status() const noexcept {
  hal::CanStatus s = inner_.status();
  const std::int64_t k = state_.frame();
  if (state_.active(FaultKind::CanBusOff, k) != nullptr) {
    s.state = hal::CanControllerState::BusOff;
  } else if (state_.active(FaultKind::CanErrorPassive, k) != nullptr) {
    s.state = hal::CanControllerState::ErrorPassive;
  }
  s.tx_dropped += state_.tally().can_refused;
  s.tx_queue_full = s.tx_queue_full || last_full_;
  return s;
}

void FaultyCanBus::push(const hal::CanFrame& f) noexcept {
  if (rx_count_ == kQueue) return;
  rx_[(rx_head_ + rx_count_) % kQueue] = f;
  ++rx_count_;
}

void FaultyCanBus::queue_commands(const Fault& f) noexcept {
  const icd::IdMap ids{base_id_};
  FaultTally& t = state_.tally();
  hal::CanFrame c;
  // A valid track (the mode the run is in: acting on it changes nothing).
  fc_counter_ = static_cast<std::uint8_t>((fc_counter_ + 1U) & 0xFU);
  icd::encode(icd::Command::Track, fc_counter_, ids, c);
  c.timestamp_ns = clock_.now_ns();
  push(c);
  ++t.good_commands;
  // Then the bad ones: standby (or code 9), which would be visible if acted on.
  // Their counters do not advance the flight controller's own.
  const auto next = static_cast<std::uint8_t>((fc_counter_ + 1U) & 0xFU);
  const auto old = static_cast<std::uint8_t>((fc_counter_ + 13U) & 0xFU);  // 3 behind
  for (std::uint32_t i = 0; i < f.count; ++i) {
    switch (f.kind) {
      case FaultKind::CommandBadCrc:
        icd::encode(icd::Command::Standby, next, ids, c);
        c.data[0] = static_cast<std::uint8_t>(c.data[0] ^ 0x5AU);
        break;
      case FaultKind::CommandOldCounter:
        icd::encode(icd::Command::Standby, old, ids, c);
        break;
      default:
        icd::encode(static_cast<icd::Command>(9), next, ids, c);
        break;
    }
    c.timestamp_ns = clock_.now_ns();
    push(c);
    ++t.injected[static_cast<int>(f.kind)];
  }
}

bool FaultyCanBus::receive(hal::CanFrame& out) noexcept {
  const std::int64_t k = state_.frame();
  const FaultScript& s = state_.script();
  for (int i = 0; i < s.count; ++i) {
    const Fault& f = s.faults[i];
    if (!is_command(f.kind) || command_fired_[i] || k < static_cast<std::int64_t>(f.start_frame)) {
      continue;
    }
    command_fired_[i] = true;
    queue_commands(f);
  }
  if (rx_count_ > 0) {
    out = rx_[rx_head_];
    rx_head_ = (rx_head_ + 1) % kQueue;
    --rx_count_;
    return true;
  }
  return inner_.receive(out);
}

// ---- SlowWork ---------------------------------------------------------------------

void SlowWork::detect_or_track(const executive::CycleInput& in) noexcept {
  inner_.detect_or_track(in);
  const Fault* f = state_.active(FaultKind::SlowStage, state_.frame());
  if (f == nullptr) return;
  state_.note(FaultKind::SlowStage);
  ++state_.tally().stalls;
  clock_.sleep_until(clock_.now_ns() + std::llround(f->stall_ms * 1e6));
}

}  // namespace aarvis::sim
