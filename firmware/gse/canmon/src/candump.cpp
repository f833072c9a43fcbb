#include "candump.hpp"

#include <cctype>
#include <cstdio>
#include <sstream>
#include <vector>

namespace aarvis::canmon {

namespace {

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> tokens;
  std::istringstream in(s);
  std::string t;
  while (in >> t) {
    tokens.push_back(t);
  }
  return tokens;
}

bool is_hex(char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return c - 'A' + 10;
}

bool parse_hex_u32(const std::string& s, std::uint32_t& out) {
  if (s.empty() || s.size() > 8) return false;
  std::uint32_t v = 0;
  for (char c : s) {
    if (!is_hex(c)) return false;
    v = (v << 4U) | static_cast<std::uint32_t>(hex_value(c));
  }
  out = v;
  return true;
}

// "(1700000000.123456)" -> ns. Integer arithmetic: no rounding of the fraction.
bool parse_time(const std::string& tok, std::int64_t& ns, std::string& error) {
  if (tok.size() < 3 || tok.front() != '(' || tok.back() != ')') {
    error = "bad timestamp '" + tok + "' (expected (seconds.fraction))";
    return false;
  }
  const std::string body = tok.substr(1, tok.size() - 2);
  const auto dot = body.find('.');
  const std::string sec = body.substr(0, dot);
  const std::string frac = dot == std::string::npos ? "" : body.substr(dot + 1);
  if (sec.empty() || sec.size() > 12 || frac.size() > 9) {
    error = "bad timestamp '" + tok + "'";
    return false;
  }
  std::int64_t s = 0;
  for (char c : sec) {
    if (c < '0' || c > '9') {
      error = "bad timestamp '" + tok + "'";
      return false;
    }
    s = s * 10 + (c - '0');
  }
  std::int64_t f = 0;
  for (std::size_t i = 0; i < 9; ++i) {
    const char c = i < frac.size() ? frac[i] : '0';
    if (c < '0' || c > '9') {
      error = "bad timestamp '" + tok + "'";
      return false;
    }
    f = f * 10 + (c - '0');
  }
  // 12 digits of seconds would overflow int64 nanoseconds (found by fuzz_candump).
  if (s > (INT64_MAX - 999999999LL) / 1000000000LL) {
    error = "timestamp '" + tok + "' out of range";
    return false;
  }
  ns = s * 1000000000LL + f;
  return true;
}

bool parse_id(const std::string& tok, hal::CanFrame& frame, std::string& error) {
  std::uint32_t id = 0;
  if ((tok.size() != 3 && tok.size() != 8) || !parse_hex_u32(tok, id)) {
    error = "bad CAN ID '" + tok + "' (3 hex digits standard, 8 extended)";
    return false;
  }
  frame.extended = tok.size() == 8;
  if (!frame.extended && id > 0x7FFU) {
    error = "standard CAN ID '" + tok + "' above 7FF";
    return false;
  }
  if (frame.extended && id > 0x1FFFFFFFU) {
    error = "extended CAN ID '" + tok + "' above 1FFFFFFF";
    return false;
  }
  frame.id = id;
  return true;
}

// "301#0102..." (log format)
bool parse_log_frame(const std::string& tok, CandumpLine& out, std::string& error) {
  const auto hash = tok.find('#');
  if (!parse_id(tok.substr(0, hash), out.frame, error)) return false;
  const std::string data = tok.substr(hash + 1);
  if (!data.empty() && data[0] == '#') {
    error = "CAN FD frame '" + tok + "' (the ICD uses classic CAN)";
    return false;
  }
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    out.remote = true;
    out.frame.dlc = 0;
    return true;
  }
  if (data.size() % 2 != 0 || data.size() > 16) {
    error = "bad data '" + data + "' (0 to 8 bytes as hex pairs)";
    return false;
  }
  for (std::size_t i = 0; i < data.size(); i += 2) {
    if (!is_hex(data[i]) || !is_hex(data[i + 1])) {
      error = "bad data '" + data + "' (not hex)";
      return false;
    }
    out.frame.data[i / 2] =
        static_cast<std::uint8_t>(hex_value(data[i]) * 16 + hex_value(data[i + 1]));
  }
  out.frame.dlc = static_cast<std::uint8_t>(data.size() / 2);
  return true;
}

}  // namespace

