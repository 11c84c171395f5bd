/* campaign.c — the campaign file, its cases and each run's scenario
 * (campaign.h); the results and tables are campaign_tab.c. */
#include "campaign.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "assembly.h"

const char *camp_strerror(int err) {
  switch (err) {
#define CAMP_STR_(name, val, str) \
  case (val):                     \
    return (str);
    CAMP_ERRNO_MAP(CAMP_STR_)
#undef CAMP_STR_
  default:
    return "unknown campaign error";
  }
}

/* ---- key paths ------------------------------------------------------------ */

#define CAMP_PATH_DEPTH 8  /* components of a dotted key */
#define CAMP_MAX_OVERRIDE 64 /* keys of one override: */
/* a run's patches: two overrides, the sweep's keys, faults and seed */
#define CAMP_MAX_PATCHES (2 * CAMP_MAX_OVERRIDE + 2 * CAMP_PATH_DEPTH + 2)
#define CAMP_KEY_LEN 64

/* One component: a mapping key, or a sequence index ([i]) when index >= 0. */
typedef struct camp_comp {
  char key[CAMP_KEY_LEN];
  long index;
} camp_comp;

typedef struct camp_path {
  size_t n;
  camp_comp c[CAMP_PATH_DEPTH];
} camp_path;

/* "a.b[2].c" into components; -1 when malformed. */
static int path_parse(const char *s, camp_path *p) {
  memset(p, 0, sizeof *p);
  const char *q = s;
  if (!*q) return -1;
  while (*q) {
    if (p->n == CAMP_PATH_DEPTH) return -1;
    camp_comp *c = &p->c[p->n];
    c->index = -1;
    if (*q == '[') {
      if (p->n == 0) return -1;
      char *end;
      errno = 0;
      const long v = strtol(q + 1, &end, 10);
      if (end == q + 1 || *end != ']' || v < 0 || errno || q[1] == '-' || q[1] == '+') return -1;
      c->index = v;
      q = end + 1;
    } else {
      size_t k = 0;
      while (*q && *q != '.' && *q != '[') {
        const char ch = *q++;
        if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_'))
          return -1;
        if (k + 1 >= CAMP_KEY_LEN) return -1;
        c->key[k++] = ch;
      }
      if (k == 0) return -1;
    }
    p->n++;
    if (*q == '.') {
      q++;
      if (!*q || *q == '.' || *q == '[') return -1;
    } else if (*q && *q != '[') {
      return -1;
    }
  }
  return 0;
}

/* ---- the parsed file ------------------------------------------------------ */

/* Where a value put into a run's scenario comes from. */
typedef struct camp_patch {
  camp_path path;                  /* in the scenario */
  char spath[CAMP_NAME_LEN];       /* the same, as text ("vehicle.j1_force_limit_N") */
  char cpath[CAMP_NAME_LEN + 64];  /* in the campaign file ("sweep.vehicle.j1_force_limit_N[1]") */
  int node;                        /* the value in the campaign document; 0: text */
  char text[32];                   /* a plain scalar (the seed) when node is 0 */
} camp_patch;

typedef struct camp_entry {
  char name[SCN_NAME_LEN];
  int faults;       /* node of faults: */
  int override;     /* node of its override:, 0 none */
} camp_entry;

typedef struct camp_sweep_key {
  char spath[CAMP_NAME_LEN];
  camp_path path;
  int node;         /* the values' sequence */
  size_t n_values;
} camp_sweep_key;

struct camp__priv {
  yaml_document_t cdoc, sdoc;   /* the campaign file and the base scenario */
  int have_cdoc, have_sdoc;
  size_t n_entries;
  camp_entry *entries;
  int override;                 /* node of the top-level override:, 0 none */
  size_t n_sweep;
  camp_sweep_key *sweep;
};

/* ---- reading the campaign document --------------------------------------- */

typedef struct creader {
  yaml_document_t *doc;
  const char *origin;
  char *err;
} creader;

static yaml_node_t *node_at(yaml_document_t *d, int i) { return i ? yaml_document_get_node(d, i) : NULL; }
static size_t line_of(const yaml_node_t *n) { return n ? n->start_mark.line + 1 : 0; }

static int is_null(const yaml_node_t *n) {
  if (!n || n->type != YAML_SCALAR_NODE || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) return 0;
  const char *v = (const char *)n->data.scalar.value;
  return !*v || !strcmp(v, "~") || !strcmp(v, "null") || !strcmp(v, "Null") || !strcmp(v, "NULL");
}

static int is_plain(const yaml_node_t *n) {
  return n->type == YAML_SCALAR_NODE && n->data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
}

/* "a mapping", "a sequence", "null" or the scalar's text (quoted when it was). */
static void describe(const yaml_node_t *n, char *out, size_t len) {
  if (!n) {
    snprintf(out, len, "nothing");
  } else if (n->type == YAML_MAPPING_NODE) {
    snprintf(out, len, "a mapping");
  } else if (n->type == YAML_SEQUENCE_NODE) {
    snprintf(out, len, "a sequence");
  } else if (is_null(n)) {
    snprintf(out, len, "null");
  } else {
    char t[52];
    size_t k = 0;
    for (size_t i = 0; i < n->data.scalar.length && k + 4 < sizeof t; i++) {
      const unsigned char ch = n->data.scalar.value[i];
      t[k++] = ch < 0x20 ? ' ' : (char)ch;
    }
    if (k < n->data.scalar.length) memcpy(t + k, "...", 4);
    else t[k] = '\0';
    snprintf(out, len, is_plain(n) ? "%s" : "\"%s\"", t);
  }
}

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int fail(creader *r, size_t line, const char *path, const char *fmt, ...) {
  char msg[CAMP_ERR_LEN / 2];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  snprintf(r->err, CAMP_ERR_LEN, "%.400s:%zu: %.100s: %s", r->origin, line, *path ? path : "(root)", msg);
  for (char *p = r->err; *p; p++)
    if ((unsigned char)*p < 0x20) *p = ' ';
  return CAMP_EFILE;
}

/* Check that n is a mapping with distinct scalar keys of keys[0..nk), and
 * point vals[i] at the value of keys[i] (0 absent). */
