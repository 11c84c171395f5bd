/* report.c — summary.json and the gnuplot figures of a run. */
#include "report.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "att.h"
#include "ofault.h"
#include "sd_build.h"
#include "sha256.h"

int report_final_errors(const scn_scenario *s, const recorder *r, int32_t agent, double *pos_m,
                        double *att_rad) {
  const swarm_Truth *t = rec_last_truth(r, agent);
  const scn_agent *a = scn_find_agent(s, agent);
  if (!t || !a) return -1;
  const double *target = a->pose;
  for (size_t i = 0; i < s->n_tasks; i++)
    if (s->tasks[i].agent == agent && s->tasks[i].kind == SCN_TASK_GOTO) target = s->tasks[i].go.pose;
  double d[3], q[4];
  for (int k = 0; k < 3; k++) d[k] = t->r_LVLH[k] - target[k];
  att_quat_from_euler(&target[3], q);
  *pos_m = vec_norm(d);
  *att_rad = att_error_angle(q, t->q_LVLH_B);
  return 0;
}

void report_verdict_of(const scn_scenario *s, const recorder *r, const asm_plan *a, const asm_status *fm,
                       const report_end *end, report_verdict *out) {
  char *reason = out->reason;
  const size_t len = sizeof out->reason;
  const rec_event *end_ev = rec_find_event(r, "run_end");
  snprintf(reason, len, "%s",
           end_ev ? end_ev->detail : end->interrupted ? "interrupted" : "world ended without run_end");
  /* an agent out by a scheduled kill or hang is not lost, nor is one a
   * re-plan of the formation covered (it was re-planned out) */
  const rec_event *lost = NULL;
  for (size_t i = 0; i < r->n_ev && lost == NULL; i++) {
    const rec_event *e = &r->ev[i];
    if (strcmp(e->kind, "agent_lost") != 0 || ofault_out_at(s, r, e->agent, e->tick)) continue;
    const size_t ai = scn_agent_index(s, e->agent);
    if (a && a->on && ai < s->n_agents && ai < FM_MAX_AGENTS && a->released[ai]) continue;
    lost = e;
  }
  if (lost && end_ev && strcmp(reason, "interrupted"))
    snprintf(reason, len, "agent %d lost", lost->agent);
  /* every contact that is not a capture fails the run */
  const rec_event *col = rec_find_event(r, "collision");
  if (col && end_ev && strcmp(reason, "interrupted"))
    snprintf(reason, len, "collision: agent %d with agent %d", col->agent, col->peer_agent);
  /* the criteria count the tasks of the agents not out for good */
  size_t tasks = 0;
  for (size_t i = 0; i < s->n_tasks; i++) tasks += !ofault_out_for_good(s, r, s->tasks[i].agent);
  const int criteria = s->success_all_tasks_done && tasks > 0;
  const int world_ok = end->no_spawn ? end_ev != NULL : end->world_exit == 0;
  /* a formation run completes only with the formation complete */
  if (a && a->on && fm && !fm->complete && !strcmp(reason, "success"))
    snprintf(reason, len, "formation incomplete: %d of %d latches, edge error %.3g m", fm->edges_latched,
             fm->edges, fm->max_edge_error_m);
  out->completed = world_ok && !lost && !col &&
                   (!strcmp(reason, "success") || (!criteria && !strcmp(reason, "duration reached")));
  /* a complete formation a re-plan gave slots up in: degraded, still a success */
  if (out->completed && a && a->on && a->n_missing > 0 && !strcmp(reason, "success")) {
    size_t n = (size_t)snprintf(reason, len, "success (degraded: slot%s", a->n_missing > 1 ? "s" : "");
    for (int k = 0; k < a->n_missing && n < len; k++)
      n += (size_t)snprintf(reason + n, len - n, "%s %d", k ? "," : "", a->missing_slot[k]);
    if (n < len) snprintf(reason + n, len - n, " missing)");
  }
  if (end->run_failed || !world_ok || (end_ev && !strcmp(end_ev->detail, "startup failed")))
    out->exit_code = end->interrupted ? REPORT_EXIT_CRITERIA : REPORT_EXIT_FAILED;
  else /* interrupted without run_end lands here too: the reason is then "interrupted" */
    out->exit_code = out->completed ? REPORT_EXIT_OK : REPORT_EXIT_CRITERIA;
}

/* JSON number: full precision; NaN and infinities are not JSON: null. */
static void jnum(FILE *f, double v) {
  if (isfinite(v))
    fprintf(f, "%.17g", v);
  else
    fputs("null", f);
}

static void jvec(FILE *f, const double *v, int n) {
  fputc('[', f);
  for (int i = 0; i < n; i++) {
    if (i) fputs(", ", f);
    jnum(f, v[i]);
  }
  fputc(']', f);
}

static void jstr(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\')
      fprintf(f, "\\%c", c);
    else if (c < 0x20)
      fprintf(f, "\\u%04x", c);
    else
      fputc(c, f);
  }
  fputc('"', f);
}

/* The CPU model of this host (/proc/cpuinfo's first "model name"), "" when
 * it has none. */
static void cpu_model(char *out, size_t len) {
  out[0] = '\0';
  FILE *f = fopen("/proc/cpuinfo", "r");
  if (!f) return;
  char line[512];
  while (fgets(line, sizeof line, f)) {
    char *colon = strchr(line, ':');
    if (strncmp(line, "model name", 10) || !colon) continue;
    colon++;
    while (*colon == ' ' || *colon == '\t') colon++;
    colon[strcspn(colon, "\n")] = '\0';
    snprintf(out, len, "%s", colon);
    break;
  }
  fclose(f);
}

/* summary.json's build block: the orchestrator's build (every process of
 * the run has it: the world refuses another at the join), the host it ran
 * on and the resolved scenario's SHA-256. */
static void write_build(FILE *f, const report_run *run) {
  char id[SD_BUILD_ID_LEN], host[256] = "", cpu[256], hex[SHA256_HEX_LEN] = "";
  fprintf(f, ",\n  \"build\": {\"id\": ");
  jstr(f, sd_build_id(id, sizeof id));
  for (int k = 0; k < SD_BUILD_N_KEYS; k++) {
    fprintf(f, ", \"%s\": ", sd_build_key_name((sd_build_key)k));
    jstr(f, sd_build_value((sd_build_key)k));
  }
  fprintf(f, ", \"flags_text\": ");
  jstr(f, sd_build_flags_text());
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  host[sizeof host - 1] = '\0';
  cpu_model(cpu, sizeof cpu);
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  fprintf(f, ",\n            \"host\": ");
  jstr(f, host);
  fprintf(f, ", \"cpu\": ");
  jstr(f, cpu);
  fprintf(f, ", \"cores\": %ld, \"scenario_sha256\": ", cores > 0 ? cores : 0);
  if (run->scenario_yaml) {
    sha256_hex(run->scenario_yaml, strlen(run->scenario_yaml), hex);
    jstr(f, hex);
  } else {
    fprintf(f, "null");
  }
  fputc('}', f);
}