ParseResult parse_candump_line(const std::string& line, CandumpLine& out, std::string& error) {
  out = CandumpLine{};
  std::vector<std::string> t = split_ws(line);
  // Blank, or a comment (first non-blank character '#'): skipped, as the
  // host-sim board's --can-in reader skips them (hal/sim candump_can.hpp).
  if (t.empty() || t[0].front() == '#') return ParseResult::Blank;
  std::size_t i = 0;
  if (t[0].front() == '(') {
    if (!parse_time(t[0], out.time_ns, error)) return ParseResult::Error;
    out.has_time = true;
    out.frame.timestamp_ns = out.time_ns;
    i = 1;
  }
  if (t.size() < i + 2) {
    error = "truncated line (expected interface and frame)";
    return ParseResult::Error;
  }
  out.iface = t[i];
  const std::string& f = t[i + 1];
  if (f.find('#') != std::string::npos) {
    if (t.size() != i + 2) {
      error = "unexpected text after the frame: '" + t[i + 2] + "'";
      return ParseResult::Error;
    }
    return parse_log_frame(f, out, error) ? ParseResult::Frame : ParseResult::Error;
  }
  // default format: ID  [n]  b0 b1 ...
  if (!parse_id(f, out.frame, error)) return ParseResult::Error;
  if (t.size() < i + 3) {
    error = "truncated line (expected [length])";
    return ParseResult::Error;
  }
  const std::string& len = t[i + 2];
  if (len.size() != 3 || len[0] != '[' || len[2] != ']' || len[1] < '0' || len[1] > '8') {
    error = "bad length '" + len + "' (expected [0] to [8])";
    return ParseResult::Error;
  }
  const auto n = static_cast<std::size_t>(len[1] - '0');
  const std::size_t first = i + 3;
  if (t.size() == first + 2 && t[first] == "remote" && t[first + 1] == "request") {
    out.remote = true;
    out.frame.dlc = 0;
    return ParseResult::Frame;
  }
  if (t.size() != first + n) {
    error = "length [" + std::to_string(n) + "] but " + std::to_string(t.size() - first) +
            " data bytes";
    return ParseResult::Error;
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::string& b = t[first + k];
    if (b.size() != 2 || !is_hex(b[0]) || !is_hex(b[1])) {
      error = "bad data byte '" + b + "'";
      return ParseResult::Error;
    }
    out.frame.data[k] = static_cast<std::uint8_t>(hex_value(b[0]) * 16 + hex_value(b[1]));
  }
  out.frame.dlc = static_cast<std::uint8_t>(n);
  return ParseResult::Frame;
}

std::string strip_utf8_bom(const std::string& line, bool& had) {
  had = line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0;
  return had ? line.substr(3) : line;
}

std::string format_log_line(const hal::CanFrame& frame, const std::string& iface) {
  char head[64];
  const std::int64_t us = frame.timestamp_ns / 1000;
  (void)std::snprintf(head, sizeof head, "(%lld.%06lld) ", static_cast<long long>(us / 1000000),
                      static_cast<long long>(us % 1000000));
  char id[16];
  (void)std::snprintf(id, sizeof id, frame.extended ? "%08X#" : "%03X#",
                      static_cast<unsigned>(frame.id));
  std::string s = std::string(head) + iface + " " + id;
  for (std::uint8_t k = 0; k < frame.dlc && k < 8; ++k) {
    char b[3];
    (void)std::snprintf(b, sizeof b, "%02X", frame.data[k]);
    s += b;
  }
  return s;
}

}  // namespace aarvis::canmon
