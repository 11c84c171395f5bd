/* diff.c — where two runs part (diff.h). */
#include "diff.h"

#include "sd_build.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

const char *diff_strerror(int err) {
  switch (err) {
#define DIFF_STR_(name, val, str) \
  case name:                      \
    return str;
    DIFF_ERRNO_MAP(DIFF_STR_)
#undef DIFF_STR_
  }
  return err == 0 ? "ok" : "unknown diff error";
}

static int fail(char err[DIFF_ERR_LEN], const char *path, long line, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(char err[DIFF_ERR_LEN], const char *path, long line, const char *fmt, ...) {
  int n = snprintf(err, DIFF_ERR_LEN, "%s:%ld: ", path, line);
  if (n < 0) n = 0;
  if (n < DIFF_ERR_LEN) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err + n, (size_t)(DIFF_ERR_LEN - n), fmt, ap);
    va_end(ap);
  }
  for (char *c = err; *c; c++) /* one line, whatever a field held */
    if (*c == '\n' || *c == '\r') *c = ' ';
  return DIFF_EINPUT;
}

/* ---- truth.csv, one tick at a time ------------------------------------- */

/* A row: its key fields and every column as a number (NaN where the
 * column is not numeric: none in truth.csv but state_digest). */
typedef struct row {
  int64_t tick;
  int32_t agent;
  uint64_t digest;
  double t_s;
  long line;
  double *v;                 /* [ncols] */
} row;

typedef struct csv_in {
  const char *path;
  FILE *f;
  long line;
  char *buf;
  size_t cap;
  size_t ncols;
  char **names;              /* [ncols] */
  long c_t, c_tick, c_agent, c_digest; /* column indices, -1 absent (t_s optional) */
  row pending;               /* the next row, read ahead */
  int has_pending, eof;
  int64_t last_tick;         /* of the newest row, -1 none */
  /* the current tick's rows */
  row *rows;
  size_t n, rows_cap;
} csv_in;

static void csv_close(csv_in *c) {
  if (c->f) fclose(c->f);
  free(c->buf);
  for (size_t i = 0; i < c->ncols; i++) free(c->names[i]);
  free(c->names);
  free(c->pending.v);
  for (size_t i = 0; i < c->rows_cap; i++) free(c->rows[i].v);
  free(c->rows);
  memset(c, 0, sizeof *c);
}

/* The next line without its end of line; 0 at the end of the file. */
static int next_line(csv_in *c, char err[DIFF_ERR_LEN], int *r) {
  errno = 0;
  const ssize_t n = getline(&c->buf, &c->cap, c->f);
  if (n < 0) {
    *r = ferror(c->f) ? fail(err, c->path, c->line + 1, "cannot read (%s)", strerror(errno)) : 0;
    return 0;
  }
  c->line++;
  size_t k = (size_t)n;
  while (k > 0 && (c->buf[k - 1] == '\n' || c->buf[k - 1] == '\r')) c->buf[--k] = '\0';
  if (strlen(c->buf) != k) {
    *r = fail(err, c->path, c->line, "expected text, got a NUL byte");
    return 0;
  }
  return 1;
}

/* Split buf at commas in place: up to max fields, their count (max + 1
 * when there are more). */
static size_t split(char *buf, char **f, size_t max) {
  size_t n = 0;
  char *p = buf;
  for (;;) {
    if (n < max) f[n] = p;
    n++;
    char *comma = strchr(p, ',');
    if (!comma || n > max) break;
    *comma = '\0';
    p = comma + 1;
  }
  return n;
}