static int read_keys(creader *r, yaml_node_t *n, const char *path, const char *what, const char *const *keys,
                     size_t nk, int *vals) {
  char got[64];
  if (!n || n->type != YAML_MAPPING_NODE) {
    describe(n, got, sizeof got);
    return fail(r, line_of(n), path, "expected %s, got %s", what, got);
  }
  for (size_t i = 0; i < nk; i++) vals[i] = 0;
  for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
    yaml_node_t *k = node_at(r->doc, p->key);
    char kp[CAMP_NAME_LEN];
    if (!k || k->type != YAML_SCALAR_NODE) return fail(r, line_of(k), path, "expected a scalar key");
    const char *key = (const char *)k->data.scalar.value;
    snprintf(kp, sizeof kp, "%s%s%s", path, *path ? "." : "", key);
    size_t i = 0;
    while (i < nk && strcmp(keys[i], key)) i++;
    if (i == nk) {
      char list[256] = "";
      for (size_t j = 0; j < nk; j++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", j ? ", " : "", keys[j]);
      return fail(r, line_of(k), kp, "unknown key (expected one of %s)", list);
    }
    if (vals[i]) return fail(r, line_of(k), kp, "duplicate key");
    vals[i] = p->value;
  }
  return CAMP_OK;
}

/* A name: a scalar of [A-Za-z0-9_.-], 1..SCN_NAME_LEN-1 characters. */
static int read_name(creader *r, int id, const char *path, char *out) {
  yaml_node_t *n = node_at(r->doc, id);
  char got[64];
  describe(n, got, sizeof got);
  if (!n || n->type != YAML_SCALAR_NODE || is_null(n) || n->data.scalar.length >= SCN_NAME_LEN)
    return fail(r, line_of(n), path, "expected a name of 1-%d characters [A-Za-z0-9_.-], got %s", SCN_NAME_LEN - 1,
                got);
  const char *v = (const char *)n->data.scalar.value;
  for (const char *q = v; *q; q++)
    if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9') || *q == '_' ||
          *q == '.' || *q == '-'))
      return fail(r, line_of(n), path, "expected a name of 1-%d characters [A-Za-z0-9_.-], got %s",
                  SCN_NAME_LEN - 1, got);
  if (!strcmp(v, ".") || !strcmp(v, ".."))
    return fail(r, line_of(n), path, "expected a name that is not . or .., got %s", got);
  snprintf(out, SCN_NAME_LEN, "%s", v);
  return CAMP_OK;
}

/* A plain integer scalar in [min, max]. */
static int read_uint(creader *r, yaml_node_t *n, const char *path, uint64_t min, uint64_t max, const char *want,
                     uint64_t *out) {
  char got[64];
  describe(n, got, sizeof got);
  if (!n || !is_plain(n) || is_null(n)) return fail(r, line_of(n), path, "expected %s, got %s", want, got);
  const char *v = (const char *)n->data.scalar.value;
  const char *d = v + (*v == '+');
  if (!*d) return fail(r, line_of(n), path, "expected %s, got %s", want, got);
  for (const char *q = d; *q; q++)
    if (*q < '0' || *q > '9') return fail(r, line_of(n), path, "expected %s, got %s", want, got);
  errno = 0;
  const unsigned long long x = strtoull(d, NULL, 10);
  if (errno || x < min || x > max) return fail(r, line_of(n), path, "expected %s, got %s", want, got);
  *out = x;
  return CAMP_OK;
}

static int read_seeds(creader *r, campaign *c, int id) {
  yaml_node_t *n = node_at(r->doc, id);
  if (n && n->type == YAML_SEQUENCE_NODE) {
    const size_t len = (size_t)(n->data.sequence.items.top - n->data.sequence.items.start);
    if (len == 0 || len > CAMP_MAX_SEEDS)
      return fail(r, line_of(n), "seeds", "expected 1-%d seeds, got %zu", CAMP_MAX_SEEDS, len);
    if (!(c->seeds = calloc(len, sizeof *c->seeds))) return CAMP_ENOMEM;
    for (size_t i = 0; i < len; i++) {
      char kp[32];
      snprintf(kp, sizeof kp, "seeds[%zu]", i);
      yaml_node_t *e = node_at(r->doc, n->data.sequence.items.start[i]);
      int e_r = read_uint(r, e, kp, 0, UINT64_MAX, "a non-negative integer", &c->seeds[i]);
      if (e_r) return e_r;
      for (size_t j = 0; j < i; j++)
        if (c->seeds[j] == c->seeds[i])
          return fail(r, line_of(e), kp, "expected a seed not already listed, got %llu (seeds[%zu])",
                      (unsigned long long)c->seeds[i], j);
      c->n_seeds = i + 1;
    }
    return CAMP_OK;
  }
  char want[80];
  snprintf(want, sizeof want, "an integer 1-%d (seeds 1..N) or a list of seeds", CAMP_MAX_SEEDS);
  uint64_t k;
  int e_r = read_uint(r, n, "seeds", 1, CAMP_MAX_SEEDS, want, &k);
  if (e_r) return e_r;
  if (!(c->seeds = calloc((size_t)k, sizeof *c->seeds))) return CAMP_ENOMEM;
  for (uint64_t i = 0; i < k; i++) c->seeds[i] = i + 1;
  c->n_seeds = (size_t)k;
  return CAMP_OK;
}

/* The keys of an override: mapping are scenario key paths; faults and
 * seed belong to the cases and the seeds. */
static int check_override(creader *r, int id, const char *path) {
  yaml_node_t *n = node_at(r->doc, id);
  char got[64];
  if (!n || n->type != YAML_MAPPING_NODE) {
    describe(n, got, sizeof got);
    return fail(r, line_of(n), path, "expected a mapping of scenario keys to values, got %s", got);
  }
  if (n->data.mapping.pairs.top - n->data.mapping.pairs.start > CAMP_MAX_OVERRIDE)
    return fail(r, line_of(n), path, "expected at most %d keys", CAMP_MAX_OVERRIDE);
  for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
    yaml_node_t *k = node_at(r->doc, p->key);
    if (!k || k->type != YAML_SCALAR_NODE) return fail(r, line_of(k), path, "expected a scalar key");
    const char *key = (const char *)k->data.scalar.value;
    char kp[CAMP_NAME_LEN];
    snprintf(kp, sizeof kp, "%s.%s", path, key);
    camp_path cp;
    if (path_parse(key, &cp))
      return fail(r, line_of(k), kp, "expected a scenario key or a dotted key path (a.b[2].c)");
    if (!strcmp(cp.c[0].key, "faults") || !strcmp(cp.c[0].key, "seed"))
      return fail(r, line_of(k), kp, "expected a key other than %s (set by %s)", cp.c[0].key,
                  cp.c[0].key[0] == 'f' ? "each case's faults" : "seeds");
    for (yaml_node_pair_t *q = n->data.mapping.pairs.start; q < p; q++)
      if (!strcmp((const char *)node_at(r->doc, q->key)->data.scalar.value, key))
        return fail(r, line_of(k), kp, "duplicate key");
  }
  return CAMP_OK;
}