/* An agent_lost of agent id while it was not out by a process fault. */
static int agent_was_lost(const scn_scenario *s, const recorder *r, int32_t id) {
  for (size_t i = 0; i < r->n_ev; i++)
    if (r->ev[i].agent == id && strcmp(r->ev[i].kind, "agent_lost") == 0 && !ofault_out_at(s, r, id, r->ev[i].tick))
      return 1;
  return 0;
}

/* The summary's faults[]: one entry per fault injected, by (tick, index)
 * (ofault_list); 0 or -ENOMEM. */
static int write_faults(FILE *f, const scn_scenario *s, const recorder *r) {
  const size_t n = ofault_list(s, r, NULL, 0);
  ofault_entry *e = calloc(n ? n : 1, sizeof *e);
  if (!e) return -ENOMEM;
  ofault_list(s, r, e, n);
  fprintf(f, ",\n  \"faults\": [");
  for (size_t i = 0; i < n; i++) {
    const scn_fault *ft = &s->faults[e[i].fault];
    const rec_event *in = e[i].injected;
    char target[96];
    ofault_target(ft, target, sizeof target);
    fprintf(f, "%s\n    {\"name\": ", i ? "," : "");
    jstr(f, ft->name);
    fprintf(f, ", \"t_s\": ");
    jnum(f, (double)in->t_ns / 1e9); /* / 1e9: the double nearest the decimal time */
    fprintf(f, ", \"kind\": ");
    jstr(f, scn_fault_kind_name((int)ft->kind));
    fprintf(f, ", \"agent\": %d, \"port\": %d, \"target\": ", in->agent, in->port);
    jstr(f, target);
    fprintf(f, ", \"cleared_t_s\": ");
    if (e[i].cleared) jnum(f, (double)e[i].cleared->t_ns / 1e9);
    else fputs("null", f);
    fprintf(f, ", \"detail\": ");
    jstr(f, in->detail);
    fputc('}', f);
  }
  fprintf(f, "%s]", n ? "\n  " : "");
  free(e);
  return 0;
}

/* Every latch made in the run, from its capture and latch events: when,
 * how (the capture's distance, misalignment and relative speed), the peak
 * load the latch carried (Truth) and how it ended (unlatch, breakaway, or
 * still latched at the end). */
static void write_latches(FILE *f, const recorder *r) {
  int first = 1;
  for (size_t e = 0; e < r->n_ev; e++) {
    const rec_event *lv = &r->ev[e];
    if (strcmp(lv->kind, "latch")) continue;
    double dist = NAN, ang = NAN, speed = NAN;
    for (size_t c = e; c-- > 0;) { /* the capture just before it */
      const rec_event *cv = &r->ev[c];
      if (!strcmp(cv->kind, "capture") && cv->agent == lv->agent && cv->port == lv->port) {
        if (sscanf(cv->detail, "distance %lf m, misalignment %lf deg, relative speed %lf m/s", &dist,
                   &ang, &speed) != 3)
          dist = ang = speed = NAN;
        break;
      }
    }
    const rec_event *end = NULL;
    for (size_t k = e + 1; k < r->n_ev && !end; k++) {
      const rec_event *x = &r->ev[k];
      if ((!strcmp(x->kind, "unlatch") || !strcmp(x->kind, "breakaway")) &&
          ((x->agent == lv->agent && x->port == lv->port) ||
           (x->peer_agent == lv->agent && x->peer_port == lv->port)))
        end = x;
    }
    double peak = 0.0, peak_step = 0.0;
    for (size_t k = 0; k < r->n_truth; k++) {
      const swarm_Truth *t = &r->truth[k];
      if (t->agent != lv->agent || t->tick < lv->tick || (end && t->tick > end->tick)) continue;
      if (lv->port >= 0 && lv->port < swarm_MAX_EHS) {
        peak = fmax(peak, t->latch_load_N[lv->port]);
        peak_step = fmax(peak_step, t->latch_max_load_N[lv->port]);
      }
    }
    fprintf(f, "%s\n    {\"agents\": [%d, %d], \"ports\": [%d, %d], \"capture_t_s\": ", first ? "" : ",",
            lv->agent, lv->peer_agent, lv->port, lv->peer_port);
    first = 0;
    jnum(f, (double)lv->t_ns * 1e-9);
    fprintf(f, ", \"capture_distance_m\": ");
    jnum(f, dist);
    fprintf(f, ", \"capture_misalignment_deg\": ");
    jnum(f, ang);
    fprintf(f, ", \"capture_relative_speed_mps\": ");
    jnum(f, speed);
    fprintf(f, ", \"peak_load_N\": "); /* tick means */
    jnum(f, peak);
    fprintf(f, ", \"peak_step_load_N\": ");
    jnum(f, peak_step);
    fprintf(f, ", \"ended\": ");
    if (end)
      fprintf(f, "\"%s\", \"end_t_s\": ", end->kind);
    else
      fprintf(f, "null, \"end_t_s\": ");
    if (end) jnum(f, (double)end->t_ns * 1e-9);
    else fprintf(f, "null");
    fputc('}', f);
  }
  if (!first) fprintf(f, "\n  ");
}

/* The summary's formation block (docs/outputs.md, "Summary"): kind,
 * complete, when, edges, the worst edge length error, the largest latch
 * load in the closed structure; and the plan: the agents' slots and the
 * planned delta-v. */
static void write_formation(FILE *f, const scn_scenario *s, const report_run *run) {
  const asm_plan *a = run->assembly;
  const asm_status *st = run->formation;
  if (!a || !a->on || !st) {
    fprintf(f, "  \"formation\": {\"kind\": \"none\", \"complete\": false, \"complete_at_s\": null, "
               "\"edges\": 0, \"max_edge_error_m\": null, \"max_internal_load_N\": null}");
    return;
  }
  fprintf(f, "  \"formation\": {\"kind\": \"%s\", \"complete\": %s, \"complete_at_s\": ",
          s->formation.kind == SCN_FORMATION_HONEYCOMB ? "honeycomb" : "hexagon-ring",
          st->complete ? "true" : "false");
  jnum(f, st->complete_at_s >= 0.0 ? st->complete_at_s : NAN);
  fprintf(f, ", \"edges\": %d, \"edges_latched\": %d, \"max_edge_error_m\": ", st->edges,
          st->edges_latched);
  jnum(f, st->max_edge_error_m);
  fprintf(f, ", \"max_internal_load_N\": ");
  jnum(f, st->complete_at_s >= 0.0 ? st->max_internal_load_N : NAN);
  fprintf(f, ", \"planned_delta_v_mps\": ");
  jnum(f, a->dv_planned_mps);
  fprintf(f, ", \"slots\": [");
  for (size_t i = 0; i < s->n_agents; i++)
    fprintf(f, "%s{\"agent\": %d, \"slot\": %d}", i ? ", " : "", s->agents[i].id, a->slot_of_agent[i]);
  fprintf(f, "], \"spares\": [");
  for (size_t i = 0; i < s->formation.n_spares; i++) fprintf(f, "%s%d", i ? ", " : "", (int)s->formation.spares[i]);
  fprintf(f, "], \"revision\": %d, \"degraded\": %s, \"missing_slots\": [", a->revision,
          a->n_missing > 0 ? "true" : "false");
  for (int k = 0; k < a->n_missing; k++) fprintf(f, "%s%d", k ? ", " : "", a->missing_slot[k]);
  fprintf(f, "], \"replans\": [");
  for (int k = 0; k < a->n_replans && k < ASM_MAX_REPLANS; k++) {
    const asm_replan_rec *rr = &a->replan[k];
    fprintf(f, "%s{\"revision\": %d, \"state_tick\": %lld, \"effect_tick\": %lld, \"out\": [", k ? ", " : "",
            rr->revision, (long long)rr->state_tick, (long long)rr->effect_tick);
    for (int j = 0; j < rr->n_out; j++) fprintf(f, "%s%d", j ? ", " : "", (int)rr->out_id[j]);
    fprintf(f, "], \"filled\": [");
    for (int j = 0; j < rr->n_filled; j++) {
      fprintf(f, "%s{\"slot\": %d, \"agent\": %d, \"delta_v_mps\": ", j ? ", " : "", rr->filled_slot[j],
              (int)rr->filled_id[j]);
      jnum(f, rr->filled_dv_mps[j]);
      fputc('}', f);
    }
    fprintf(f, "], \"missing_slots\": %d, \"edges\": %d}", rr->n_missing, rr->n_edges);
  }
  fprintf(f, "]}");
}

