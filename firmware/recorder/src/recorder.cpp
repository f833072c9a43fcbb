#include "aarvis/recorder/recorder.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <new>

namespace aarvis::recorder {

namespace {
constexpr std::int64_t kWriterPeriodNs = 2'000'000;  // the writer looks at the ring every 2 ms
constexpr std::uint32_t kSyncEveryRecords = 60;      // fdatasync about once a second at 60 Hz
// (and the records skipped after a write error before the next try)
constexpr int kNameCap = 64;

void sleep_ns(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  // EINTR cuts a sleep short: the caller's loop looks again, nothing is lost.
  (void)::nanosleep(&ts, nullptr);
}

std::uint64_t mib(int n) noexcept { return static_cast<std::uint64_t>(n) * 1024U * 1024U; }

void copy_text(char* dst, int cap, const char* src) noexcept {
  (void)std::snprintf(dst, static_cast<std::size_t>(cap), "%s", src != nullptr ? src : "");
}
}  // namespace

// ---------------------------------------------------------------------------
// The taps: each passes every call to the board's device and keeps what it
// answered in the cycle's slot (nothing outside begin_cycle/end_cycle).

class Recorder::ClockTap final : public hal::Clock {
 public:
  ClockTap(Recorder& r, hal::Clock& inner) noexcept : r_(r), inner_(inner) {}
  std::int64_t now_ns() const noexcept override {
    const std::int64_t t = inner_.now_ns();
    CycleEntry* e = r_.current();
    if (e != nullptr) {
      if (e->clock_reads < kMaxClockReads) {
        e->clock_ns[e->clock_reads++] = t;
      } else {
        e->flags |= kFlagCapped;
      }
    }
    return t;
  }
  void sleep_until(std::int64_t t_ns) noexcept override { inner_.sleep_until(t_ns); }

 private:
  Recorder& r_;
  hal::Clock& inner_;
};

class Recorder::CameraTap final : public hal::Camera {
 public:
  CameraTap(Recorder& r, hal::Camera& inner) noexcept : r_(r), inner_(inner) {}
  hal::CameraStatus start() noexcept override { return inner_.start(); }
  void stop() noexcept override { inner_.stop(); }
  hal::CameraStatus acquire_latest(hal::Frame& out, std::int64_t timeout_ns) noexcept override {
    const hal::CameraStatus st = inner_.acquire_latest(out, timeout_ns);
    CycleEntry* e = r_.current();
    if (e == nullptr) return st;
    if ((e->flags & kFlagAcquired) != 0) e->flags |= kFlagCapped;  // one acquire per cycle kept
    e->flags |= kFlagAcquired;
    e->acquire_status = static_cast<std::uint8_t>(st);
    if (st == hal::CameraStatus::Ok) {
      e->pixel_format = static_cast<std::uint8_t>(out.format);
      e->frame_width = out.width;
      e->frame_height = out.height;
      e->pixel_step = out.pixel_step;
      e->stride_bytes = static_cast<std::int64_t>(out.stride_bytes);
      e->exposure_ns = out.exposure_ns;
      e->sequence = out.sequence;
      if (out.luma == nullptr) e->flags |= kFlagLumaNull;
    }
    return st;
  }
  // After the pipeline ran on the frame (the executive releases it at the
  // end of the pose stage): the pixels, and in Roi mode this cycle's ROI.
  void release(const hal::Frame& frame) noexcept override {
    if (r_.current() != nullptr) r_.copy_pixels(frame);
    inner_.release(frame);
  }
  hal::CameraCounters counters() const noexcept override { return inner_.counters(); }