static int csv_open(csv_in *c, const char *path, char err[DIFF_ERR_LEN]) {
  memset(c, 0, sizeof *c);
  c->path = path;
  c->c_t = c->c_tick = c->c_agent = c->c_digest = -1;
  c->last_tick = -1;
  if (!(c->f = fopen(path, "r"))) return fail(err, path, 0, "expected a readable file (%s)", strerror(errno));
  int r = 0;
  if (!next_line(c, err, &r)) return r ? r : fail(err, path, 1, "expected a header row, got an empty file");
  size_t n = 1;
  for (const char *p = c->buf; *p; p++) n += *p == ',';
  c->names = calloc(n, sizeof *c->names);
  char **f = calloc(n, sizeof *f);
  if (!c->names || !f) {
    free(f);
    return DIFF_ENOMEM;
  }
  c->ncols = split(c->buf, f, n);
  for (size_t i = 0; i < c->ncols; i++) {
    if (!(c->names[i] = strdup(f[i]))) {
      free(f);
      return DIFF_ENOMEM;
    }
    for (size_t j = 0; j < i; j++)
      if (!strcmp(c->names[j], f[i])) {
        free(f);
        return fail(err, path, 1, "expected each column once in the header, got '%s' twice", c->names[i]);
      }
    if (!strcmp(f[i], "t_s")) c->c_t = (long)i;
    if (!strcmp(f[i], "tick")) c->c_tick = (long)i;
    if (!strcmp(f[i], "agent")) c->c_agent = (long)i;
    if (!strcmp(f[i], "state_digest")) c->c_digest = (long)i;
  }
  free(f);
  const char *need = c->c_tick < 0 ? "tick" : c->c_agent < 0 ? "agent" : c->c_digest < 0 ? "state_digest" : NULL;
  if (need) return fail(err, path, 1, "expected a column '%s' in the header", need);
  if (!(c->pending.v = calloc(c->ncols, sizeof *c->pending.v))) return DIFF_ENOMEM;
  return 0;
}

static int parse_i64(const char *s, int64_t lo, int64_t hi, int64_t *out) {
  if (!*s || isspace((unsigned char)*s)) return -1;
  char *end;
  errno = 0;
  const long long v = strtoll(s, &end, 10);
  if (*end || errno || v < lo || v > hi) return -1;
  *out = v;
  return 0;
}

static int parse_digest(const char *s, uint64_t *out) {
  if (strlen(s) != 16) return -1;
  uint64_t v = 0;
  for (int i = 0; i < 16; i++) {
    const int ch = (unsigned char)s[i];
    if (!isxdigit(ch)) return -1;
    v = v << 4 | (uint64_t)(isdigit(ch) ? ch - '0' : tolower(ch) - 'a' + 10);
  }
  *out = v;
  return 0;
}

/* A number as %.17g writes it (and nan, inf): all of the field. */
static int parse_num(const char *s, double *out) {
  if (!*s || isspace((unsigned char)*s)) return -1;
  char *end;
  *out = strtod(s, &end);
  return *end ? -1 : 0;
}

/* Read the next row into c->pending: 1 read, 0 end of file, < 0 error. */
static int read_row(csv_in *c, char err[DIFF_ERR_LEN]) {
  int r = 0;
  if (!next_line(c, err, &r)) {
    c->eof = 1;
    return r;
  }
  char *f[256];
  char **fv = c->ncols <= 256 ? f : malloc(c->ncols * sizeof *fv);
  if (!fv) return DIFF_ENOMEM;
  const size_t n = split(c->buf, fv, c->ncols);
  row *w = &c->pending;
  w->line = c->line;
  r = 1;
  if (n != c->ncols) {
    r = fail(err, c->path, c->line, "expected %zu fields (as the header), got %s%zu", c->ncols,
             n > c->ncols ? "more: " : "", n > c->ncols ? c->ncols + 1 : n);
    goto out;
  }
  int64_t v;
  if (parse_i64(fv[c->c_tick], 0, INT64_MAX, &v)) {
    r = fail(err, c->path, c->line, "tick: expected a non-negative integer, got '%s'", fv[c->c_tick]);
    goto out;
  }
  w->tick = v;
  if (parse_i64(fv[c->c_agent], INT32_MIN, INT32_MAX, &v)) {
    r = fail(err, c->path, c->line, "agent: expected an integer id, got '%s'", fv[c->c_agent]);
    goto out;
  }
  w->agent = (int32_t)v;
  if (parse_digest(fv[c->c_digest], &w->digest)) {
    r = fail(err, c->path, c->line, "state_digest: expected 16 hex digits, got '%s'", fv[c->c_digest]);
    goto out;
  }
  for (size_t i = 0; i < c->ncols; i++) {
    if ((long)i == c->c_digest) {
      w->v[i] = NAN;
    } else if (parse_num(fv[i], &w->v[i])) {
      r = fail(err, c->path, c->line, "%s: expected a number, got '%s'", c->names[i], fv[i]);
      goto out;
    }
  }
  w->t_s = c->c_t >= 0 ? w->v[c->c_t] : NAN;
  if (w->tick < c->last_tick) {
    r = fail(err, c->path, c->line, "tick: expected rows in tick order (after tick %" PRId64 "), got %" PRId64,
             c->last_tick, w->tick);
    goto out;
  }
  c->last_tick = w->tick;
out:
  if (fv != f) free(fv);
  return r;
}

