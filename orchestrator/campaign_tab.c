/* campaign_tab.c — a campaign's results: each run's figures from its run
 * directory, the statistics per case, campaign.csv, campaign.json,
 * campaign.md and the plots (campaign.h). */
#include "campaign.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "jsonr.h"

/* A whole file into a malloc'd, terminated buffer (64 MiB at most). */
static char *slurp(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 1 << 16, n = 0;
  char *b = malloc(cap);
  while (b) {
    if (n + 1 >= cap) {
      char *nb = cap < ((size_t)64 << 20) ? realloc(b, cap * 2) : NULL;
      if (!nb) {
        free(b);
        b = NULL;
        break;
      }
      b = nb;
      cap *= 2;
    }
    const size_t got = fread(b + n, 1, cap - 1 - n, f);
    n += got;
    if (got == 0) break;
  }
  if (b && ferror(f)) {
    free(b);
    b = NULL;
  }
  fclose(f);
  if (b) {
    b[n] = '\0';
    *len = n;
  }
  return b;
}

/* Collision events in dir/telemetry/events.csv (kind is its third field). */
static int count_collisions(const char *dir) {
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/telemetry/events.csv", dir);
  size_t len;
  char *t = slurp(path, &len);
  if (!t) return 0;
  int n = 0;
  for (char *line = t; line && *line;) {
    char *nl = strchr(line, '\n');
    if (nl) *nl = '\0';
    const char *k = strchr(line, ',');
    if (k) k = strchr(k + 1, ',');
    if (k && !strncmp(k + 1, "collision,", 10)) n++;
    line = nl ? nl + 1 : NULL;
  }
  free(t);
  return n;
}

int camp_read_run(const char *dir, camp_result *r) {
  if (!dir || !r) return CAMP_EINVAL;
  r->have_summary = 0;
  r->completed = 0;
  r->reason[0] = r->digest[0] = '\0';
  r->completion_time_s = r->propellant_kg = r->delta_v_mps = r->max_latch_load_N = NAN;
  r->collisions = r->agents_lost = 0;
  r->telemetry_gaps = -1;
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/summary.json", dir);
  size_t len;
  char *t = slurp(path, &len);
  if (!t) return CAMP_EIO;
  jsonr j;
  if (jsonr_parse(&j, t, len) != JSONR_OK || jsonr_root(&j)->type != JSONR_OBJECT) {
    free(t);
    return CAMP_EIO;
  }
  const jsonr_node *root = jsonr_root(&j);
  r->have_summary = 1;
  r->completed = jsonr_bool(jsonr_get(&j, root, "completed"), 0);
  jsonr_str(&j, jsonr_get(&j, root, "reason"), r->reason, sizeof r->reason);
  jsonr_str(&j, jsonr_get(&j, root, "state_digest"), r->digest, sizeof r->digest);
  const jsonr_node *gaps = jsonr_get(&j, root, "telemetry_gaps");
  if (gaps && gaps->type == JSONR_NUMBER) r->telemetry_gaps = (long)gaps->num;
  if (r->completed) {
    const jsonr_node *fm = jsonr_get(&j, root, "formation");
    char kind[32];
    jsonr_str(&j, jsonr_get(&j, fm, "kind"), kind, sizeof kind);
    const double at = jsonr_num(jsonr_get(&j, fm, "complete_at_s"), NAN);
    r->completion_time_s = strcmp(kind, "none") && kind[0] && isfinite(at)
                               ? at
                               : jsonr_num(jsonr_get(&j, root, "sim_time_s"), NAN);
  }
  double prop = 0.0, dv = 0.0;
  int have = 0;
  for (const jsonr_node *a = jsonr_first(&j, jsonr_get(&j, root, "agents")); a; a = jsonr_next(&j, a)) {
    const double p = jsonr_num(jsonr_get(&j, a, "propellant_kg"), NAN);
    const double v = jsonr_num(jsonr_get(&j, a, "delta_v_mps"), NAN);
    if (isfinite(p)) prop += p, have = 1;
    if (isfinite(v)) dv += v;
    r->agents_lost += jsonr_bool(jsonr_get(&j, a, "lost"), 0);
  }
  if (have) {
    r->propellant_kg = prop;
    r->delta_v_mps = dv;
  }
  for (const jsonr_node *l = jsonr_first(&j, jsonr_get(&j, root, "latches")); l; l = jsonr_next(&j, l)) {
    const double p = jsonr_num(jsonr_get(&j, l, "peak_load_N"), NAN);
    if (isfinite(p) && !(p <= r->max_latch_load_N)) r->max_latch_load_N = p;
  }
  jsonr_free(&j);
  free(t);
  r->collisions = count_collisions(dir);
  return CAMP_OK;
}

