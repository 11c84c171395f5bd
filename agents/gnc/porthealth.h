/* porthealth.h — is a port's end effector dead or weak?  Detected from what
 * the flight software measures (docs/guidance.md, "Port failover"), never
 * from the fault list:
 *
 *   1. the capture's outcome: a capture in force, the partner's tip within
 *      near_m of this port's tip (the tip proximity sensor) for dwell_s and
 *      no latch.  Two healthy magnets pull 0.37 N at 2 cm and latch within
 *      a few ticks; a pair that sits there unlatched feels no attraction.
 *      That says the pair is dead, not which end: the partner sees the same;
 *   2. the port's own magnet on the magnetometer: the field it puts at the
 *      bus's magnetometer with the boom folded (a few uT, against 100 nT of
 *      noise; deployed, metres away, it puts ~1 nT there).  The samples of
 *      n_ref ticks right after the outcome (the boom still out) and of
 *      n_check ticks once it is folded again are each corrected by the
 *      Earth field and the other own magnets' model fields, and the
 *      moment's fraction is
 *          f = (c_folded - c_out) . (G_folded - G_out) / |G_folded - G_out|^2
 *      (c the corrected field, G the port's own magnet's model field as
 *      healthy): 1 for a healthy magnet, 0 for a dead one, the factor of a
 *      weak one.  The difference cancels a constant magnetometer bias.
 *      f < f_fail: the port has failed.
 *
 * Pure: no DDS, no allocation, no model of the fields (the caller gives the
 * model fields), so the decision can be tested on scripted inputs.  Times
 * integer sim ns; fields [T] in body axes.
 */
#ifndef SD_PORTHEALTH_H
#define SD_PORTHEALTH_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define PH_MAX_PORTS 4

#define PH_ERRNO_MAP(X)                                                                          \
  X(PH_OK, 0, "ok")                                                                              \
  X(PH_EINVAL, -1, "invalid argument (null pointer, n_ports not in 0..PH_MAX_PORTS)")            \
  X(PH_EPARAMS, -2, "params out of range (near_m, dwell_s, recapture_dwell_s, n_ref, n_check, "  \
                    "f_fail, min_signal_T)")                                                     \
  X(PH_ESTALE, -3, "in.t_ns not newer than the last step's")

typedef enum ph_err {
#define PH_ENUM_(name, val, str) name = (val),
  PH_ERRNO_MAP(PH_ENUM_)
#undef PH_ENUM_
} ph_err;

const char *ph_strerror(int err);

/* A port's magnetometer check. */
typedef enum ph_check {
  PH_CHECK_NONE = 0,    /* none asked (no capture has found no attraction) */
  PH_CHECK_PENDING = 1, /* the capture found no attraction; the check runs */
  PH_CHECK_OK = 2,      /* the port's magnet is there (f >= f_fail, or too weak a signal to tell) */
  PH_CHECK_FAILED = 3   /* its magnet is dead or weak: f < f_fail */
} ph_check;

typedef struct ph_params {
  double near_m;      /* [m] the partner's tip this close counts as in range.  Default 0.02
                         (two healthy magnets pull 0.37 N there, a latch follows within
                         0.3 s); > 0 */
  double dwell_s;     /* [s] in range this long without a latch: no attraction.  Default 1
                         (a healthy pair latches within 0.3 s of 2 cm); > 0 */
  double recapture_dwell_s; /* [s] the same for a capture after a latch of that port was lost
                         (a breakaway, a spurious release): the two tips are still touching,
                         and what opened the latch may keep them from latching for a while.
                         Default 30; >= dwell_s */
  int n_ref;          /* magnetometer samples with the boom still out.  Default 10 (1 s at
                         10 Hz); 1..1000 */
  int n_check;        /* samples once folded.  Default 20; 1..1000 */
  double f_fail;      /* the moment fraction below which the magnet has failed.  Default 0.5
                         (dead 0, healthy 1; sigma of f ~0.01 on the defaults); (0, 1) */
  double min_signal_T; /* [T] |G_folded - G_out| below this cannot tell (a magnetometer too far
                         from the folded tip): the check says OK.  Default 5e-7; > 0 */
} ph_params;

void ph_default_params(ph_params *p);

typedef struct ph_in {
  int64_t t_ns;                      /* [ns] sim time, newer than the last step */
  int n_ports;                       /* 0..PH_MAX_PORTS */
  int capture[PH_MAX_PORTS];         /* a capture in force on the port (its task) */
  int engaged[PH_MAX_PORTS];         /* a capture, hold or release in force (compliant) */
  int latched[PH_MAX_PORTS];         /* latch switch */
  double tip_dist_m[PH_MAX_PORTS];   /* [m] tip proximity: nearest foreign tip, -1 none */
  int folded[PH_MAX_PORTS];          /* the boom is folded (encoders) */
  int mag_valid;                     /* a magnetometer sample this tick */
  double mag_B_T[3];                 /* [T] measured field, body axes */
  double earth_B_T[3];               /* [T] the Earth field model in body axes */
  double model_B_T[PH_MAX_PORTS][3]; /* [T] each own magnet's field at the magnetometer as a
                                        healthy one (its pose, its coil current), body axes */
} ph_in;

typedef struct ph_out {
  int no_attraction[PH_MAX_PORTS];   /* 1: the port's capture found no attraction this step */
  int verdict[PH_MAX_PORTS];         /* 1: the port's check ended this step */
  int check[PH_MAX_PORTS];           /* ph_check of each port after this step */
  int failed_mask;                   /* bit p: port p's check said FAILED (sticky) */
} ph_out;

typedef struct ph_port {
  int phase;                /* internal: watch, reference, wait folded, check */
  int check;                /* ph_check */
  int failed;               /* a check said FAILED */
  int was_latched;          /* latched since its capture, hold or release began */
  int64_t near_t0_ns;       /* [ns] first tick of the current in-range run, -1 none */
  double near_min_m;        /* [m] the closest the partner's tip came in that run */
  double dwell_s;           /* [s] the in-range run that gave the outcome */
  int n;                    /* samples in the current window */
  double sum_c[3], sum_G[3];
  double ref_c[3], ref_G[3]; /* the reference window's means */
  double f;                 /* the last check's moment fraction, NaN none */
  double dG_T;              /* its |G_folded - G_out| [T] */
} ph_port;

typedef struct ph_state {
  ph_params p;
  int stepped;
  int64_t last_t_ns;
  ph_port port[PH_MAX_PORTS];
} ph_state;

/* 0, or PH_EINVAL / PH_EPARAMS (state zeroed). */
int ph_init(ph_state *s, const ph_params *p);
/* One tick.  0, or PH_EINVAL / PH_ESTALE with the state unchanged and out
 * holding the current checks. */
int ph_step(ph_state *s, const ph_in *in, ph_out *out);
/* The evidence of port q's last outcome and check, for the event text. */
const ph_port *ph_port_info(const ph_state *s, int q);

#ifdef __cplusplus
}
#endif
#endif