 private:
  Recorder& r_;
  hal::Camera& inner_;
};

class Recorder::CanTap final : public hal::CanBus {
 public:
  CanTap(Recorder& r, hal::CanBus& inner) noexcept : r_(r), inner_(inner) {}
  hal::CanTxResult send(const hal::CanFrame& f) noexcept override {
    const hal::CanTxResult res = inner_.send(f);
    CycleEntry* e = r_.current();
    if (e != nullptr) {
      if (e->can_tx < kMaxCanTx) {
        keep(e->tx[e->can_tx++], f, static_cast<std::uint8_t>(res));
      } else {
        e->flags |= kFlagCapped;
      }
    }
    return res;
  }
  // Every call is kept, an empty answer too (result 0), so the replay
  // answers the link's calls in the same order.
  bool receive(hal::CanFrame& out) noexcept override {
    const bool got = inner_.receive(out);
    CycleEntry* e = r_.current();
    if (e != nullptr) {
      if (e->can_rx < kMaxCanRx) {
        CanEntry& c = e->rx[e->can_rx++];
        if (got) {
          keep(c, out, 1);
        } else {
          c = CanEntry{};
        }
      } else {
        e->flags |= kFlagCapped;
      }
    }
    return got;
  }
  hal::CanStatus status() const noexcept override {
    const hal::CanStatus s = inner_.status();
    CycleEntry* e = r_.current();
    if (e != nullptr) {
      if (e->can_status < kMaxCanStatus) {
        CanStatusEntry& c = e->status[e->can_status++];
        c.state = static_cast<std::uint8_t>(s.state);
        c.tx_queue_full = s.tx_queue_full ? 1 : 0;
        c.link_up = s.link_up ? 1 : 0;
        c.tx_frames = s.tx_frames;
        c.tx_dropped = s.tx_dropped;
        c.rx_frames = s.rx_frames;
        c.error_frames = s.error_frames;
        c.link_down_errors = s.link_down_errors;
      } else {
        e->flags |= kFlagCapped;
      }
    }
    return s;
  }