int camp_run_failed(const camp_result *r) {
  return r->exit_code != 0 && r->exit_code != 1 ? 1 : !r->have_summary;
}

/* ---- statistics ---------------------------------------------------------- */

double camp_quantile(const double *x, size_t n, double q) {
  if (!x || n == 0) return NAN;
  if (q <= 0.0) return x[0];
  if (q >= 1.0) return x[n - 1];
  const double h = (double)(n - 1) * q;
  const size_t i = (size_t)floor(h);
  if (i + 1 >= n) return x[n - 1];
  return x[i] + (h - (double)i) * (x[i + 1] - x[i]);
}

void camp_wilson(size_t k, size_t n, double z, double *lo, double *hi) {
  if (n == 0) {
    *lo = 0.0;
    *hi = 1.0;
    return;
  }
  const double nn = (double)n, p = (double)k / nn, z2 = z * z;
  const double d = 1.0 + z2 / nn;
  const double c = (p + z2 / (2.0 * nn)) / d;
  const double h = z * sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / d;
  *lo = fmax(0.0, c - h);
  *hi = fmin(1.0, c + h);
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The sorted completion times (over completed runs) and propellants (over
 * runs that ran) of results[0..n); malloc'd, caller frees. */
static int samples(const camp_result *res, size_t n, double **t, size_t *nt, double **p, size_t *np) {
  *t = malloc((n ? n : 1) * sizeof **t);
  *p = malloc((n ? n : 1) * sizeof **p);
  if (!*t || !*p) {
    free(*t);
    free(*p);
    return CAMP_ENOMEM;
  }
  *nt = *np = 0;
  for (size_t i = 0; i < n; i++) {
    const camp_result *r = &res[i];
    if (r->state != CAMP_RUN_DONE || camp_run_failed(r)) continue;
    if (r->completed && isfinite(r->completion_time_s)) (*t)[(*nt)++] = r->completion_time_s;
    if (isfinite(r->propellant_kg)) (*p)[(*np)++] = r->propellant_kg;
  }
  qsort(*t, *nt, sizeof **t, cmp_double);
  qsort(*p, *np, sizeof **p, cmp_double);
  return CAMP_OK;
}

int camp_stats_of(const camp_result *res, size_t n, camp_stats *o) {
  if (!o || (n && !res)) return CAMP_EINVAL;
  memset(o, 0, sizeof *o);
  for (size_t i = 0; i < n; i++) {
    if (res[i].state != CAMP_RUN_DONE) continue;
    if (camp_run_failed(&res[i])) {
      o->not_run++;
      continue;
    }
    o->runs++;
    o->successes += res[i].completed != 0;
  }
  o->rate = o->runs ? (double)o->successes / (double)o->runs : NAN;
  camp_wilson(o->successes, o->runs, CAMP_Z95, &o->lo95, &o->hi95);
  double *t, *p;
  if (samples(res, n, &t, &o->n_time, &p, &o->n_prop)) return CAMP_ENOMEM;
  o->time_median_s = camp_quantile(t, o->n_time, 0.5);
  o->time_p95_s = camp_quantile(t, o->n_time, 0.95);
  o->prop_median_kg = camp_quantile(p, o->n_prop, 0.5);
  o->prop_p95_kg = camp_quantile(p, o->n_prop, 0.95);
  free(t);
  free(p);
  return CAMP_OK;
}

/* ---- tables -------------------------------------------------------------- */

static void num(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
}

static void jnum(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.17g", v);
  else fputs("null", f);
}

static void jstr(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; s++) {
    const unsigned char ch = (unsigned char)*s;
    if (ch == '"' || ch == '\\') fprintf(f, "\\%c", ch);
    else if (ch < 0x20) fprintf(f, "\\u%04x", ch);
    else fputc(ch, f);
  }
  fputc('"', f);
}

