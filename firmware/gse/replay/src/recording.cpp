#include "recording.hpp"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "aarvis/app/firmware.hpp"
#include "aarvis/hal/sim/candump_can.hpp"
#include "aarvis/recorder/format.hpp"
#include "aarvis/recorder/reader.hpp"
#include "replay.hpp"

namespace aarvis::replay {

namespace fs = std::filesystem;
using recorder::CycleEntry;
using recorder::SegmentHeader;

namespace {

std::string hex_bytes(const std::uint8_t* d, int n) {
  std::string s;
  char b[4];
  for (int i = 0; i < n; ++i) {
    (void)std::snprintf(b, sizeof b, i == 0 ? "%02X" : " %02X", d[i]);
    s += b;
  }
  return s;
}

// The cycle records of one run, segment after segment, each checked.
class RecordStream {
 public:
  RecordStream(const std::string& dir, std::uint32_t run) {
    std::error_code ec;
    std::vector<std::pair<std::uint32_t, std::string>> segs;
    std::uint32_t newest = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      std::uint32_t r = 0;
      std::uint32_t s = 0;
      const std::string name = e.path().filename().string();
      if (!recorder::parse_segment_name(name.c_str(), r, s)) continue;
      newest = std::max(newest, r);
      all_.push_back({r, s, e.path().string()});
    }
    if (ec) throw InputError(dir + ": cannot read the recording folder: " + ec.message());
    run_ = run != 0 ? run : newest;
    for (const Seg& s : all_) {
      if (s.run == run_) segs.push_back({s.segment, s.path});
    }
    if (segs.empty()) {
      throw InputError(dir + (run != 0 ? ": no segments of run " + std::to_string(run)
                                       : std::string(": no recording segments (run-*-seg-*.arec)")));
    }
    std::sort(segs.begin(), segs.end());
    for (const auto& s : segs) paths_.push_back(s.second), numbers_.push_back(s.first);
    buf_.reset(new std::uint8_t[recorder::kMaxPayload]);
    std::string err;
    if (!open_segment(0, err)) throw InputError(err);
    first_ = header_;
  }

  const SegmentHeader& header() const { return first_; }
  std::uint32_t run() const { return run_; }
  std::uint32_t segments_read() const { return static_cast<std::uint32_t>(seg_ + 1); }
  std::uint32_t first_segment() const { return numbers_.front(); }

  // The next cycle record; false at the end (error empty) or on a bad
  // record (error names file, record and byte).
  bool next(CycleEntry& e, std::vector<std::uint8_t>& pixels, std::string& error) {
    for (;;) {
      recorder::RecordFrame fr;
      const recorder::ReadStatus st = reader_->next(fr, buf_.get(), recorder::kMaxPayload);
      if (st == recorder::ReadStatus::End) {
        if (seg_ + 1 >= paths_.size()) return false;
        if (numbers_[seg_ + 1] != numbers_[seg_] + 1U) {
          error = paths_[seg_ + 1] + ": segment " + std::to_string(numbers_[seg_] + 1U) +
                  " of run " + std::to_string(run_) + " is missing before it";
          return false;
        }
        if (!open_segment(seg_ + 1, error)) return false;
        continue;
      }
      if (st != recorder::ReadStatus::Ok) {
        io::ErrorText t;
        reader_->describe(st, t);
        error = t.c_str();
        return false;
      }
      if (fr.type != recorder::kTypeCycle || fr.length < sizeof(CycleEntry)) {
        error = paths_[seg_] + ": record " + std::to_string(reader_->record_number()) +
                " at byte " + std::to_string(reader_->record_offset()) + " is not a cycle record";
        return false;
      }
      std::memcpy(&e, buf_.get(), sizeof e);
      if (e.pixel_bytes != fr.length - sizeof(CycleEntry)) {
        error = paths_[seg_] + ": record " + std::to_string(reader_->record_number()) +
                " at byte " + std::to_string(reader_->record_offset()) +
                ": pixel_bytes disagrees with the record length";
        return false;
      }
      pixels.assign(buf_.get() + sizeof e, buf_.get() + fr.length);
      return true;
    }
  }