 private:
  static void keep(CanEntry& c, const hal::CanFrame& f, std::uint8_t result) noexcept {
    c.id = f.id;
    c.extended = f.extended ? 1 : 0;
    c.dlc = f.dlc;
    c.result = result;
    std::memcpy(c.data, f.data, sizeof c.data);
    c.timestamp_ns = f.timestamp_ns;
  }
  Recorder& r_;
  hal::CanBus& inner_;
};

// ---------------------------------------------------------------------------

Recorder::Recorder() noexcept = default;
Recorder::~Recorder() {
  close();
  delete clock_tap_;
  delete camera_tap_;
  delete can_tap_;
  delete[] slots_;
  delete[] files_;
}

bool Recorder::open(const RecorderConfig& config, const RunInfo& info,
                    io::ErrorText& error) noexcept {
  config_ = config;
  if (!config.enabled) return true;
  if (slots_ != nullptr) {
    error.set("recorder: opened twice");
    return false;
  }
  if (info.width <= 0 || info.height <= 0 || config.ring_slots < 2 || config.decimation < 1 ||
      config.segment_mb < 1 || config.total_mb < config.segment_mb) {
    error.set("recorder: bad settings (ring_slots %d, decimation %d, segment_mb %d, total_mb %d)",
              config.ring_slots, config.decimation, config.segment_mb, config.total_mb);
    return false;
  }
  // The folder: created if missing (one level), and it must be a writable directory.
  if (::mkdir(config.dir, 0755) != 0 && errno != EEXIST) {
    error.set("recorder.dir %s: cannot create the recording folder (%s)", config.dir,
              std::strerror(errno));
    return false;
  }
  struct stat st {};
  if (::stat(config.dir, &st) != 0 || !S_ISDIR(st.st_mode) || ::access(config.dir, W_OK) != 0) {
    error.set("recorder.dir %s: not a writable directory", config.dir);
    return false;
  }
  // The segments already there (earlier runs): counted against total_mb;
  // this run's number is one more than the highest.
  int existing = 0;
  std::uint32_t max_run = 0;
  DIR* d = ::opendir(config.dir);
  if (d == nullptr) {
    error.set("recorder.dir %s: cannot list (%s)", config.dir, std::strerror(errno));
    return false;
  }
  for (int i = 0; i < 1'000'000; ++i) {  // bounded: a folder of a million names is refused
    const dirent* de = ::readdir(d);
    if (de == nullptr) break;
    std::uint32_t r = 0;
    std::uint32_t s = 0;
    if (!parse_segment_name(de->d_name, r, s)) continue;
    ++existing;
    if (r > max_run) max_run = r;
  }
  files_cap_ = existing + config.total_mb / config.segment_mb + 2;
  files_ = new (std::nothrow) SegmentFile[static_cast<std::size_t>(files_cap_)];  // flight-ok: init
  if (files_ == nullptr) {
    (void)::closedir(d);
    error.set("recorder: no memory for the segment table");
    return false;
  }
  ::rewinddir(d);
  for (int i = 0; i < 1'000'000 && files_n_ < files_cap_; ++i) {
    const dirent* de = ::readdir(d);
    if (de == nullptr) break;
    SegmentFile f{};
    if (!parse_segment_name(de->d_name, f.run, f.segment)) continue;
    char path[kDirCapacity + sizeof de->d_name + 2];
    (void)std::snprintf(path, sizeof path, "%s/%s", config.dir, de->d_name);
    struct stat fs {};
    f.bytes = ::stat(path, &fs) == 0 ? static_cast<std::uint64_t>(fs.st_size) : 0U;
    // Insertion in (run, segment) order: oldest first.
    int j = files_n_++;
    while (j > 0 && (files_[j - 1].run > f.run ||
                     (files_[j - 1].run == f.run && files_[j - 1].segment > f.segment))) {
      files_[j] = files_[j - 1];
      --j;
    }
    files_[j] = f;
  }
  (void)::closedir(d);

  header_ = SegmentHeader{};
  header_.run = max_run + 1U;
  header_.mode = static_cast<std::uint8_t>(config.mode);
  header_.decimation = config.decimation;
  header_.width = info.width;
  header_.height = info.height;
  header_.config_hash = info.config_hash;
  copy_text(header_.build_id, kIdCapacity, info.build_id);
  copy_text(header_.board, static_cast<int>(sizeof header_.board), info.board);
  copy_text(header_.config_path, kTextCapacity, info.config_path);
  copy_text(header_.scenario_dir, kTextCapacity, info.scenario_dir);

  const auto frame = static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.height);
  const auto dec = static_cast<std::size_t>(info.width / config.decimation) *
                   static_cast<std::size_t>(info.height / config.decimation);
  pixel_capacity_ = config.mode == Mode::Full ? frame : frame + dec;
  // Slots 8-byte aligned: each starts with a CycleEntry.
  slot_bytes_ = (sizeof(CycleEntry) + pixel_capacity_ + 7U) & ~static_cast<std::size_t>(7U);
  if (slot_bytes_ > kMaxPayload) {
    error.set("recorder: a %dx%d frame does not fit a record (%u bytes at most)", info.width,
              info.height, kMaxPayload);
    return false;
  }
  nslots_ = config.ring_slots;
  const std::size_t total = slot_bytes_ * static_cast<std::size_t>(nslots_);
  slots_ = new (std::nothrow) std::uint8_t[total];  // flight-ok: init, the ring
  if (slots_ == nullptr) {
    error.set("recorder: no memory for %d ring slots of %zu bytes", nslots_, slot_bytes_);
    return false;
  }
  std::memset(slots_, 0, total);  // touch every page now, not in the loop
  head_.store(0);
  tail_.store(0);
  stop_.store(false);
  const int rc = ::pthread_create(&writer_, nullptr, &Recorder::writer_entry, this);
  if (rc != 0) {
    delete[] slots_;
    slots_ = nullptr;
    error.set("recorder: cannot start the writer thread (%s)", std::strerror(rc));
    return false;
  }
  writer_running_ = true;
  recording_ = config.record_at_start;
  return true;
}

const char* to_string(RecorderState s) noexcept {
  switch (s) {
    case RecorderState::Disabled:
      return "disabled";
    case RecorderState::Stopped:
      return "stopped";
    case RecorderState::Recording:
      return "recording";
  }
  return "?";
}