/* The rows of the next tick into c->rows: its count, 0 at the end. */
static long next_tick(csv_in *c, char err[DIFF_ERR_LEN]) {
  c->n = 0;
  if (!c->has_pending && !c->eof) {
    const int r = read_row(c, err);
    if (r < 0) return r;
    c->has_pending = r == 1;
  }
  if (!c->has_pending) return 0;
  const int64_t tick = c->pending.tick;
  while (c->has_pending && c->pending.tick == tick) {
    if (c->n == c->rows_cap) {
      const size_t cap = c->rows_cap ? 2 * c->rows_cap : 16;
      row *g = realloc(c->rows, cap * sizeof *g);
      if (!g) return DIFF_ENOMEM;
      memset(g + c->rows_cap, 0, (cap - c->rows_cap) * sizeof *g);
      const size_t from = c->rows_cap;
      c->rows = g;
      c->rows_cap = cap; /* csv_close frees what the loop allocated */
      for (size_t i = from; i < cap; i++)
        if (!(c->rows[i].v = calloc(c->ncols, sizeof(double)))) return DIFF_ENOMEM;
    }
    const row *p = &c->pending;
    if (c->n > 0) {
      const row *first = &c->rows[0], *prev = &c->rows[c->n - 1];
      if (p->agent <= prev->agent)
        return fail(err, c->path, p->line,
                    "agent: expected each agent once per tick in increasing order (tick %" PRId64
                    ": agent %d after %d)", tick, p->agent, prev->agent);
      if (p->digest != first->digest)
        return fail(err, c->path, p->line,
                    "state_digest: expected the tick's one digest %016" PRIx64 " (line %ld), got %016" PRIx64,
                    first->digest, first->line, p->digest);
    }
    /* swap the buffers: the pending row becomes the block's */
    row *d = &c->rows[c->n++];
    double *keep = d->v;
    *d = *p;
    c->pending.v = keep;
    const int r = read_row(c, err);
    if (r < 0) return r;
    c->has_pending = r == 1;
  }
  return (long)c->n;
}

/* ---- comparing ticks ----------------------------------------------------- */

/* Equal as written (%.17g reads back exactly): the same value, or both NaN. */
static int same_value(double a, double b) {
  if (isnan(a) || isnan(b)) return isnan(a) && isnan(b);
  return a == b && signbit(a) == signbit(b);
}

typedef struct colmap {
  size_t n;
  size_t *ia, *ib;           /* [n] indices of the common value columns */
} colmap;

static int is_key_col(const csv_in *c, size_t i) {
  return (long)i == c->c_tick || (long)i == c->c_agent || (long)i == c->c_digest || (long)i == c->c_t;
}

static int colmap_make(colmap *m, const csv_in *a, const csv_in *b) {
  memset(m, 0, sizeof *m);
  m->ia = calloc(a->ncols + 1, sizeof *m->ia);
  m->ib = calloc(a->ncols + 1, sizeof *m->ib);
  if (!m->ia || !m->ib) return DIFF_ENOMEM;
  for (size_t i = 0; i < a->ncols; i++) {
    if (is_key_col(a, i)) continue;
    for (size_t j = 0; j < b->ncols; j++)
      if (!is_key_col(b, j) && !strcmp(a->names[i], b->names[j])) {
        m->ia[m->n] = i;
        m->ib[m->n++] = j;
      }
  }
  return 0;
}

static size_t value_cols(const csv_in *c) {
  size_t n = 0;
  for (size_t i = 0; i < c->ncols; i++) n += !is_key_col(c, i);
  return n;
}

static int rows_equal(const colmap *m, const row *x, const row *y) {
  for (size_t k = 0; k < m->n; k++)
    if (!same_value(x->v[m->ia[k]], y->v[m->ib[k]])) return 0;
  return 1;
}

static int ticks_equal(const colmap *m, const csv_in *a, const csv_in *b) {
  if (a->n != b->n) return 0;
  for (size_t i = 0; i < a->n; i++)
    if (a->rows[i].agent != b->rows[i].agent || !rows_equal(m, &a->rows[i], &b->rows[i])) return 0;
  return 1;
}

