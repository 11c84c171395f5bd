/* vec.c — 3-vector helpers. */
#include "vec.h"

#include <math.h>

double vec_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void vec_cross(const double a[3], const double b[3], double out[3]) {
  const double x = a[1] * b[2] - a[2] * b[1];
  const double y = a[2] * b[0] - a[0] * b[2];
  const double z = a[0] * b[1] - a[1] * b[0];
  out[0] = x; /* temporaries: out may alias a or b */
  out[1] = y;
  out[2] = z;
}

double vec_norm(const double a[3]) { return sqrt(vec_dot(a, a)); }