RecorderState Recorder::state() const noexcept {
  if (slots_ == nullptr) return RecorderState::Disabled;
  return recording_ && !stop_pending_ ? RecorderState::Recording : RecorderState::Stopped;
}

bool Recorder::start() noexcept {
  if (slots_ == nullptr) return false;  // no ring: none is allocated at run time
  if (stop_pending_) {
    stop_pending_ = false;  // stop then start in one cycle: the segment goes on
    --stops_;
    return true;
  }
  if (recording_) return true;
  recording_ = true;
  start_flag_ = true;
  ++starts_;
  return true;
}

void Recorder::stop() noexcept {
  if (slots_ == nullptr || !recording_ || stop_pending_) return;
  ++stops_;
  if (filling_) {
    stop_pending_ = true;  // this cycle is the last record: end_cycle() publishes it first
    return;
  }
  recording_ = false;
  close_at_.store(head_.load(std::memory_order_relaxed), std::memory_order_release);
}

hal::Board Recorder::tap(const hal::Board& b) noexcept {
  if (slots_ == nullptr) return b;
  if (clock_tap_ == nullptr) {
    clock_tap_ = new (std::nothrow) ClockTap(*this, b.clock);  // flight-ok: init
    camera_tap_ = new (std::nothrow) CameraTap(*this, b.camera);  // flight-ok: init
    can_tap_ = new (std::nothrow) CanTap(*this, b.can);  // flight-ok: init
  }
  if (clock_tap_ == nullptr || camera_tap_ == nullptr || can_tap_ == nullptr) return b;
  return hal::Board{*clock_tap_, *camera_tap_, *can_tap_, b.health};
}

void Recorder::begin_cycle() noexcept {
  if (slots_ == nullptr) return;
  ++cycle_;
  filling_ = false;
  if (!recording_) return;  // stopped: the taps pass every call on, keep nothing
  ++offered_;
  const std::uint64_t h = head_.load(std::memory_order_relaxed);
  if (h - tail_.load(std::memory_order_acquire) >= static_cast<std::uint64_t>(nslots_)) {
    ++dropped_;  // the writer is behind by a whole ring: this cycle is not kept
    return;
  }
  cur_ = slots_ + static_cast<std::size_t>(h % static_cast<std::uint64_t>(nslots_)) * slot_bytes_;
  // Bytes, padding included, all zero: the record's CRC covers them (0.0 is all-zero bits).
  // cppcheck-suppress memsetClassFloat
  std::memset(cur_, 0, sizeof(CycleEntry));
  auto* e = reinterpret_cast<CycleEntry*>(cur_);
  e->recorded = cycle_;
  if (start_flag_) {
    e->flags |= kFlagRecordStart;  // a new segment: the writer closes the one before
    start_flag_ = false;
  }
  filling_ = true;
}

