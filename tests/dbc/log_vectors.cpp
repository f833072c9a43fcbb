// Turns a recorded candump -l log of the firmware (tests/dbc/record_log.sh)
// into input for the DBC check (check_dbc.js --log): every frame on an ICD ID
// with the receiver library's reading of each signal. Each frame must also
// pass the library's checks in sequence (aarvis_rx_feed with the log's time):
// a frame the flight controller's library would refuse fails here, named by
// line, before candied compares any value.
// Usage: icd_log_vectors CANDUMP_LOG OUTPUT_FILE
#include <cstdint>
#include <fstream>
#include <iostream>
#include <string>

#include "aarvis/hal/sim/candump_can.hpp"
#include "aarvis/icd/aarvis_rx.h"
#include "aarvis/icd/messages.hpp"
#include "vector_json.hpp"

using namespace aarvis;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: icd_log_vectors CANDUMP_LOG OUTPUT_FILE\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::cerr << "icd_log_vectors: cannot read " << argv[1] << "\n";
    return 1;
  }
  std::ofstream out(argv[2]);
  static aarvis_rx_t rx;  // ~1.2 KiB, static like an FC's
  const icd::IdMap ids{};
  if (aarvis_rx_init(&rx, ids.base_id) == 0) {
    std::cerr << "icd_log_vectors: aarvis_rx_init refused the base ID\n";
    return 1;
  }
  std::string line;
  int n = 0, frames = 0, refused = 0;
  while (std::getline(in, line)) {
    ++n;
    if (hal::sim::candump_line_is_blank_or_comment(line.c_str())) continue;
    hal::CanFrame f;
    if (!hal::sim::parse_candump_line(line.c_str(), f)) {
      std::cerr << argv[1] << ":" << n << ": malformed candump line\n";
      return 1;
    }
    icd::MessageType type{};
    if (f.extended || !ids.lookup(f.id, type)) continue;  // not an ICD frame
    const aarvis_rx_status_t st =
        aarvis_rx_feed(&rx, f.id, f.extended ? 1 : 0, f.dlc, f.data, f.timestamp_ns / 1000);
    if (aarvis_rx_accepted(st) == 0) {
      std::cerr << argv[1] << ":" << n << ": " << icd::to_string(type)
                << " refused by the receiver library: " << aarvis_rx_status_name(st) << "\n";
      ++refused;
      continue;
    }
    icd::dbc_check::Vector v;
    v.frame = f;
    v.decoded = false;
    out << icd::dbc_check::json(v) << "\n";
    ++frames;
  }
  out.close();
  if (!out) {
    std::cerr << "icd_log_vectors: cannot write " << argv[2] << "\n";
    return 1;
  }
  if (refused > 0 || frames == 0) {
    std::cerr << "icd_log_vectors: " << refused << " frames refused, " << frames << " accepted\n";
    return 1;
  }
  std::cout << "icd_log_vectors: " << frames << " frames of " << argv[1] << " -> " << argv[2] << "\n";
  return 0;
}
