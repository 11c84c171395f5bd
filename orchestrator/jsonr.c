/* jsonr.c — the small JSON reader (jsonr.h). */
#include "jsonr.h"

#include <stdlib.h>
#include <string.h>

const char *jsonr_strerror(int err) {
  switch (err) {
#define JSONR_STR_(name, val, str) \
  case (val):                      \
    return (str);
    JSONR_ERRNO_MAP(JSONR_STR_)
#undef JSONR_STR_
  default:
    return "unknown JSON reader error";
  }
}

typedef struct jparse {
  jsonr *j;
  size_t len, pos;
} jparse;

static void skip_ws(jparse *p) {
  while (p->pos < p->len) {
    const char c = p->j->text[p->pos];
    if (c != ' ' && c != '\t' && c != '\n' && c != '\r') break;
    p->pos++;
  }
}

/* A new node (index), or 0 out of memory. */
static size_t new_node(jparse *p, jsonr_type t) {
  jsonr *j = p->j;
  if (j->count == j->cap) {
    const size_t cap = j->cap ? 2 * j->cap : 64;
    jsonr_node *n = realloc(j->n, cap * sizeof *n);
    if (!n) return 0;
    j->n = n;
    j->cap = cap;
  }
  memset(&j->n[j->count], 0, sizeof j->n[0]);
  j->n[j->count].type = t;
  j->n[j->count].start = p->pos;
  return j->count++;
}