/* A NEES sample of the agent at scenario position `a`, for the percentile. */
typedef struct nees_sample {
  double v;
  size_t a;
} nees_sample;

static int cmp_nees(const void *pa, const void *pb) {
  const nees_sample *x = pa, *y = pb;
  if (x->a != y->a) return x->a < y->a ? -1 : 1;
  return (x->v > y->v) - (x->v < y->v);
}

/* The scenario position of agent `id`; rows come in agent order within a
 * tick, so the one after `hint` is tried first. */
static size_t agent_pos(const scn_scenario *s, int32_t id, size_t hint) {
  if (hint + 1 < s->n_agents && s->agents[hint + 1].id == id) return hint + 1;
  if (hint < s->n_agents && s->agents[hint].id == id) return hint;
  return scn_agent_index(s, id);
}

int report_nav_of(const scn_scenario *s, const recorder *r, report_nav *out) {
  memset(out, 0, s->n_agents * sizeof *out);
  nees_sample *ns = malloc((r->n_nav ? r->n_nav : 1) * sizeof *ns);
  if (!ns) return -ENOMEM;
  /* sums of squares and of trace(P_r)/3 in the RMS fields until the end */
  size_t n_ns = 0, a = 0;
  for (size_t i = 0; i < r->n_nav; i++) {
    const rec_nav *n = &r->nav[i];
    a = agent_pos(s, n->agent, a);
    if (a >= s->n_agents || n->tier < 0 || n->tier >= OCODEC_N_TIERS) continue;
    report_nav *o = &out[a];
    report_nav_tier *ti = &o->tier[n->tier];
    ti->ticks++;
    const swarm_Truth *t = rec_truth_at(r, n->tick, n->agent);
    if (!t) continue;
    rec_nav_err e;
    rec_nav_error(n, t, &e);
    ti->n++;
    ti->pos_rms_m += e.pos_m * e.pos_m;
    ti->att_rms_rad += e.att_rad * e.att_rad;
    ti->pos_max_m = ti->n == 1 ? e.pos_m : fmax(ti->pos_max_m, e.pos_m);
    ti->att_max_rad = ti->n == 1 ? e.att_rad : fmax(ti->att_max_rad, e.att_rad);
    ti->sigma_pos_rms_m += (n->P[0] + n->P[1] + n->P[2]) / 3.0;
    o->samples++;
    if (isnan(e.nees_pos)) continue;
    o->nees_n++;
    o->nees_pos_mean += e.nees_pos;
    ns[n_ns++] = (nees_sample){e.nees_pos, a};
  }
  qsort(ns, n_ns, sizeof *ns, cmp_nees);
  size_t first = 0; /* ns[first ..) are agent a's, ascending */
  for (a = 0; a < s->n_agents; a++) {
    report_nav *o = &out[a];
    for (int k = 0; k < OCODEC_N_TIERS; k++) {
      report_nav_tier *ti = &o->tier[k];
      const double m = (double)ti->n;
      ti->pos_rms_m = ti->n ? sqrt(ti->pos_rms_m / m) : NAN;
      ti->att_rms_rad = ti->n ? sqrt(ti->att_rms_rad / m) : NAN;
      ti->sigma_pos_rms_m = ti->n ? sqrt(ti->sigma_pos_rms_m / m) : NAN;
      if (!ti->n) ti->pos_max_m = ti->att_max_rad = NAN;
    }
    o->nees_pos_mean = o->nees_n ? o->nees_pos_mean / (double)o->nees_n : NAN;
    o->nees_pos_p95 = NAN;
    if (o->nees_n) {
      const size_t rank = (95 * o->nees_n + 99) / 100; /* ceil(0.95 n), 1 .. n, in integers */
      o->nees_pos_p95 = ns[first + rank - 1].v;
    }
    first += o->nees_n;
  }
  free(ns);
  return 0;
}

/* The agent's nav block (docs/outputs.md, "Summary"): the mode alone in
 * truth, else the tiers it visited, in code order, and the NEES. */
static void write_agent_nav(FILE *f, const scn_scenario *s, const report_nav *o) {
  if (s->navigation == SCN_NAV_TRUTH) {
    fprintf(f, "{\"mode\": \"truth\"}");
    return;
  }
  fprintf(f, "{\"mode\": \"estimated\", \"samples\": %zu, \"nees_pos_mean\": ", o->samples);
  jnum(f, o->nees_pos_mean);
  fprintf(f, ", \"nees_pos_p95\": ");
  jnum(f, o->nees_pos_p95);
  fprintf(f, ", \"tiers\": {");
  int first = 1;
  for (int k = 0; k < OCODEC_N_TIERS; k++) {
    const report_nav_tier *ti = &o->tier[k];
    const char *name = ocodec_tier_name(k);
    if (!ti->ticks || !name) continue;
    fprintf(f, "%s\n        \"%s\": {\"time_s\": ", first ? "" : ",", name);
    first = 0;
    jnum(f, s->control_hz ? (double)ti->ticks / (double)s->control_hz : NAN);
    const struct {
      const char *key;
      double v;
    } st[] = {{"pos_rms_m", ti->pos_rms_m},     {"pos_max_m", ti->pos_max_m},
              {"att_rms_rad", ti->att_rms_rad}, {"att_max_rad", ti->att_max_rad},
              {"sigma_pos_rms_m", ti->sigma_pos_rms_m}};
    for (size_t j = 0; j < sizeof st / sizeof st[0]; j++) {
      fprintf(f, ", \"%s\": ", st[j].key);
      jnum(f, st[j].v);
    }
    fputc('}', f);
  }
  fprintf(f, "%s}}", first ? "" : "\n      ");
}