/* A CSV field: quoted when it holds a comma, a quote or a line break. */
static void csv_str(FILE *f, const char *s) {
  if (!strpbrk(s, ",\"\n\r")) {
    fputs(s, f);
    return;
  }
  fputc('"', f);
  for (; *s; s++) {
    if (*s == '"') fputc('"', f);
    fputc(*s, f);
  }
  fputc('"', f);
}

/* A Markdown table cell: '|' escaped, line breaks as spaces. */
static void md_str(FILE *f, const char *s) {
  for (; *s; s++) {
    if (*s == '|') fputs("\\|", f);
    else fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
  }
}

static FILE *open_in(const char *dir, const char *name) {
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return fopen(path, "w");
}

static int close_ok(FILE *f, int ok) {
  if (fclose(f) != 0) ok = 0;
  return ok ? 0 : (errno ? -errno : -EIO);
}

static int write_csv(const char *dir, const campaign *c, const camp_result *res) {
  FILE *f = open_in(dir, "campaign.csv");
  if (!f) return -errno;
  fputs("case,seed,exit_code,completed,reason,completion_time_s,propellant_kg,delta_v_mps,max_latch_load_N,"
        "collisions,agents_lost,telemetry_gaps,state_digest,wall_time_s,run_dir\n",
        f);
  for (size_t i = 0; i < c->n_cases; i++)
    for (size_t k = 0; k < c->n_seeds; k++) {
      const camp_result *r = &res[i * c->n_seeds + k];
      if (r->state != CAMP_RUN_DONE) continue;
      csv_str(f, c->cases[i].name);
      fprintf(f, ",%llu,%d,%s,", (unsigned long long)c->seeds[k], r->exit_code,
              r->have_summary ? (r->completed ? "true" : "false") : "");
      csv_str(f, r->have_summary ? r->reason : "no summary.json");
      fputc(',', f);
      num(f, r->completion_time_s);
      fputc(',', f);
      num(f, r->propellant_kg);
      fputc(',', f);
      num(f, r->delta_v_mps);
      fputc(',', f);
      num(f, r->max_latch_load_N);
      if (r->have_summary) fprintf(f, ",%d,%d,", r->collisions, r->agents_lost);
      else fputs(",,,", f);
      if (r->telemetry_gaps >= 0) fprintf(f, "%ld", r->telemetry_gaps);
      fprintf(f, ",%s,", r->digest);
      num(f, r->wall_time_s);
      fprintf(f, ",%s/seed-%llu\n", c->cases[i].name, (unsigned long long)c->seeds[k]);
    }
  return close_ok(f, !ferror(f));
}

static size_t runs_done(const campaign *c, const camp_result *res) {
  size_t n = 0;
  for (size_t i = 0; i < c->n_cases * c->n_seeds; i++) n += res[i].state == CAMP_RUN_DONE;
  return n;
}