static int read_cases(creader *r, struct camp__priv *pv, int id) {
  yaml_node_t *n = node_at(r->doc, id);
  char got[64];
  describe(n, got, sizeof got);
  if (!n || n->type != YAML_SEQUENCE_NODE || n->data.sequence.items.top == n->data.sequence.items.start)
    return fail(r, line_of(n), "cases", "expected a non-empty list of cases ({name, faults}), got %s", got);
  const size_t len = (size_t)(n->data.sequence.items.top - n->data.sequence.items.start);
  if (len > CAMP_MAX_CASES) return fail(r, line_of(n), "cases", "expected at most %d cases", CAMP_MAX_CASES);
  if (!(pv->entries = calloc(len, sizeof *pv->entries))) return CAMP_ENOMEM;
  static const char *const keys[] = {"name", "faults", "override"};
  for (size_t i = 0; i < len; i++) {
    char kp[64], sub[96];
    snprintf(kp, sizeof kp, "cases[%zu]", i);
    yaml_node_t *e = node_at(r->doc, n->data.sequence.items.start[i]);
    int v[3];
    int e_r = read_keys(r, e, kp, "a case ({name, faults, override})", keys, 3, v);
    if (e_r) return e_r;
    camp_entry *ce = &pv->entries[i];
    snprintf(sub, sizeof sub, "%s.name", kp);
    if (!v[0]) return fail(r, line_of(e), sub, "required key missing");
    if ((e_r = read_name(r, v[0], sub, ce->name))) return e_r;
    for (size_t j = 0; j < i; j++)
      if (!strcmp(pv->entries[j].name, ce->name))
        return fail(r, line_of(node_at(r->doc, v[0])), sub, "expected a name not already used, got %s (cases[%zu])",
                    ce->name, j);
    snprintf(sub, sizeof sub, "%s.faults", kp);
    if (!v[1]) return fail(r, line_of(e), sub, "required key missing (faults: [] for none)");
    yaml_node_t *f = node_at(r->doc, v[1]);
    if (f->type != YAML_SEQUENCE_NODE) {
      describe(f, got, sizeof got);
      return fail(r, line_of(f), sub, "expected a list of faults (docs/scenario.md, Faults), got %s", got);
    }
    ce->faults = v[1];
    if (v[2]) {
      snprintf(sub, sizeof sub, "%s.override", kp);
      if ((e_r = check_override(r, v[2], sub))) return e_r;
      ce->override = v[2];
    }
    pv->n_entries = i + 1;
  }
  return CAMP_OK;
}

static int read_sweep(creader *r, struct camp__priv *pv, int id) {
  yaml_node_t *n = node_at(r->doc, id);
  char got[64];
  describe(n, got, sizeof got);
  if (!n || n->type != YAML_MAPPING_NODE || n->data.mapping.pairs.top == n->data.mapping.pairs.start)
    return fail(r, line_of(n), "sweep", "expected a mapping of scenario key paths to lists of values, got %s", got);
  const size_t len = (size_t)(n->data.mapping.pairs.top - n->data.mapping.pairs.start);
  if (len > CAMP_PATH_DEPTH * 2) return fail(r, line_of(n), "sweep", "expected at most %d keys", CAMP_PATH_DEPTH * 2);
  if (!(pv->sweep = calloc(len, sizeof *pv->sweep))) return CAMP_ENOMEM;
  size_t combos = 1;
  for (size_t i = 0; i < len; i++) {
    yaml_node_pair_t *p = &n->data.mapping.pairs.start[i];
    yaml_node_t *k = node_at(r->doc, p->key), *v = node_at(r->doc, p->value);
    if (!k || k->type != YAML_SCALAR_NODE) return fail(r, line_of(k), "sweep", "expected a scalar key");
    camp_sweep_key *sk = &pv->sweep[i];
    snprintf(sk->spath, sizeof sk->spath, "%s", (const char *)k->data.scalar.value);
    char kp[CAMP_NAME_LEN + 8];
    snprintf(kp, sizeof kp, "sweep.%s", sk->spath);
    if (path_parse(sk->spath, &sk->path))
      return fail(r, line_of(k), kp, "expected a scenario key or a dotted key path (a.b[2].c)");
    if (!strcmp(sk->path.c[0].key, "faults") || !strcmp(sk->path.c[0].key, "seed"))
      return fail(r, line_of(k), kp, "expected a key other than %s (set by %s)", sk->path.c[0].key,
                  sk->path.c[0].key[0] == 'f' ? "each case's faults" : "seeds");
    for (size_t j = 0; j < i; j++)
      if (!strcmp(pv->sweep[j].spath, sk->spath)) return fail(r, line_of(k), kp, "duplicate key");
    describe(v, got, sizeof got);
    const size_t nv = v && v->type == YAML_SEQUENCE_NODE
                          ? (size_t)(v->data.sequence.items.top - v->data.sequence.items.start)
                          : 0;
    if (nv == 0 || nv > CAMP_MAX_SWEEP_VALUES)
      return fail(r, line_of(v), kp, "expected a list of 1-%d values, got %s", CAMP_MAX_SWEEP_VALUES, got);
    for (size_t j = 0; j < nv; j++) {
      yaml_node_t *e = node_at(r->doc, v->data.sequence.items.start[j]);
      if (e->type != YAML_SCALAR_NODE || is_null(e)) {
        describe(e, got, sizeof got);
        return fail(r, line_of(e), kp, "expected scalar values (a number, a name), got %s at [%zu]", got, j);
      }
    }
    sk->node = p->value;
    sk->n_values = nv;
    combos *= nv;
    if (combos * pv->n_entries > CAMP_MAX_CASES)
      return fail(r, line_of(v), kp, "expected at most %d cases in all (cases x sweep combinations)", CAMP_MAX_CASES);
    pv->n_sweep = i + 1;
  }
  return CAMP_OK;
}

/* The text of sweep key k's value v, as a file name's part: characters
 * outside [A-Za-z0-9_.=+-] become '_'. */
static void value_text(const campaign *c, size_t k, size_t v, char *out, size_t len) {
  struct camp__priv *pv = c->priv;
  yaml_node_t *seq = node_at(&pv->cdoc, pv->sweep[k].node);
  yaml_node_t *e = node_at(&pv->cdoc, seq->data.sequence.items.start[v]);
  size_t o = 0;
  for (size_t i = 0; i < e->data.scalar.length && o + 1 < len; i++) {
    const char ch = (char)e->data.scalar.value[i];
    const int ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
                   ch == '.' || ch == '=' || ch == '+' || ch == '-';
    out[o++] = ok ? ch : '_';
  }
  out[o] = '\0';
}

