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

static int agent_was_lost(const recorder *r, int32_t id) {
  for (size_t i = 0; i < r->n_ev; i++)
    if (r->ev[i].agent == id && strcmp(r->ev[i].kind, "agent_lost") == 0) return 1;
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

/* DESIGN section 5's formation block: kind, complete, when, edges, the
 * worst edge length error, the largest latch load in the closed structure;
 * and the plan: the agents' slots and the planned delta-v. */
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
  fprintf(f, "]}");
}

int report_summary(const char *dir, const scn_scenario *s, const recorder *r, const report_run *run) {
  char path[4096];
  snprintf(path, sizeof path, "%s/summary.json", dir);
  FILE *f = fopen(path, "w");
  if (!f) return -errno;
  const swarm_Truth *last = r->n_truth ? &r->truth[r->n_truth - 1] : NULL;
  const double sim_s = last ? (double)last->t_ns * 1e-9 : 0.0;
  const long long ticks = last ? (long long)last->tick : 0;
  const double loop_s = last ? last->loop_wall_s : 0.0;
  fprintf(f, "{\n  \"schema\": 1,\n  \"scenario\": ");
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
    fprintf(f, ", \"lost\": %s, \"collisions\": %d, \"ehs\": [",
            agent_was_lost(r, a->id) ? "true" : "false", t ? (int)t->collisions : 0);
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
    fprintf(f, "%s]}", t && a->ehs_ports ? "\n    " : "");
  }
  fprintf(f, "\n  ],\n  \"latches\": [");
  write_latches(f, r);
  fprintf(f, "],\n");
  write_formation(f, s, run);
  fprintf(f, ",\n  \"faults\": []\n}\n");
  return fclose(f) ? -errno : 0;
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