static int write_json(const char *dir, const campaign *c, const camp_result *res, const camp_stats *st,
                      int interrupted) {
  FILE *f = open_in(dir, "campaign.json");
  if (!f) return -errno;
  fputs("{\n  \"schema\": 1,\n  \"campaign\": ", f);
  jstr(f, c->name);
  fputs(",\n  \"scenario\": ", f);
  jstr(f, c->scenario);
  fputs(",\n  \"seeds\": [", f);
  for (size_t k = 0; k < c->n_seeds; k++) fprintf(f, "%s%llu", k ? ", " : "", (unsigned long long)c->seeds[k]);
  fprintf(f, "],\n  \"runs_total\": %zu,\n  \"runs_done\": %zu,\n  \"interrupted\": %s,\n  \"cases\": [",
          c->n_cases * c->n_seeds, runs_done(c, res), interrupted ? "true" : "false");
  for (size_t i = 0; i < c->n_cases; i++) {
    const camp_stats *s = &st[i];
    fprintf(f, "%s\n    {\"name\": ", i ? "," : "");
    jstr(f, c->cases[i].name);
    fprintf(f, ", \"runs\": %zu, \"not_run\": %zu, \"successes\": %zu, \"success_rate\": ", s->runs, s->not_run,
            s->successes);
    jnum(f, s->rate);
    fputs(", \"success_rate_ci95\": [", f);
    jnum(f, s->lo95);
    fputs(", ", f);
    jnum(f, s->hi95);
    fprintf(f, "],\n     \"completion_time_s\": {\"n\": %zu, \"median\": ", s->n_time);
    jnum(f, s->time_median_s);
    fputs(", \"p95\": ", f);
    jnum(f, s->time_p95_s);
    fprintf(f, "}, \"propellant_kg\": {\"n\": %zu, \"median\": ", s->n_prop);
    jnum(f, s->prop_median_kg);
    fputs(", \"p95\": ", f);
    jnum(f, s->prop_p95_kg);
    fputs("}}", f);
  }
  fputs("\n  ]\n}\n", f);
  return close_ok(f, !ferror(f));
}

/* "x" with digits significant figures, "–" for none. */
static void md_num(FILE *f, double v, int digits) {
  if (isfinite(v)) fprintf(f, "%.*g", digits, v);
  else fputs("–", f);
}

static int write_md(const char *dir, const campaign *c, const camp_result *res, const camp_stats *st,
                    int interrupted) {
  FILE *f = open_in(dir, "campaign.md");
  if (!f) return -errno;
  fprintf(f, "# Campaign %s\n\nScenario `%s`, %zu seeds, %zu cases: %zu of %zu runs done%s.\n\n", c->name,
          c->scenario, c->n_seeds, c->n_cases, runs_done(c, res), c->n_cases * c->n_seeds,
          interrupted ? " (interrupted)" : "");
  fputs("| case | runs | not run | successes | success rate [95 % CI] | completion time median / p95 [s] "
        "| propellant median / p95 [kg] |\n|---|---:|---:|---:|---|---|---|\n",
        f);
  for (size_t i = 0; i < c->n_cases; i++) {
    const camp_stats *s = &st[i];
    fputs("| ", f);
    md_str(f, c->cases[i].name);
    fprintf(f, " | %zu | %zu | %zu | ", s->runs, s->not_run, s->successes);
    if (s->runs) fprintf(f, "%.2f [%.2f, %.2f]", s->rate, s->lo95, s->hi95);
    else fputs("–", f);
    fputs(" | ", f);
    md_num(f, s->time_median_s, 5);
    fputs(" / ", f);
    md_num(f, s->time_p95_s, 5);
    fputs(" | ", f);
    md_num(f, s->prop_median_kg, 4);
    fputs(" / ", f);
    md_num(f, s->prop_p95_kg, 4);
    fputs(" |\n", f);
  }
  fputs("\nCompletion time over the completed runs, propellant over the runs that ran; "
        "percentiles interpolated between ranks; the interval is Wilson's. "
        "Per run: `campaign.csv`.\n",
        f);
  return close_ok(f, !ferror(f));
}

int camp_write_tables(const char *dir, const campaign *c, const camp_result *res, int interrupted) {
  if (!dir || !c || !res) return -EINVAL;
  camp_stats *st = calloc(c->n_cases ? c->n_cases : 1, sizeof *st);
  if (!st) return -ENOMEM;
  int r = 0;
  for (size_t i = 0; i < c->n_cases && r == 0; i++)
    if (camp_stats_of(&res[i * c->n_seeds], c->n_seeds, &st[i]) != CAMP_OK) r = -ENOMEM;
  if (r == 0) r = write_csv(dir, c, res);
  if (r == 0) r = write_json(dir, c, res, st, interrupted);
  if (r == 0) r = write_md(dir, c, res, st, interrupted);
  free(st);
  return r;
}

