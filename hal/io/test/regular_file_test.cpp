// io::open_regular_file: a FIFO, a directory or a device given where a file is
// read is refused at once with the file named (a FIFO used to block forever).
#include "aarvis/io/regular_file.hpp"

#include <CppUTest/TestHarness.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <string>

using namespace aarvis;

TEST_GROUP(RegularFile){};

TEST(RegularFile, AFifoIsRefusedWithoutWaitingForAWriter) {
  const std::string fifo = std::string(AARVIS_TEST_TMP) + "/regular_file.fifo";
  (void)::unlink(fifo.c_str());
  CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
  io::ErrorText err;
  LONGS_EQUAL(-1, io::open_regular_file(fifo.c_str(), "configuration file", err));
  STRCMP_CONTAINS("regular_file.fifo: the configuration file is a FIFO, not a regular file",
                  err.c_str());
  CHECK_TRUE(io::fopen_regular_file(fifo.c_str(), "fault script", err) == nullptr);
  STRCMP_CONTAINS("the fault script is a FIFO", err.c_str());
}

TEST(RegularFile, ADirectoryADeviceAndAMissingFileAreNamed) {
  io::ErrorText err;
  LONGS_EQUAL(-1, io::open_regular_file(AARVIS_TEST_TMP, "configuration file", err));
  STRCMP_CONTAINS("the configuration file is a directory, not a regular file", err.c_str());
  LONGS_EQUAL(-1, io::open_regular_file("/dev/null", "configuration file", err));
  STRCMP_CONTAINS("/dev/null: the configuration file is a character device", err.c_str());
  LONGS_EQUAL(-1, io::open_regular_file("/nonexistent/x.toml", "configuration file", err));
  STRCMP_CONTAINS("/nonexistent/x.toml: cannot open the configuration file (No such file",
                  err.c_str());
}

TEST(RegularFile, ARegularFileReadsNormally) {
  const std::string path = std::string(AARVIS_TEST_TMP) + "/regular_file.txt";
  std::FILE* w = std::fopen(path.c_str(), "w");
  CHECK_TRUE(w != nullptr);
  (void)std::fputs("hello\n", w);
  (void)std::fclose(w);
  io::ErrorText err;
  std::FILE* f = io::fopen_regular_file(path.c_str(), "test file", err);
  CHECK_TEXT(f != nullptr, err.c_str());
  char buf[16] = {};
  CHECK_TRUE(std::fgets(buf, sizeof buf, f) != nullptr);
  STRCMP_EQUAL("hello\n", buf);
  (void)std::fclose(f);
}
