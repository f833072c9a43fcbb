#include "aarvis/icd/e2e.hpp"

#include "aarvis/icd/messages.hpp"

namespace aarvis::icd {

namespace {

std::uint8_t crc8h2f_update(std::uint8_t crc, std::uint8_t byte) noexcept {
  crc = static_cast<std::uint8_t>(crc ^ byte);
  for (int bit = 0; bit < 8; ++bit) {
    const bool top = (crc & 0x80U) != 0U;
    crc = static_cast<std::uint8_t>(crc << 1U);
    if (top) {
      crc = static_cast<std::uint8_t>(crc ^ kCrcPolynomial);
    }
  }
  return crc;
}

bool frame_shape_ok(const CanFrame& frame) noexcept {
  return frame.dlc == kFrameLength && !frame.extended;
}

}  // namespace

std::uint8_t crc8h2f(const std::uint8_t* data, std::size_t size) noexcept {
  std::uint8_t crc = kCrcInit;
  for (std::size_t i = 0; i < size; ++i) {
    crc = crc8h2f_update(crc, data[i]);
  }
  return static_cast<std::uint8_t>(crc ^ kCrcXorOut);
}

std::uint8_t e2e_crc(const std::uint8_t (&data)[8], std::uint8_t data_id) noexcept {
  std::uint8_t crc = kCrcInit;
  for (std::size_t i = 1; i < kFrameLength; ++i) {
    crc = crc8h2f_update(crc, data[i]);
  }
  crc = crc8h2f_update(crc, data_id);
  return static_cast<std::uint8_t>(crc ^ kCrcXorOut);
}

void e2e_protect(CanFrame& frame, std::uint8_t data_id, std::uint8_t counter) noexcept {
  frame.dlc = kFrameLength;
  frame.data[1] = static_cast<std::uint8_t>((frame.data[1] & 0xF0U) | (counter & 0x0FU));
  frame.data[0] = e2e_crc(frame.data, data_id);
}

const char* to_string(E2eStatus status) noexcept {
  switch (status) {
    case E2eStatus::Ok:
      return "ok";
    case E2eStatus::Lost:
      return "lost";
    case E2eStatus::Repeated:
      return "repeated";
    case E2eStatus::Corrupt:
      return "corrupt";
    case E2eStatus::WrongDataId:
      return "wrong-data-id";
    case E2eStatus::WrongLength:
      return "wrong-length";
  }
  return "?";
}

bool find_other_data_id(const CanFrame& frame, std::uint8_t expected,
                        std::uint8_t& found) noexcept {
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    const std::uint8_t id = kDataIds[i];
    if (id != expected && e2e_crc(frame.data, id) == frame.data[0]) {
      found = id;
      return true;
    }
  }
  return false;
}

E2eResult E2eChecker::check(const CanFrame& frame) noexcept {
  ++counters_.frames;
  E2eResult result{};
  if (!frame_shape_ok(frame)) {
    result.status = E2eStatus::WrongLength;
    ++counters_.wrong_length;
    ++rejected_since_accept_;
    return result;
  }
  if (e2e_crc(frame.data, data_id_) != frame.data[0]) {
    std::uint8_t other = 0;
    if (find_other_data_id(frame, data_id_, other)) {
      result.status = E2eStatus::WrongDataId;
      ++counters_.wrong_data_id;
    } else {
      result.status = E2eStatus::Corrupt;
      ++counters_.corrupt;
    }
    ++rejected_since_accept_;
    return result;
  }
  const std::uint8_t counter = e2e_counter(frame);
  if (!synced_) {
    synced_ = true;
    last_counter_ = counter;
    last_accepted_ns_ = frame.timestamp_ns;
    last_good_ns_ = frame.timestamp_ns;
    rejected_since_accept_ = 0;
    ++counters_.accepted;
    return result;
  }
  const auto delta = static_cast<std::uint32_t>((counter - last_counter_) & 0x0F);
  std::uint64_t advance = delta;
  // Time since the last frame with a good CRC (a repeat included, so a sender
  // stuck on one counter reads as repeats, not as 16 k lost frames).
  const std::int64_t elapsed = frame.timestamp_ns - last_good_ns_;
  last_good_ns_ = frame.timestamp_ns;
  if (period_ns_ > 0 && elapsed > 0) {
    // Expected advance from the elapsed time, rounded to the nearest period.
    const auto periods = static_cast<std::uint64_t>((elapsed + period_ns_ / 2) / period_ns_);
    if (periods > delta) {
      const std::uint64_t k = (periods - delta + kCounterModulo / 2U) / kCounterModulo;
      advance = delta + k * kCounterModulo;
    }
  }
  if (advance == 0U) {
    result.status = E2eStatus::Repeated;
    ++counters_.repeated;
    return result;
  }
  // Missing slots, less those taken by the rejected frames seen since.
  const std::uint64_t missing = advance - 1U;
  if (missing > rejected_since_accept_) {
    const std::uint64_t net = missing - rejected_since_accept_;
    result.status = E2eStatus::Lost;
    result.lost = net > 0xFFFFFFFFU ? 0xFFFFFFFFU : static_cast<std::uint32_t>(net);
    counters_.lost += result.lost;
    ++counters_.loss_events;
  }
  ++counters_.accepted;
  last_counter_ = counter;
  last_accepted_ns_ = frame.timestamp_ns;
  rejected_since_accept_ = 0;
  return result;
}

bool E2eChecker::stale(std::int64_t now_ns) const noexcept {
  if (!synced_) {
    return true;
  }
  return timeout_ns_ > 0 && now_ns - last_accepted_ns_ > timeout_ns_;
}

void E2eChecker::reset() noexcept {
  synced_ = false;
  last_counter_ = 0;
  last_accepted_ns_ = 0;
  last_good_ns_ = 0;
  rejected_since_accept_ = 0;
  counters_ = E2eCounters{};
}

}  // namespace aarvis::icd