void Recorder::copy_pixels(const hal::Frame& f) noexcept {
  CycleEntry* e = current();
  const int w = header_.width;
  const int h = header_.height;
  const int step = f.format == hal::PixelFormat::Grey8 ? 1 : 2;
  // Only a frame of the configured size and a sane layout (the executive
  // refuses the others as WrongFormat without reading a pixel).
  if (e == nullptr || f.luma == nullptr || f.width != w || f.height != h ||
      f.pixel_step != step || f.stride_bytes < static_cast<std::ptrdiff_t>(w) * step) {
    return;
  }
  std::uint8_t* px = cur_ + sizeof(CycleEntry);
  std::size_t n = 0;
  auto row = [&](int y) { return f.luma + static_cast<std::ptrdiff_t>(y) * f.stride_bytes; };
  auto copy_span = [&](int y, int x0, int len) {
    const std::uint8_t* s = row(y) + static_cast<std::ptrdiff_t>(x0) * step;
    if (step == 1) {
      std::memcpy(px + n, s, static_cast<std::size_t>(len));
    } else {
      for (int x = 0; x < len; ++x) px[n + static_cast<std::size_t>(x)] = s[static_cast<std::ptrdiff_t>(2) * x];
    }
    n += static_cast<std::size_t>(len);
  };
  if (config_.mode == Mode::Full) {
    for (int y = 0; y < h; ++y) copy_span(y, 0, w);
  } else {
    // The crop: this cycle's ROI (frame pixels), clamped; none: the centre quarter.
    int x0 = w / 4;
    int y0 = h / 4;
    int x1 = 3 * w / 4;
    int y1 = 3 * h / 4;
    if (roi_ != nullptr && roi_->width > 0 && roi_->height > 0) {
      x0 = static_cast<int>(std::floor(roi_->x));
      y0 = static_cast<int>(std::floor(roi_->y));
      x1 = static_cast<int>(std::ceil(roi_->x + roi_->width));
      y1 = static_cast<int>(std::ceil(roi_->y + roi_->height));
    }
    x0 = x0 < 0 ? 0 : (x0 > w ? w : x0);
    y0 = y0 < 0 ? 0 : (y0 > h ? h : y0);
    x1 = x1 < x0 ? x0 : (x1 > w ? w : x1);
    y1 = y1 < y0 ? y0 : (y1 > h ? h : y1);
    for (int y = y0; y < y1; ++y) copy_span(y, x0, x1 - x0);
    e->roi_x = x0;
    e->roi_y = y0;
    e->roi_w = x1 - x0;
    e->roi_h = y1 - y0;
    const int nd = config_.decimation;
    e->dec_w = w / nd;
    e->dec_h = h / nd;
    for (int y = 0; y < e->dec_h; ++y) {
      const std::uint8_t* s = row(y * nd);
      for (int x = 0; x < e->dec_w; ++x) {
        px[n++] = s[static_cast<std::ptrdiff_t>(x) * nd * step];
      }
    }
  }
  e->pixel_bytes = static_cast<std::uint32_t>(n);
  e->flags |= kFlagPixels;
}

void Recorder::end_cycle(const executive::CycleRecord& r, std::int64_t start_ns) noexcept {
  if (filling_) publish(r, start_ns);
  if (stop_pending_) {
    stop_pending_ = false;
    recording_ = false;
    close_at_.store(head_.load(std::memory_order_relaxed), std::memory_order_release);
  }
}

void Recorder::publish(const executive::CycleRecord& r, std::int64_t start_ns) noexcept {
  auto* e = reinterpret_cast<CycleEntry*>(cur_);
  e->index = r.index;
  e->start_ns = start_ns;
  e->deadline_ns = r.deadline_ns;
  e->wake_ns = r.wake_ns;
  e->end_ns = r.end_ns;
  for (int s = 0; s < 4; ++s) e->stage_ns[s] = r.stages.ns[s];
  e->skipped = r.skipped;
  e->frame_condition = static_cast<std::uint8_t>(r.frame);
  e->camera_status = static_cast<std::uint8_t>(r.camera);
  e->overran = r.overran ? 1 : 0;
  e->frame_sequence = r.frame_sequence;
  const executive::PositionReport& p = r.report;
  const executive::Measurement& m = r.measurement;
  e->output_state = static_cast<std::uint8_t>(p.state);
  e->measurement_valid = m.valid ? 1 : 0;
  e->vision_state = static_cast<std::uint8_t>(m.state);
  e->filtered_valid = p.filtered_valid ? 1 : 0;
  e->raw_valid = p.raw_valid ? 1 : 0;
  e->integrity = p.integrity;
  e->criteria[0] = p.criteria.mae;
  e->criteria[1] = p.criteria.jump_xy_px;
  e->criteria[2] = p.criteria.jump_width_px;
  e->criteria[3] = p.criteria.inside_percent;
  for (int i = 0; i < 3; ++i) {
    e->measured_m[i] = m.position_m[i];
    e->measured_sigma_m[i] = m.sigma_m[i];
    e->filtered_m[i] = p.filtered_m[i];
    e->filtered_sigma_m[i] = p.filtered_sigma_m[i];
  }
  e->latency_ns = p.latency_ns;
  filling_ = false;
  head_.store(head_.load(std::memory_order_relaxed) + 1U, std::memory_order_release);
}