static int cmp_q(const void *x, const void *y) {
  const diff_quantity *p = x, *q = y;
  if (p->abs_diff != q->abs_diff) return p->abs_diff < q->abs_diff ? 1 : -1;
  if (p->agent != q->agent) return p->agent < q->agent ? -1 : 1;
  return 0;
}

/* The bodies and quantities of the parting tick (either block may be empty). */
static int compare_tick(diff_truth *r, const colmap *m, const csv_in *a, const csv_in *b) {
  r->bodies = calloc(a->n + b->n + 1, sizeof *r->bodies);
  r->q = calloc((a->n < b->n ? a->n : b->n) * m->n + 1, sizeof *r->q);
  if (!r->bodies || !r->q) return DIFF_ENOMEM;
  size_t i = 0, j = 0;
  while (i < a->n || j < b->n) {
    diff_body *d = &r->bodies[r->n_bodies++];
    const row *x = i < a->n ? &a->rows[i] : NULL, *y = j < b->n ? &b->rows[j] : NULL;
    if (x && (!y || x->agent < y->agent)) {
      *d = (diff_body){.agent = x->agent, .in_a = 1};
      i++;
      continue;
    }
    if (y && (!x || y->agent < x->agent)) {
      *d = (diff_body){.agent = y->agent, .in_b = 1};
      j++;
      continue;
    }
    *d = (diff_body){.agent = x->agent, .in_a = 1, .in_b = 1};
    for (size_t k = 0; k < m->n; k++) {
      const double va = x->v[m->ia[k]], vb = y->v[m->ib[k]];
      if (same_value(va, vb)) continue;
      diff_quantity *q = &r->q[r->n_q++];
      q->agent = x->agent;
      snprintf(q->column, sizeof q->column, "%s", a->names[m->ia[k]]);
      q->a = va;
      q->b = vb;
      if (isnan(va) || isnan(vb)) {
        q->abs_diff = INFINITY;
        q->rel_diff = INFINITY;
      } else {
        q->abs_diff = fabs(vb - va);
        const double s = fmax(fabs(va), fabs(vb));
        q->rel_diff = isinf(s) ? (va == vb ? 0.0 : INFINITY) : q->abs_diff / s;
        if (isnan(q->abs_diff)) q->abs_diff = INFINITY; /* inf - inf of one sign each */
      }
      d->n_differ++;
    }
    i++;
    j++;
  }
  qsort(r->q, r->n_q, sizeof *r->q, cmp_q);
  return 0;
}

int diff_truth_files(const char *path_a, const char *path_b, diff_truth *r, char err[DIFF_ERR_LEN]) {
  memset(r, 0, sizeof *r);
  r->tick = r->last_a = r->last_b = -1;
  err[0] = '\0';
  csv_in a, b;
  colmap m = {0};
  memset(&b, 0, sizeof b);
  int ret = csv_open(&a, path_a, err);
  if (ret == 0) ret = csv_open(&b, path_b, err);
  if (ret == 0) ret = colmap_make(&m, &a, &b);
  if (ret != 0) goto out;
  r->n_cols_a = value_cols(&a);
  r->n_cols_b = value_cols(&b);
  r->n_cols_common = m.n;
  for (;;) {
    const long na = next_tick(&a, err);
    if (na < 0) {
      ret = (int)na;
      goto out;
    }
    const long nb = next_tick(&b, err);
    if (nb < 0) {
      ret = (int)nb;
      goto out;
    }
    if (na == 0 && nb == 0) break;
    if (na == 0 || nb == 0) {
      /* one ended: where, and how far the other goes */
      csv_in *longer = na == 0 ? &b : &a;
      r->part = DIFF_SHORTER;
      r->tick = longer->rows[0].tick;
      r->t_s = longer->rows[0].t_s;
      long k;
      while ((k = next_tick(longer, err)) > 0) {
      }
      if (k < 0) {
        ret = (int)k;
        goto out;
      }
      r->last_a = a.last_tick;
      r->last_b = b.last_tick;
      break;
    }
    const int64_t ta = a.rows[0].tick, tb = b.rows[0].tick;
    if (ta != tb) {
      /* a tick one run lacks: the earlier one is where they part */
      r->part = DIFF_TICK;
      r->tick = ta < tb ? ta : tb;
      r->has_tick_a = ta < tb;
      r->has_tick_b = tb < ta;
      r->t_s = ta < tb ? a.rows[0].t_s : b.rows[0].t_s;
      csv_in empty = {0};
      ret = ta < tb ? compare_tick(r, &m, &a, &empty) : compare_tick(r, &m, &empty, &b);
      goto out;
    }
    r->digest_a = a.rows[0].digest;
    r->digest_b = b.rows[0].digest;
    const int digest_same = r->digest_a == r->digest_b;
    if (!digest_same || !ticks_equal(&m, &a, &b)) {
      r->part = digest_same ? DIFF_ROWS : DIFF_DIGEST;
      r->tick = ta;
      r->t_s = a.rows[0].t_s;
      r->has_tick_a = r->has_tick_b = 1;
      ret = compare_tick(r, &m, &a, &b);
      goto out;
    }
    r->ticks++;
  }
out:
  if (ret != 0) diff_truth_free(r);
  free(m.ia);
  free(m.ib);
  csv_close(&a);
  csv_close(&b);
  return ret;
}

