#include "aarvis/hal/sim/candump_can.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace aarvis::hal::sim {

namespace {
constexpr long kWriterPeriodNs = 20'000'000;  // the writer drains and flushes every 20 ms
constexpr int kWaitSteps = 5000;              // waits for the writer: 5000 x 1 ms at most

void sleep_ns(long ns) noexcept {
  timespec ts{0, ns};
  while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
}  // namespace

bool parse_candump_line(const char* line, hal::CanFrame& frame, char* iface,
                        int iface_cap) noexcept {
  const char* p = line;
  if (*p != '(') return false;
  ++p;
  std::int64_t sec = 0;
  int digits = 0;
  for (; *p >= '0' && *p <= '9' && digits < 12; ++p, ++digits) sec = sec * 10 + (*p - '0');
  // 12 digits of seconds would overflow int64 nanoseconds (found by fuzz_candump).
  if (digits == 0 || *p != '.' || sec > (INT64_MAX - 999999999LL) / 1'000'000'000LL) return false;
  ++p;
  std::int64_t usec = 0;
  digits = 0;
  for (; *p >= '0' && *p <= '9' && digits < 6; ++p, ++digits) usec = usec * 10 + (*p - '0');
  if (digits != 6 || *p != ')') return false;
  ++p;
  if (*p != ' ') return false;
  ++p;
  int n = 0;
  for (; *p != '\0' && *p != ' ' && n < 15; ++p, ++n) {
    if (iface != nullptr && n < iface_cap - 1) iface[n] = *p;
  }
  if (iface != nullptr && iface_cap > 0) iface[n < iface_cap - 1 ? n : iface_cap - 1] = '\0';
  if (n == 0 || *p != ' ') return false;
  ++p;
  std::uint32_t id = 0;
  int id_digits = 0;
  for (; hex_value(*p) >= 0 && id_digits < 8; ++p, ++id_digits) {
    id = (id << 4U) | static_cast<std::uint32_t>(hex_value(*p));
  }
  if ((id_digits != 3 && id_digits != 8) || *p != '#') return false;
  ++p;
  if (*p == '#' || *p == 'R') return false;  // CAN FD and remote frames are not ours
  hal::CanFrame f;
  f.extended = id_digits == 8;
  if ((!f.extended && id > 0x7FFU) || (f.extended && id > 0x1FFFFFFFU)) return false;
  f.id = id;
  int bytes = 0;
  while (hex_value(p[0]) >= 0) {
    if (bytes >= 8 || hex_value(p[1]) < 0) return false;
    f.data[bytes] = static_cast<std::uint8_t>((hex_value(p[0]) << 4) | hex_value(p[1]));
    ++bytes;
    p += 2;
  }
  while (*p == ' ' || *p == '\r' || *p == '\n') ++p;
  if (*p != '\0') return false;
  f.dlc = static_cast<std::uint8_t>(bytes);
  f.timestamp_ns = sec * 1'000'000'000LL + usec * 1000;
  frame = f;
  return true;
}

int format_candump_line(const hal::CanFrame& frame, std::int64_t time_ns, const char* iface,
                        char* out, int cap) noexcept {
  const std::int64_t t = time_ns < 0 ? 0 : time_ns;
  const long long sec = t / 1'000'000'000LL;
  const long long usec = (t % 1'000'000'000LL) / 1000;
  int n = frame.extended ? std::snprintf(out, static_cast<std::size_t>(cap),
                                         "(%lld.%06lld) %s %08X#", sec, usec, iface, frame.id)
                         : std::snprintf(out, static_cast<std::size_t>(cap),
                                         "(%lld.%06lld) %s %03X#", sec, usec, iface, frame.id);
  if (n < 0 || n >= cap) return -1;
  static const char kHex[] = "0123456789ABCDEF";
  const int dlc = frame.dlc > 8 ? 8 : frame.dlc;
  if (n + 2 * dlc + 2 > cap) return -1;
  for (int i = 0; i < dlc; ++i) {
    out[n++] = kHex[frame.data[i] >> 4U];
    out[n++] = kHex[frame.data[i] & 0xFU];
  }
  out[n++] = '\n';
  out[n] = '\0';
  return n;
}

CandumpCanBus::~CandumpCanBus() { close(); }

// A regular input file is read through once at init: a malformed line stops
// the board before the loop with its file and line named (a FIFO cannot be
// read ahead: its malformed lines are skipped and counted as error frames).
bool CandumpCanBus::check_input_file(const char* path, io::ErrorText& error) noexcept {
  struct stat st {};
  if (::stat(path, &st) != 0) {
    error.set("%s: cannot open the CAN input", path);
    return false;
  }
  if (!S_ISREG(st.st_mode)) return true;
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) {
    error.set("%s: cannot open the CAN input", path);
    return false;
  }
  constexpr int kLine = 256;  // receive()'s line buffer
  char line[kLine];
  int len = 0;
  int line_no = 1;
  bool ok = true;
  bool nul = false;
  std::int64_t last_ns = -1;
  // Byte by byte (a NUL inside a line must not hide the rest of it).
  for (int c = std::fgetc(f); ok; c = std::fgetc(f)) {
    if (c != EOF && c != '\n') {
      if (c == '\0') nul = true;
      if (len < kLine - 1) line[len] = static_cast<char>(c);
      ++len;
      continue;
    }
    if (len >= kLine - 1) {
      error.set("%s:%d: line longer than %d characters", path, line_no, kLine - 2);
      ok = false;
      break;
    }
    line[len] = '\0';
    const bool skip = len == 0 || line[0] == '#' || (len == 1 && line[0] == '\r');
    hal::CanFrame frame;
    if (!skip && (nul || !parse_candump_line(line, frame))) {
      error.set("%s:%d: malformed candump line (expected '(seconds.micros) IFACE ID#DATA')", path,
                line_no);
      ok = false;
    } else if (!skip && frame.timestamp_ns < last_ns) {
      error.set("%s:%d: time goes backwards (the frames must be in time order)", path, line_no);
      ok = false;
    } else if (!skip) {
      last_ns = frame.timestamp_ns;
    }
    if (c == EOF) break;
    len = 0;
    nul = false;
    ++line_no;
  }
  (void)std::fclose(f);
  return ok;
}

bool CandumpCanBus::open(const char* interface_name, const char* log_path, const char* input_path,
                         io::ErrorText& error, bool wait_when_full) noexcept {
  close();
  wait_when_full_ = wait_when_full;
  if (interface_name != nullptr) {
    (void)std::snprintf(iface_, sizeof iface_, "%s", interface_name);
  }
  if (log_path != nullptr && log_path[0] != '\0') {
    log_ = std::fopen(log_path, "w");
    if (log_ == nullptr) {
      error.set("%s: cannot open the CAN log for writing", log_path);
      return false;
    }
    // Our own buffer: stdio allocates nothing on the first write.
    (void)std::setvbuf(log_, log_buf_, _IOFBF, kLogBuffer);
    head_.store(0);
    tail_.store(0);
    writer_stop_.store(false);
    write_failures_.store(0);
    write_failures_seen_ = 0;
    log_overflows_ = 0;
    const int rc = ::pthread_create(&writer_, nullptr, &CandumpCanBus::writer_entry, this);
    if (rc != 0) {
      error.set("%s: cannot start the CAN log writer thread (%s)", log_path, std::strerror(rc));
      close();
      return false;
    }
    writer_running_ = true;
  }
  if (input_path != nullptr && input_path[0] != '\0') {
    if (!check_input_file(input_path, error)) {
      close();
      return false;
    }
    in_fd_ =
        ::open(input_path, O_RDONLY | O_NONBLOCK);  // NOLINT(cppcoreguidelines-pro-type-vararg)
    if (in_fd_ < 0) {
      error.set("%s: cannot open the CAN input", input_path);
      close();
      return false;
    }
  }
  t0_ = clock_.now_ns();
  status_ = hal::CanStatus{};
  return true;
}

void CandumpCanBus::close() noexcept {
  if (writer_running_) {
    writer_stop_.store(true, std::memory_order_release);
    (void)::pthread_join(writer_, nullptr);  // its last drain writes every queued line
    writer_running_ = false;
  }
  if (log_ != nullptr) {
    (void)std::fclose(log_);
    log_ = nullptr;
  }
  if (in_fd_ >= 0) {
    (void)::close(in_fd_);
    in_fd_ = -1;
  }
}

void CandumpCanBus::flush() noexcept {
  if (log_ == nullptr) return;
  (void)wait_until_drained();
  (void)std::fflush(log_);  // stdio locks the FILE against the writer's own fflush
}

void* CandumpCanBus::writer_entry(void* self) noexcept {
  static_cast<CandumpCanBus*>(self)->writer_main();
  return nullptr;
}

void CandumpCanBus::writer_main() noexcept {
  // A log writer must not compete with the loop: leave the SCHED_FIFO it
  // inherited from the firmware's main thread.
  sched_param sp{};
  sp.sched_priority = 0;
  (void)::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &sp);
  for (;;) {
    const bool stop = writer_stop_.load(std::memory_order_acquire);
    if (drain()) (void)std::fflush(log_);
    if (stop) return;  // the drain above came after the last send
    sleep_ns(kWriterPeriodNs);
  }
}

bool CandumpCanBus::drain() noexcept {
  std::uint32_t tail = tail_.load(std::memory_order_relaxed);
  const std::uint32_t head = head_.load(std::memory_order_acquire);
  if (tail == head) return false;
  for (; tail != head; ++tail) {  // at most kLogSlots lines
    const LogSlot& slot = ring_[tail % kLogSlots];
    if (std::fwrite(slot.text, 1, slot.len, log_) != slot.len) {
      write_failures_.fetch_add(1, std::memory_order_relaxed);
    }
    tail_.store(tail + 1, std::memory_order_release);
  }
  return true;
}

bool CandumpCanBus::wait_for_room(std::uint32_t head) noexcept {
  for (int i = 0; i < kWaitSteps; ++i) {
    if (head - tail_.load(std::memory_order_acquire) < kLogSlots) return true;
    sleep_ns(1'000'000);
  }
  return false;
}

bool CandumpCanBus::wait_until_drained() noexcept {
  for (int i = 0; i < kWaitSteps; ++i) {
    if (tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_relaxed)) return true;
    sleep_ns(1'000'000);
  }
  return false;
}