// ---------------------------------------------------------------------------
// The writer thread.

void* Recorder::writer_entry(void* self) noexcept {
  static_cast<Recorder*>(self)->writer_main();
  return nullptr;
}

void Recorder::writer_main() noexcept {
  // Never compete with the loop: leave the SCHED_FIFO inherited from main.
  sched_param sp{};
  sp.sched_priority = 0;
  (void)::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &sp);
  for (;;) {
    const bool stopping = stop_.load(std::memory_order_acquire);  // close(): drain, then end
    // A record-stop took effect after the last slot written: the segment
    // ends now (its records complete and synced), not at the next start.
    if (tail_.load(std::memory_order_relaxed) == close_at_.load(std::memory_order_acquire)) {
      close_segment();
    }
    // Bounded per pass: at most one ring's worth, then look at stop again.
    for (int i = 0; i < nslots_ && !(paused_.load() && !stopping); ++i) {
      const std::uint64_t t = tail_.load(std::memory_order_relaxed);
      if (t == head_.load(std::memory_order_acquire)) break;
      const std::int64_t stall = stall_ns_.load(std::memory_order_relaxed);
      if (stall > 0) sleep_ns(stall);
      write_slot(slots_ + static_cast<std::size_t>(t % static_cast<std::uint64_t>(nslots_)) *
                              slot_bytes_);
      tail_.store(t + 1U, std::memory_order_release);
      if (t + 1U == close_at_.load(std::memory_order_acquire)) close_segment();  // the stop's last
    }
    if (stopping && tail_.load() == head_.load()) return;
    sleep_ns(kWriterPeriodNs);
  }
}

bool Recorder::write_record(std::uint32_t type, void* a, std::size_t na, void* b,
                            std::size_t nb) noexcept {
  RecordFrame fr;
  fr.type = type;
  fr.length = static_cast<std::uint32_t>(na + nb);
  fr.crc = crc32(b, nb, crc32(a, na));
  iovec v[3] = {{&fr, sizeof fr}, {a, na}, {b, nb}};
  const std::size_t want = sizeof fr + na + nb;
  std::size_t done = 0;
  int iov = 0;
  // Each writev either makes progress or fails; bounded retries for EINTR.
  for (int attempt = 0; done < want && attempt < 1000; ++attempt) {
    const ssize_t w = ::writev(fd_, v + iov, 3 - iov);
    if (w < 0) {
      if (errno == EINTR) continue;
      errno_.store(errno);
      return false;
    }
    done += static_cast<std::size_t>(w);
    auto left = static_cast<std::size_t>(w);
    while (iov < 3 && left >= v[iov].iov_len) {
      left -= v[iov].iov_len;
      ++iov;
    }
    if (iov < 3) {
      v[iov].iov_base = static_cast<std::uint8_t*>(v[iov].iov_base) + left;
      v[iov].iov_len -= left;
    }
  }
  segment_bytes_ += done;
  if (files_n_ > 0) files_[files_n_ - 1].bytes = segment_bytes_;
  return done == want;
}

void Recorder::enforce_total() noexcept {
  // The open segment may grow to segment_mb: keep the others within the rest.
  const std::uint64_t budget = mib(config_.total_mb) - mib(config_.segment_mb);
  std::uint64_t others = 0;
  for (int i = 0; i + 1 < files_n_; ++i) others += files_[i].bytes;
  while (files_n_ > 1 && others > budget) {
    char name[kNameCap];
    segment_name(files_[0].run, files_[0].segment, name, kNameCap);
    char path[kDirCapacity + kNameCap];
    (void)std::snprintf(path, sizeof path, "%s/%s", config_.dir, name);
    if (::unlink(path) != 0 && errno != ENOENT) errno_.store(errno);
    deleted_.fetch_add(1);
    others -= files_[0].bytes;
    for (int i = 1; i < files_n_; ++i) files_[i - 1] = files_[i];
    --files_n_;
  }
}