/* Sweep key k's value index in combination `combo` (first key slowest). */
static size_t combo_pick(const struct camp__priv *pv, size_t combo, size_t k) {
  size_t div = 1;
  for (size_t j = k + 1; j < pv->n_sweep; j++) div *= pv->sweep[j].n_values;
  return (combo / div) % pv->sweep[k].n_values;
}

static int expand_cases(creader *r, campaign *c) {
  struct camp__priv *pv = c->priv;
  size_t combos = 1;
  for (size_t k = 0; k < pv->n_sweep; k++) combos *= pv->sweep[k].n_values;
  c->n_cases = pv->n_entries * combos;
  if (c->n_cases * c->n_seeds > CAMP_MAX_RUNS)
    return fail(r, 1, "seeds", "expected at most %d runs in all (cases x seeds), got %zu", CAMP_MAX_RUNS,
                c->n_cases * c->n_seeds);
  if (!(c->cases = calloc(c->n_cases, sizeof *c->cases))) return CAMP_ENOMEM;
  for (size_t e = 0; e < pv->n_entries; e++)
    for (size_t m = 0; m < combos; m++) {
      camp_case *cc = &c->cases[e * combos + m];
      cc->entry = e;
      cc->combo = m;
      size_t o = (size_t)snprintf(cc->name, sizeof cc->name, "%s", pv->entries[e].name);
      for (size_t k = 0; k < pv->n_sweep && o < sizeof cc->name; k++) {
        char vt[64];
        value_text(c, k, combo_pick(pv, m, k), vt, sizeof vt);
        o += (size_t)snprintf(cc->name + o, sizeof cc->name - o, "+%s=%s", pv->sweep[k].spath, vt);
      }
      if (o >= sizeof cc->name)
        return fail(r, line_of(node_at(&pv->cdoc, pv->sweep[0].node)), "sweep",
                    "expected shorter keys and values (case name %.40s... longer than %d characters)", cc->name,
                    CAMP_NAME_LEN - 1);
      for (size_t j = 0; j < e * combos + m; j++)
        if (!strcmp(c->cases[j].name, cc->name))
          return fail(r, line_of(node_at(&pv->cdoc, pv->sweep[0].node)), "sweep",
                      "expected values that give distinct case names, got %s twice", cc->name);
    }
  return CAMP_OK;
}

/* Read a file (16 MiB at most) into a malloc'd, terminated buffer. */
static int read_file(const char *path, char **text, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return -errno;
  size_t cap = 4096, n = 0;
  char *b = malloc(cap);
  int r = b ? 0 : -ENOMEM;
  while (r == 0) {
    if (n + 1 >= cap) {
      if (cap >= (size_t)16 << 20) {
        r = -EFBIG;
        break;
      }
      char *nb = realloc(b, cap * 2);
      if (!nb) {
        r = -ENOMEM;
        break;
      }
      b = nb;
      cap *= 2;
    }
    const size_t got = fread(b + n, 1, cap - 1 - n, f);
    n += got;
    if (got == 0) {
      if (ferror(f)) r = -EIO;
      break;
    }
  }
  fclose(f);
  if (r) {
    free(b);
    return r;
  }
  b[n] = '\0';
  *text = b;
  *len = n;
  return 0;
}

/* Parse text as one YAML document into d. */
static int load_doc(const char *text, size_t len, const char *origin, yaml_document_t *d, char err[CAMP_ERR_LEN]) {
  yaml_parser_t p;
  if (!yaml_parser_initialize(&p)) return CAMP_ENOMEM;
  yaml_parser_set_input_string(&p, (const unsigned char *)text, len);
  int r = CAMP_OK;
  if (!yaml_parser_load(&p, d)) {
    snprintf(err, CAMP_ERR_LEN, "%s:%zu: (root): expected YAML, got a syntax error (%s)", origin,
             p.problem_mark.line + 1, p.problem ? p.problem : "?");
    r = CAMP_EFILE;
  } else {
    yaml_document_t extra;
    if (yaml_document_get_root_node(d) && yaml_parser_load(&p, &extra)) {
      if (yaml_document_get_root_node(&extra)) {
        snprintf(err, CAMP_ERR_LEN, "%s:%zu: (root): expected a single document", origin,
                 (size_t)extra.start_mark.line + 1);
        r = CAMP_EFILE;
      }
      yaml_document_delete(&extra);
    }
    if (r) yaml_document_delete(d);
  }
  yaml_parser_delete(&p);
  return r;
}