 private:
  struct Seg {
    std::uint32_t run;
    std::uint32_t segment;
    // cppcheck-suppress unusedStructMember -- read in the constructor (segs.push_back)
    std::string path;
  };
  bool open_segment(std::size_t i, std::string& error) {
    seg_ = i;
    reader_ = std::make_unique<recorder::SegmentReader>();
    io::ErrorText t;
    if (!reader_->open(paths_[i].c_str(), t) || !reader_->read_header(header_, t)) {
      error = t.c_str();
      return false;
    }
    if (i > 0 && (header_.run != first_.run || header_.width != first_.width ||
                  header_.height != first_.height || header_.mode != first_.mode ||
                  header_.config_hash != first_.config_hash)) {
      error = paths_[i] + ": its header disagrees with the run's first segment";
      return false;
    }
    return true;
  }
  std::vector<Seg> all_;
  std::vector<std::string> paths_;
  std::vector<std::uint32_t> numbers_;
  std::uint32_t run_ = 0;
  std::size_t seg_ = 0;
  std::unique_ptr<recorder::SegmentReader> reader_;
  std::unique_ptr<std::uint8_t[]> buf_;
  SegmentHeader header_{};
  SegmentHeader first_{};
};

class PlaybackBoard;

// The devices answer from the cycle record being played.
class PlaybackClock final : public hal::Clock {
 public:
  explicit PlaybackClock(const PlaybackBoard& b) : b_(b) {}
  std::int64_t now_ns() const noexcept override;
  void sleep_until(std::int64_t) noexcept override {}
  mutable int next = 0;

 private:
  const PlaybackBoard& b_;
};

class PlaybackCamera final : public hal::Camera {
 public:
  explicit PlaybackCamera(PlaybackBoard& b) : b_(b) {}
  hal::CameraStatus start() noexcept override { return hal::CameraStatus::Ok; }
  void stop() noexcept override {}
  hal::CameraStatus acquire_latest(hal::Frame& out, std::int64_t) noexcept override;
  void release(const hal::Frame&) noexcept override {}
  hal::CameraCounters counters() const noexcept override { return {}; }

 private:
  PlaybackBoard& b_;
};

class PlaybackCan final : public hal::CanBus {
 public:
  explicit PlaybackCan(const PlaybackBoard& b) : b_(b) {}
  hal::CanTxResult send(const hal::CanFrame& f) noexcept override;
  bool receive(hal::CanFrame& out) noexcept override;
  hal::CanStatus status() const noexcept override;
  std::vector<hal::CanFrame> sent;  // reserved: no allocation in the loop
  std::vector<bool> taken;          // sent[i]'s answer was Sent (the frame went on the bus)
  int rx_next = 0;
  mutable int status_next = 0;

 private:
  const PlaybackBoard& b_;
};

class NoHealth final : public hal::Health {
 public:
  void kick_watchdog() noexcept override {}
  void set_healthy(bool) noexcept override {}
};

class PlaybackBoard final : public app::BoardPort {
 public:
  PlaybackBoard(RecordStream& s, std::string scenario, RecordingResult& result, bool progress)
      : stream_(s), scenario_(std::move(scenario)), result_(result), progress_(progress) {
    can_.sent.reserve(64);
    can_.taken.reserve(64);
    frame_.resize(static_cast<std::size_t>(s.header().width) *
                  static_cast<std::size_t>(s.header().height));
  }
  const char* name() const noexcept override { return stream_.header().board; }
  int check_options(const app::Options&, io::ErrorText&) const noexcept override { return 0; }
  bool prepare(const app::Options&, io::ErrorText&) noexcept override { return true; }
  const char* scenario_dir() const noexcept override {
    return scenario_.empty() ? nullptr : scenario_.c_str();
  }
  bool open(const app::Options&, const config::Config& c, io::ErrorText& error) noexcept override {
    const SegmentHeader& h = stream_.header();
    if (c.camera.width != h.width || c.camera.height != h.height) {
      error.set("%s: camera %dx%d, the recording's frames are %dx%d (camera.width/height)", c.file,
                c.camera.width, c.camera.height, h.width, h.height);
      return false;
    }
    iface_ = c.can.interface;
    load_next();
    return true;
  }
  // The replayed frames the recorded bus took go to `log` as candump -l lines
  // stamped with the cycle's start (the recorded board clock).
  void set_can_log(std::FILE* log) { log_ = log; }
  hal::Board hal() noexcept override { return hal::Board{clock_, camera_, can_, health_}; }
  void plan_run(const app::Options&, const config::Config&, std::int64_t& max_cycles,
                std::int64_t& run_ns) const noexcept override {
    max_cycles = INT64_MAX;  // until the recording ends (finished())
    run_ns = 0;
  }
  void describe(const app::Options&, const app::InitFacts&) const noexcept override {
    const SegmentHeader& h = stream_.header();
    (void)std::printf("  playback: run %u, %s mode, %dx%d, recorded by %s\n", h.run,
                recorder::to_string(static_cast<recorder::Mode>(h.mode)), h.width, h.height,
                h.build_id);
  }
  bool start_anchor(const config::Config&, std::int64_t& anchor_ns) const noexcept override {
    anchor_ns = cur_.start_ns;
    return true;
  }
  void after_cycle(const executive::CycleRecord&) noexcept override {
    compare();
    write_log();
    ++result_.cycles;
    if (progress_ && result_.cycles % 600 == 0) {
      (void)std::fprintf(stderr, "\r  %u cycles played", result_.cycles);
    }
    load_next();
  }
  bool finished(const executive::CycleRecord&) const noexcept override { return !have_; }
  void print_summary(const app::Options&) const noexcept override {}