int report_plots(const char *dir, const scn_scenario *s, FILE *log) {
  char gp[4096];
  snprintf(gp, sizeof gp, "%s/plots/plots.gp", dir);
  FILE *f = fopen(gp, "w");
  if (!f) return -1;
  char ids[2048] = "";
  size_t len = 0;
  for (size_t i = 0; i < s->n_agents && len + 16 < sizeof ids; i++)
    len += (size_t)snprintf(ids + len, sizeof ids - len, "%s%d", i ? " " : "", s->agents[i].id);
  /* Columns: see the headers of telemetry/actuators.csv and truth.csv. */
  fprintf(f,
          "# swarmdock plots of run %s; run from the run directory: gnuplot plots/plots.gp\n"
          "set datafile separator ','\n"
          "set terminal pngcairo size 1200,800 noenhanced font 'sans,11'\n"
          "A = 'telemetry/actuators.csv'\n"
          "T = 'telemetry/truth.csv'\n"
          "ids = '%s'\n"
          "set grid\nset key outside right top\nset xlabel 't [s]'\n"
          "sel(id, v) = (column(3) == id ? v : 1/0)\n"
          "set output 'plots/forces.png'\n"
          "set title 'Thrust force per LVLH axis (applied)'\nset ylabel 'F [mN]'\n"
          "plot for [id in ids] A skip 1 using 1:(sel(id+0, 1e3*$10)) with lines title 'agent '.id.' X', \\\n"
          "     for [id in ids] A skip 1 using 1:(sel(id+0, 1e3*$11)) with lines title 'agent '.id.' Y', \\\n"
          "     for [id in ids] A skip 1 using 1:(sel(id+0, 1e3*$12)) with lines title 'agent '.id.' Z'\n"
          "set output 'plots/torques.png'\n"
          "set title 'Reaction-wheel torque on the bus per body axis (applied)'\nset ylabel 'tau [uN m]'\n"
          "plot for [id in ids] A skip 1 using 1:(sel(id+0, 1e6*$7)) with lines title 'agent '.id.' X', \\\n"
          "     for [id in ids] A skip 1 using 1:(sel(id+0, 1e6*$8)) with lines title 'agent '.id.' Y', \\\n"
          "     for [id in ids] A skip 1 using 1:(sel(id+0, 1e6*$9)) with lines title 'agent '.id.' Z'\n"
          "set output 'plots/attitude.png'\n"
          "set title 'Attitude (roll, pitch, yaw; intrinsic z-y-x)'\nset ylabel 'angle [deg]'\n"
          "plot for [id in ids] T skip 1 using 1:(sel(id+0, $17*180/pi)) with lines title 'agent '.id.' roll', \\\n"
          "     for [id in ids] T skip 1 using 1:(sel(id+0, $18*180/pi)) with lines title 'agent '.id.' pitch', \\\n"
          "     for [id in ids] T skip 1 using 1:(sel(id+0, $19*180/pi)) with lines title 'agent '.id.' yaw'\n"
          "set output 'plots/trajectory.png'\n"
          "set title 'Trajectory of the bus frame origin (LVLH)'\n"
          "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]'\nset ticslevel 0\n"
          "splot for [id in ids] T skip 1 using 4:5:(sel(id+0, $6)) with lines title 'agent '.id\n"
          "set output\n",
          s->name, ids);
  int any_ehs = 0;
  for (size_t i = 0; i < s->n_agents; i++) any_ehs |= s->agents[i].ehs_ports > 0;
  if (any_ehs)
    fprintf(f,
            "H = 'telemetry/ehs.csv'\n"
            "set output 'plots/ehs.png'\n"
            "set multiplot layout 2,1 title 'EHS joint efforts (applied; ports overlaid)'\n"
            "set xlabel 't [s]'\n"
            "set ylabel 'J1 bar force [N]'\n"
            "plot for [id in ids] H skip 1 using 1:(sel(id+0, $10)) with lines title 'agent '.id.' J1'\n"
            "set ylabel 'torque [mN m]'\n"
            "plot for [id in ids] H skip 1 using 1:(sel(id+0, 1e3*$12)) with lines title 'agent '.id.' J2', \\\n"
            "     for [id in ids] H skip 1 using 1:(sel(id+0, 1e3*$13)) with lines title 'agent '.id.' J3'\n"
            "unset multiplot\n"
            "set output\n");
  if (s->formation.kind != SCN_FORMATION_NONE) {
    /* top view of the formation plane: the paths from the dispersal, the
     * buses at the end and their booms (bus centre to tip) */
    static const int axes[3][2] = {{4, 5}, {5, 6}, {4, 6}}; /* truth.csv x,y | y,z | x,z */
    static const int tips[3][2] = {{16, 17}, {17, 18}, {16, 18}}; /* ehs.csv tip x,y,z */
    static const char *const names[3][2] = {{"x", "y"}, {"y", "z"}, {"x", "z"}};
    const int pl = s->formation.plane;
    fprintf(f,
            "H = 'telemetry/ehs.csv'\n"
            "stats T skip 1 using 1 nooutput\n"
            "tend = STATS_max\n"
            "fin(v) = (abs(column(1) - tend) < 1e-6 ? v : 1/0)\n"
            "set output 'plots/formation.png'\n"
            "set size ratio -1\nset title 'Formation, top view (LVLH %s-%s): paths, final buses and booms'\n"
            "set xlabel '%s [m]'\nset ylabel '%s [m]'\n"
            "plot for [id in ids] T skip 1 using %d:(sel(id+0, $%d)) with points pt 7 ps 0.25 title 'agent '.id, \\\n"
            "     T skip 1 using (fin($%d)):%d with points pt 5 ps 2 lc rgb 'black' title 'buses at the end', \\\n"
            "     H skip 1 using (fin($%d)):%d with points pt 7 ps 1 lc rgb 'red' title 'end effectors at the end'\n"
            "set size noratio\nset output\n",
            names[pl][0], names[pl][1], names[pl][0], names[pl][1], axes[pl][0], axes[pl][1],
            axes[pl][0], axes[pl][1], tips[pl][0], tips[pl][1]);
  }
  if (fclose(f)) return -1;
  return run_gnuplot(dir, log);
}
