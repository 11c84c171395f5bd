/* vec.h — 3-vector helpers: pure functions, no state.  Outputs may alias
 * the inputs. */
#ifndef SD_VEC_H
#define SD_VEC_H

#ifdef __cplusplus
extern "C" {
#endif

double vec_dot(const double a[3], const double b[3]);
void vec_cross(const double a[3], const double b[3], double out[3]);
double vec_norm(const double a[3]);

#ifdef __cplusplus
}
#endif
#endif