void diff_truth_free(diff_truth *r) {
  free(r->bodies);
  free(r->q);
  r->bodies = NULL;
  r->q = NULL;
  r->n_bodies = r->n_q = 0;
}

/* ---- summary.json: top-level values as text ------------------------------ */

static char *read_all(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t n = 0, cap = 4096;
  char *s = malloc(cap);
  while (s) {
    const size_t k = fread(s + n, 1, cap - n - 1, f);
    n += k;
    if (k == 0) break;
    if (n + 1 == cap) {
      char *g = realloc(s, cap *= 2);
      if (!g) {
        free(s);
        s = NULL;
      }
      s = g;
    }
  }
  fclose(f);
  if (s) s[n] = '\0';
  return s;
}

/* Past one JSON value at p (string, number, literal, object, array): the
 * end, NULL when malformed.  Nesting at most 64. */
static const char *json_skip(const char *p, int depth) {
  while (isspace((unsigned char)*p)) p++;
  if (*p == '"') {
    for (p++; *p && *p != '"'; p++)
      if (*p == '\\' && !*++p) return NULL;
    return *p ? p + 1 : NULL;
  }
  if (*p == '{' || *p == '[') {
    const char close = *p == '{' ? '}' : ']';
    if (depth > 64) return NULL;
    p++;
    for (;;) {
      while (isspace((unsigned char)*p)) p++;
      if (*p == close) return p + 1;
      if (close == '}') {
        if (*p != '"' || !(p = json_skip(p, depth + 1))) return NULL;
        while (isspace((unsigned char)*p)) p++;
        if (*p++ != ':') return NULL;
      }
      if (!(p = json_skip(p, depth + 1))) return NULL;
      while (isspace((unsigned char)*p)) p++;
      if (*p == ',') p++;
      else if (*p != close) return NULL;
    }
  }
  const char *s = p;
  while (*p && (isalnum((unsigned char)*p) || strchr("+-.", *p))) p++;
  return p > s ? p : NULL;
}

/* The text of top-level key `key` of a JSON object, whitespace outside
 * strings removed, into out; 0 found, -1 absent or malformed. */
static int json_top(const char *js, const char *key, char *out, size_t n) {
  const char *p = js;
  while (isspace((unsigned char)*p)) p++;
  if (*p++ != '{') return -1;
  const size_t kl = strlen(key);
  for (;;) {
    while (isspace((unsigned char)*p)) p++;
    if (*p != '"') return -1;
    const char *k = p + 1, *ke = json_skip(p, 1);
    if (!ke) return -1;
    while (isspace((unsigned char)*ke)) ke++;
    if (*ke != ':') return -1;
    const char *v = ke + 1;
    while (isspace((unsigned char)*v)) v++;
    const char *ve = json_skip(v, 1);
    if (!ve) return -1;
    if ((size_t)(ke - k) >= kl + 1 && !strncmp(k, key, kl) && k[kl] == '"') {
      size_t o = 0;
      int in_str = 0;
      for (const char *c = v; c < ve && o + 1 < n; c++) {
        if (!in_str && isspace((unsigned char)*c)) continue;
        if (*c == '"' && (c == v || c[-1] != '\\')) in_str = !in_str;
        out[o++] = *c;
      }
      out[o] = '\0';
      return 0;
    }
    p = ve;
    while (isspace((unsigned char)*p)) p++;
    if (*p != ',') return -1;
    p++;
  }
}

