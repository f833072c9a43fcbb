#pragma once
// Opening an input that must be a regular file. A FIFO given where a file is
// expected would block open() or read() forever with no message (issue 19,
// item 12), and a directory "opens" and then reads as an error far from the
// cause; both are refused here, at open, with the file named. The test itself
// never blocks: the path is opened with O_NONBLOCK, checked with fstat, and
// only a regular file is switched back to blocking reads.
#include <cstdio>

#include "aarvis/io/error_text.hpp"

namespace aarvis::io {

// What a st_mode is, for messages: "a regular file", "a directory", "a FIFO",
// "a character device", "a block device", "a socket", "a special file".
const char* file_kind(unsigned st_mode) noexcept;

// Opens `path` read-only if it is a regular file (symlinks followed). Returns
// the descriptor (the caller closes it), or -1 with `error` set to
//   "<path>: cannot open the <what> (<strerror>)"            (no such file, ...)
//   "<path>: the <what> is a FIFO, not a regular file"        (or a directory, ...)
int open_regular_file(const char* path, const char* what, ErrorText& error) noexcept;

// The same as a stdio stream opened "rb"; null on error.
std::FILE* fopen_regular_file(const char* path, const char* what, ErrorText& error) noexcept;

}  // namespace aarvis::io
