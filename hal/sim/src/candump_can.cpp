#include "aarvis/hal/sim/candump_can.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "aarvis/io/regular_file.hpp"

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

bool candump_line_is_blank_or_comment(const char* line) noexcept {
  const char* p = line;
  while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
  return *p == '\0' || *p == '#';
}

const char* skip_utf8_bom(const char* line) noexcept {
  const auto* u = reinterpret_cast<const unsigned char*>(line);
  return u[0] == 0xEF && u[1] == 0xBB && u[2] == 0xBF ? line + 3 : line;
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

// A regular input file is read through once at init: a malformed line, a
// frame on another interface or time going backwards stops the board before
// the loop with its file and line named (a FIFO cannot be read ahead: there
// such lines are skipped and counted as error frames). in_fd_ is open.
bool CandumpCanBus::check_input_file(const char* path, io::ErrorText& error) noexcept {
  constexpr int kLine = 256;  // receive()'s line buffer
  char line[kLine];
  char chunk[4096];
  int len = 0;
  int line_no = 1;
  bool nul = false;
  std::int64_t last_ns = -1;
  ssize_t got = 0;
  int pos = 0;
  // Byte by byte (a NUL inside a line must not hide the rest of it); the
  // last line may lack its newline. Bounded by the file's size.
  for (;;) {
    int c = -1;  // -1: end of file
    if (pos == got) {
      got = ::read(in_fd_, chunk, sizeof chunk);
      pos = 0;
      if (got < 0 && errno == EINTR) {
        got = 0;
        continue;
      }
      if (got < 0) {
        error.set("%s: cannot read the CAN input (%s)", path, std::strerror(errno));
        return false;
      }
    }
    if (pos < got) c = static_cast<unsigned char>(chunk[pos++]);
    if (c >= 0 && c != '\n') {
      if (c == '\0') nul = true;
      if (len < kLine - 1) line[len] = static_cast<char>(c);
      ++len;
      continue;
    }
    if (c < 0 && len == 0) break;  // end of file after a newline
    if (len >= kLine - 1) {
      error.set("%s:%d: line longer than %d characters", path, line_no, kLine - 2);
      return false;
    }
    line[len] = '\0';
    const char* text = line_no == 1 ? skip_utf8_bom(line) : line;
    if (!candump_line_is_blank_or_comment(text)) {
      hal::CanFrame frame;
      char iface[16];
      if (nul || !parse_candump_line(text, frame, iface, sizeof iface)) {
        error.set("%s:%d: malformed candump line (expected '(seconds.micros) IFACE ID#DATA')",
                  path, line_no);
        return false;
      }
      if (std::strcmp(iface, iface_) != 0) {
        error.set("%s:%d: frame on interface '%s', but this bus is '%s' (can.interface)", path,
                  line_no, iface, iface_);
        return false;
      }
      if (frame.timestamp_ns < last_ns) {
        error.set("%s:%d: time goes backwards (the frames must be in time order)", path, line_no);
        return false;
      }
      last_ns = frame.timestamp_ns;
    }
    if (c < 0) break;
    len = 0;
    nul = false;
    ++line_no;
  }
  if (::lseek(in_fd_, 0, SEEK_SET) != 0) {
    error.set("%s: cannot rewind the CAN input (%s)", path, std::strerror(errno));
    return false;
  }
  return true;
}

bool CandumpCanBus::open_input(const char* path, io::ErrorText& error) noexcept {
  // O_NONBLOCK: a FIFO opens without waiting for its writer, and receive()
  // never waits for a line.
  in_fd_ = ::open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);  // NOLINT(cppcoreguidelines-pro-type-vararg)
  if (in_fd_ < 0) {
    error.set("%s: cannot open the CAN input (%s)", path, std::strerror(errno));
    return false;
  }
  struct stat st {};
  if (::fstat(in_fd_, &st) != 0) {
    error.set("%s: cannot open the CAN input (%s)", path, std::strerror(errno));
    return false;
  }
  if (S_ISFIFO(st.st_mode)) return true;
  if (!S_ISREG(st.st_mode)) {
    error.set("%s: the CAN input is %s, not a regular file or a FIFO", path,
              io::file_kind(static_cast<unsigned>(st.st_mode)));
    return false;
  }
  return check_input_file(path, error);
}