hal::CanTxResult CandumpCanBus::send(const hal::CanFrame& frame) noexcept {
  if (queue_full_left_ > 0) {
    --queue_full_left_;
    status_.tx_queue_full = true;
    ++status_.tx_dropped;
    return hal::CanTxResult::QueueFull;
  }
  status_.tx_queue_full = false;
  if (frame.dlc > 8) return hal::CanTxResult::Error;
  if (log_ != nullptr) {
    // Lines the writer failed to write since the last send are dropped frames.
    const std::uint32_t failed = write_failures_.load(std::memory_order_relaxed);
    status_.tx_dropped += failed - write_failures_seen_;
    write_failures_seen_ = failed;
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const bool room = head - tail_.load(std::memory_order_acquire) < kLogSlots ||
                      (wait_when_full_ && wait_for_room(head));
    if (!room) {
      ++log_overflows_;
      ++status_.tx_dropped;
      status_.tx_queue_full = true;
      return hal::CanTxResult::QueueFull;
    }
    LogSlot& slot = ring_[head % kLogSlots];
    const int n = format_candump_line(frame, clock_.now_ns() - t0_, iface_, slot.text,
                                      static_cast<int>(sizeof slot.text));
    if (n < 0) {
      ++status_.tx_dropped;
      return hal::CanTxResult::Error;
    }
    slot.len = static_cast<std::uint8_t>(n);
    head_.store(head + 1, std::memory_order_release);
  }
  ++status_.tx_frames;
  return hal::CanTxResult::Sent;
}