int report_summary(const char *dir, const scn_scenario *s, const recorder *r, const report_run *run) {
  char path[4096];
  snprintf(path, sizeof path, "%s/summary.json", dir);
  /* the nav blocks first (truth has no statistics): the one allocation */
  report_nav *nav = calloc(s->n_agents ? s->n_agents : 1, sizeof *nav);
  if (!nav || (s->navigation != SCN_NAV_TRUTH && report_nav_of(s, r, nav) != 0)) {
    free(nav);
    return -ENOMEM;
  }
  FILE *f = fopen(path, "w");
  if (!f) {
    const int err = -errno;
    free(nav);
    return err;
  }
  const swarm_Truth *last = r->n_truth ? &r->truth[r->n_truth - 1] : NULL;
  const double sim_s = last ? (double)last->t_ns * 1e-9 : 0.0;
  const long long ticks = last ? (long long)last->tick : 0;
  const double loop_s = last ? last->loop_wall_s : 0.0;
  fprintf(f, "{\n  \"schema\": 3,\n  \"scenario\": ");
  jstr(f, s->name);
  fprintf(f, ",\n  \"seed\": %llu,\n  \"completed\": %s,\n  \"reason\": ", (unsigned long long)s->seed,
          run->completed ? "true" : "false");
  jstr(f, run->reason);
  fprintf(f, ",\n  \"sim_time_s\": ");
  jnum(f, sim_s);
  fprintf(f, ",\n  \"wall_time_s\": ");
  jnum(f, run->wall_time_s);
  fprintf(f, ",\n  \"startup_s\": ");
  jnum(f, run->startup_s);
  fprintf(f, ",\n  \"real_time_factor\": ");
  jnum(f, loop_s > 0 ? sim_s / loop_s : 0.0);
  fprintf(f, ",\n  \"ticks\": %lld,\n  \"physics_hz\": %u,\n  \"control_hz\": %u,\n"
             "  \"command_latency_ticks\": %u,\n  \"state_digest\": \"%016llx\",\n",
          ticks, s->physics_hz, s->control_hz, s->command_latency_ticks,
          last ? (unsigned long long)last->state_digest : 0ULL);
  /* Where the stepping loop's time went, per control tick. */
  fprintf(f, "  \"loop_us_per_tick\": ");
  jnum(f, ticks ? loop_s / (double)ticks * 1e6 : 0.0);
  fprintf(f, ",\n  \"physics_us_per_tick\": ");
  jnum(f, ticks && last ? last->physics_wall_s / (double)ticks * 1e6 : 0.0);
  fprintf(f, ",\n  \"tick_overhead_us\": ");
  jnum(f, ticks && last ? (loop_s - last->physics_wall_s) / (double)ticks * 1e6 : 0.0);
  fprintf(f, ",\n  \"telemetry_gaps\": %zu", rec_telemetry_gaps(r, s));
  write_build(f, run);
  fprintf(f, ",\n  \"agents\": [");
  for (size_t i = 0; i < s->n_agents; i++) {
    const scn_agent *a = &s->agents[i];
    const swarm_Truth *t = rec_last_truth(r, a->id);
    fprintf(f, "%s\n    {\"id\": %d", i ? "," : "", a->id);
    if (t) {
      double ep, ea;
      report_final_errors(s, r, a->id, &ep, &ea);
      fprintf(f, ", \"impulse_Ns\": ");
      jvec(f, t->impulse_LVLH, 3);
      fprintf(f, ", \"max_force_N\": ");
      jvec(f, t->max_force_LVLH, 3);
      fprintf(f, ", \"max_force_body_N\": ");
      jvec(f, t->max_force_B, 3);
      fprintf(f, ", \"max_torque_body_Nm\": ");
      jvec(f, t->max_torque_B, 3);
      fprintf(f, ", \"delta_v_mps\": ");
      jnum(f, t->delta_v_mps);
      fprintf(f, ", \"propellant_kg\": ");
      jnum(f, t->propellant_kg);
      fprintf(f, ", \"saturated_s\": ");
      jnum(f, t->saturated_s);
      fprintf(f, ", \"wheel_momentum_Nms\": ");
      jvec(f, t->wheel_h_B, 3);
      fprintf(f, ", \"final_position_error_m\": ");
      jnum(f, ep);
      fprintf(f, ", \"final_attitude_error_rad\": ");
      jnum(f, ea);
    }
    fprintf(f, ", \"lost\": %s, \"out_s\": ", agent_was_lost(s, r, a->id) ? "true" : "false");
    jnum(f, ofault_out_s(s, r, a->id));
    fprintf(f, ", \"collisions\": %d, \"ehs\": [", t ? (int)t->collisions : 0);
    for (int p = 0; t && p < a->ehs_ports; p++) {
      fprintf(f, "%s\n      {\"port\": %d, \"extension_m\": ", p ? "," : "", p);
      jnum(f, t->ehs_x_m[p]);
      fprintf(f, ", \"j2_deg\": ");
      jnum(f, t->ehs_q2_rad[p] * 180.0 / M_PI);
      fprintf(f, ", \"j3_deg\": ");
      jnum(f, t->ehs_q3_rad[p] * 180.0 / M_PI);
      fprintf(f, ", \"max_j1_force_N\": ");
      jnum(f, t->ehs_max_f_y_N[p]);
      fprintf(f, ", \"max_j2_torque_Nm\": ");
      jnum(f, t->ehs_max_tau2_Nm[p]);
      fprintf(f, ", \"max_j3_torque_Nm\": ");
      jnum(f, t->ehs_max_tau3_Nm[p]);
      fprintf(f, ", \"max_power_W\": ");
      jnum(f, t->ehs_max_power_W[p]);
      fprintf(f, ", \"energy_J\": ");
      jnum(f, t->ehs_energy_J[p]);
      fprintf(f, ", \"coil_energy_J\": ");
      jnum(f, t->coil_energy_J[p]);
      fputc('}', f);
    }
    fprintf(f, "%s], \"nav\": ", t && a->ehs_ports ? "\n    " : "");
    write_agent_nav(f, s, &nav[i]);
    fputc('}', f);
  }
  fprintf(f, "\n  ],\n  \"latches\": [");
  write_latches(f, r);
  fprintf(f, "],\n");
  write_formation(f, s, run);
  const int wf = write_faults(f, s, r);
  fprintf(f, "\n}\n");
  free(nav);
  const int wc = fclose(f) ? -errno : 0;
  return wf ? wf : wc;
}

/* Run gnuplot on plots/plots.gp inside the run directory, so the script
 * names only relative paths. */
static int run_gnuplot(const char *dir, FILE *log) {
  fflush(log);
  pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    int fd = fileno(log);
    dup2(fd, 1);
    dup2(fd, 2);
    if (chdir(dir) != 0) _exit(126);
    execlp("gnuplot", "gnuplot", "plots/plots.gp", (char *)NULL);
    _exit(127); /* only async-signal-safe calls after fork */
  }
  int st;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? 0 : -1;
}