bool CandumpCanBus::open_log(const char* path, io::ErrorText& error) noexcept {
  const int n = std::snprintf(log_path_, sizeof log_path_, "%s", path);
  if (n < 0 || n >= static_cast<int>(sizeof log_path_)) {
    error.set("%s: CAN log path longer than %d characters", path,
              static_cast<int>(sizeof log_path_) - 1);
    log_path_[0] = '\0';
    return false;
  }
  // O_NONBLOCK for the open only: a FIFO without a reader is refused (ENXIO)
  // instead of blocking init forever.
  log_fd_ = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_NONBLOCK | O_CLOEXEC,  // NOLINT
                   0644);
  if (log_fd_ < 0) {
    error.set("%s: cannot open the CAN log for writing (%s)", path,
              errno == ENXIO ? "a FIFO with no reader" : std::strerror(errno));
    return false;
  }
  struct stat st {};
  const int flags = ::fcntl(log_fd_, F_GETFL);  // NOLINT(cppcoreguidelines-pro-type-vararg)
  if (::fstat(log_fd_, &st) != 0 || flags < 0 ||
      ::fcntl(log_fd_, F_SETFL, flags & ~O_NONBLOCK) != 0) {  // NOLINT
    error.set("%s: cannot open the CAN log for writing (%s)", path, std::strerror(errno));
    return false;
  }
  log_is_regular_ = S_ISREG(st.st_mode);
  const int rc = ::pthread_create(&writer_, nullptr, &CandumpCanBus::writer_entry, this);
  if (rc != 0) {
    error.set("%s: cannot start the CAN log writer thread (%s)", path, std::strerror(rc));
    return false;
  }
  writer_running_ = true;
  return true;
}

bool CandumpCanBus::open(const char* interface_name, const char* log_path, const char* input_path,
                         io::ErrorText& error, bool wait_when_full) noexcept {
  close();
  // Counters of this opening only (the writer thread is not running).
  head_.store(0);
  tail_.store(0);
  done_.store(0);
  writer_stop_.store(false);
  write_failures_.store(0);
  lines_written_.store(0);
  lines_lost_.store(0);
  log_errno_.store(0);
  lines_queued_ = 0;
  write_failures_seen_ = 0;
  log_overflows_ = 0;
  log_buf_len_ = 0;
  log_buf_lines_ = 0;
  file_bytes_ = 0;
  write_failed_ = false;
  wait_when_full_ = wait_when_full;
  in_first_line_ = true;
  in_len_ = 0;
  have_pending_ = false;
  if (interface_name != nullptr) {
    // Never cut a name: the log would name another interface than configured.
    const int n = std::snprintf(iface_, sizeof iface_, "%s", interface_name);
    if (n <= 0 || n >= static_cast<int>(sizeof iface_)) {
      error.set("CAN interface name '%s' is not 1 .. %d characters", interface_name,
                static_cast<int>(sizeof iface_) - 1);
      return false;
    }
  }
  // The input first: a refused input must not have truncated an old log.
  if (input_path != nullptr && input_path[0] != '\0' && !open_input(input_path, error)) {
    close();
    return false;
  }
  if (log_path != nullptr && log_path[0] != '\0' && !open_log(log_path, error)) {
    close();
    return false;
  }
  t0_ = clock_.now_ns();
  status_ = hal::CanStatus{};
  return true;
}

void CandumpCanBus::close() noexcept {
  (void)finish_log();
  log_path_[0] = '\0';
  if (in_fd_ >= 0) {
    (void)::close(in_fd_);
    in_fd_ = -1;
  }
}

void CandumpCanBus::flush() noexcept {
  if (log_fd_ < 0) return;
  (void)wait_until_drained();
}

bool CandumpCanBus::finish_log() noexcept {
  if (writer_running_) {
    flush();
    writer_stop_.store(true, std::memory_order_release);
    (void)::pthread_join(writer_, nullptr);  // its last drain writes every queued line
    writer_running_ = false;
  }
  if (log_fd_ >= 0) {
    // A regular file's data must reach the disk; devices and FIFOs (EINVAL,
    // /dev/null) have nothing to sync.
    if (::fsync(log_fd_) != 0 && errno != EINVAL && errno != EROFS) {
      int expected = 0;
      (void)log_errno_.compare_exchange_strong(expected, errno);
    }
    if (::close(log_fd_) != 0 && errno != EINTR) {
      int expected = 0;
      (void)log_errno_.compare_exchange_strong(expected, errno);
    }
    log_fd_ = -1;
  }
  return log_counters().complete();
}

