// Writes the receiver library's message and signal tables
// (firmware/icd/receiver) as JSON for check_rx_tables.js, which compares
// them with docs/aarvis.dbc. Usage: icd_rx_tables OUTPUT_FILE
#include <cstdio>
#include <fstream>
#include <iostream>

#include "aarvis/icd/aarvis_rx.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: icd_rx_tables OUTPUT_FILE\n";
    return 2;
  }
  std::ofstream out(argv[1]);
  out << "{\"messages\":[";
  for (int m = 0; m < AARVIS_RX_MESSAGE_COUNT; ++m) {
    const aarvis_rx_message_info_t& info = aarvis_rx_messages[m];
    out << (m > 0 ? "," : "") << "{\"offset\":" << m << ",\"name\":\"" << info.name
        << "\",\"data_id\":" << static_cast<int>(info.data_id) << ",\"signals\":[";
    for (int i = info.first_signal; i < info.first_signal + info.signal_count; ++i) {
      const aarvis_rx_signal_t& s = aarvis_rx_signals[i];
      out << (i > info.first_signal ? "," : "") << "{\"name\":\"" << s.name
          << "\",\"start\":" << static_cast<int>(s.start_bit)
          << ",\"length\":" << static_cast<int>(s.length)
          << ",\"signed\":" << (s.is_signed != 0 ? "true" : "false") << ",\"num\":" << s.factor_num
          << ",\"den\":" << s.factor_den << ",\"raw_min\":" << s.raw_min
          << ",\"raw_max\":" << s.raw_max << "}";
    }
    out << "]}";
  }
  out << "]}\n";
  if (!out) {
    std::cerr << "icd_rx_tables: cannot write " << argv[1] << "\n";
    return 1;
  }
  return 0;
}