/* ---- plots --------------------------------------------------------------- */

/* plots/<case>.<series>.dat: sorted values with their empirical CDF
 * (rank / of). */
static int write_dat(const char *dir, const char *name, const char *series, const char *head, const double *x,
                     size_t n, size_t of) {
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/plots/%s.%s.dat", dir, name, series);
  FILE *f = fopen(path, "w");
  if (!f) return -1;
  fprintf(f, "# %s fraction_of_%zu_runs\n", head, of);
  for (size_t i = 0; i < n; i++) fprintf(f, "%.17g %.17g\n", x[i], (double)(i + 1) / (double)of);
  return close_ok(f, !ferror(f)) ? -1 : 0;
}

/* One panel: the ECDF of plots/<name>.<series>.dat, or a note when it is empty. */
static void gp_panel(FILE *g, const char *name, const char *series, size_t n, const char *xlabel, const char *title,
                     const char *none) {
  fprintf(g, "set title '%s'\nset xlabel '%s'\n", title, xlabel);
  if (n == 0) {
    fprintf(g, "set xrange [0:1]\nset label 1 '%s' at graph 0.5, 0.5 center\nplot 2 notitle\n"
               "unset label 1\nset xrange [*:*]\n",
            none);
    return;
  }
  fprintf(g, "plot 'plots/%s.%s.dat' using 1:2 with steps lw 2 notitle, '' using 1:2 with points pt 7 ps 0.6 notitle\n",
          name, series);
}

static int run_gnuplot(const char *dir, FILE *log) {
  if (log) fflush(log);
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (log) {
      dup2(fileno(log), 1);
      dup2(fileno(log), 2);
    }
    if (chdir(dir) != 0) _exit(126);
    execlp("gnuplot", "gnuplot", "plots/campaign.gp", (char *)NULL);
    _exit(127);
  }
  int st;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? 0 : -1;
}

int camp_write_plots(const char *dir, const campaign *c, const camp_result *res, FILE *log) {
  if (!dir || !c || !res) return -1;
  char path[PATH_MAX];
  snprintf(path, sizeof path, "%s/plots/campaign.gp", dir);
  FILE *g = fopen(path, "w");
  if (!g) return -1;
  fprintf(g, "# swarmdock campaign %s: per case, the completion times and propellants as empirical\n"
             "# distributions; run from the campaign directory: gnuplot plots/campaign.gp\n"
             "set terminal pngcairo size 1200,450 font ',10' noenhanced\nset grid\nset key off\nset yrange [0:1.05]\n"
             "set ylabel 'fraction of runs'\n",
          c->name);
  int ok = 1;
  for (size_t i = 0; i < c->n_cases && ok; i++) {
    const camp_result *r = &res[i * c->n_seeds];
    double *t, *p;
    size_t nt, np;
    if (samples(r, c->n_seeds, &t, &nt, &p, &np)) {
      ok = 0;
      break;
    }
    camp_stats st;
    camp_stats_of(r, c->n_seeds, &st);
    const char *name = c->cases[i].name;
    ok = write_dat(dir, name, "time", "completion_time_s", t, nt, st.runs ? st.runs : 1) == 0 &&
         write_dat(dir, name, "propellant", "propellant_kg", p, np, np ? np : 1) == 0;
    free(t);
    free(p);
    char title[CAMP_NAME_LEN + 96];
    fprintf(g, "set output 'plots/%s.png'\nset multiplot layout 1, 2 title '%s: %zu of %zu runs completed'\n", name,
            name, st.successes, st.runs);
    snprintf(title, sizeof title, "completion time (completed runs, of all %zu)", st.runs);
    gp_panel(g, name, "time", nt, "completion time [s]", title, "no run completed");
    gp_panel(g, name, "propellant", np, "propellant [kg]", "propellant (every run that ran)", "no run");
    fputs("unset multiplot\nset output\n", g);
  }
  if (fclose(g) != 0) ok = 0;
  if (!ok) return -1;
  return run_gnuplot(dir, log);
}