int camp_load(campaign *c, const char *path, char err[CAMP_ERR_LEN]) {
  if (!c || !path || !err) return CAMP_EINVAL;
  memset(c, 0, sizeof *c);
  err[0] = '\0';
  struct camp__priv *pv = calloc(1, sizeof *pv);
  if (!pv) return CAMP_ENOMEM;
  c->priv = pv;
  snprintf(c->path, sizeof c->path, "%s", path);
  char *text = NULL;
  size_t len = 0;
  int rr = read_file(path, &text, &len);
  if (rr) {
    snprintf(err, CAMP_ERR_LEN, "%.400s:0: file: cannot read (%s)", path, strerror(-rr));
    return CAMP_EFILE;
  }
  int r = load_doc(text, len, path, &pv->cdoc, err);
  free(text);
  if (r) return r;
  pv->have_cdoc = 1;
  creader cr = {.doc = &pv->cdoc, .origin = path, .err = err};
  static const char *const keys[] = {"name", "scenario", "seeds", "cases", "override", "sweep"};
  int v[6];
  yaml_node_t *root = yaml_document_get_root_node(&pv->cdoc);
  if ((r = read_keys(&cr, root, "", "a campaign (name, scenario, seeds, cases)", keys, 6, v))) return r;
  static const char *const req[] = {"name", "scenario", "seeds", "cases"};
  for (int i = 0; i < 4; i++)
    if (!v[i]) return fail(&cr, line_of(root), req[i], "required key missing");
  if ((r = read_name(&cr, v[0], "name", c->name))) return r;
  yaml_node_t *sn = node_at(&pv->cdoc, v[1]);
  if (sn->type != YAML_SCALAR_NODE || is_null(sn) || sn->data.scalar.length == 0 ||
      sn->data.scalar.length >= PATH_MAX / 2) {
    char got[64];
    describe(sn, got, sizeof got);
    return fail(&cr, line_of(sn), "scenario", "expected the scenario file's path (relative to this file), got %s",
                got);
  }
  const char *sp = (const char *)sn->data.scalar.value;
  if (sp[0] == '/') {
    snprintf(c->scenario, sizeof c->scenario, "%s", sp);
  } else {
    const char *slash = strrchr(path, '/');
    const int dl = slash ? (int)(slash - path) : 0;
    if (snprintf(c->scenario, sizeof c->scenario, "%.*s%s%s", dl, path, slash ? "/" : "", sp) >=
        (int)sizeof c->scenario)
      return fail(&cr, line_of(sn), "scenario", "expected a shorter path");
  }
  if ((r = read_seeds(&cr, c, v[2]))) return r;
  if ((r = read_cases(&cr, pv, v[3]))) return r;
  if (v[4]) {
    if ((r = check_override(&cr, v[4], "override"))) return r;
    pv->override = v[4];
  }
  if (v[5] && (r = read_sweep(&cr, pv, v[5]))) return r;
  if ((r = expand_cases(&cr, c))) return r;

  /* The base scenario: valid on its own (its own error line), then as a
   * document to build the runs' scenarios from. */
  scn_scenario s;
  char serr[SCN_ERR_LEN];
  if (scn_load(&s, c->scenario, serr) != SCN_OK) {
    snprintf(err, CAMP_ERR_LEN, "%s", serr);
    return CAMP_EFILE;
  }
  c->n_agents = s.n_agents;
  scn_free(&s);
  if ((rr = read_file(c->scenario, &text, &len))) {
    snprintf(err, CAMP_ERR_LEN, "%.400s:0: file: cannot read (%s)", c->scenario, strerror(-rr));
    return CAMP_EFILE;
  }
  r = load_doc(text, len, c->scenario, &pv->sdoc, err);
  free(text);
  if (r) return r;
  pv->have_sdoc = 1;
  yaml_node_t *sroot = yaml_document_get_root_node(&pv->sdoc);
  if (!sroot || sroot->type != YAML_MAPPING_NODE) {
    snprintf(err, CAMP_ERR_LEN, "%.400s:1: (root): expected a mapping", c->scenario);
    return CAMP_EFILE;
  }
  return CAMP_OK;
}

void camp_free(campaign *c) {
  if (!c) return;
  struct camp__priv *pv = c->priv;
  if (pv) {
    if (pv->have_cdoc) yaml_document_delete(&pv->cdoc);
    if (pv->have_sdoc) yaml_document_delete(&pv->sdoc);
    free(pv->entries);
    free(pv->sweep);
    free(pv);
  }
  free(c->seeds);
  free(c->cases);
  memset(c, 0, sizeof *c);
}

/* ---- building a run's scenario -------------------------------------------- */

enum { SRC_BASE = 0, SRC_CAMPAIGN = 1, SRC_TEXT = 2 };

/* Where each node of the built document came from (by node id). */
typedef struct camp_origin {
  int src;      /* SRC_* */
  size_t line;  /* in its file (SRC_BASE, SRC_CAMPAIGN) */
  int patch;    /* the patch it belongs to, -1 none */
} camp_origin;

typedef struct builder {
  const campaign *c;
  yaml_document_t out;
  camp_origin *org;
  size_t n_org, cap_org;
  const camp_patch *patches;
  size_t n_patches;
  char *err;
  int failed;   /* CAMP_* */
} builder;

#define BUILD_MAX_DEPTH 64

static int note(builder *b, int id, int src, size_t line, int patch) {
  if (!id) {
    b->failed = CAMP_ENOMEM;
    return 0;
  }
  if ((size_t)id >= b->cap_org) {
    const size_t cap = b->cap_org ? 2 * b->cap_org : 256;
    camp_origin *o = realloc(b->org, cap * sizeof *o);
    if (!o) {
      b->failed = CAMP_ENOMEM;
      return 0;
    }
    b->org = o;
    b->cap_org = cap;
  }
  b->org[id] = (camp_origin){src, line, patch};
  if ((size_t)id >= b->n_org) b->n_org = (size_t)id + 1;
  return id;
}

static int copy_node(builder *b, yaml_document_t *src, int src_kind, int id, int patch, const int *act, size_t n_act,
                     size_t depth);

/* Patch j's value as a node of the output, with the later patches act[]
 * below it applied. */
static int patch_value(builder *b, int j, const int *act, size_t n_act, size_t depth) {
  const camp_patch *p = &b->patches[j];
  struct camp__priv *pv = b->c->priv;
  if (!p->node) {
    const int id = yaml_document_add_scalar(&b->out, NULL, (yaml_char_t *)p->text, (int)strlen(p->text),
                                            YAML_PLAIN_SCALAR_STYLE);
    return note(b, id, SRC_TEXT, 0, j);
  }
  return copy_node(b, &pv->cdoc, SRC_CAMPAIGN, p->node, j, act, n_act, depth);
}

static int fail_patch(builder *b, int j, const char *fmt, const char *what) {
  const camp_patch *p = &b->patches[j];
  struct camp__priv *pv = b->c->priv;
  size_t line = 0;
  if (p->node) line = line_of(node_at(&pv->cdoc, p->node));
  snprintf(b->err, CAMP_ERR_LEN, "%.400s:%zu: %s: ", b->c->path, line, p->cpath);
  snprintf(b->err + strlen(b->err), CAMP_ERR_LEN - strlen(b->err), fmt, what);
  b->failed = CAMP_ESCENARIO;
  return 0;
}

/* A mapping built from nothing for the patches act[] (all at this depth or
 * below, none ending above it): inserted keys. */
static int make_mapping(builder *b, const int *act, size_t n_act, size_t depth, int patch);

/* The value for key (of a mapping at `depth`) from the patches act[]: the
 * last patch ending here replaces it (the deeper ones after it apply
 * inside); without one, the deeper ones apply inside the original (src,
 * id) or, when absent, a new mapping.  *any: some patch matched. */
static int keyed_value(builder *b, yaml_document_t *src, int src_kind, int id, int patch, const int *act, size_t n_act,
                       size_t depth, const char *key, long index, int *any) {
  int sub[CAMP_MAX_PATCHES] = {0};
  size_t n_sub = 0;
  int last_end = -1;
  *any = 0;
  for (size_t i = 0; i < n_act; i++) {
    const camp_patch *p = &b->patches[act[i]];
    const camp_comp *cc = &p->path.c[depth];
    const int match = index >= 0 ? cc->index == index : (cc->index < 0 && !strcmp(cc->key, key));
    if (!match) continue;
    *any = 1;
    if (p->path.n == depth + 1) {
      last_end = act[i];
      n_sub = 0; /* everything before it is replaced */
    } else if (n_sub < CAMP_MAX_PATCHES) {
      sub[n_sub++] = act[i];
    }
  }
  if (last_end >= 0) return patch_value(b, last_end, sub, n_sub, depth + 1);
  if (id) return copy_node(b, src, src_kind, id, patch, sub, n_sub, depth + 1);
  if (n_sub && b->patches[sub[0]].path.c[depth + 1].index >= 0)
    return fail_patch(b, sub[0], "%s", "expected a key path to an element that exists in the scenario");
  return make_mapping(b, sub, n_sub, depth + 1, sub[0]);
}

