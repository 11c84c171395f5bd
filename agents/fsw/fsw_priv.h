/* fsw_priv.h — what the files of the flight software share (fsw.c the
 * tick, fsw_link.c the partners' statuses, fsw_role.c the formation role).
 * Not for use outside agents/fsw/ (tests/fsw's unit tests aside). */
#ifndef SD_FSW_PRIV_H
#define SD_FSW_PRIV_H

#include "fsw.h"

/* A new event in out (NULL when FSW_MAX_EVENTS are used: dropped);
 * port -1, peer 0, peer_port -1, not a guidance mode change. */
fsw_event *fsw__event(fsw_out *out, fsw_event_kind kind, const char *detail);
/* A diagnostic line (printf format); dropped beyond FSW_MAX_DIAG. */
void fsw__diag(fsw_out *out, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* ---- fsw_link.c ---- */
/* The partner table from the scenario (every other agent); 0 or FSW_ENOMEM. */
int fsw__partners_init(fsw_state *s, const fsw_params *p);
/* The partners' broadcasts for navigation at tick k into s->nav_partners:
 * each one's status of tick k - 1, else its newest before (nav ages it
 * out); returns their count. */
int fsw__gather_partners(fsw_state *s, int64_t k);
/* A partner's broadcast for tick k as the guidance takes it: of tick k - 1,
 * else its newest before; NULL none, or the partner is gone. */
const fsw_status_rec *fsw__partner_status(const fsw_partner *pt, int64_t k);
/* A partner gone from the Link (lost or out) as last known: its newest
 * status propagated (unforced CW) to the time of tick k - 1.  1 with *out
 * set, 0 when it is in the Link or was never heard with a valid estimate. */
int fsw__partner_last_known(const fsw_state *s, const fsw_partner *pt, int64_t k, fsw_status_rec *out);
/* The members of the structure (every agent of the scenario, in its order)
 * as broadcast at tick t, the own broadcast included: their positions r
 * [m] LVLH and the sum of their wheels' momentum H_L [N m s] LVLH, added in
 * that order, so every member gets the same figures bit for bit.  Returns
 * the count with *mine the own index and h_mine_L its own share of H, or -1 when a broadcast of tick t is
 * missing or has no valid estimate. */
int fsw__members_at(const fsw_state *s, const fsw_params *p, int64_t t, double (*r)[3], double H_L[3], int *mine,
                    double h_mine_L[3]);
/* Agent i of the scenario (the own included) as broadcast at tick t, with
 * its folded mass; NULL when that broadcast is missing or the partner gone. */
const fsw_status_rec *fsw__member_at(const fsw_state *s, const fsw_params *p, size_t i, int64_t t, double *mass_kg);

/* ---- fsw_role.c ---- */
/* The mode machine's mode as broadcast, and a broadcast mode as guid reads
 * it (a task-driven or unknown mode: not at a slot). */
fsw_mode fsw__mode_of_gd(int m);
/* The guidance of this tick: measurements and partners in, actions
 * executed (a transit planned, tasks appended), events out. */
void fsw__role_step(fsw_state *s, const fsw_params *p, const fsw_in *in, const nav_estimate *e,
                    fsw_out *out);
/* The capture gate's view of a partner in estimated navigation, after its
 * rel_none and relative sigmas from the relative filter: its attitude
 * variance (summed over the axes) and each of its n_ports tips' arm from
 * its broadcast r.  No broadcast (NULL: none, or the partner is gone), or
 * one without a valid estimate (nav_ok 0): rel_none 1, the gate closed,
 * whatever the relative filter says (its tips are not known). */
void fsw__gate_partner(gd_partner *g, const fsw_status_rec *r, int n_ports);
/* The whole formation's centre of mass (every agent's broadcast of tick
 * k - 1 and the own estimate) and whether the structure is complete.  0,
 * or -1 when an agent's broadcast is missing. */
int fsw__structure_state(const fsw_state *s, int64_t k, const nav_estimate *e, double c[3], double cd[3],
                         int *complete);
/* The plan revision taken (s->next_*) put in force at this tick: the role
 * replaced in place, the members and edges of the structure; one
 * mode_change event says what changed. */
void fsw__role_replan(fsw_state *s, const fsw_params *p, const fsw_in *in, fsw_out *out);
/* The partners' has_slot from s->next_member, the edges from
 * s->next_structure_edges. */
void fsw__apply_members(fsw_state *s);
/* Tasks done of a role: the slot once at station, each dock latched. */
int32_t fsw__role_tasks_done(const fsw_state *s);

#endif
