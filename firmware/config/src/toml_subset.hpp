#pragma once
// The board configuration's TOML subset, checked before toml++ sees the text.
//
// Debian 12's toml++ 3.3.0 asserts (with NDEBUG: TOML_ASSUME /
// TOML_UNREACHABLE, i.e. undefined behaviour) on several kinds of malformed
// input instead of returning a parse error (fuzz_config found table headers,
// a BOM, unbalanced brackets, non-ASCII text and malformed numbers such as
// `x=0f%--2---x 5`). Following toml++'s parser states to refuse exactly those
// inputs is a race that cannot be won; instead this scanner accepts only a
// small, strict subset of TOML that the board files use, and refuses
// everything else with `name:line: TOML syntax error: ...`:
//
//   line    := ws* [ header | key ws* '=' ws* value ] ws* [ comment ] EOL
//   header  := '[' ws* key ws* ']'                 (no [[arrays of tables]])
//   key     := [A-Za-z0-9_-]+                      (bare, not dotted, not quoted)
//   value   := scalar | '[' ws* [ scalar (ws* ',' ws* scalar)* [ws* ','] ws* ] ']'
//   scalar  := "basic" (escapes \b \t \n \f \r \" \\ only) | 'literal'
//            | true | false | integer | 0xHEX | float | [+-]inf | [+-]nan
//   comment := '#' printable ASCII or tab
//   EOL     := LF | CR LF | end of text
//
// Integers and floats follow TOML (no leading zeros, '_' only between
// digits), at most 32 characters. Everything is 7-bit ASCII (no BOM, no
// control characters but tab). Every accepted text is valid TOML, so toml++
// only ever parses well-formed documents; duplicate keys and tables are left
// to toml++, which reports them as errors.
#include <cstddef>

#include "aarvis/io/error_text.hpp"

namespace aarvis::config {

// True if `text` (n bytes, NUL bytes refused) is in the subset above; else
// false with error = "name:line: TOML syntax error: <what> (column c)".
bool check_toml_subset(const char* name, const char* text, std::size_t n,
                       io::ErrorText& error) noexcept;

}  // namespace aarvis::config