static int make_mapping(builder *b, const int *act, size_t n_act, size_t depth, int patch) {
  const int m = note(b, yaml_document_add_mapping(&b->out, NULL, YAML_BLOCK_MAPPING_STYLE), SRC_TEXT, 0, patch);
  if (!m) return 0;
  for (size_t i = 0; i < n_act && !b->failed; i++) {
    const camp_patch *p = &b->patches[act[i]];
    const char *key = p->path.c[depth].key;
    int seen = 0;
    for (size_t j = 0; j < i; j++)
      if (!strcmp(b->patches[act[j]].path.c[depth].key, key)) seen = 1;
    if (seen) continue;
    if (p->path.c[depth].index >= 0)
      return fail_patch(b, act[i], "%s", "expected a key path to an element that exists in the scenario");
    const int k = note(b, yaml_document_add_scalar(&b->out, NULL, (yaml_char_t *)key, (int)strlen(key),
                                                   YAML_PLAIN_SCALAR_STYLE),
                       SRC_TEXT, 0, act[i]);
    int any;
    const int v = k ? keyed_value(b, NULL, 0, 0, act[i], act, n_act, depth, key, -1, &any) : 0;
    if (!v || !yaml_document_append_mapping_pair(&b->out, m, k, v)) {
      if (!b->failed) b->failed = CAMP_ENOMEM;
      return 0;
    }
  }
  return b->failed ? 0 : m;
}

/* Copy node id of src (SRC_BASE or SRC_CAMPAIGN) with the patches act[]
 * (their components from `depth` on) applied. */
static int copy_node(builder *b, yaml_document_t *src, int src_kind, int id, int patch, const int *act, size_t n_act,
                     size_t depth) {
  yaml_node_t *n = node_at(src, id);
  if (!n || b->failed) {
    if (!b->failed) b->failed = CAMP_ENOMEM;
    return 0;
  }
  if (depth > BUILD_MAX_DEPTH) {
    snprintf(b->err, CAMP_ERR_LEN, "%.400s:%zu: (root): expected a document nested less than %d deep (an alias cycle?)",
             src_kind == SRC_BASE ? b->c->scenario : b->c->path, line_of(n), BUILD_MAX_DEPTH);
    b->failed = CAMP_ESCENARIO;
    return 0;
  }
  const size_t line = line_of(n);
  const char *tag = (const char *)n->tag;
  switch (n->type) {
  case YAML_SCALAR_NODE: {
    if (n_act) return fail_patch(b, act[0], "%s", "expected a key path through mappings and lists of the scenario");
    const int s = yaml_document_add_scalar(&b->out, (yaml_char_t *)tag, n->data.scalar.value,
                                           (int)n->data.scalar.length, n->data.scalar.style);
    return note(b, s, src_kind, line, patch);
  }
  case YAML_SEQUENCE_NODE: {
    for (size_t i = 0; i < n_act; i++) {
      const camp_comp *cc = &b->patches[act[i]].path.c[depth];
      const long len = (long)(n->data.sequence.items.top - n->data.sequence.items.start);
      if (cc->index < 0 || cc->index >= len)
        return fail_patch(b, act[i], "%s", "expected a key path to an element that exists in the scenario");
    }
    const int q = note(b, yaml_document_add_sequence(&b->out, (yaml_char_t *)tag, n->data.sequence.style), src_kind,
                       line, patch);
    if (!q) return 0;
    for (yaml_node_item_t *it = n->data.sequence.items.start; it < n->data.sequence.items.top; it++) {
      int any;
      const long index = (long)(it - n->data.sequence.items.start);
      const int v = keyed_value(b, src, src_kind, *it, patch, act, n_act, depth, "", index, &any);
      if (!v || !yaml_document_append_sequence_item(&b->out, q, v)) {
        if (!b->failed) b->failed = CAMP_ENOMEM;
        return 0;
      }
    }
    return q;
  }
  case YAML_MAPPING_NODE: {
    for (size_t i = 0; i < n_act; i++)
      if (b->patches[act[i]].path.c[depth].index >= 0)
        return fail_patch(b, act[i], "%s", "expected a key path through mappings and lists of the scenario");
    const int m = note(b, yaml_document_add_mapping(&b->out, (yaml_char_t *)tag, n->data.mapping.style), src_kind,
                       line, patch);
    if (!m) return 0;
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
      yaml_node_t *k = node_at(src, p->key);
      const char *key = k && k->type == YAML_SCALAR_NODE ? (const char *)k->data.scalar.value : "";
      const int kid = copy_node(b, src, src_kind, p->key, patch, NULL, 0, depth + 1);
      int any;
      const int v = kid ? keyed_value(b, src, src_kind, p->value, patch, act, n_act, depth, key, -1, &any) : 0;
      if (!v || !yaml_document_append_mapping_pair(&b->out, m, kid, v)) {
        if (!b->failed) b->failed = CAMP_ENOMEM;
        return 0;
      }
    }
    /* keys the patches insert: those matching no key of the mapping */
    int ins[CAMP_MAX_PATCHES];
    size_t n_ins = 0;
    for (size_t i = 0; i < n_act && n_ins < CAMP_MAX_PATCHES; i++) {
      const char *key = b->patches[act[i]].path.c[depth].key;
      int found = 0;
      for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top && !found; p++) {
        yaml_node_t *k = node_at(src, p->key);
        found = k && k->type == YAML_SCALAR_NODE && !strcmp((const char *)k->data.scalar.value, key);
      }
      if (!found) ins[n_ins++] = act[i];
    }
    for (size_t i = 0; i < n_ins && !b->failed; i++) {
      const char *key = b->patches[ins[i]].path.c[depth].key;
      int seen = 0;
      for (size_t j = 0; j < i; j++)
        if (!strcmp(b->patches[ins[j]].path.c[depth].key, key)) seen = 1;
      if (seen) continue;
      const int kid = note(b, yaml_document_add_scalar(&b->out, NULL, (yaml_char_t *)key, (int)strlen(key),
                                                       YAML_PLAIN_SCALAR_STYLE),
                           SRC_TEXT, 0, ins[i]);
      int any;
      const int v = kid ? keyed_value(b, NULL, 0, 0, ins[i], ins, n_ins, depth, key, -1, &any) : 0;
      if (!v || !yaml_document_append_mapping_pair(&b->out, m, kid, v)) {
        if (!b->failed) b->failed = CAMP_ENOMEM;
        return 0;
      }
    }
    return b->failed ? 0 : m;
  }
  default:
    b->failed = CAMP_ENOMEM;
    return 0;
  }
}