bool CandumpCanBus::next_input_line(char* line, int cap) noexcept {
  // Bounded: at most one read per call, at most one line returned.
  for (int attempt = 0; attempt < 2; ++attempt) {
    for (int i = 0; i < in_len_; ++i) {
      if (in_buf_[i] != '\n') continue;
      const int len = i < cap - 1 ? i : cap - 1;
      std::memcpy(line, in_buf_, static_cast<std::size_t>(len));
      line[len] = '\0';
      std::memmove(in_buf_, in_buf_ + i + 1, static_cast<std::size_t>(in_len_ - i - 1));
      in_len_ -= i + 1;
      return true;
    }
    if (in_len_ == static_cast<int>(sizeof in_buf_)) in_len_ = 0;  // over-long line: drop it
    const ssize_t got =
        ::read(in_fd_, in_buf_ + in_len_, sizeof in_buf_ - static_cast<std::size_t>(in_len_));
    if (got <= 0) return false;
    in_len_ += static_cast<int>(got);
  }
  return false;
}

bool CandumpCanBus::receive(hal::CanFrame& out) noexcept {
  if (in_fd_ < 0) return false;
  constexpr int kMaxLinesPerCall = 16;
  for (int i = 0; i < kMaxLinesPerCall && !have_pending_; ++i) {
    char line[256];
    if (!next_input_line(line, sizeof line)) return false;
    if (line[0] == '\0' || line[0] == '#') continue;
    if (parse_candump_line(line, pending_)) {
      have_pending_ = true;
    } else {
      ++status_.error_frames;
    }
  }
  if (!have_pending_) return false;
  if (pending_.timestamp_ns > clock_.now_ns() - t0_) return false;  // not due yet
  out = pending_;
  have_pending_ = false;
  ++status_.rx_frames;
  return true;
}

}  // namespace aarvis::hal::sim
