#pragma once
// One line of the DBC check's input (check_dbc.js): a frame, what
// aarvis::icd decoded from it (values, value-table names; empty for a frame
// from a recorded log) and the receiver library's reading of every signal
// (its signal table: raw x factor). Shared by icd_dbc_vectors (encoded
// vectors) and icd_log_vectors (a recorded candump log).
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "aarvis/icd/aarvis_rx.h"
#include "aarvis/icd/messages.hpp"

namespace aarvis::icd::dbc_check {

struct Vector {
  hal::CanFrame frame;
  bool decoded = true;  // false: from a log, no aarvis::icd values (the keys are left out)
  std::vector<std::pair<std::string, double>> values;
  std::vector<std::pair<std::string, std::string>> names;
};

inline std::string number(double v) {
  char buf[64];
  (void)std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

inline std::string json(const Vector& v) {
  std::ostringstream o;
  MessageType type{};
  IdMap{}.lookup(v.frame.id, type);
  o << "{\"message\":\"" << to_string(type) << "\",\"id\":" << v.frame.id << ",\"data\":[";
  for (int i = 0; i < 8; ++i) {
    o << (i > 0 ? "," : "") << static_cast<int>(v.frame.data[i]);
  }
  o << "]";
  if (v.decoded) {
    o << ",\"values\":{";
    for (std::size_t i = 0; i < v.values.size(); ++i) {
      o << (i > 0 ? "," : "") << '"' << v.values[i].first << "\":" << number(v.values[i].second);
    }
    o << "},\"names\":{";
    for (std::size_t i = 0; i < v.names.size(); ++i) {
      o << (i > 0 ? "," : "") << '"' << v.names[i].first << "\":\"" << v.names[i].second << '"';
    }
    o << "}";
  }
  // The receiver library's reading of the same frame (signal table, raw x
  // factor), and whether it accepts the values: check_dbc.js compares it too.
  const aarvis_rx_message_info_t& info = aarvis_rx_messages[static_cast<int>(type)];
  o << ",\"rx\":{";
  for (int i = info.first_signal; i < info.first_signal + info.signal_count; ++i) {
    const aarvis_rx_signal_t& s = aarvis_rx_signals[i];
    const double value = static_cast<double>(aarvis_rx_signal_raw(v.frame.data, static_cast<std::uint8_t>(i))) *
                         s.factor_num / s.factor_den;
    o << (i > info.first_signal ? "," : "") << '"' << s.name << "\":" << number(value);
  }
  o << "}}";
  return o.str();
}

}  // namespace aarvis::icd::dbc_check