/* The patches of case i with seed, in the order they apply. */
static int case_patches(const campaign *c, size_t i, uint64_t seed, camp_patch **out, size_t *n) {
  struct camp__priv *pv = c->priv;
  const camp_case *cc = &c->cases[i];
  const camp_entry *e = &pv->entries[cc->entry];
  size_t cap = pv->n_sweep + 2;
  const int ov[2] = {pv->override, e->override};
  for (int k = 0; k < 2; k++)
    if (ov[k]) {
      yaml_node_t *m = node_at(&pv->cdoc, ov[k]);
      cap += (size_t)(m->data.mapping.pairs.top - m->data.mapping.pairs.start);
    }
  camp_patch *p = calloc(cap, sizeof *p);
  if (!p) return CAMP_ENOMEM;
  size_t np = 0;
  for (int k = 0; k < 2; k++) {
    if (!ov[k]) continue;
    yaml_node_t *m = node_at(&pv->cdoc, ov[k]);
    for (yaml_node_pair_t *q = m->data.mapping.pairs.start; q < m->data.mapping.pairs.top; q++) {
      const char *key = (const char *)node_at(&pv->cdoc, q->key)->data.scalar.value;
      path_parse(key, &p[np].path); /* checked at load */
      snprintf(p[np].spath, sizeof p[np].spath, "%s", key);
      if (k == 0) snprintf(p[np].cpath, sizeof p[np].cpath, "override.%s", key);
      else snprintf(p[np].cpath, sizeof p[np].cpath, "cases[%zu].override.%s", cc->entry, key);
      p[np++].node = q->value;
    }
  }
  for (size_t k = 0; k < pv->n_sweep; k++) {
    const size_t v = combo_pick(pv, cc->combo, k);
    yaml_node_t *seq = node_at(&pv->cdoc, pv->sweep[k].node);
    p[np].path = pv->sweep[k].path;
    snprintf(p[np].spath, sizeof p[np].spath, "%s", pv->sweep[k].spath);
    snprintf(p[np].cpath, sizeof p[np].cpath, "sweep.%s[%zu]", pv->sweep[k].spath, v);
    p[np++].node = seq->data.sequence.items.start[v];
  }
  path_parse("faults", &p[np].path);
  snprintf(p[np].spath, sizeof p[np].spath, "faults");
  snprintf(p[np].cpath, sizeof p[np].cpath, "cases[%zu].faults", cc->entry);
  p[np++].node = e->faults;
  path_parse("seed", &p[np].path);
  snprintf(p[np].spath, sizeof p[np].spath, "seed");
  snprintf(p[np].cpath, sizeof p[np].cpath, "seeds");
  snprintf(p[np++].text, sizeof p[0].text, "%llu", (unsigned long long)seed);
  *out = p;
  *n = np;
  return CAMP_OK;
}

typedef struct outbuf {
  char *b;
  size_t n, cap;
  int oom;
} outbuf;

static int write_out(void *data, unsigned char *buf, size_t size) {
  outbuf *o = data;
  if (o->n + size + 1 > o->cap) {
    size_t cap = o->cap ? o->cap : 4096;
    while (o->n + size + 1 > cap) cap *= 2;
    char *nb = realloc(o->b, cap);
    if (!nb) {
      o->oom = 1;
      return 0;
    }
    o->b = nb;
    o->cap = cap;
  }
  memcpy(o->b + o->n, buf, size);
  o->n += size;
  o->b[o->n] = '\0';
  return 1;
}

/* Build case i's text with seed; the origin table into *org (n_org
 * entries by node id) when org is not NULL, the patches into *patches. */
static int build(const campaign *c, size_t i, uint64_t seed, char **yaml, camp_origin **org, size_t *n_org,
                 camp_patch **patches, char err[CAMP_ERR_LEN]) {
  struct camp__priv *pv = c->priv;
  builder b = {.c = c, .err = err};
  camp_patch *pt;
  size_t npt;
  int r = case_patches(c, i, seed, &pt, &npt);
  if (r) return r;
  b.patches = pt;
  b.n_patches = npt;
  if (!yaml_document_initialize(&b.out, NULL, NULL, NULL, 1, 1)) {
    free(pt);
    return CAMP_ENOMEM;
  }
  int act[CAMP_MAX_PATCHES];
  size_t n_act = 0;
  for (size_t k = 0; k < npt && n_act < sizeof act / sizeof act[0]; k++) act[n_act++] = (int)k;
  yaml_node_t *root = yaml_document_get_root_node(&pv->sdoc);
  const int root_id = (int)(root - pv->sdoc.nodes.start) + 1;
  copy_node(&b, &pv->sdoc, SRC_BASE, root_id, -1, act, n_act, 0);
  if (b.failed) {
    yaml_document_delete(&b.out);
    free(b.org);
    free(pt);
    return b.failed;
  }
  outbuf o = {0};
  char head[512];
  snprintf(head, sizeof head, "# swarmdock campaign %s (%.100s): case %s, seed %llu, from %.100s\n", c->name, c->path,
           c->cases[i].name, (unsigned long long)seed, c->scenario);
  for (char *q = head; q[1]; q++)
    if ((unsigned char)*q < 0x20) *q = ' ';
  write_out(&o, (unsigned char *)head, strlen(head));
  yaml_emitter_t em;
  r = CAMP_ENOMEM;
  if (yaml_emitter_initialize(&em)) {
    yaml_emitter_set_output(&em, write_out, &o);
    yaml_emitter_set_width(&em, -1);
    yaml_emitter_set_unicode(&em, 1);
    const int ok = yaml_emitter_open(&em) && yaml_emitter_dump(&em, &b.out) && yaml_emitter_close(&em);
    yaml_emitter_delete(&em);
    if (ok && !o.oom) r = CAMP_OK;
  } else {
    yaml_document_delete(&b.out);
  }
  if (r != CAMP_OK) {
    free(o.b);
    free(b.org);
    free(pt);
    return r;
  }
  *yaml = o.b;
  if (org) {
    *org = b.org;
    *n_org = b.n_org;
  } else {
    free(b.org);
  }
  if (patches) *patches = pt;
  else free(pt);
  return CAMP_OK;
}