static int hexval(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/* A string at p->pos (the opening quote); *out its node. */
static int parse_string(jparse *p, size_t *out) {
  const char *t = p->j->text;
  p->pos++;
  const size_t id = new_node(p, JSONR_STRING);
  if (!id) return JSONR_ENOMEM;
  while (p->pos < p->len && t[p->pos] != '"') {
    const unsigned char c = (unsigned char)t[p->pos];
    if (c < 0x20) return JSONR_ESYNTAX;
    if (c == '\\') {
      if (++p->pos >= p->len) return JSONR_ESYNTAX;
      const char e = t[p->pos];
      if (e == 'u') {
        if (p->pos + 4 >= p->len) return JSONR_ESYNTAX;
        for (int k = 1; k <= 4; k++)
          if (hexval(t[p->pos + (size_t)k]) < 0) return JSONR_ESYNTAX;
        p->pos += 4;
      } else if (!strchr("\"\\/bfnrt", e)) {
        return JSONR_ESYNTAX;
      }
    }
    p->pos++;
  }
  if (p->pos >= p->len) return JSONR_ESYNTAX;
  p->j->n[id].len = p->pos - p->j->n[id].start;
  p->pos++;
  *out = id;
  return JSONR_OK;
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

static int parse_number(jparse *p, size_t *out) {
  const char *t = p->j->text;
  const size_t s = p->pos;
  size_t i = s;
  if (i < p->len && t[i] == '-') i++;
  if (i >= p->len || !is_digit(t[i])) return JSONR_ESYNTAX;
  if (t[i] == '0') i++;
  else
    while (i < p->len && is_digit(t[i])) i++;
  if (i < p->len && t[i] == '.') {
    if (++i >= p->len || !is_digit(t[i])) return JSONR_ESYNTAX;
    while (i < p->len && is_digit(t[i])) i++;
  }
  if (i < p->len && (t[i] == 'e' || t[i] == 'E')) {
    i++;
    if (i < p->len && (t[i] == '+' || t[i] == '-')) i++;
    if (i >= p->len || !is_digit(t[i])) return JSONR_ESYNTAX;
    while (i < p->len && is_digit(t[i])) i++;
  }
  char buf[64];
  if (i - s >= sizeof buf) return JSONR_ESYNTAX;
  memcpy(buf, t + s, i - s);
  buf[i - s] = '\0';
  const size_t id = new_node(p, JSONR_NUMBER);
  if (!id) return JSONR_ENOMEM;
  p->j->n[id].len = i - s;
  p->j->n[id].num = strtod(buf, NULL);
  p->pos = i;
  *out = id;
  return JSONR_OK;
}

static int parse_value(jparse *p, int depth, size_t *out);

/* An array or object at p->pos; members get their key. */
static int parse_container(jparse *p, int depth, size_t *out) {
  const int obj = p->j->text[p->pos] == '{';
  const char close = obj ? '}' : ']';
  const size_t id = new_node(p, obj ? JSONR_OBJECT : JSONR_ARRAY);
  if (!id) return JSONR_ENOMEM;
  p->pos++;
  skip_ws(p);
  size_t last = 0;
  if (p->pos < p->len && p->j->text[p->pos] == close) {
    p->pos++;
    *out = id;
    return JSONR_OK;
  }
  for (;;) {
    size_t key = 0, v;
    skip_ws(p);
    if (obj) {
      if (p->pos >= p->len || p->j->text[p->pos] != '"') return JSONR_ESYNTAX;
      int r = parse_string(p, &key);
      if (r) return r;
      skip_ws(p);
      if (p->pos >= p->len || p->j->text[p->pos] != ':') return JSONR_ESYNTAX;
      p->pos++;
    }
    int r = parse_value(p, depth + 1, &v);
    if (r) return r;
    p->j->n[v].key = key;
    if (last) p->j->n[last].next = v;
    else p->j->n[id].child = v;
    last = v;
    skip_ws(p);
    if (p->pos >= p->len) return JSONR_ESYNTAX;
    const char c = p->j->text[p->pos++];
    if (c == close) break;
    if (c != ',') return JSONR_ESYNTAX;
  }
  p->j->n[id].len = p->pos - p->j->n[id].start;
  *out = id;
  return JSONR_OK;
}

static int parse_word(jparse *p, const char *w, jsonr_type t, size_t *out) {
  const size_t n = strlen(w);
  if (p->len - p->pos < n || memcmp(p->j->text + p->pos, w, n)) return JSONR_ESYNTAX;
  const size_t id = new_node(p, t);
  if (!id) return JSONR_ENOMEM;
  p->j->n[id].len = n;
  p->pos += n;
  *out = id;
  return JSONR_OK;
}

static int parse_value(jparse *p, int depth, size_t *out) {
  if (depth > JSONR_MAX_DEPTH) return JSONR_EDEPTH;
  skip_ws(p);
  if (p->pos >= p->len) return JSONR_ESYNTAX;
  switch (p->j->text[p->pos]) {
  case '{':
  case '[':
    return parse_container(p, depth, out);
  case '"':
    return parse_string(p, out);
  case 't':
    return parse_word(p, "true", JSONR_TRUE, out);
  case 'f':
    return parse_word(p, "false", JSONR_FALSE, out);
  case 'n':
    return parse_word(p, "null", JSONR_NULL, out);
  default:
    return parse_number(p, out);
  }
}

int jsonr_parse(jsonr *j, const char *text, size_t len) {
  if (!j || !text) return JSONR_EINVAL;
  memset(j, 0, sizeof *j);
  j->text = text;
  jparse p = {.j = j, .len = len};
  size_t root;
  new_node(&p, JSONR_NULL); /* n[0]: "none" */
  int r = j->count == 1 ? JSONR_OK : JSONR_ENOMEM;
  if (r == JSONR_OK) r = parse_value(&p, 0, &root);
  if (r == JSONR_OK) {
    skip_ws(&p);
    if (p.pos != len) r = JSONR_ESYNTAX;
  }
  if (r != JSONR_OK) jsonr_free(j);
  return r;
}

void jsonr_free(jsonr *j) {
  if (!j) return;
  free(j->n);
  j->n = NULL;
  j->count = j->cap = 0;
}

const jsonr_node *jsonr_root(const jsonr *j) { return j && j->count > 1 ? &j->n[1] : NULL; }

static int str_eq(const jsonr *j, const jsonr_node *s, const char *key) {
  const size_t n = strlen(key);
  return s->len == n && !memcmp(j->text + s->start, key, n);
}

const jsonr_node *jsonr_get(const jsonr *j, const jsonr_node *o, const char *key) {
  if (!j || !o || o->type != JSONR_OBJECT) return NULL;
  for (size_t i = o->child; i; i = j->n[i].next)
    if (str_eq(j, &j->n[j->n[i].key], key)) return &j->n[i];
  return NULL;
}

const jsonr_node *jsonr_first(const jsonr *j, const jsonr_node *v) {
  if (!j || !v || (v->type != JSONR_ARRAY && v->type != JSONR_OBJECT) || !v->child) return NULL;
  return &j->n[v->child];
}

const jsonr_node *jsonr_next(const jsonr *j, const jsonr_node *v) {
  return j && v && v->next ? &j->n[v->next] : NULL;
}

double jsonr_num(const jsonr_node *v, double fallback) {
  return v && v->type == JSONR_NUMBER ? v->num : fallback;
}

int jsonr_bool(const jsonr_node *v, int fallback) {
  if (v && v->type == JSONR_TRUE) return 1;
  if (v && v->type == JSONR_FALSE) return 0;
  return fallback;
}

char *jsonr_str(const jsonr *j, const jsonr_node *v, char *out, size_t len) {
  if (!out || !len) return out;
  size_t o = 0;
  if (j && v && v->type == JSONR_STRING) {
    const char *t = j->text + v->start;
    for (size_t i = 0; i < v->len && o + 1 < len; i++) {
      char c = t[i];
      if (c == '\\' && i + 1 < v->len) {
        const char e = t[++i];
        switch (e) {
        case 'b': c = '\b'; break;
        case 'f': c = '\f'; break;
        case 'n': c = '\n'; break;
        case 'r': c = '\r'; break;
        case 't': c = '\t'; break;
        case 'u': {
          int cp = 0;
          for (int k = 1; k <= 4 && i + (size_t)k < v->len; k++) cp = cp * 16 + hexval(t[i + (size_t)k]);
          i += 4;
          c = cp < 0x80 ? (char)cp : '?';
          break;
        }
        default: c = e; break;
        }
      }
      out[o++] = c;
    }
  }
  out[o] = '\0';
  return out;
}