/* The plot data.  gnuplot reading the telemetry CSVs once per agent and
 * axis is O(agents^2 x ticks) (minutes for 24 agents), so report_plots
 * writes small files under plots/ instead: one data block per agent, in
 * the scenario's order (gnuplot's `index i-1` is the i-th word of `ids`),
 * blocks separated by two blank lines; an agent without samples gets one
 * NaN row so the indices stay aligned.  Each series (an agent, or an
 * agent's port) is cut to at most PLOT_ROWS rows: when longer, into
 * buckets of consecutive ticks, each keeping the samples at which each of
 * the PLOT_MAX_COL quantities is smallest and largest (the first such), in
 * tick order, plus the series' first and last sample; as many buckets as
 * stay within PLOT_ROWS (about 1000 for smooth signals, at least 333).
 * Every row is a recorded sample, and a one-tick spike (a capture's load,
 * a thrust pulse) survives, which taking every k-th tick would drop. */
enum {
  PLOT_ROWS = 2000,  /* per series: gnuplot's time is about agents x rows; a figure is ~1000 px wide */
  PLOT_MAX_COL = 3   /* the quantities of a series (all kinds have three) */
};

typedef struct plot_kind {
  const char *file;     /* under plots/ */
  const char *what;     /* header comment: the quantity */
  const char *columns;  /* header comment: the columns after t_s */
  int per_port;         /* one sub-block (one blank line apart) per EHS port */
  void (*get)(const swarm_Truth *t, int port, double v[PLOT_MAX_COL]); /* NULL: nav */
  int nav;              /* rows are the estimates r->nav with plot_src.nav_v, else r->truth */
} plot_kind;

/* What a series is cut from: the recorder, and per estimate r->nav[k] its
 * pos_err_m, att_err_rad (NaN without a Truth of the tick) and tier code. */
typedef struct plot_src {
  const recorder *r;
  const double (*nav_v)[PLOT_MAX_COL]; /* NULL unless a nav kind is written */
} plot_src;

/* The quantities of row `row` of kind k into v; its time [ns]. */
static int64_t plot_value(const plot_src *src, const plot_kind *k, size_t row, int port,
                          double v[PLOT_MAX_COL]) {
  if (k->nav) {
    memcpy(v, src->nav_v[row], sizeof src->nav_v[row]);
    return src->r->nav[row].t_ns;
  }
  const swarm_Truth *t = &src->r->truth[row];
  k->get(t, port, v);
  return t->t_ns;
}

static void get_force(const swarm_Truth *t, int port, double v[PLOT_MAX_COL]) {
  (void)port;
  for (int k = 0; k < 3; k++) v[k] = t->force_LVLH[k];
}
static void get_torque(const swarm_Truth *t, int port, double v[PLOT_MAX_COL]) {
  (void)port;
  for (int k = 0; k < 3; k++) v[k] = t->torque_B[k];
}
static void get_attitude(const swarm_Truth *t, int port, double v[PLOT_MAX_COL]) {
  (void)port;
  att_euler_from_quat(t->q_LVLH_B, v); /* as truth.csv's roll, pitch, yaw */
}
static void get_position(const swarm_Truth *t, int port, double v[PLOT_MAX_COL]) {
  (void)port;
  for (int k = 0; k < 3; k++) v[k] = t->r_LVLH[k];
}
static void get_ehs(const swarm_Truth *t, int port, double v[PLOT_MAX_COL]) {
  v[0] = t->ehs_f_y_N[port];
  v[1] = t->ehs_tau2_Nm[port];
  v[2] = t->ehs_tau3_Nm[port];
}

static const plot_kind plot_forces = {"forces.dat", "thrust force (applied), LVLH",
                                      "fx_LVLH_N fy_LVLH_N fz_LVLH_N", 0, get_force, 0};
static const plot_kind plot_torques = {"torques.dat", "reaction-wheel torque on the bus (applied), body",
                                       "tx_B_Nm ty_B_Nm tz_B_Nm", 0, get_torque, 0};
static const plot_kind plot_attitude = {"attitude.dat", "attitude, intrinsic z-y-x Euler angles",
                                        "roll_rad pitch_rad yaw_rad", 0, get_attitude, 0};
static const plot_kind plot_trajectory = {"trajectory.dat", "bus frame origin, LVLH",
                                          "x_m y_m z_m", 0, get_position, 0};
static const plot_kind plot_ehs = {"ehs.dat", "EHS joint efforts (applied), one sub-block per port",
                                   "j1_f_y_N j2_tau_Nm j3_tau_Nm", 1, get_ehs, 0};
static const plot_kind plot_nav = {"nav.dat",
                                   "navigation estimate against the truth of its tick (telemetry/nav.csv)",
                                   "pos_err_m att_err_rad tier (the tier's code: plots.gp names them)", 0,
                                   NULL, 1};

/* The rows of one series, the n rows idx[0..n) of kind k (tick order) at
 * port `port`, cut into buckets of `len` samples; written to f unless f is
 * NULL; the number of rows. */
static size_t plot_buckets(FILE *f, const plot_src *src, const size_t *idx, size_t n,
                           const plot_kind *k, int port, size_t len) {
  double v[PLOT_MAX_COL];
  size_t rows = 0, next = 0; /* rows go out in increasing i; `next` is the lowest allowed */
  for (size_t b0 = 0; b0 < n; b0 += len) {
    const size_t b1 = b0 + len < n ? b0 + len : n;
    size_t pick[2 * PLOT_MAX_COL + 2];
    size_t np = 0;
    double lo[PLOT_MAX_COL] = {0}, hi[PLOT_MAX_COL] = {0};
    size_t ilo[PLOT_MAX_COL] = {0}, ihi[PLOT_MAX_COL] = {0};
    for (size_t i = b0; i < b1; i++) {
      plot_value(src, k, idx[i], port, v);
      for (int c = 0; c < PLOT_MAX_COL; c++) { /* the first extreme; a NaN only if all are */
        if (i == b0 || v[c] < lo[c] || (isnan(lo[c]) && !isnan(v[c]))) lo[c] = v[c], ilo[c] = i;
        if (i == b0 || v[c] > hi[c] || (isnan(hi[c]) && !isnan(v[c]))) hi[c] = v[c], ihi[c] = i;
      }
    }
    for (int c = 0; c < PLOT_MAX_COL; c++) pick[np++] = ilo[c], pick[np++] = ihi[c];
    if (b0 == 0) pick[np++] = 0;
    if (b1 == n) pick[np++] = n - 1;
    for (size_t a = 1; a < np; a++) /* insertion sort of at most 8 */
      for (size_t j = a; j > 0 && pick[j - 1] > pick[j]; j--) {
        const size_t tmp = pick[j];
        pick[j] = pick[j - 1];
        pick[j - 1] = tmp;
      }
    for (size_t j = 0; j < np; j++) {
      if (pick[j] < next) continue; /* a duplicate */
      next = pick[j] + 1;
      rows++;
      if (!f) continue;
      const int64_t t_ns = plot_value(src, k, idx[pick[j]], port, v);
      fprintf(f, "%.9g", (double)t_ns * 1e-9);
      for (int c = 0; c < PLOT_MAX_COL; c++) fprintf(f, " %.9g", v[c]);
      fputc('\n', f);
    }
  }
  return rows;
}