  const CycleEntry& cur() const { return cur_; }
  const std::uint8_t* frame_pixels() {
    if ((cur_.flags & recorder::kFlagPixels) == 0) return nullptr;
    const SegmentHeader& h = stream_.header();
    if (h.mode == static_cast<std::uint8_t>(recorder::Mode::Full)) return pixels_.data();
    // Roi: the decimated frame blown up, the crop pasted in (for looking at:
    // the pixels outside the crop are not the recorded run's).
    const int n = h.decimation;
    const std::uint8_t* dec = pixels_.data() + static_cast<std::size_t>(cur_.roi_w) * cur_.roi_h;
    for (int y = 0; y < h.height; ++y) {
      const int dy = std::min(y / n, cur_.dec_h - 1);
      for (int x = 0; x < h.width; ++x) {
        const int dx = std::min(x / n, cur_.dec_w - 1);
        frame_[static_cast<std::size_t>(y) * h.width + x] =
            dec[static_cast<std::size_t>(dy) * cur_.dec_w + dx];
      }
    }
    for (int y = 0; y < cur_.roi_h; ++y) {
      std::memcpy(&frame_[static_cast<std::size_t>(cur_.roi_y + y) * h.width + cur_.roi_x],
                  pixels_.data() + static_cast<std::size_t>(y) * cur_.roi_w,
                  static_cast<std::size_t>(cur_.roi_w));
    }
    return frame_.data();
  }

 private:
  void load_next() {
    std::string err;
    CycleEntry e{};
    have_ = false;
    clock_.next = 0;
    can_.sent.clear();
    can_.taken.clear();
    can_.rx_next = 0;
    can_.status_next = 0;
    if (!stream_.next(e, pixels_, err)) {
      result_.error = err;
      return;
    }
    // Started by a record-start COMMAND (record_at_start = false, or again
    // after a record-stop): the cycles before it were never recorded, so the
    // executive's state there (filter, track, counters) is unknown.
    if ((e.flags & recorder::kFlagRecordStart) != 0) {
      result_.stopped =
          last_recorded_ == 0
              ? "the recording was started by a record-start COMMAND at cycle " +
                    std::to_string(e.recorded) +
                    " of its run (recorder.record_at_start = false): the cycles before it were "
                    "not recorded, no known state to play from"
              : "cycles " + std::to_string(last_recorded_ + 1U) + " .. " +
                    std::to_string(e.recorded - 1U) +
                    " were not recorded (a record-stop COMMAND, then a record-start): compared "
                    "up to cycle " +
                    std::to_string(last_recorded_);
      return;
    }
    if (e.recorded != last_recorded_ + 1U) {
      result_.stopped =
          last_recorded_ == 0
              ? "the recording starts at cycle " + std::to_string(e.recorded) +
                    " of its run (the segments before were deleted, or the records dropped): "
                    "no known state to play from"
              : "cycles " + std::to_string(last_recorded_ + 1U) + " .. " +
                    std::to_string(e.recorded - 1U) +
                    " were dropped by the recorder (ring full): compared up to cycle " +
                    std::to_string(last_recorded_);
      return;
    }
    if ((e.flags & recorder::kFlagCapped) != 0) {
      result_.stopped = "cycle " + std::to_string(e.recorded) +
                        ": more device calls than the recorder keeps per cycle: compared up to "
                        "the cycle before";
      return;
    }
    last_recorded_ = e.recorded;
    cur_ = e;
    have_ = true;
  }
  void compare() {
    bool same = static_cast<int>(can_.sent.size()) == cur_.can_tx;
    int at = -1;
    const int n = std::min(static_cast<int>(can_.sent.size()), cur_.can_tx);
    for (int i = 0; i < n && at < 0; ++i) {
      const hal::CanFrame& f = can_.sent[static_cast<std::size_t>(i)];
      const recorder::CanEntry& r = cur_.tx[i];
      if (f.id != r.id || f.extended != (r.extended != 0) || f.dlc != r.dlc ||
          std::memcmp(f.data, r.data, f.dlc) != 0) {
        at = i;
      }
    }
    if (at >= 0) same = false;
    if (same) {
      ++result_.identical;
      return;
    }
    if (result_.differs) return;
    result_.differs = true;
    char b[512];
    if (at >= 0) {
      const hal::CanFrame& f = can_.sent[static_cast<std::size_t>(at)];
      const recorder::CanEntry& r = cur_.tx[at];
      (void)std::snprintf(b, sizeof b,
                    "cycle %" PRIu64 " (k = %" PRIu64 "), frame %d of the cycle: recorded 0x%03X [%u] %s, "
                    "replayed 0x%03X [%u] %s",
                    cur_.recorded, cur_.index, at + 1, r.id, r.dlc, hex_bytes(r.data, r.dlc).c_str(),
                    f.id, f.dlc, hex_bytes(f.data, f.dlc).c_str());
    } else {
      (void)std::snprintf(b, sizeof b, "cycle %" PRIu64 " (k = %" PRIu64 "): recorded %d CAN frames, replayed %zu",
                    cur_.recorded, cur_.index, cur_.can_tx, can_.sent.size());
    }
    result_.first_difference = b;
  }