bool Recorder::open_segment() noexcept {
  ++segment_no_;
  char name[kNameCap];
  segment_name(header_.run, segment_no_, name, kNameCap);
  char path[kDirCapacity + kNameCap];
  (void)std::snprintf(path, sizeof path, "%s/%s", config_.dir, name);
  fd_ = ::open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);  // NOLINT(cppcoreguidelines-pro-type-vararg)
  if (fd_ < 0) {
    errno_.store(errno);
    return false;
  }
  if (files_n_ == files_cap_) {  // cannot happen with the cap from open(); drop the oldest entry
    for (int i = 1; i < files_n_; ++i) files_[i - 1] = files_[i];
    --files_n_;
  }
  files_[files_n_++] = SegmentFile{header_.run, segment_no_, 0};
  segment_bytes_ = 0;
  segments_.fetch_add(1);
  enforce_total();
  header_.segment = segment_no_;
  if (!write_record(kTypeHeader, &header_, sizeof header_, nullptr, 0)) {
    close_segment();
    // A segment without its whole header holds nothing: not left behind.
    if (::unlink(path) == 0) --files_n_;
    return false;
  }
  return true;
}

void Recorder::close_segment() noexcept {
  if (fd_ < 0) return;
  if (::fdatasync(fd_) != 0 && errno != EINVAL) errno_.store(errno);
  if (::close(fd_) != 0 && errno != EINTR) errno_.store(errno);
  fd_ = -1;
}

void Recorder::write_slot(std::uint8_t* slot) noexcept {
  const auto* e = reinterpret_cast<const CycleEntry*>(slot);
  const std::size_t record = sizeof(RecordFrame) + sizeof(CycleEntry) + e->pixel_bytes;
  // The first record after a record-start opens a new segment (the stop
  // closed the last one already, unless the writer had not got there).
  if ((e->flags & kFlagRecordStart) != 0) close_segment();
  // After a failed write (a full or failing disk), wait a second's worth of
  // records before the next try: no burst of new segments per record.
  if (backoff_ > 0) {
    --backoff_;
    write_errors_.fetch_add(1);
    return;
  }
  if (fd_ >= 0 && segment_bytes_ + record > mib(config_.segment_mb)) close_segment();
  if (fd_ < 0 && !open_segment()) {
    write_errors_.fetch_add(1);
    backoff_ = kSyncEveryRecords;
    return;
  }
  if (!write_record(kTypeCycle, slot, sizeof(CycleEntry), slot + sizeof(CycleEntry),
                    e->pixel_bytes)) {
    write_errors_.fetch_add(1);
    close_segment();  // the next record starts a new segment after the torn one
    backoff_ = kSyncEveryRecords;
    return;
  }
  const std::uint32_t n = written_.fetch_add(1) + 1U;
  if (n % kSyncEveryRecords == 0 && ::fdatasync(fd_) != 0 && errno != EINVAL) {
    errno_.store(errno);
  }
}

void Recorder::close() noexcept {
  if (writer_running_) {
    stop_.store(true, std::memory_order_release);
    (void)::pthread_join(writer_, nullptr);  // its last pass writes every queued record
    writer_running_ = false;
  }
  close_segment();
}

RecorderCounters Recorder::counters() const noexcept {
  RecorderCounters c;
  c.offered = offered_;
  c.dropped = dropped_;
  c.written = written_.load();
  c.write_errors = write_errors_.load();
  c.segments = segments_.load();
  c.segments_deleted = deleted_.load();
  c.run = header_.run;
  c.starts = starts_;
  c.stops = stops_;
  c.last_errno = errno_.load();
  return c;
}

}  // namespace aarvis::recorder
