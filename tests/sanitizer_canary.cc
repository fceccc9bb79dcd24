// The sanitizer build's negative check (issue 6, issue 11 item 5): a program
// that commits, on request, one heap-buffer overflow (AddressSanitizer) or one
// signed integer overflow (UndefinedBehaviorSanitizer). Built only with
// BISAC_SANITIZE; ctest expects the sanitizer's report (tests/CMakeLists.txt),
// so the preset's flags (optimisation and debug level included) are shown to
// still catch both, with a source line in the stack trace.
//
//   sanitizer_canary heap N   reads element N of a 4-element heap array
//   sanitizer_canary int  N   adds N to INT_MAX
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

// The index and the addend come from the command line, so no compiler can
// prove the overflow away at any optimisation level.
int ReadPastEnd(int index) {
  std::vector<int> v(4, 7);
  return v.data()[index];
}

int AddToMax(int addend) {
  volatile int max = INT_MAX;
  return max + addend;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: sanitizer_canary heap|int N\n");
    return 2;
  }
  const int n = std::atoi(argv[2]);
  int r = 0;
  if (std::strcmp(argv[1], "heap") == 0) {
    r = ReadPastEnd(n);
  } else if (std::strcmp(argv[1], "int") == 0) {
    r = AddToMax(n);
  } else {
    std::fprintf(stderr, "sanitizer_canary: unknown check '%s' (heap or int)\n", argv[1]);
    return 2;
  }
  std::printf("no sanitizer report (value %d)\n", r);
  return 0;
}