  void write_log() {
    if (log_ == nullptr) return;
    char line[128];
    for (std::size_t i = 0; i < can_.sent.size(); ++i) {
      if (!can_.taken[i]) continue;
      const int n = hal::sim::format_candump_line(can_.sent[i], cur_.start_ns, iface_.c_str(),
                                                  line, static_cast<int>(sizeof line));
      if (n > 0) (void)std::fwrite(line, 1, static_cast<std::size_t>(n), log_);
    }
  }

  friend class PlaybackClock;
  friend class PlaybackCamera;
  friend class PlaybackCan;
  RecordStream& stream_;
  std::string scenario_;
  RecordingResult& result_;
  bool progress_;
  CycleEntry cur_{};
  std::vector<std::uint8_t> pixels_;
  std::vector<std::uint8_t> frame_;
  std::uint64_t last_recorded_ = 0;
  bool have_ = false;
  std::FILE* log_ = nullptr;
  std::string iface_;
  PlaybackClock clock_{*this};
  PlaybackCamera camera_{*this};
  PlaybackCan can_{*this};
  NoHealth health_;
};

std::int64_t PlaybackClock::now_ns() const noexcept {
  const CycleEntry& e = b_.cur();
  if (next < e.clock_reads) return e.clock_ns[next++];
  return e.clock_reads > 0 ? e.clock_ns[e.clock_reads - 1] : e.end_ns;
}

hal::CameraStatus PlaybackCamera::acquire_latest(hal::Frame& out, std::int64_t) noexcept {
  const CycleEntry& e = b_.cur();
  if ((e.flags & recorder::kFlagAcquired) == 0) return hal::CameraStatus::Timeout;
  const auto st = static_cast<hal::CameraStatus>(e.acquire_status);
  if (st != hal::CameraStatus::Ok) return st;
  out = hal::Frame{};
  out.width = e.frame_width;
  out.height = e.frame_height;
  out.exposure_ns = e.exposure_ns;
  out.sequence = e.sequence;
  const std::uint8_t* px = b_.frame_pixels();
  if (px != nullptr) {
    out.luma = px;
    out.stride_bytes = e.frame_width;
    out.pixel_step = 1;
    out.format = hal::PixelFormat::Grey8;
  } else {
    // Not copied: the executive refuses it on its metadata, never reads a pixel.
    static const std::uint8_t kNone[16] = {};
    out.luma = (e.flags & recorder::kFlagLumaNull) != 0 ? nullptr : kNone;
    out.stride_bytes = static_cast<std::ptrdiff_t>(e.stride_bytes);
    out.pixel_step = e.pixel_step;
    out.format = static_cast<hal::PixelFormat>(e.pixel_format);
  }
  return st;
}

hal::CanTxResult PlaybackCan::send(const hal::CanFrame& f) noexcept {
  const CycleEntry& e = b_.cur();
  const std::size_t i = sent.size();
  const hal::CanTxResult r = static_cast<int>(i) < e.can_tx
                                 ? static_cast<hal::CanTxResult>(e.tx[i].result)
                                 : hal::CanTxResult::Sent;
  if (sent.size() < sent.capacity()) {
    sent.push_back(f);
    taken.push_back(r == hal::CanTxResult::Sent);
  }
  return r;
}

bool PlaybackCan::receive(hal::CanFrame& out) noexcept {
  const CycleEntry& e = b_.cur();
  if (rx_next >= e.can_rx) return false;
  const recorder::CanEntry& r = e.rx[rx_next++];
  if (r.result == 0) return false;
  out = hal::CanFrame{};
  out.id = r.id;
  out.extended = r.extended != 0;
  out.dlc = r.dlc;
  std::memcpy(out.data, r.data, sizeof out.data);
  out.timestamp_ns = r.timestamp_ns;
  return true;
}

hal::CanStatus PlaybackCan::status() const noexcept {
  const CycleEntry& e = b_.cur();
  hal::CanStatus s;
  if (e.can_status == 0) return s;
  const recorder::CanStatusEntry& r =
      e.status[status_next < e.can_status ? status_next++ : e.can_status - 1];
  s.state = static_cast<hal::CanControllerState>(r.state);
  s.tx_queue_full = r.tx_queue_full != 0;
  s.link_up = r.link_up != 0;
  s.tx_frames = r.tx_frames;
  s.tx_dropped = r.tx_dropped;
  s.rx_frames = r.rx_frames;
  s.error_frames = r.error_frames;
  s.link_down_errors = r.link_down_errors;
  return s;
}

}  // namespace

