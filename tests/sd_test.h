/* sd_test.h — the minimal test harness of swarmdock's C tests.
 *
 * One executable per area holds many cases; ctest runs one case per test.
 * The case table below is the only list: `prog --list` prints one line per
 * case ("name" or "name timeout_s"), and CMake's sd_register_cases
 * (tests/CMakeLists.txt) registers exactly what it prints after each build.
 * A case is `static void name(void)`; checks print "file:line: what" and mark
 * the case failed; the process exits 1 if any check failed, 2 on an unknown
 * case name.
 *
 *   static void traj_trapezoid(void) { SD_CHECK_NEAR(x, 1.0, 1e-12); }
 *   SD_TEST_MAIN(SD_CASE(traj_trapezoid), SD_CASE_T(slow_one, 120))
 */
#ifndef SD_TEST_H
#define SD_TEST_H

#include <math.h>
#include <stdio.h>
#include <string.h>

static int sd_test_failed;

#define SD_CHECK(cond)                                                          \
  do {                                                                          \
    if (!(cond)) {                                                              \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);  \
      sd_test_failed = 1;                                                       \
    }                                                                           \
  } while (0)

/* |a - b| <= tol; NaN always fails. */
#define SD_CHECK_NEAR(a, b, tol)                                                \
  do {                                                                          \
    double sd_a_ = (double)(a), sd_b_ = (double)(b), sd_t_ = (double)(tol);     \
    if (!(fabs(sd_a_ - sd_b_) <= sd_t_)) {                                      \
      fprintf(stderr, "%s:%d: %s = %.17g, expected %s = %.17g within %.3g\n",   \
              __FILE__, __LINE__, #a, sd_a_, #b, sd_b_, sd_t_);                 \
      sd_test_failed = 1;                                                       \
    }                                                                           \
  } while (0)

typedef struct sd_test_case {
  const char *name;
  void (*fn)(void);
  int timeout_s; /* 0: the program's default (sd_register_cases TIMEOUT) */
} sd_test_case;

#define SD_CASE(f) {#f, f, 0}
#define SD_CASE_T(f, timeout_s) {#f, f, timeout_s}
/* Runnable by name but not a test (a child process a case starts). */
#define SD_HELPER(f) {#f, f, -1}

#define SD_TEST_MAIN(...)                                                       \
  int main(int argc, char **argv) {                                             \
    static const sd_test_case cases[] = {__VA_ARGS__};                          \
    const size_t n = sizeof cases / sizeof cases[0];                            \
    int ran = 0;                                                                \
    if (argc > 1 && strcmp(argv[1], "--list") == 0) {                           \
      for (size_t i = 0; i < n; i++) {                                          \
        if (cases[i].timeout_s < 0) continue;                                   \
        if (cases[i].timeout_s > 0)                                             \
          printf("%s %d\n", cases[i].name, cases[i].timeout_s);                \
        else                                                                    \
          printf("%s\n", cases[i].name);                                       \
      }                                                                         \
      return 0;                                                                 \
    }                                                                           \
    for (size_t i = 0; i < n; i++) {                                            \
      if (argc > 1 && strcmp(argv[1], cases[i].name) != 0) continue;            \
      cases[i].fn();                                                            \
      ran++;                                                                    \
    }                                                                           \
    if (ran == 0) {                                                             \
      fprintf(stderr, "unknown test case '%s'\n", argc > 1 ? argv[1] : "");     \
      return 2;                                                                 \
    }                                                                           \
    return sd_test_failed ? 1 : 0;                                              \
  }

#endif