/* One series, at most PLOT_ROWS rows: all of it when short enough, else in
 * the most buckets (from PLOT_ROWS / 2 down) that stay within PLOT_ROWS;
 * (PLOT_ROWS - 2) / (2 PLOT_MAX_COL) buckets always do. */
static void plot_series(FILE *f, const plot_src *src, const size_t *idx, size_t n, const plot_kind *k,
                        int port) {
  if (n <= PLOT_ROWS) {
    plot_buckets(f, src, idx, n, k, port, 1);
    return;
  }
  const size_t least = (PLOT_ROWS - 2) / (2 * PLOT_MAX_COL);
  size_t buckets = PLOT_ROWS / 2, len = 1;
  for (;; buckets = buckets * 3 / 4) {
    if (buckets < least) buckets = least;
    len = (n + buckets - 1) / buckets;
    if (buckets == least || plot_buckets(NULL, src, idx, n, k, port, len) <= PLOT_ROWS) break;
  }
  plot_buckets(f, src, idx, n, k, port, len);
}

/* plots/<k->file>: per agent (by[a0[i]..a0[i+1]) are agent i's rows) a
 * block; 0 or -1. */
static int plot_file(const char *dir, const scn_scenario *s, const plot_src *src, const size_t *by,
                     const size_t *a0, const plot_kind *k) {
  char path[4096];
  snprintf(path, sizeof path, "%s/plots/%s", dir, k->file);
  FILE *f = fopen(path, "w");
  if (!f) return -1;
  fprintf(f, "# plots/%s of swarmdock run %s: %s.\n"
             "# One block per agent (two blank lines apart, in the order of plots.gp's ids),\n"
             "# at most %d rows per series (see report.c).  Columns: t_s %s\n",
          k->file, s->name, k->what, PLOT_ROWS, k->columns);
  for (size_t i = 0; i < s->n_agents; i++) {
    const size_t n = a0[i + 1] - a0[i];
    const int ports = k->per_port ? s->agents[i].ehs_ports : 1;
    fprintf(f, "%s# agent %d\n", i ? "\n\n" : "", s->agents[i].id);
    if (n == 0 || ports <= 0) fputs("NaN NaN NaN NaN\n", f);
    for (int p = 0; n && p < ports && p < swarm_MAX_EHS; p++) {
      if (p) fprintf(f, "\n# agent %d port %d\n", s->agents[i].id, p);
      plot_series(f, src, by + a0[i], n, k, p);
    }
  }
  return fclose(f) ? -1 : 0;
}

/* plots/final.dat: the newest tick's buses (block 0: x y z id) and booms
 * (block 1: bus x y z, tip x y z, id, port), LVLH; 0 or -1. */
static int plot_final(const char *dir, const scn_scenario *s, const recorder *r) {
  char path[4096];
  snprintf(path, sizeof path, "%s/plots/final.dat", dir);
  FILE *f = fopen(path, "w");
  if (!f) return -1;
  const int64_t tick = r->truth[r->n_truth - 1].tick; /* sorted by (tick, agent) */
  size_t first = r->n_truth;
  while (first > 0 && r->truth[first - 1].tick == tick) first--;
  fprintf(f, "# plots/final.dat of swarmdock run %s: at the newest tick (%lld), LVLH.\n"
             "# Block 0, the buses: x_m y_m z_m agent\n",
          s->name, (long long)tick);
  for (size_t i = first; i < r->n_truth; i++) {
    const swarm_Truth *t = &r->truth[i];
    fprintf(f, "%.9g %.9g %.9g %d\n", t->r_LVLH[0], t->r_LVLH[1], t->r_LVLH[2], t->agent);
  }
  fprintf(f, "\n\n# Block 1, the booms: bus x_m y_m z_m, tip x_m y_m z_m, agent, port\n");
  int rows = 0;
  for (size_t i = first; i < r->n_truth; i++) {
    const swarm_Truth *t = &r->truth[i];
    const scn_agent *a = scn_find_agent(s, t->agent);
    for (int p = 0; a && p < a->ehs_ports && p < swarm_MAX_EHS; p++, rows++)
      fprintf(f, "%.9g %.9g %.9g %.9g %.9g %.9g %d %d\n", t->r_LVLH[0], t->r_LVLH[1], t->r_LVLH[2],
              t->ehs_tip_LVLH[p][0], t->ehs_tip_LVLH[p][1], t->ehs_tip_LVLH[p][2], t->agent, p);
  }
  if (!rows) fputs("NaN NaN NaN NaN NaN NaN 0 0\n", f);
  return fclose(f) ? -1 : 0;
}

/* by[a0[i] .. a0[i+1]): agent i's rows (r->nav's when nav, else
 * r->truth's) in tick order, a counting sort of the (tick, agent)-sorted
 * recorder by scenario position; the caller frees both; 0 or -1. */
static int plot_by_agent(const scn_scenario *s, const recorder *r, int nav, size_t **by_out,
                         size_t **a0_out) {
  const size_t rows = nav ? r->n_nav : r->n_truth;
  size_t *a0 = calloc(s->n_agents + 1, sizeof *a0);
  size_t *by = malloc((rows ? rows : 1) * sizeof *by);
  size_t *pos = malloc((s->n_agents ? s->n_agents : 1) * sizeof *pos);
  *by_out = by;
  *a0_out = a0;
  if (!a0 || !by || !pos) {
    free(pos);
    return -1;
  }
  for (size_t k = 0; k < rows; k++) {
    const size_t i = scn_agent_index(s, nav ? r->nav[k].agent : r->truth[k].agent);
    if (i < s->n_agents) a0[i + 1]++;
  }
  for (size_t i = 0; i < s->n_agents; i++) a0[i + 1] += a0[i], pos[i] = a0[i];
  for (size_t k = 0; k < rows; k++) {
    const size_t i = scn_agent_index(s, nav ? r->nav[k].agent : r->truth[k].agent);
    if (i < s->n_agents) by[pos[i]++] = k;
  }
  free(pos);
  return 0;
}

/* The tier code of estimate row k, -1 for a code outside the known ones. */
static int row_tier(const recorder *r, size_t k) {
  const int32_t t = r->nav[k].tier;
  return t >= 0 && t < OCODEC_N_TIERS ? (int)t : -1;
}

/* The tier most of the rows idx[0..n) were in (the lowest code on a tie). */
static int bucket_tier(const recorder *r, const size_t *idx, size_t n) {
  size_t count[OCODEC_N_TIERS + 1] = {0}; /* [0]: outside, [1 + code] */
  for (size_t i = 0; i < n; i++) count[row_tier(r, idx[i]) + 1]++;
  int best = 0;
  for (int c = 1; c <= OCODEC_N_TIERS; c++)
    if (count[c] > count[best]) best = c;
  return best - 1;
}