RecordingResult replay_recording(const RecordingOptions& o) {
  RecordStream stream(o.dir, o.run);
  const SegmentHeader& h = stream.header();
  RecordingResult result;
  result.run = stream.run();
  result.build_recorded = h.build_id;
  result.build_here = app::build_id();
  result.roi = h.mode == static_cast<std::uint8_t>(recorder::Mode::Roi);
  if (stream.first_segment() != 1) {
    result.stopped = "the run's segments start at " + std::to_string(stream.first_segment()) +
                     " (the oldest were deleted for recorder.total_mb): no known state to play "
                     "from";
    return result;
  }
  const std::string config = o.config.empty() ? std::string(h.config_path) : o.config;
  std::error_code ec;
  if (config.empty() || !fs::is_regular_file(config, ec)) {
    throw InputError(config + ": the configuration the recording names is not there (give "
                              "--config FILE)");
  }
  const std::string scenario = o.scenario.empty() ? std::string(h.scenario_dir) : o.scenario;
  PlaybackBoard board(stream, scenario, result, o.progress);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(nullptr, &std::fclose);
  if (!o.can_log.empty()) {
    log.reset(std::fopen(o.can_log.c_str(), "w"));
    if (!log) throw InputError(o.can_log + ": cannot write the CAN log: " + std::strerror(errno));
    board.set_can_log(log.get());
  }
  app::Options fo;
  fo.config = config.c_str();
  fo.quiet = true;
  fo.recorder_off = true;  // the recording's own [recorder] must not record the replay
  app::Firmware fw(board);
  io::ErrorText err;
  if (!fw.init(fo, err)) throw InputError(err.c_str());
  result.config_hash_differs = fw.config_hash() != h.config_hash;
  if (!result.error.empty()) return result;  // the first record is already bad
  if (!result.stopped.empty()) return result;
  fw.run_loop();
  if (o.progress) (void)std::fprintf(stderr, "\n");
  result.segments = stream.segments_read();
  if (log && (std::fflush(log.get()) != 0 || std::ferror(log.get()) != 0)) {
    throw InputError(o.can_log + ": writing the CAN log failed: " + std::strerror(errno));
  }
  return result;
}

std::string format_recording_summary(const RecordingResult& r) {
  std::string s;
  char b[256];
  (void)std::snprintf(b, sizeof b, "run %u: %u cycle records played\n", r.run, r.cycles);
  s += b;
  const bool same_build = r.build_recorded == r.build_here;
  s += "build: recorded by " + r.build_recorded +
       (same_build ? " (this build)\n" : "; this is " + r.build_here + " (differs)\n");
  s += std::string("configuration: ") +
       (r.config_hash_differs ? "differs from the recording's (hash)\n"
                              : "the recording's (same hash)\n");
  if (r.roi) {
    s += "mode roi: the frames played are the ROI crop pasted into the decimated frame, not the "
         "recorded ones: differences are expected (record with mode = \"full\" to reproduce)\n";
  }
  if (r.cycles == 0) {
    s += "reproduced nothing: no cycle was played\n";  // the reason is on the stopped line
  } else if (!r.differs) {
    (void)std::snprintf(b, sizeof b, "reproduced %u of %u cycles: every CAN frame bit for bit\n",
                  r.identical, r.cycles);
    s += b;
  } else {
    (void)std::snprintf(b, sizeof b, "%u of %u cycles identical; first differs at %s\n", r.identical,
                  r.cycles, r.first_difference.c_str());
    s += b;
  }
  if (!r.stopped.empty()) s += "stopped: " + r.stopped + "\n";
  return s;
}

}  // namespace aarvis::replay
