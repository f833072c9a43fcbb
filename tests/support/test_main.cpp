// Shared CppUTest main for every aarvis test executable. CppUTest's memory
// leak detection stays on: a test that leaks fails.
#include <CppUTest/CommandLineTestRunner.h>

int main(int argc, char** argv) { return CommandLineTestRunner::RunAllTests(argc, argv); }
