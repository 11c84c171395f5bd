/* dock.c — capture, breakaway, release and collision decisions (dock.h). */
#include "dock.h"

#include <math.h>
#include <stddef.h>

void dock_default_params(dock_params *p) {
  p->capture_dist_m = 0.015;
  p->capture_angle_rad = 20.0 * M_PI / 180.0;
  p->capture_speed_mps = 0.05;
  p->capture_zone_m = 0.10;
  p->hold_N = 20.0;
  p->slip_s = 0.05;
  p->release_frac = 0.05;
}

int dock_params_validate(const dock_params *p, const char **bad) {
  const char *b = NULL;
  if (!(p->capture_dist_m > 0.0 && p->capture_dist_m < 1.0)) b = "capture_dist_m";
  else if (!(p->capture_angle_rad > 0.0 && p->capture_angle_rad < M_PI / 2)) b = "capture_angle_rad";
  else if (!(p->capture_speed_mps > 0.0 && p->capture_speed_mps < 10.0)) b = "capture_speed_mps";
  else if (!(p->capture_zone_m >= p->capture_dist_m && p->capture_zone_m < 10.0)) b = "capture_zone_m";
  else if (!(p->hold_N > 0.0 && isfinite(p->hold_N))) b = "hold_N";
  else if (!(p->slip_s >= 0.0 && p->slip_s < 10.0)) b = "slip_s";
  else if (!(p->release_frac > 0.0 && p->release_frac < 1.0)) b = "release_frac";
  if (bad) *bad = b;
  return b ? -1 : 0;
}

static double dist3(const double a[3], const double b[3]) {
  const double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
  return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

static int attracts(const dock_tip *a, const dock_tip *b, const double F_b[3]) {
  /* attraction: the force on b has a component toward a (magnet centres,
   * behind the faces: well apart even with the faces touching) */
  double r[3];
  for (int i = 0; i < 3; i++)
    r[i] = (a->p_W[i] - a->depth_m * a->u_W[i]) - (b->p_W[i] - b->depth_m * b->u_W[i]);
  const double along = F_b[0] * r[0] + F_b[1] * r[1] + F_b[2] * r[2];
  if (along != 0.0) return along > 0.0;
  /* coincident points: attraction is facing axes with like signed moments
   * of opposite polarity, i.e. m_a m_b (u_a . u_b) < 0 for facing tips */
  const double c = a->u_W[0] * b->u_W[0] + a->u_W[1] * b->u_W[1] + a->u_W[2] * b->u_W[2];
  return a->m_Am2 * b->m_Am2 * c < 0.0;
}

int dock_capture(const dock_params *p, const dock_tip *a, const dock_tip *b,
                 const double F_on_b_N[3], dock_check *c) {
  c->dist_m = dist3(a->p_W, b->p_W);
  const double cosang = -(a->u_W[0] * b->u_W[0] + a->u_W[1] * b->u_W[1] + a->u_W[2] * b->u_W[2]);
  c->angle_rad = acos(fmax(-1.0, fmin(1.0, cosang)));
  c->speed_mps = dist3(a->v_W, b->v_W);
  c->attract = attracts(a, b, F_on_b_N);
  /* both magnets must hold: twice the release threshold, so a latch just
   * released by a cancelled magnet is not captured again at once */
  const int holding = fabs(a->m_Am2) > 2.0 * p->release_frac * a->m_perm_Am2 &&
                      fabs(b->m_Am2) > 2.0 * p->release_frac * b->m_perm_Am2;
  return a->agent != b->agent && holding && c->attract && c->dist_m <= p->capture_dist_m &&
         c->angle_rad <= p->capture_angle_rad && c->speed_mps <= p->capture_speed_mps;
}

int dock_in_range(const dock_params *p, const dock_tip *a, const dock_tip *b) {
  return dist3(a->p_W, b->p_W) <= p->capture_dist_m;
}

int dock_breakaway(const dock_params *p, double load_N, double dt_s, double *slip_s) {
  /* Bullet clamps the impulse at hold_N dt: a latch at its limit slips */
  if (load_N >= p->hold_N * (1.0 - 1e-3))
    *slip_s += dt_s;
  else
    *slip_s = 0.0;
  return *slip_s >= p->slip_s * (1.0 - 1e-9);
}

int dock_released(const dock_params *p, const dock_tip *a, const dock_tip *b) {
  return fabs(a->m_Am2) <= p->release_frac * a->m_perm_Am2 ||
         fabs(b->m_Am2) <= p->release_frac * b->m_perm_Am2;
}

int dock_capture_contact(const dock_params *p, const dock_tip *a, const dock_tip *b,
                         const double F_on_b_N[3]) {
  /* attracting (capture in progress), or one magnet cancelled (a release
   * in progress: the tips part from touching) */
  return a->agent != b->agent && dist3(a->p_W, b->p_W) <= p->capture_zone_m &&
         (attracts(a, b, F_on_b_N) || dock_released(p, a, b));
}