/* ---- scenario.yaml: its top-level keys ------------------------------------ */

typedef struct section {
  char key[64];
  const char *text;          /* from the key's line to the next top-level key */
  size_t len;
} section;

static size_t sections(const char *y, section *s, size_t max) {
  size_t n = 0;
  for (const char *p = y; p && *p;) {
    const char *eol = strchr(p, '\n');
    const char *colon = memchr(p, ':', eol ? (size_t)(eol - p) : strlen(p));
    if (colon && (isalpha((unsigned char)*p) || *p == '_')) {
      if (n < max) {
        const size_t kl = (size_t)(colon - p) < sizeof s[n].key ? (size_t)(colon - p) : sizeof s[n].key - 1;
        memcpy(s[n].key, p, kl);
        s[n].key[kl] = '\0';
        s[n].text = p;
      }
      n++;
    }
    if (n > 0 && n <= max) s[n - 1].len = (size_t)((eol ? eol + 1 : p + strlen(p)) - s[n - 1].text);
    p = eol ? eol + 1 : NULL;
  }
  return n < max ? n : max;
}

/* The value of a one-line section ("seed: 2" -> "2"), else NULL. */
static const char *one_line(const section *s, char *buf, size_t n) {
  const char *nl = memchr(s->text, '\n', s->len);
  if (nl && (size_t)(nl - s->text) + 1 < s->len) return NULL;
  const char *v = s->text + strlen(s->key) + 1;
  while (*v == ' ') v++;
  size_t l = (size_t)((nl ? nl : s->text + s->len) - v);
  if (l >= n) l = n - 1;
  memcpy(buf, v, l);
  buf[l] = '\0';
  return buf;
}

#define DIFF_MAX_SECTIONS 64

static void report_scenario(FILE *out, const char *dir_a, const char *dir_b, const char *sum_a,
                            const char *sum_b) {
  char pa[4096], pb[4096];
  snprintf(pa, sizeof pa, "%s/scenario.yaml", dir_a);
  snprintf(pb, sizeof pb, "%s/scenario.yaml", dir_b);
  char *ya = read_all(pa), *yb = read_all(pb);
  char name[2][256], seed[2][64];
  for (int k = 0; k < 2; k++) {
    const char *js = k ? sum_b : sum_a;
    if (!js || json_top(js, "scenario", name[k], sizeof name[k])) snprintf(name[k], sizeof name[k], "?");
    if (!js || json_top(js, "seed", seed[k], sizeof seed[k])) snprintf(seed[k], sizeof seed[k], "?");
  }
  fprintf(out, "scenario: A %s seed %s, B %s seed %s", name[0], seed[0], name[1], seed[1]);
  if (!ya || !yb) {
    fprintf(out, "; %s: no scenario.yaml, not compared\n", !ya ? "A" : "B");
  } else if (!strcmp(ya, yb)) {
    fprintf(out, "; scenario.yaml the same\n");
  } else {
    section sa[DIFF_MAX_SECTIONS], sb[DIFF_MAX_SECTIONS];
    const size_t na = sections(ya, sa, DIFF_MAX_SECTIONS), nb = sections(yb, sb, DIFF_MAX_SECTIONS);
    fprintf(out, "; scenario.yaml differs in:");
    int any = 0;
    for (size_t i = 0; i < na; i++) {
      size_t j = 0;
      while (j < nb && strcmp(sa[i].key, sb[j].key)) j++;
      if (j < nb && sa[i].len == sb[j].len && !memcmp(sa[i].text, sb[j].text, sa[i].len)) continue;
      char va[48], vb[48];
      const char *x = one_line(&sa[i], va, sizeof va), *y = j < nb ? one_line(&sb[j], vb, sizeof vb) : NULL;
      if (j == nb) fprintf(out, "%s %s (only in A)", any ? "," : "", sa[i].key);
      else if (x && y) fprintf(out, "%s %s (%s vs %s)", any ? "," : "", sa[i].key, x, y);
      else fprintf(out, "%s %s", any ? "," : "", sa[i].key);
      any = 1;
    }
    for (size_t j = 0; j < nb; j++) {
      size_t i = 0;
      while (i < na && strcmp(sa[i].key, sb[j].key)) i++;
      if (i == na) {
        fprintf(out, "%s %s (only in B)", any ? "," : "", sb[j].key);
        any = 1;
      }
    }
    fprintf(out, "%s\n", any ? "" : " its comments or layout only");
  }
  /* the faults as run (summary schema 2): beside the scenario's own */
  char fa[2048], fb[2048];
  if (sum_a && sum_b && !json_top(sum_a, "faults", fa, sizeof fa) && !json_top(sum_b, "faults", fb, sizeof fb))
    fprintf(out, "faults:   %s\n", strcmp(fa, fb) ? "differ (summary.json faults[])" : "the same");
  free(ya);
  free(yb);
}