/* One agent's tier runs, rows idx[0..n) in tick order: "t_from_s t_to_s
 * tier", a run lasting until the next one starts (the last until its last
 * row).  With more than PLOT_ROWS runs (a tier chattering), the rows go in
 * PLOT_ROWS equal buckets, each in the tier most of its rows were in. */
static void plot_tier_runs(FILE *f, const recorder *r, const size_t *idx, size_t n) {
  size_t runs = n ? 1 : 0, len = 1;
  for (size_t i = 1; i < n; i++) runs += row_tier(r, idx[i]) != row_tier(r, idx[i - 1]);
  if (runs > PLOT_ROWS) len = (n + PLOT_ROWS - 1) / PLOT_ROWS;
  int cur = 0;
  double from = 0.0;
  for (size_t b0 = 0; b0 < n; b0 += len) {
    const int tier = bucket_tier(r, idx + b0, len < n - b0 ? len : n - b0);
    const double t = (double)r->nav[idx[b0]].t_ns * 1e-9;
    if (b0 && tier == cur) continue;
    if (b0) fprintf(f, "%.9g %.9g %d\n", from, t, cur);
    cur = tier;
    from = t;
  }
  if (n) fprintf(f, "%.9g %.9g %d\n", from, (double)r->nav[idx[n - 1]].t_ns * 1e-9, cur);
  else fputs("NaN NaN NaN\n", f);
}

/* plots/nav_tiers.dat: per agent a block of its tier runs; 0 or -1. */
static int plot_tiers_file(const char *dir, const scn_scenario *s, const recorder *r, const size_t *by,
                           const size_t *a0) {
  char path[4096];
  snprintf(path, sizeof path, "%s/plots/nav_tiers.dat", dir);
  FILE *f = fopen(path, "w");
  if (!f) return -1;
  fprintf(f, "# plots/nav_tiers.dat of swarmdock run %s: the navigation tier over time.\n"
             "# One block per agent (two blank lines apart, in the order of plots.gp's ids),\n"
             "# one row per run of ticks in one tier, at most %d (see report.c).\n"
             "# Columns: t_from_s t_to_s tier (the tier's code: plots.gp names them; -1 unknown)\n",
          s->name, PLOT_ROWS);
  for (size_t i = 0; i < s->n_agents; i++) {
    fprintf(f, "%s# agent %d\n", i ? "\n\n" : "", s->agents[i].id);
    plot_tier_runs(f, r, by + a0[i], a0[i + 1] - a0[i]);
  }
  return fclose(f) ? -1 : 0;
}

/* plots/nav.dat: each estimate's errors against the Truth of its tick
 * (rec_nav_error, as nav.csv) and its tier; plots/nav_tiers.dat; 0 or -1. */
static int plot_nav_data(const char *dir, const scn_scenario *s, const recorder *r) {
  double (*v)[PLOT_MAX_COL] = malloc((r->n_nav ? r->n_nav : 1) * sizeof *v);
  size_t *by = NULL, *a0 = NULL;
  int ret = -1;
  if (!v || plot_by_agent(s, r, 1, &by, &a0)) goto out;
  for (size_t k = 0; k < r->n_nav; k++) {
    const rec_nav *n = &r->nav[k];
    const swarm_Truth *t = rec_truth_at(r, n->tick, n->agent);
    rec_nav_err e = {.pos_m = NAN, .att_rad = NAN};
    if (t) rec_nav_error(n, t, &e);
    v[k][0] = e.pos_m;
    v[k][1] = e.att_rad;
    v[k][2] = (double)n->tier;
  }
  const plot_src src = {r, (const double(*)[PLOT_MAX_COL])v};
  ret = plot_file(dir, s, &src, by, a0, &plot_nav) | plot_tiers_file(dir, s, r, by, a0);
out:
  free(v);
  free(by);
  free(a0);
  return ret;
}

/* The data files; 0 or -1. */
static int plot_data(const char *dir, const scn_scenario *s, const recorder *r, int any_ehs, int nav) {
  size_t *by, *a0;
  int ret = -1;
  const plot_src src = {r, NULL};
  if (plot_by_agent(s, r, 0, &by, &a0)) goto out;
  ret = plot_file(dir, s, &src, by, a0, &plot_forces) | plot_file(dir, s, &src, by, a0, &plot_torques) |
        plot_file(dir, s, &src, by, a0, &plot_attitude) | plot_file(dir, s, &src, by, a0, &plot_trajectory);
  if (any_ehs) ret |= plot_file(dir, s, &src, by, a0, &plot_ehs);
  if (s->formation.kind != SCN_FORMATION_NONE) ret |= plot_final(dir, s, r);
  if (nav) ret |= plot_nav_data(dir, s, r);
out:
  free(a0);
  free(by);
  return ret ? -1 : 0;
}

/* plots/nav.png: above, each agent's position error on a log scale; below,
 * one strip per agent coloured by the tier it was in, on the same time
 * axis (readable for a few agents, still drawn for many); the key names
 * the tiers the run visited. */
static void plot_nav_script(FILE *f, const scn_scenario *s, const recorder *r) {
  static const char *const rgb[OCODEC_N_TIERS] = {"#999999", "#1f77b4", "#ff7f0e", "#2ca02c"}; /* by code */
  int seen[OCODEC_N_TIERS] = {0};
  for (size_t k = 0; k < r->n_nav; k++)
    if (row_tier(r, k) >= 0) seen[row_tier(r, k)] = 1;
  const size_t n = s->n_agents;
  const size_t step = n > 12 ? (n + 11) / 12 : 1; /* at most 12 agent labels */
  fprintf(f,
          "set output 'plots/nav.png'\n"
          "unset title\nset multiplot title 'Navigation: position estimate error against truth, and the tier'\n"
          "set xrange [%.9g:%.9g]\nset lmargin at screen 0.08\nset rmargin at screen 0.82\n"
          "set origin 0,0.36\nset size 1,0.6\nset bmargin 1\nset logscale y\nset format x ''\n"
          "unset xlabel\nset ylabel '|r_est - r_truth| [m]'\n"
          "N = 'plots/nav.dat'\n",
          (double)r->nav[0].t_ns * 1e-9, (double)r->nav[r->n_nav - 1].t_ns * 1e-9);
  if (n > 16) fprintf(f, "set key off\n"); /* the colours repeat anyway */
  fprintf(f,
          "plot for [i=1:n] N index i-1 using 1:2 with lines title 'agent '.word(ids, i)\n"
          "set key on\nunset logscale y\nset format x\nset xlabel 't [s]'\n"
          "set origin 0,0\nset size 1,0.36\nset bmargin\nset tmargin 1\n"
          "set ylabel 'agent'\nset yrange [n+0.5:0.5]\nset ytics (");
  for (size_t i = 0; i < n; i += step) fprintf(f, "%s'%d' %zu", i ? ", " : "", s->agents[i].id, i + 1);
  fprintf(f, ")\nset grid noytics\ntier_rgb(c) = ");
  for (int k = 0; k < OCODEC_N_TIERS; k++) fprintf(f, "c == %d ? 0x%s : ", k, rgb[k] + 1);
  fprintf(f, "0x000000\n"
             "T = 'plots/nav_tiers.dat'\n"
             "plot for [i=1:n] T index i-1 using 1:(i):1:2:(i-0.35):(i+0.35):(tier_rgb($3)) "
             "with boxxyerror fs solid noborder lc rgb variable notitle");
  for (int k = 0; k < OCODEC_N_TIERS; k++)
    if (seen[k])
      fprintf(f, ", \\\n     NaN with boxes fs solid noborder lc rgb '%s' title '%s'", rgb[k],
              ocodec_tier_name(k));
  fprintf(f, "\nunset multiplot\nset output\n");
}

