#pragma once
// aarvis-replay --recording DIR: plays a flight recording (firmware/recorder)
// through the flight firmware on a playback board whose clock, camera and
// CAN bus answer every call as the recorded run's devices did, and compares
// the CAN frames the firmware sends with the recorded ones, bit for bit.
// Host only; a bad recording raises InputError naming the file and offset
// once the cycles before it have been played and compared.
#include <cstdint>
#include <string>

namespace aarvis::replay {

struct RecordingOptions {
  std::string dir;       // the recording folder
  std::uint32_t run = 0;  // 0: the newest run in dir
  std::string config;    // empty: the configuration path the recording names
  std::string scenario;  // empty: the {scenario} folder the recording names
  std::string can_log;   // non-empty: the replayed frames the recorded bus took, candump -l
  bool progress = true;
};

struct RecordingResult {
  std::uint32_t run = 0;
  std::uint32_t segments = 0;
  std::uint32_t cycles = 0;       // cycle records played
  std::uint32_t identical = 0;    // of them, every CAN frame identical
  bool differs = false;
  std::string first_difference;   // cycle, message, bytes
  std::string build_recorded;
  std::string build_here;
  bool config_hash_differs = false;
  bool roi = false;     // a roi recording: the frames are reconstructions, differences expected
  std::string stopped;  // why the comparison ended before the recording (a gap, a cap)
  std::string error;    // a bad or truncated recording: file, record, byte
};

// Throws InputError for a folder without segments, a missing or mismatched
// configuration; a truncated or corrupt segment is RecordingResult::error.
RecordingResult replay_recording(const RecordingOptions& o);
std::string format_recording_summary(const RecordingResult& r);

}  // namespace aarvis::replay
