// aarvis-fw: the flight application's entry point.
//
// Skeleton stage: the executive, the detect/track pipeline and the boards
// arrive with their issues; until then this prints what it is and exits 0.
#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--version") == 0) {
      std::printf("aarvis-fw %s\n", AARVIS_VERSION);
      return 0;
    }
  }
  std::printf("aarvis-fw %s: skeleton build; the 60 Hz executive and the host-sim board "
              "are not implemented yet (see the open issues).\n",
              AARVIS_VERSION);
  return 0;
}