int report_plots(const char *dir, const scn_scenario *s, const recorder *r, FILE *log) {
  if (!dir || !s || !r || !log || !r->n_truth) return -1;
  int any_ehs = 0;
  for (size_t i = 0; i < s->n_agents; i++) any_ehs |= s->agents[i].ehs_ports > 0;
  const int nav = s->navigation != SCN_NAV_TRUTH && r->n_nav > 0; /* truth: no errors to show */
  if (plot_data(dir, s, r, any_ehs, nav)) return -1;
  char gp[4096];
  snprintf(gp, sizeof gp, "%s/plots/plots.gp", dir);
  FILE *f = fopen(gp, "w");
  if (!f) return -1;
  /* Columns: see the headers of the plots/ *.dat files. */
  fprintf(f,
          "# swarmdock plots of run %s; run from the run directory: gnuplot plots/plots.gp\n"
          "# Data: plots/*.dat (from the run's Truth samples and estimates), one block per agent of ids.\n"
          "set terminal pngcairo size 1200,800 noenhanced font 'sans,11'\n"
          "ids = '",
          s->name);
  for (size_t i = 0; i < s->n_agents; i++) fprintf(f, "%s%d", i ? " " : "", s->agents[i].id);
  fprintf(f,
          "'\n"
          "n = words(ids)\n"
          "set grid\nset key outside right top\nset xlabel 't [s]'\n"
          "set output 'plots/forces.png'\n"
          "set title 'Thrust force per LVLH axis (applied)'\nset ylabel 'F [mN]'\n"
          "D = 'plots/forces.dat'\n"
          "plot for [i=1:n] D index i-1 using 1:(1e3*$2) with lines title 'agent '.word(ids, i).' X', \\\n"
          "     for [i=1:n] D index i-1 using 1:(1e3*$3) with lines title 'agent '.word(ids, i).' Y', \\\n"
          "     for [i=1:n] D index i-1 using 1:(1e3*$4) with lines title 'agent '.word(ids, i).' Z'\n"
          "set output 'plots/torques.png'\n"
          "set title 'Reaction-wheel torque on the bus per body axis (applied)'\nset ylabel 'tau [uN m]'\n"
          "D = 'plots/torques.dat'\n"
          "plot for [i=1:n] D index i-1 using 1:(1e6*$2) with lines title 'agent '.word(ids, i).' X', \\\n"
          "     for [i=1:n] D index i-1 using 1:(1e6*$3) with lines title 'agent '.word(ids, i).' Y', \\\n"
          "     for [i=1:n] D index i-1 using 1:(1e6*$4) with lines title 'agent '.word(ids, i).' Z'\n"
          "set output 'plots/attitude.png'\n"
          "set title 'Attitude (roll, pitch, yaw; intrinsic z-y-x)'\nset ylabel 'angle [deg]'\n"
          "D = 'plots/attitude.dat'\n"
          "plot for [i=1:n] D index i-1 using 1:($2*180/pi) with lines title 'agent '.word(ids, i).' roll', \\\n"
          "     for [i=1:n] D index i-1 using 1:($3*180/pi) with lines title 'agent '.word(ids, i).' pitch', \\\n"
          "     for [i=1:n] D index i-1 using 1:($4*180/pi) with lines title 'agent '.word(ids, i).' yaw'\n"
          "set output 'plots/trajectory.png'\n"
          "set title 'Trajectory of the bus frame origin (LVLH)'\n"
          "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]'\nset ticslevel 0\n"
          "P = 'plots/trajectory.dat'\n"
          "splot for [i=1:n] P index i-1 using 2:3:4 with lines title 'agent '.word(ids, i)\n"
          "set output\n");
  if (any_ehs)
    fprintf(f,
            "set output 'plots/ehs.png'\n"
            "set multiplot layout 2,1 title 'EHS joint efforts (applied; ports overlaid)'\n"
            "unset title\nset xlabel 't [s]'\n"
            "D = 'plots/ehs.dat'\n"
            "set ylabel 'J1 bar force [N]'\n"
            "plot for [i=1:n] D index i-1 using 1:2 with lines title 'agent '.word(ids, i).' J1'\n"
            "set ylabel 'torque [mN m]'\n"
            "plot for [i=1:n] D index i-1 using 1:(1e3*$3) with lines title 'agent '.word(ids, i).' J2', \\\n"
            "     for [i=1:n] D index i-1 using 1:(1e3*$4) with lines title 'agent '.word(ids, i).' J3'\n"
            "unset multiplot\n"
            "set output\n");
  if (s->formation.kind != SCN_FORMATION_NONE) {
    /* top view of the formation plane: the paths from the dispersal, the
     * buses at the end and their booms (bus centre to tip) */
    static const int path[3][2] = {{2, 3}, {3, 4}, {2, 4}}; /* trajectory.dat x,y | y,z | x,z */
    static const int bus[3][2] = {{1, 2}, {2, 3}, {1, 3}};  /* final.dat bus, then tip +3 */
    static const char *const names[3][2] = {{"x", "y"}, {"y", "z"}, {"x", "z"}};
    const int pl = s->formation.plane;
    const int bx = bus[pl][0], by = bus[pl][1];
    fprintf(f,
            "set output 'plots/formation.png'\n"
            "set size ratio -1\nset title 'Formation, top view (LVLH %s-%s): paths, final buses and booms'\n"
            "set xlabel '%s [m]'\nset ylabel '%s [m]'\n"
            "F = 'plots/final.dat'\n"
            "plot for [i=1:n] P index i-1 using %d:%d with points pt 7 ps 0.25 title 'agent '.word(ids, i), \\\n"
            "     F index 0 using %d:%d with points pt 5 ps 2 lc rgb 'black' title 'buses at the end', \\\n"
            "     F index 1 using %d:%d:($%d-$%d):($%d-$%d) with vectors nohead lw 2 lc rgb 'red' title 'booms at the end', \\\n"
            "     F index 1 using %d:%d with points pt 7 ps 1 lc rgb 'red' title 'end effectors at the end'\n"
            "set size noratio\nset output\n",
            names[pl][0], names[pl][1], names[pl][0], names[pl][1], path[pl][0], path[pl][1], bx, by,
            bx, by, bx + 3, bx, by + 3, by, bx + 3, by + 3);
  }
  if (nav) plot_nav_script(f, s, r);
  if (fclose(f)) return -1;
  return run_gnuplot(dir, log);
}