/* A string value of a JSON object's key, its quotes taken off ("?" none). */
static const char *json_field(const char *obj, const char *key, char *out, size_t n) {
  if (json_top(obj, key, out, n)) {
    snprintf(out, n, "?");
  } else if (out[0] == '"') {
    const size_t l = strlen(out);
    memmove(out, out + 1, l);
    if (l >= 2 && out[l - 2] == '"') out[l - 2] = '\0';
  }
  return out;
}

/* Whether both runs share a build: their build blocks' identities
 * (summary.json build.id, sd_build.h); when not, the facts that differ;
 * then the hosts (a build gives the same digests on any host). */
static void report_build(FILE *out, const char *sum_a, const char *sum_b) {
  char ba[4096], bb[4096];
  const int ha = sum_a && !json_top(sum_a, "build", ba, sizeof ba);
  const int hb = sum_b && !json_top(sum_b, "build", bb, sizeof bb);
  if (!ha || !hb) {
    fprintf(out, "build:    not recorded (%s): cannot tell whether both runs share a build\n",
            !ha && !hb ? "no build block in either summary.json" : !ha ? "none in A's summary.json"
                                                                       : "none in B's summary.json");
    return;
  }
  char ia[SD_BUILD_ID_LEN + 8], ib[SD_BUILD_ID_LEN + 8], va[128], vb[128], vc[128], vd[128];
  json_field(ba, "id", ia, sizeof ia);
  json_field(bb, "id", ib, sizeof ib);
  if (!strcmp(ia, ib)) {
    fprintf(out, "build:    the same: %s %s, commit %.12s, modified %s", json_field(ba, "version", va, sizeof va),
            json_field(ba, "build_type", vb, sizeof vb), json_field(ba, "commit", vc, sizeof vc),
            json_field(ba, "modified", vd, sizeof vd));
  } else {
    fprintf(out, "build:    DIFFERENT:");
    int any = 0;
    for (int k = 0; k < SD_BUILD_N_KEYS; k++) {
      const char *key = sd_build_key_name((sd_build_key)k);
      json_field(ba, key, va, sizeof va);
      json_field(bb, key, vb, sizeof vb);
      if (strcmp(va, vb)) fprintf(out, "%s %s %s vs %s", any++ ? "," : "", key, va, vb);
    }
    if (!any) fprintf(out, " identities %s vs %s", ia, ib);
  }
  fprintf(out, "; host %s", json_field(ba, "host", va, sizeof va));
  if (strcmp(va, json_field(bb, "host", vb, sizeof vb))) fprintf(out, " vs %s", vb);
  fprintf(out, "\n");
}

static const char *part_what(diff_part p) {
  switch (p) {
  case DIFF_DIGEST: return "state_digest differs";
  case DIFF_ROWS: return "state_digest equal but rows differ (a quantity the digest does not cover)";
  case DIFF_TICK: return "the tick is in one run only";
  case DIFF_SHORTER: return "one run ends";
  case DIFF_SAME: break;
  }
  return "identical";
}