int camp_build(const campaign *c, size_t i, uint64_t seed, char **yaml, char err[CAMP_ERR_LEN]) {
  if (!c || !c->priv || i >= c->n_cases || !yaml || !err) return CAMP_EINVAL;
  return build(c, i, seed, yaml, NULL, NULL, NULL, err);
}

/* Where line `line` of the built text came from: the first node on it, or
 * the first there that a patch put in (`duration_s: -5`: the key is the
 * base's, the value the campaign's).  0 when no node starts there. */
static int locate(const campaign *c, yaml_document_t *d, const camp_origin *org, size_t n_org, const camp_patch *pt,
                  const char *origin, size_t line, const char **file, size_t *fline, const camp_patch **pp) {
  size_t id = 0;
  for (yaml_node_t *n = d->nodes.start; n < d->nodes.top; n++) {
    const size_t k = (size_t)(n - d->nodes.start) + 1;
    if (n->start_mark.line + 1 != line || k >= n_org) continue;
    if (!id) id = k;
    if (org[k].patch >= 0) {
      id = k;
      break;
    }
  }
  if (!id) return 0;
  const camp_origin *o = &org[id];
  *pp = o->patch >= 0 ? &pt[o->patch] : NULL;
  if (o->src == SRC_BASE) {
    *file = c->scenario;
    *fline = o->line;
  } else if (o->src == SRC_CAMPAIGN) {
    *file = c->path;
    *fline = o->line;
  } else if (*pp && (*pp)->node) { /* a key a patch inserted: the patch's line */
    *file = c->path;
    *fline = line_of(node_at(&c->priv->cdoc, (*pp)->node));
  } else {                         /* the seed: the built file itself */
    *file = origin;
    *fline = line;
  }
  return 1;
}

/* Re-address a scenario error line "ORIGIN:L: PATH: ..." of the built text
 * to the file and line the offending node came from, its path to the
 * campaign file's key path when it came from there, and each "line N" the
 * message names to where that line came from. */
static void readdress(const campaign *c, const char *case_name, const char *text, const char *origin,
                      const camp_origin *org, size_t n_org, const camp_patch *pt, const char *serr,
                      char err[CAMP_ERR_LEN]) {
  snprintf(err, CAMP_ERR_LEN, "%s", serr);
  const size_t ol = strlen(origin);
  if (strncmp(serr, origin, ol) || serr[ol] != ':') return;
  char *end;
  const unsigned long line = strtoul(serr + ol + 1, &end, 10);
  if (end == serr + ol + 1 || *end != ':' || line == 0) return;
  const char *rest = end + 1; /* " PATH: message" */
  yaml_parser_t p;
  yaml_document_t d;
  if (!yaml_parser_initialize(&p)) return;
  yaml_parser_set_input_string(&p, (const unsigned char *)text, strlen(text));
  if (!yaml_parser_load(&p, &d)) {
    yaml_parser_delete(&p);
    return;
  }
  const char *file;
  size_t fline;
  const camp_patch *pp;
  if (locate(c, &d, org, n_org, pt, origin, line, &file, &fline, &pp)) {
    char msg[CAMP_ERR_LEN];
    size_t o = 0;
    /* the path: the campaign's key path when a patch put the value there */
    const char *q = rest;
    if (pp && file == c->path && rest[0] == ' ') {
      const size_t sl = strlen(pp->spath);
      if (!strncmp(rest + 1, pp->spath, sl) && (rest[1 + sl] == ':' || rest[1 + sl] == '.' || rest[1 + sl] == '[')) {
        o = (size_t)snprintf(msg, sizeof msg, " %s", pp->cpath);
        q = rest + 1 + sl;
      }
    }
    /* the message, each "line N" re-addressed */
    while (*q && o + 1 < sizeof msg) {
      if (!strncmp(q, "line ", 5) && q[5] >= '0' && q[5] <= '9' && (q == rest || q[-1] == '(' || q[-1] == ' ')) {
        const unsigned long n = strtoul(q + 5, &end, 10);
        const char *rf;
        size_t rl;
        const camp_patch *rp;
        if (locate(c, &d, org, n_org, pt, origin, n, &rf, &rl, &rp)) {
          if (rf == file)
            o += (size_t)snprintf(msg + o, sizeof msg - o, "line %zu", rl);
          else
            o += (size_t)snprintf(msg + o, sizeof msg - o, "line %zu of %.300s", rl, rf);
          q = end;
          continue;
        }
      }
      msg[o++] = *q++;
    }
    msg[o < sizeof msg ? o : sizeof msg - 1] = '\0';
    if (file == c->scenario) /* the base scenario's node: the case says which run found it wrong */
      snprintf(err, CAMP_ERR_LEN, "%.300s:%zu:%.500s (in case %.150s)", file, fline, msg, case_name);
    else
      snprintf(err, CAMP_ERR_LEN, "%.400s:%zu:%.560s", file, fline, msg);
  }
  yaml_document_delete(&d);
  yaml_parser_delete(&p);
}

int camp_check(const campaign *c, char err[CAMP_ERR_LEN]) {
  if (!c || !c->priv || !err) return CAMP_EINVAL;
  asm_plan *a = calloc(1, sizeof *a);
  if (!a) return CAMP_ENOMEM;
  int r = CAMP_OK;
  for (size_t i = 0; i < c->n_cases && r == CAMP_OK; i++)
    for (size_t k = 0; k < c->n_seeds && r == CAMP_OK; k++) {
      char *text;
      camp_origin *org;
      size_t n_org;
      camp_patch *pt;
      if ((r = build(c, i, c->seeds[k], &text, &org, &n_org, &pt, err))) break;
      char origin[CAMP_NAME_LEN + 64];
      snprintf(origin, sizeof origin, "%s/seed-%llu/input.yaml", c->cases[i].name, (unsigned long long)c->seeds[k]);
      scn_scenario s;
      char serr[SCN_ERR_LEN];
      int ok = scn_parse(&s, text, strlen(text), origin, serr) == SCN_OK;
      if (ok) {
        ok = scn_check_runnable(&s, origin, serr) == SCN_OK;
        if (ok) {
          memset(a, 0, sizeof *a);
          ok = asm_expand(&s, origin, a, serr) == SCN_OK;
        }
        scn_free(&s);
      }
      if (!ok) {
        readdress(c, c->cases[i].name, text, origin, org, n_org, pt, serr, err);
        r = CAMP_ESCENARIO;
      }
      free(text);
      free(org);
      free(pt);
    }
  free(a);
  return r;
}