CanLogCounters CandumpCanBus::log_counters() const noexcept {
  CanLogCounters c;
  c.lines_queued = lines_queued_;
  c.lines_written = lines_written_.load(std::memory_order_acquire);
  c.lines_lost = lines_lost_.load(std::memory_order_acquire);
  c.ring_overflows = log_overflows_;
  c.error_number = log_errno_.load(std::memory_order_acquire);
  return c;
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
    drain();
    if (stop) return;  // the drain above came after the last send
    sleep_ns(kWriterPeriodNs);
  }
}

void CandumpCanBus::write_out() noexcept {
  if (log_buf_len_ == 0) return;
  std::size_t off = 0;
  int err = 0;
  // Each write either makes progress or fails; EINTR retries are bounded too.
  for (int attempt = 0; off < log_buf_len_ && !write_failed_ && attempt < 1000; ++attempt) {
    const ssize_t w = ::write(log_fd_, log_buf_ + off, log_buf_len_ - off);
    if (w > 0) {
      off += static_cast<std::size_t>(w);
    } else if (w < 0 && errno == EINTR) {
      continue;
    } else {
      err = w < 0 ? errno : EIO;
      break;
    }
  }
  if (off == log_buf_len_) {
    file_bytes_ += off;
    lines_written_.fetch_add(log_buf_lines_, std::memory_order_release);
  } else {
    // The lines wholly written stay; the file is cut back to the last of
    // them (no partial line for a reader to trip on) and nothing more is
    // written: every later line is lost, and counted.
    std::uint64_t whole = 0;
    std::size_t whole_bytes = 0;
    for (std::size_t i = 0; i < off; ++i) {
      if (log_buf_[i] == '\n') {
        ++whole;
        whole_bytes = i + 1;
      }
    }
    if (!write_failed_) {
      int expected = 0;
      (void)log_errno_.compare_exchange_strong(expected, err != 0 ? err : EIO);
      if (log_is_regular_) {
        (void)::ftruncate(log_fd_, static_cast<off_t>(file_bytes_ + whole_bytes));
      }
    }
    write_failed_ = true;
    lines_written_.fetch_add(whole, std::memory_order_release);
    lines_lost_.fetch_add(log_buf_lines_ - whole, std::memory_order_release);
    write_failures_.fetch_add(static_cast<std::uint32_t>(log_buf_lines_ - whole),
                              std::memory_order_relaxed);
  }
  log_buf_len_ = 0;
  log_buf_lines_ = 0;
}

void CandumpCanBus::drain() noexcept {
  std::uint32_t tail = tail_.load(std::memory_order_relaxed);
  const std::uint32_t head = head_.load(std::memory_order_acquire);
  if (tail == head) return;
  for (; tail != head; ++tail) {  // at most kLogSlots lines
    const LogSlot& slot = ring_[tail % kLogSlots];
    if (log_buf_len_ + slot.len > kLogBuffer) write_out();
    std::memcpy(log_buf_ + log_buf_len_, slot.text, slot.len);
    log_buf_len_ += slot.len;
    ++log_buf_lines_;
    tail_.store(tail + 1, std::memory_order_release);
  }
  write_out();
  done_.store(tail, std::memory_order_release);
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
    if (done_.load(std::memory_order_acquire) == head_.load(std::memory_order_relaxed)) return true;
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
  if (log_fd_ >= 0) {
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
    ++lines_queued_;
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
    if (got == 0 && in_len_ > 0) {
      // End of the file (or the FIFO's writer closed it): the last line
      // needs no newline.
      const int len = in_len_ < cap - 1 ? in_len_ : cap - 1;
      std::memcpy(line, in_buf_, static_cast<std::size_t>(len));
      line[len] = '\0';
      in_len_ = 0;
      return true;
    }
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
    const char* text = in_first_line_ ? skip_utf8_bom(line) : line;
    in_first_line_ = false;
    if (candump_line_is_blank_or_comment(text)) continue;
    char iface[16];
    if (parse_candump_line(text, pending_, iface, sizeof iface) &&
        std::strcmp(iface, iface_) == 0) {
      have_pending_ = true;
    } else {
      ++status_.error_frames;  // malformed, or not on this bus's interface
    }
  }
  if (!have_pending_) return false;
  if (pending_.timestamp_ns > clock_.now_ns() - t0_) return false;  // not due yet
  out = pending_;
  // The log's time is relative to the board's start (t0_, as the output log
  // writes it); a received frame is stamped on the board clock, as the
  // kernel stamps it on the target: TIME_SYNC's offset is taken against it.
  out.timestamp_ns = pending_.timestamp_ns + t0_;
  have_pending_ = false;
  ++status_.rx_frames;
  return true;
}

}  // namespace aarvis::hal::sim