static void report_truth(FILE *out, const diff_params *p, const diff_truth *r) {
  if (r->n_cols_common < r->n_cols_a || r->n_cols_common < r->n_cols_b)
    fprintf(out, "columns:  %zu in both compared; A has %zu, B %zu (different truth.csv headers)\n",
            r->n_cols_common, r->n_cols_a, r->n_cols_b);
  if (r->part == DIFF_SAME) {
    fprintf(out, "truth:    identical: %" PRId64 " ticks, every state_digest and row equal\n", r->ticks);
    return;
  }
  if (r->part == DIFF_SHORTER) {
    const int a_short = r->last_a < r->last_b;
    const int64_t last_short = a_short ? r->last_a : r->last_b, last_long = a_short ? r->last_b : r->last_a;
    fprintf(out, "truth:    equal for %" PRId64 " ticks, then %s ends", r->ticks, a_short ? "A" : "B");
    if (last_short >= 0) fprintf(out, " after tick %" PRId64, last_short);
    else fprintf(out, " without a row");
    fprintf(out, "; %s goes on from tick %" PRId64 " (t = %.9g s) to tick %" PRId64 "\n", a_short ? "B" : "A",
            r->tick, r->t_s, last_long);
    return;
  }
  fprintf(out, "truth:    equal for %" PRId64 " ticks; first difference at tick %" PRId64 " (t = %.9g s): %s\n",
          r->ticks, r->tick, r->t_s, part_what(r->part));
  if (r->part == DIFF_DIGEST || r->part == DIFF_ROWS)
    fprintf(out, "          state_digest A %016" PRIx64 ", B %016" PRIx64 "\n", r->digest_a, r->digest_b);
  if (r->part == DIFF_TICK)
    fprintf(out, "          tick %" PRId64 " only in %s\n", r->tick, r->has_tick_a ? "A" : "B");
  fprintf(out, "bodies:  ");
  for (size_t i = 0; i < r->n_bodies; i++) {
    const diff_body *b = &r->bodies[i];
    fprintf(out, "%s agent %d ", i ? "," : "", b->agent);
    if (!b->in_b) fprintf(out, "only in A");
    else if (!b->in_a) fprintf(out, "only in B");
    else if (b->n_differ) fprintf(out, "%zu of %zu quantities differ", b->n_differ, r->n_cols_common);
    else fprintf(out, "the same");
  }
  fprintf(out, "\n");
  if (r->n_q == 0 && r->part == DIFF_DIGEST)
    fprintf(out, "          every row the same: the digests part on state truth.csv does not carry (latches, "
                 "wheels, brakes, coils, sensor streams, active faults; physics.md, Determinism)\n");
  if (r->n_q == 0) return;
  const size_t top = p->top_n < r->n_q ? p->top_n : r->n_q;
  fprintf(out, "largest differences (%zu of %zu, by absolute difference):\n", top, r->n_q);
  fprintf(out, "  %-6s %-16s %-24s %-24s %-10s %s\n", "agent", "quantity", "A", "B", "abs", "rel");
  for (size_t i = 0; i < top; i++) {
    const diff_quantity *q = &r->q[i];
    fprintf(out, "  %-6d %-16s %-24.17g %-24.17g %-10.3g %.3g\n", q->agent, q->column, q->a, q->b, q->abs_diff,
            q->rel_diff);
  }
}

int diff_runs(const diff_params *p, const char *dir_a, const char *dir_b, FILE *out, char err[DIFF_ERR_LEN]) {
  const diff_params def = {.top_n = DIFF_TOP_DEFAULT};
  if (!p) p = &def;
  err[0] = '\0';
  const char *dirs[2] = {dir_a, dir_b};
  for (int k = 0; k < 2; k++) {
    struct stat st;
    if (stat(dirs[k], &st) != 0 || !S_ISDIR(st.st_mode))
      return fail(err, dirs[k], 0, "expected a run directory (%s)", stat(dirs[k], &st) ? strerror(errno)
                                                                                        : "not a directory");
  }
  char ta[4096], tb[4096], sa[4096], sb[4096];
  snprintf(ta, sizeof ta, "%s/telemetry/truth.csv", dir_a);
  snprintf(tb, sizeof tb, "%s/telemetry/truth.csv", dir_b);
  snprintf(sa, sizeof sa, "%s/summary.json", dir_a);
  snprintf(sb, sizeof sb, "%s/summary.json", dir_b);
  diff_truth r;
  const int ret = diff_truth_files(ta, tb, &r, err);
  if (ret != 0) return ret;
  char *ja = read_all(sa), *jb = read_all(sb);
  fprintf(out, "swarmdock diff\n  A %s\n  B %s\n", dir_a, dir_b);
  if (!ja || !jb) fprintf(out, "summary:  %s has no summary.json\n", !ja ? "A" : "B");
  report_build(out, ja, jb);
  report_scenario(out, dir_a, dir_b, ja, jb);
  report_truth(out, p, &r);
  const int code = r.part == DIFF_SAME ? 0 : 1;
  fprintf(out, "%s\n", code ? "the runs differ" : "the runs are identical");
  free(ja);
  free(jb);
  diff_truth_free(&r);
  return code;
}
